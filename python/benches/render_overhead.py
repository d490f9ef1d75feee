"""The cost of a frame rendered from Python against the command's frame on
the same view: prints numbers, asserts nothing.

Alternates, round by round, one `curvipeel render --dataset NAME` process
and one `curvipeel.render(grid)` call in this process (the grid loaded once,
as a notebook keeps it; the process's first frame, which opens the EGL
display, is reported apart), and reports per side the median wall and CPU
seconds (CPU: every thread's user + system time, the child's for the
command) and the frame's own parts as the statistics give them (the frame,
`total_s`; the GL set-up of its renderer: context, shaders, upload,
warm-up; pre-processing), so that what is left is the front end's:
process start, libEGL and the display, the grid's read for the command;
the scene's copy, the record's hashes, numpy and JSON for Python.

    python python/benches/render_overhead.py --cli target/release/curvipeel [--rounds 10]

Both sides should be built alike (the command with `cargo build --release`,
the package with `pip install ./python`, release too); say which commit and
whether the machine was shared when quoting the numbers.
"""

import argparse
import json
import os
import resource
import statistics
import subprocess
import tempfile
import time

import curvipeel


def cpu(who):
    r = resource.getrusage(who)
    return r.ru_utime + r.ru_stime


def parts(stats):
    s = stats["setup"]
    gl = s["context_s"] + s["compile_s"] + s["upload_s"] + s["warmup_s"]
    return stats["total_s"], gl, s["preprocess_s"], s["read_s"]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--cli", required=True, help="the curvipeel command (a release build)")
    ap.add_argument("--dataset", default="bluntfin")
    ap.add_argument("--size", type=int, default=256)
    ap.add_argument("--rounds", type=int, default=10)
    args = ap.parse_args()

    grid = curvipeel.datasets.load(args.dataset)
    t0, c0 = time.perf_counter(), cpu(resource.RUSAGE_SELF)
    first = curvipeel.render(grid, size=args.size)
    first_wall, first_cpu = time.perf_counter() - t0, cpu(resource.RUSAGE_SELF) - c0

    rows = {"command": [], "python": []}
    with tempfile.TemporaryDirectory() as tmp:
        out, stats_path = os.path.join(tmp, "f.png"), os.path.join(tmp, "f.json")
        for _ in range(args.rounds):
            c0, t0 = cpu(resource.RUSAGE_CHILDREN), time.perf_counter()
            subprocess.run(
                [args.cli, "render", "--dataset", args.dataset, "--size", str(args.size),
                 "--out", out, "--stats", stats_path],
                check=True, stdout=subprocess.DEVNULL,
            )
            wall, used = time.perf_counter() - t0, cpu(resource.RUSAGE_CHILDREN) - c0
            with open(stats_path) as f:
                stats = json.load(f)
            rows["command"].append((wall, used, *parts(stats), stats["image"]["sha256"]))

            c0, t0 = cpu(resource.RUSAGE_SELF), time.perf_counter()
            frame = curvipeel.render(grid, size=args.size)
            wall, used = time.perf_counter() - t0, cpu(resource.RUSAGE_SELF) - c0
            # The grid was read once, before: no read in the call.
            total, gl, pre, _ = parts(frame.stats)
            rows["python"].append((wall, used, total, gl, pre, 0.0, frame.stats["image"]["sha256"]))

    same = {r[-1] for side in rows.values() for r in side} == {first.stats["image"]["sha256"]}
    print(f"{args.dataset} at {args.size}², {args.rounds} alternated rounds, medians (seconds); "
          f"curvipeel {curvipeel.__version__} commit {curvipeel.COMMIT[:7]}; "
          f"same image bits on both sides: {same}")
    print(f"{'':<10} {'wall':>7} {'cpu':>7} {'frame':>7} {'gl set-up':>9} {'preproc':>7} "
          f"{'read':>7} {'rest (wall − parts)':>20}")
    for side, data in rows.items():
        med = [statistics.median(r[i] for r in data) for i in range(6)]
        rest = statistics.median(r[0] - r[2] - r[3] - r[4] - r[5] for r in data)
        print(f"{side:<10} {med[0]:7.3f} {med[1]:7.3f} {med[2]:7.3f} {med[3]:9.3f} {med[4]:7.3f} "
              f"{med[5]:7.3f} {rest:20.3f}")
    w = statistics.median(b[0] / a[0] for a, b in zip(rows["command"], rows["python"]))
    c = statistics.median(b[1] / a[1] for a, b in zip(rows["command"], rows["python"]))
    print(f"python / command per round: wall {w:.2f}×, cpu {c:.2f}×")
    print(f"the process's first python frame (opens the EGL display): wall {first_wall:.3f} s, "
          f"cpu {first_cpu:.3f} s")


if __name__ == "__main__":
    main()
