"""docs/python-example.py runs as a newcomer runs it, and says what it
should: the paper's 75 iterations, and the figure written."""

import os
import subprocess
import sys

from conftest import REPO


def test_the_docs_example_runs_as_is(tmp_path):
    env = dict(os.environ, MPLBACKEND="Agg")
    env.pop("DISPLAY", None)
    p = subprocess.run(
        [sys.executable, str(REPO / "docs" / "python-example.py")],
        cwd=tmp_path, capture_output=True, text=True, env=env,
    )
    assert p.returncode == 0, p.stdout + p.stderr
    assert "iterations: 75 here, 75 in the paper's Table 1 (a) (the same)" in p.stdout, p.stdout
    figure = tmp_path / "bluntfin-python.png"
    assert figure.is_file() and figure.read_bytes()[:4] == b"\x89PNG"
