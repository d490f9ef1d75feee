"""`curvipeel.render`: one frame of ``curvipeel render``, from Python."""

import json
import os
import warnings

import numpy as np

from . import _curvipeel
from ._grids import as_grid


class Frame:
    """One rendered frame.

    - ``image``: uint8 (H, W, 4), premultiplied RGBA, top row first; its
      RGB is the PNG ``curvipeel render --out`` writes (:meth:`png` gives
      those very bytes);
    - ``rgba``: the same image as the renderer's float32, the bits that
      ``stats["image"]["sha256"]`` hashes;
    - ``stats``: the ``--stats`` dictionary (the frame's statistics and what
      repeats the run: inputs, camera, transfer function, options, GL);
    - ``iterations``, ``rendered_cells``: Table 1's counts;
    - ``error``: with ``error=True``, ``{"rmse", "max", "reference_s"}``
      against the exact CPU reference (whose image is ``truth``), else None;
    - ``summary``: what ``curvipeel render`` prints for it.
    """

    def __init__(self, image, stats, summary, truth):
        self._image = image
        self.image = image.rgba8()
        self.rgba = image.rgba()
        self.stats = json.loads(stats)
        self.summary = summary
        self.truth = None if truth is None else truth.rgba()

    @property
    def iterations(self):
        """Iterations of the peeling loop (Figure 6 rows 10–19)."""
        return self.stats["iterations"]

    @property
    def rendered_cells(self):
        """Cells drawn over all iterations (Table 1's "# rendered cells")."""
        return self.stats["rendered_cells"]

    @property
    def error(self):
        """RMSE and max over RGBA against the exact reference, where asked."""
        if "error_rmse" not in self.stats:
            return None
        return {
            "rmse": self.stats["error_rmse"],
            "max": self.stats["error_max"],
            "reference_s": self.stats.get("reference_s"),
        }

    def png(self):
        """The bytes of the PNG ``render --out`` writes (RGB over black)."""
        return self._image.png()

    def save_png(self, path):
        """Writes :meth:`png` to ``path``."""
        with open(path, "wb") as f:
            f.write(self.png())

    def save_stats(self, path):
        """Writes ``stats`` as ``render --stats`` does; for a grid read from
        files with the camera and transfer function as files (or the
        preset's), ``curvipeel render --repeat PATH`` renders it again and
        compares the bits and every count."""
        with open(path, "w") as f:
            json.dump(self.stats, f, indent=2)
            f.write("\n")

    def _repr_png_(self):
        return self.png()

    def __repr__(self):
        h, w = self.image.shape[:2]
        err = "" if self.error is None else f", error rmse {self.error['rmse']:.2e}"
        return (
            f"<curvipeel.Frame {w}×{h}, {self.stats['renderer']}, {self.iterations} iterations, "
            f"{self.rendered_cells} rendered cells, {self.stats['total_s']:.3f} s{err}>"
        )


def _json_default(value):
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    raise TypeError(f"{type(value).__name__} is not JSON")


def _view_part(what, value):
    """(JSON text, file) of a camera or transfer function argument."""
    if value is None:
        return None, None
    if isinstance(value, (str, os.PathLike)):
        return None, os.fspath(value)
    if isinstance(value, (dict, list)):
        try:
            return json.dumps(value, default=_json_default), None
        except (TypeError, ValueError) as e:
            raise ValueError(f"{what}: expected the parsed JSON of a {what} file, found {e}") from None
    raise TypeError(
        f"{what}: expected the parsed JSON of a {what} file (a dict), its path or None, "
        f"found {type(value).__name__}"
    )


def _number(name, value):
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ValueError(f"{name}: expected a number, found {value!r}")
    return float(value)


def _size_text(size):
    if isinstance(size, (tuple, list)) and len(size) == 2:
        return f"{size[0]}x{size[1]}"
    return str(size)


#: render's keywords and defaults, as the command's flags default them.
DEFAULTS = dict(
    camera=None,
    tf=None,
    size=256,
    azimuth=0.0,
    elevation=0.0,
    zoom=1.0,
    sample_distance=None,
    termination=0.99,
    repairs=None,
    literal=False,
    seams="on",
    reference=False,
    error=False,
    reentry=True,
    opacity_correction=True,
    depth="24",
    values="r32f",
    pipeline=None,
    integration=None,
    threads=None,
    rasterizer=None,
)


