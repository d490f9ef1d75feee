"""Grids from Python: a duck-typed pyvista-like and VTK-like structured
grid, and a list of two blocks, against the same grid given otherwise."""

import json
from pathlib import Path

import numpy as np

import curvipeel
from conftest import REPO, warped


class FakePyvistaGrid:
    """What curvipeel reads of a pyvista.StructuredGrid: ``dimensions``,
    ``points`` (VTK's order, i fastest), ``point_data``, ``active_scalars``."""

    def __init__(self, nodes, arrays, active=None):
        self.dimensions = nodes.shape[:3]
        self.points = nodes.reshape(-1, 3, order="F")
        self.point_data = {k: v.reshape(-1, order="F") for k, v in arrays.items()}
        self.active_scalars = None if active is None else self.point_data[active]


class FakeVtkArray:
    def __init__(self, flat):
        self.flat = flat.reshape(len(flat), -1)

    def GetNumberOfTuples(self):
        return self.flat.shape[0]

    def GetNumberOfComponents(self):
        return self.flat.shape[1]

    def GetTuple(self, i):
        return tuple(self.flat[i])


class FakeVtkPoints:
    def __init__(self, flat):
        self.data = FakeVtkArray(flat)

    def GetData(self):
        return self.data


class FakeVtkPointData:
    def __init__(self, arrays):
        self.names = list(arrays)
        self.arrays = [FakeVtkArray(a) for a in arrays.values()]

    def GetNumberOfArrays(self):
        return len(self.arrays)

    def GetArray(self, i):
        return self.arrays[i]

    def GetArrayName(self, i):
        return self.names[i]

    def GetScalars(self):
        return None


class FakeVtkStructuredGrid:
    """What curvipeel reads of a vtkStructuredGrid (without VTK installed,
    tuple by tuple)."""

    def __init__(self, nodes, arrays):
        self.dims = nodes.shape[:3]
        self.points = FakeVtkPoints(nodes.reshape(-1, 3, order="F"))
        self.pd = FakeVtkPointData({k: v.reshape(-1, order="F") for k, v in arrays.items()})

    def GetDimensions(self):
        return self.dims

    def GetPoints(self):
        return self.points

    def GetPointData(self):
        return self.pd


def test_a_pyvista_like_grid_is_the_same_grid_as_its_arrays():
    # 5×3×4 nodes: a transposed axis changes the shape, a wrong point order
    # the nodes.
    nodes, scalars = warped(5, 3, 4)
    fake = FakePyvistaGrid(nodes, {"density": scalars, "velocity_x": 2 * scalars})
    grid = curvipeel.as_grid(fake, "density")
    assert grid.dims == (5, 3, 4)
    assert (grid.nodes == nodes).all()
    assert (grid.scalars == scalars).all()
    # The active scalars where no name is given.
    fake_active = FakePyvistaGrid(nodes, {"a": scalars, "b": 2 * scalars}, active="a")
    assert (curvipeel.as_grid(fake_active).scalars == scalars).all()
    # Rendered, the same bits as the arrays themselves.
    a = curvipeel.render(fake, "density", size=64)
    b = curvipeel.render(nodes, scalars, size=64)
    assert a.stats["image"]["sha256"] == b.stats["image"]["sha256"]
    assert a.iterations == b.iterations and a.iterations > 0
    assert a.image[..., 3].any(), "the grid is in view"


def test_a_vtk_like_grid_is_the_same_grid_as_its_arrays():
    nodes, scalars = warped(4, 5, 3)
    fake = FakeVtkStructuredGrid(nodes, {"temperature": scalars})
    grid = curvipeel.as_grid(fake)  # its only one-component array
    assert (grid.nodes == nodes).all()
    assert (grid.scalars == scalars).all()


def test_a_vts_file_and_its_arrays_as_a_pyvista_grid_render_alike():
    # A VTK-written file read by the command's reader, and the same nodes
    # and scalars handed over as a pyvista grid would hand them.
    path = REPO / "tests" / "data" / "vts" / "b64_none_u64_le.vts"
    read = curvipeel.load(path)
    fake = FakePyvistaGrid(read.nodes, {read.scalar_name: read.scalars})
    a = curvipeel.render(read, size=48)
    b = curvipeel.render(fake, size=48)
    assert a.stats["image"]["sha256"] == b.stats["image"]["sha256"]
    assert a.iterations == b.iterations


