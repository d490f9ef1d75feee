"""One EGL display per process, frames from several Python threads at once,
the GIL released while a frame renders."""

import threading
import time
from concurrent.futures import ThreadPoolExecutor

import numpy as np

import curvipeel
from conftest import box, warped


def scenes(bluntfin):
    nodes, scalars = warped(6, 5, 4)
    return [
        lambda: curvipeel.render(bluntfin, size=96),
        lambda: curvipeel.render(nodes, scalars, size=64, azimuth=30.0),
        lambda: curvipeel.render(box(1, 2, 3), np.linspace(0, 1, 8).reshape(2, 2, 2), size=48),
    ]


def test_frames_from_several_threads_are_the_serial_frames(bluntfin):
    jobs = scenes(bluntfin)
    serial = [job().stats["image"]["sha256"] for job in jobs]
    # Each scene twice, six frames on three threads at once: each its own
    # GL context on the one display; the same bits as alone.
    with ThreadPoolExecutor(max_workers=3) as pool:
        futures = [(i, pool.submit(jobs[i])) for i in [0, 1, 2, 2, 1, 0]]
        for i, f in futures:
            assert f.result().stats["image"]["sha256"] == serial[i], f"scene {i}"


def test_the_gil_is_released_while_a_frame_renders(bluntfin):
    span = {}

    def worker():
        span["start"] = time.perf_counter()
        span["frame"] = curvipeel.render(bluntfin, size=256)
        span["end"] = time.perf_counter()

    ticks = []
    t = threading.Thread(target=worker)
    t.start()
    while t.is_alive():
        ticks.append(time.perf_counter())
        time.sleep(0.001)
    t.join()
    assert span["frame"].iterations == 75
    # The middle 60 % of the call is the frame itself (the Python around it
    # takes milliseconds). Holding the GIL there, the render would let this
    # thread run no line: no tick. Released, this thread ticks about every
    # millisecond; ask for a tenth of that.
    d = span["end"] - span["start"]
    lo, hi = span["start"] + 0.2 * d, span["end"] - 0.2 * d
    inside = sum(lo < x < hi for x in ticks)
    assert inside >= 0.6 * d * 1000 / 10, f"{inside} ticks in {0.6 * d:.3f} s"
