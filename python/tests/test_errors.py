"""Bad input raises ValueError (FileNotFoundError for a missing file,
curvipeel.GLError without GL) with a message that names the argument,
what was expected and what was found; never a crash."""

import os
import subprocess
import sys

import numpy as np
import pytest

import curvipeel
from conftest import REPO, box, warped


def raises(exc, *words):
    """pytest.raises whose message must hold each of ``words``."""

    class Check:
        def __enter__(self):
            self.ctx = pytest.raises(exc)
            self.info = self.ctx.__enter__()
            return self.info

        def __exit__(self, *a):
            out = self.ctx.__exit__(*a)  # fails unless `exc` was raised
            message = str(self.info.value)
            for w in words:
                assert w in message, f"{w!r} not in {message!r}"
            return out

    return Check()


def test_wrong_shapes_name_the_array_and_both_shapes():
    nodes, scalars = warped(3, 4, 5)
    with raises(ValueError, "nodes", "(ni, nj, nk, 3)", "(3, 4, 5)"):
        curvipeel.render(nodes[..., 0], scalars)
    with raises(ValueError, "nodes", "(3, 4, 5, 2)"):
        curvipeel.render(nodes[..., :2], scalars)
    with raises(ValueError, "nodes", "at least 2 nodes", "(1, 4, 5)"):
        curvipeel.render(nodes[:1], scalars[:1])
    with raises(ValueError, "scalars", "shape (3, 4, 5)", "(5, 4, 3)"):
        curvipeel.render(nodes, scalars.transpose())
    with raises(ValueError, "scalars", "expected node scalars of shape (3, 4, 5)", "none"):
        curvipeel.render(nodes)


def test_a_scalar_array_of_the_wrong_length_says_both_lengths():
    nodes, scalars = warped(3, 4, 5)
    with raises(ValueError, "scalars", "60 values", "3×4×5", "found 59"):
        curvipeel.render(nodes, scalars.reshape(-1)[:59])


def test_nan_nodes_name_the_node():
    nodes, scalars = warped(3, 4, 5)
    nodes[1, 2, 3, 1] = np.nan
    nodes[2, 0, 0, 0] = np.inf
    with raises(ValueError, "nodes", "finite", "nan", "(i, j, k) = (1, 2, 3)", "coordinate y", "2 in all"):
        curvipeel.render(nodes, scalars)
    nodes, scalars = warped(3, 4, 5)
    scalars[0, 1, 2] = np.nan
    with raises(ValueError, "scalars", "finite", "(0, 1, 2)"):
        curvipeel.render(nodes, scalars)
    # float64 beyond float32's range is not finite as float32.
    with raises(ValueError, "scalars", "float32", "1e+300"):
        curvipeel.render(nodes, np.full((3, 4, 5), 1e300))


def test_a_bad_block_is_named():
    nodes, scalars = warped(3, 4, 5)
    with raises(ValueError, "block 1", "scalars", "shape (3, 4, 5)"):
        curvipeel.render([(nodes, scalars), (nodes, scalars[:2])])
    with raises(ValueError, "scalars", "list of 2 arrays"):
        curvipeel.render([nodes, nodes], scalars)
    with raises(ValueError, "at least one block"):
        curvipeel.render([])
    with raises(ValueError, "block 0: nodes: expected real numbers", "object"):
        curvipeel.render([({"not": "nodes"}, scalars)])


def test_bad_settings_carry_the_commands_messages_by_keyword():
    g = curvipeel.as_grid(box(1, 1, 1), np.zeros((2, 2, 2)))
    # The command's: "--size: expected W or WxH with integers ≥ 1, e.g. 256
    # or 320x200, found 0"; here by its keyword.
    with raises(ValueError, "size: expected W or WxH", "found 0"):
        curvipeel.render(g, size=0)
    with raises(ValueError, "zoom: expected a finite factor > 0", "found -1"):
        curvipeel.render(g, zoom=-1)
    with raises(ValueError, "repairs", "no-such-repair"):
        curvipeel.render(g, repairs="no-such-repair")
    with raises(ValueError, "seams: expected on", "found sideways"):
        curvipeel.render(g, seams="sideways")
    with raises(ValueError, "azimuth: expected a number", "'ten'"):
        curvipeel.render(g, azimuth="ten")
    with raises(ValueError, "camera: expected a camera JSON object", "position"):
        curvipeel.render(g, camera={"focal_point": [0, 0, 0]})
    with raises(ValueError, "tf: expected a ParaView colormap preset"):
        curvipeel.render(g, tf={"Points": [0, 1, 0.5, 0]})
    with raises(ValueError, "error", "reference"):
        curvipeel.render(g, reference="exact", error=True)
    with raises(ValueError, "literal", "not both"):
        curvipeel.render(g, literal=True, repairs="all")


def test_bad_files_and_datasets():
    with raises(FileNotFoundError, "no-such-grid.vts"):
        curvipeel.render("no-such-grid.vts")
    with raises(ValueError, "dataset: expected bluntfin, post or neghip", "lox"):
        curvipeel.datasets.load("lox")
    with raises(FileNotFoundError, "bluntfinxyz.bin"):
        # A data folder of the user's that lacks the file: an error, never a download.
        curvipeel.datasets.load("bluntfin", data_dir=os.devnull + "-missing")
    with raises(TypeError, "q"):
        curvipeel.render(box(1, 1, 1), np.zeros((2, 2, 2)), q="x.q")


def test_without_egl_the_error_is_a_gl_error_naming_the_packages(tmp_path):
    # libglvnd finds no EGL vendor library through a vendor file that does
    # not exist: what a machine without libegl-mesa0 looks like.
    script = (
        "import numpy as np, curvipeel, sys\n"
        "sys.path.insert(0, %r)\n"
        "from conftest import box\n"
        "try:\n"
        "    curvipeel.render(box(1, 1, 1), np.zeros((2, 2, 2)))\n"
        "except curvipeel.GLError as e:\n"
        "    print('GLError', isinstance(e, RuntimeError), e)\n"
    ) % os.path.dirname(__file__)
    env = dict(os.environ, __EGL_VENDOR_LIBRARY_FILENAMES=str(tmp_path / "none.json"))
    p = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, env=env)
    assert p.returncode == 0, p.stderr
    assert p.stdout.startswith("GLError True"), p.stdout + p.stderr
    assert "libegl1 libegl-mesa0 libgl1-mesa-dri" in p.stdout


def test_an_option_its_input_does_not_take_is_the_commands_error():
    # The command's check (scene::input): an option of one format only,
    # given with another's file, names the option, who takes it and the file.
    path = REPO / "tests" / "data" / "vts" / "b64_none_u64_le.vts"
    with raises(ValueError, "q: expected an input that takes it", "xyz", "b64_none_u64_le.vts"):
        curvipeel.load(path, q="x.q")
    with raises(ValueError, "grid: expected one grid file", "vts="):
        curvipeel.load(path, vts=path)
    with raises(ValueError, "function: expected a whole number", "-1"):
        curvipeel.load(path, function=-1)