def test_a_list_of_two_blocks_renders_as_the_single_block():
    # One warped grid cut at k = 3 into two blocks that share the plane k = 3
    # (as separately written blocks do): its faces are joined and the frame
    # is the single block's bit for bit, as tests/multiblock.rs holds for
    # the paper's datasets (the same triangles at the same f32 positions).
    nodes, scalars = warped(5, 4, 7)
    blocks = [(nodes[:, :, :4], scalars[:, :, :4]), (nodes[:, :, 3:], scalars[:, :, 3:])]
    grid = curvipeel.as_grid(blocks)
    assert grid.blocks == [([5, 4, 4], [0, 0, 0]), ([5, 4, 4], [0, 0, 4])]
    assert grid.cells == 4 * 3 * 6
    # One view and transfer function for both (a grid's own preset follows
    # its bounds and scalar range, which are the same here; said anyway).
    whole = curvipeel.as_grid(nodes, scalars)
    view = dict(size=64, sample_distance=0.05, azimuth=20.0, elevation=15.0)
    a = curvipeel.render(whole, **view)
    b = curvipeel.render(grid, **view)
    assert b.stats["joins"]["faces"]["matched_face_pairs"] == 4 * 3
    assert b.stats["stuck_rays"] == 0
    assert a.image[..., 3].any()
    assert a.stats["image"]["sha256"] == b.stats["image"]["sha256"]
    assert (a.iterations, a.rendered_cells, a.stats["rays"]) == (
        b.iterations,
        b.rendered_cells,
        b.stats["rays"],
    )
    # Blocks given as dicts, and as arrays with scalars beside them, alike.
    c = curvipeel.as_grid([{"nodes": n, "scalars": s} for n, s in blocks])
    d = curvipeel.as_grid([n for n, _ in blocks], [s for _, s in blocks])
    for g in (c, d):
        assert g.blocks == grid.blocks and (g.nodes == grid.nodes).all()


def test_a_plot3d_path_with_the_commands_flags_is_the_dataset(bluntfin, cli, tmp_path):
    # Blunt Fin's two files by path, with the command's input flags as
    # keywords (q=, function=): the dataset's grid, and the frame of
    # `curvipeel render --xyz --q --function` with the same view.
    folder = Path(curvipeel.datasets.folder()) / "bluntfin"
    xyz, q = folder / "bluntfinxyz.bin", folder / "bluntfinq.bin"
    grid = curvipeel.load(xyz, q=q, function=100)
    assert grid.dataset is None  # a file of the user's: the generic preset
    assert grid.input_flags == {"xyz": str(xyz), "q": str(q), "function": "100"}
    assert (grid.nodes == bluntfin.nodes).all() and (grid.scalars == bluntfin.scalars).all()
    # The camera and transfer function as their files, as the command
    # reads them (so that both records hash the same inputs).
    camera = REPO / "reference" / "views" / "a_bluntfin.json"
    tf = REPO / "reference" / "tf" / "bluntfin.json"
    sample_distance = curvipeel.views.sample_distance("a")
    frame = curvipeel.render(grid, size=64, camera=camera, tf=tf, sample_distance=sample_distance)
    stats = tmp_path / "cli.json"
    cli("render", "--xyz", xyz, "--q", q, "--function", "100", "--size", "64", "--camera", camera,
        "--tf", tf, "--sample-distance", sample_distance, "--out", tmp_path / "cli.png",
        "--stats", stats)
    recorded = json.loads(stats.read_text())
    assert frame.stats["image"]["sha256"] == recorded["image"]["sha256"]
    assert frame.stats["inputs"] == recorded["inputs"]
    # Another PLOT3D function is another scalar (VTK's 110: pressure).
    pressure = curvipeel.load(xyz, q=q, function=110)
    assert "110" in pressure.scalar_name and (pressure.scalars != grid.scalars).any()
    # The format's own flag names the file as well as its ending does.
    assert (curvipeel.load(xyz=xyz, q=q).scalars == grid.scalars).all()
