"""Tables 1 and 2, the paper's published numbers, and ``trace``."""

import html as _html
import json
import os

from . import _curvipeel
from ._frame import _view_part, _size_text
from ._grids import as_grid


def table1(views="abcd", *, size=256, data_dir=None, seams="on", check=False, rasterizer=None):
    """Table 1 measured as ``curvipeel table1 --json`` measures it: each
    row of ``views`` (letters of a–d) rendered at ``size``² with the GL
    renderer and the exact reference, as a list of dicts (``view``,
    ``label``, ``stats``: the frame's ``--stats`` keys, ``paper``: the
    published row, ``error_rmse``, ``error_max``, ``check``: with
    ``check=True`` each count against its recorded bound, as ``table1
    --check``). Rows with the seam off follow the rows whose fitted view
    needs it, as in the command."""
    letters = ",".join(c for c in views if c not in ", ") if isinstance(views, str) else ",".join(views)
    text = _curvipeel.table1(
        letters,
        size,
        None if data_dir is None else os.fspath(data_dir),
        seams,
        check,
        rasterizer,
    )
    return json.loads(text)["rows"]


def table2(*, data_dir=None):
    """Table 2 as ``curvipeel table2`` computes it from the files: a dict
    per dataset (``name``, ``grid_type``, ``cells``, and the published
    ``published_grid_type``, ``published_cells``, ``note``)."""
    return json.loads(_curvipeel.table2(None if data_dir is None else os.fspath(data_dir)))


class published:
    """The paper's numbers, as committed in ``reference/`` (no rendering)."""

    @staticmethod
    def table1():
        """Table 1 as printed: a dict per row (``view``, ``dataset``,
        ``iterations``, ``rendered_cells``, times, ``sample_distance``,
        ``memory_mb``)."""
        return json.loads(_curvipeel.published_table1())["rows"]

    @staticmethod
    def table2():
        """Table 2 as printed: a dict per dataset."""
        return json.loads(_curvipeel.published_table2())


class Trace:
    """One frame traced iteration by iteration (``curvipeel trace``).

    ``iterations``, ``rendered_cells``, ``end``; ``records``: the counters
    of every iteration (0: the entry) as dicts; ``rays``: the chosen
    pixels' rays, each with its record per iteration; ``deadlock``: where
    the paper's waits deadlocked (``literal=True``), else None;
    :meth:`layer` one picture of an iteration; :meth:`html` the web page
    (shown inline in Jupyter); :meth:`save` what ``trace --out`` writes.
    """

    def __init__(self, traced):
        self._trace = traced
        data = json.loads(traced.json())
        self.grid = traced.grid
        self.width, self.height = traced.width, traced.height
        self.repairs = traced.repairs
        self.iterations = traced.iterations
        self.rendered_cells = traced.rendered_cells
        self.end = traced.end
        self.records = data["counters"]
        self.rays = data["rays"]
        self.deadlock = data["deadlock"]
        self.legend = data["legend"]
        self.active_cells = data["active_cells"]

    def layer(self, iteration, name="image"):
        """uint8 (H, W, 3), top row first: ``image`` (accumulated so far),
        ``ids``, ``depth``, ``rays`` or ``cells`` of ``iteration``."""
        return self._trace.layer(iteration, name)

    def html(self, walkthrough=None):
        """The trace's self-contained web page; its links into the
        walkthrough go to ``walkthrough`` (default: the checkout's
        docs/walkthrough.md, relative to the current folder)."""
        if walkthrough is None:
            walkthrough = _curvipeel._Trace.walkthrough_href(os.getcwd())
        return self._trace.html(walkthrough)

    def save(self, folder):
        """Writes what ``trace --out FOLDER`` writes; returns the paths."""
        return [str(p) for p in self._trace.save(os.fspath(folder))]

    def _repr_html_(self):
        page = _html.escape(self.html(), quote=True)
        return (
            f'<iframe srcdoc="{page}" style="width: 100%; height: 760px; border: 0" '
            f'title="curvipeel trace: {_html.escape(self.grid)}"></iframe>'
        )

    def __repr__(self):
        return (
            f"<curvipeel.Trace {self.grid}, {self.width}×{self.height}, repairs {self.repairs}: "
            f"{self.iterations} iterations, {self.rendered_cells} rendered cells, {self.end}>"
        )


def trace(grid=None, scalars=None, *, camera=None, tf=None, size=64, azimuth=0.0, elevation=0.0,
          zoom=1.0, repairs=None, literal=False, rays=(), seams="on", cells=(3, 3, 3),
          rasterizer=None, name=None, **flags):
    """One frame iteration by iteration, as ``curvipeel trace``: ``grid``
    as :func:`render` takes it, or None for the command's synthetic warped
    grid of ``cells`` cells; ``rays``: pixels ``(x, y)`` (top-left origin)
    whose rays are recorded (every ray too at up to 128² pixels). Returns a
    :class:`Trace`."""
    g = None if grid is None and not flags else as_grid(grid, scalars, name=name, **flags)
    camera, camera_file = _view_part("camera", camera)
    tf, tf_file = _view_part("tf", tf)
    traced = _curvipeel.trace(
        g,
        camera=camera,
        camera_file=camera_file,
        tf=tf,
        tf_file=tf_file,
        size=_size_text(size),
        azimuth=float(azimuth),
        elevation=float(elevation),
        zoom=float(zoom),
        repairs=repairs,
        literal=literal,
        rays=[(int(x), int(y)) for x, y in rays],
        seams=seams,
        cells=tuple(int(c) for c in cells),
        rasterizer=rasterizer,
    )
    return Trace(traced)