def _record_options(settings, grid, kwargs):
    """The record's ``options`` by the command's flag names (so that
    ``render --repeat`` reads them), and those given."""
    abspath = lambda p: None if p is None else os.path.abspath(p)  # noqa: E731
    text = lambda v: None if v is None else str(v)  # noqa: E731
    reference = settings["reference"]
    options = {
        "size": settings["size"],
        "camera": abspath(settings["camera_file"]) if settings["camera"] is None else None,
        "tf": abspath(settings["tf_file"]) if settings["tf"] is None else None,
        "azimuth": text(settings["azimuth"]),
        "elevation": text(settings["elevation"]),
        "zoom": text(settings["zoom"]),
        "sample-distance": text(settings["sample_distance"]),
        "termination": text(settings["termination"]),
        "repairs": settings["repairs"],
        "literal": settings["literal"],
        "seams": settings["seams"],
        "reference": reference == "sampled",
        "reference-exact": reference == "exact",
        "error": settings["error"],
        "no-reentry": not settings["reentry"],
        "no-opacity-correction": not settings["opacity_correction"],
        "depth": settings["depth"],
        "values": settings["values"],
        "pipeline": settings["pipeline"],
        "integration": settings["integration"],
        "threads": text(settings["threads"]),
        "rasterizer": settings["rasterizer"],
    }
    flag_of = {
        "sample_distance": "sample-distance",
        "reentry": "no-reentry",
        "opacity_correction": "no-opacity-correction",
        "reference": "reference-exact" if reference == "exact" else "reference",
    }
    given = [flag_of.get(k, k) for k, v in kwargs.items() if v != DEFAULTS[k]]
    inputs = grid.input_flags
    options.update(inputs)
    return json.dumps(options), given + sorted(inputs)


def render(grid, scalars=None, *, name=None, **keywords):
    """Renders ``grid`` as ``curvipeel render`` does, and returns a
    :class:`Frame`.

    ``grid``: a path (with the command's input flags as keywords: ``q=``,
    ``function=``, ``function_file=``, ``variable=``, ``dims=``, ``type=``,
    ``array=``, ``data_dir=``), numpy nodes ``(ni, nj, nk, 3)`` with
    ``scalars`` ``(ni, nj, nk)``, a pyvista or VTK structured grid
    (``scalars`` a point-data array's name, or None for its active or only
    scalar), a list of blocks, or a :class:`curvipeel.Grid`
    (:func:`curvipeel.datasets.load`: a Table 1 dataset with its row's
    view). ``name`` names a grid built from arrays.

    Keywords (the command's flags; None where the command has no default):
    ``camera`` and ``tf`` the parsed JSON of ``--camera`` / ``--tf`` files
    (a dict), or their paths; None: the preset ``render`` picks (a Table 1
    dataset's row, else a framing view and a transfer function over the
    scalar range). ``size`` (256, ``(w, h)`` or ``"WxH"``), ``azimuth``,
    ``elevation``, ``zoom``, ``sample_distance`` (None: the preset's),
    ``termination`` (0.99), ``repairs`` (None: the default set; ``"none"``,
    ``"all"`` or a comma-separated list), ``literal`` (Figure 6's rules
    alone), ``seams`` (``"on"``/``"off"``), ``reference`` (False; True or
    ``"sampled"``: the CPU reference sampled as the GL path samples;
    ``"exact"``), ``error`` (also render the exact reference and measure
    the error), ``reentry`` (True), ``opacity_correction`` (True),
    ``depth`` (``"24"``/``"32f"``), ``values`` (``"r32f"``/``"u8"``),
    ``pipeline`` (``"fast"``/``"paper"``), ``integration``
    (``"closed-form"``/``"sampled"``), ``threads``, ``rasterizer``
    (``"llvmpipe"``/``"softpipe"``, before the process's first frame).

    The GIL is released while the frame renders; frames may render from
    several threads at once (one EGL display serves the process). Raises
    ValueError for bad input or settings, FileNotFoundError for a missing
    file, curvipeel.GLError where EGL or Mesa is missing; each message is
    the command's, naming the keyword.
    """
    kwargs = {k: keywords.pop(k) for k in list(keywords) if k in DEFAULTS}
    grid = as_grid(grid, scalars, name=name, **keywords)
    s = dict(DEFAULTS, **kwargs)
    camera, camera_file = _view_part("camera", s["camera"])
    tf, tf_file = _view_part("tf", s["tf"])
    reference = s["reference"]
    if reference is True:
        reference = "sampled"
    elif reference is False or reference is None:
        reference = None
    settings = dict(
        s,
        camera=camera,
        camera_file=camera_file,
        tf=tf,
        tf_file=tf_file,
        size=_size_text(s["size"]),
        reference=reference,
        termination=_number("termination", s["termination"]),
        azimuth=_number("azimuth", s["azimuth"]),
        elevation=_number("elevation", s["elevation"]),
        zoom=_number("zoom", s["zoom"]),
        sample_distance=(
            None if s["sample_distance"] is None else _number("sample_distance", s["sample_distance"])
        ),
    )
    settings["options"], settings["options_given"] = _record_options(settings, grid, kwargs)
    image, stats, summary, joins_warnings, truth = _curvipeel.render(grid, settings)
    for w in joins_warnings:
        warnings.warn(w, RuntimeWarning, stacklevel=2)
    return Frame(image, stats, summary, truth)
