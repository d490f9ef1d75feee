"""Shared helpers of the Python package's tests.

The tests need headless GL (EGL and Mesa: Debian's libegl1 libegl-mesa0
libgl1-mesa-dri), the paper's data files (Blunt Fin, found by the same
lookup as the command: ``$CURVIPEEL_DATA_DIR``, else the user cache) and,
where they compare with the command, the ``curvipeel`` binary
(``$CURVIPEEL_CLI``, else ``target/debug/curvipeel`` of the checkout or of
``$CARGO_TARGET_DIR``). None is skipped when missing: each test fails
saying what to install or where the file goes.
"""

import json
import os
import struct
import subprocess
import zlib
from pathlib import Path

import numpy as np
import pytest

#: The checkout's root (python/tests/ is two levels below it).
REPO = Path(__file__).resolve().parents[2]


def cli_path():
    """The ``curvipeel`` command the tests compare with."""
    candidates = []
    if os.environ.get("CURVIPEEL_CLI"):
        candidates.append(Path(os.environ["CURVIPEEL_CLI"]))
    if os.environ.get("CARGO_TARGET_DIR"):
        candidates.append(Path(os.environ["CARGO_TARGET_DIR"]) / "debug" / "curvipeel")
    candidates.append(REPO / "target" / "debug" / "curvipeel")
    for c in candidates:
        if c.is_file() and os.access(c, os.X_OK):
            return c
    pytest.fail(
        "the curvipeel command is needed to compare with: build it (`cargo test --locked` or "
        "`cargo build --locked`, as scripts/test.sh does) or set CURVIPEEL_CLI to its path; "
        f"looked at {', '.join(str(c) for c in candidates)}"
    )


@pytest.fixture(scope="session")
def cli():
    """Runs the command: ``cli("render", "--dataset", ...)`` → CompletedProcess."""
    exe = cli_path()

    def run(*args, check=True):
        p = subprocess.run([str(exe), *map(str, args)], capture_output=True, text=True)
        if check and p.returncode != 0:
            pytest.fail(f"curvipeel {' '.join(map(str, args))} exited {p.returncode}:\n{p.stdout}\n{p.stderr}")
        return p

    return run


@pytest.fixture(scope="session")
def bluntfin():
    """Blunt Fin through the command's data lookup (fails loudly when the
    data is in no data folder and cannot be downloaded)."""
    import curvipeel

    return curvipeel.datasets.load("bluntfin")


def read_png_rgb(path):
    """An 8-bit RGB PNG (what ``render --out`` writes) as uint8 (H, W, 3),
    decoded here (zlib and the five PNG filters) so that the comparison
    needs no imaging library."""
    data = Path(path).read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", f"{path}: not a PNG"
    pos, idat, header = 8, b"", None
    while pos < len(data):
        (length,) = struct.unpack(">I", data[pos : pos + 4])
        kind = data[pos + 4 : pos + 8]
        body = data[pos + 8 : pos + 8 + length]
        if kind == b"IHDR":
            header = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat += body
        pos += 12 + length
    width, height, depth, colour, _, _, interlace = header
    assert (depth, colour, interlace) == (8, 2, 0), f"{path}: expected 8-bit RGB, not interlaced"
    raw = zlib.decompress(idat)
    stride, bpp = width * 3, 3
    out = np.zeros((height, stride), dtype=np.uint8)
    prev = np.zeros(stride, dtype=np.int32)
    for y in range(height):
        f = raw[y * (stride + 1)]
        line = np.frombuffer(raw, np.uint8, stride, y * (stride + 1) + 1).astype(np.int32)
        cur = np.zeros(stride, dtype=np.int32)
        for x in range(stride):
            a = cur[x - bpp] if x >= bpp else 0
            b = prev[x]
            c = prev[x - bpp] if x >= bpp else 0
            if f == 0:
                pred = 0
            elif f == 1:
                pred = a
            elif f == 2:
                pred = b
            elif f == 3:
                pred = (a + b) // 2
            else:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                pred = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
            cur[x] = (line[x] + pred) & 0xFF
        out[y] = cur
        prev = cur
    return out.reshape(height, width, 3)


def read_json(path):
    return json.loads(Path(path).read_text())


#: The counts ``render --repeat`` compares (src/render/record.rs's COUNTS).
COUNTS = (
    "iterations", "rendered_cells", "distinct_cells", "loop_end", "stuck_rays",
    "stuck_resolutions", "edge_tie_rays", "edge_tie_passes", "deadlocked_rays", "cpu_steps",
    "watchdog_steps", "reentries", "entry_peels", "cycled_rays", "off_grid_rays",
    "drawn_triangles", "culled_triangles", "pass_pixels", "rays", "rays_with_reentry",
    "unfinished_rays",
)


def box(x, y, z):
    """The nodes (2, 2, 2, 3) of the box [0, x] × [0, y] × [0, z], one cell."""
    nodes = np.zeros((2, 2, 2, 3))
    for i in range(2):
        for j in range(2):
            for k in range(2):
                nodes[i, j, k] = (i * x, j * y, k * z)
    return nodes


def warped(ni, nj, nk):
    """A smoothly warped grid of ni×nj×nk nodes with a scalar that varies
    along every axis (so that a transposed axis shows in the image)."""
    i, j, k = np.meshgrid(np.arange(ni), np.arange(nj), np.arange(nk), indexing="ij")
    x = i + 0.15 * np.sin(0.9 * j + 0.4 * k)
    y = 1.3 * j + 0.1 * np.cos(0.7 * i)
    z = 0.8 * k + 0.12 * np.sin(0.5 * i + 0.8 * j)
    nodes = np.stack([x, y, z], axis=-1)
    scalars = (i / (ni - 1) + 0.5 * j / (nj - 1) + 0.25 * (k / (nk - 1)) ** 2).astype(np.float32)
    return nodes, scalars
