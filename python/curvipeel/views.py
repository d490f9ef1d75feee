"""The Table 1 views: the camera and transfer function files ``render``
reads for each row (``reference/views/``, ``reference/tf/``, as the
package embeds them), parsed, ready for ``render(camera=..., tf=...)``.

>>> import curvipeel
>>> grid = curvipeel.datasets.load(curvipeel.views.dataset("a"))
>>> frame = curvipeel.render(grid, camera=curvipeel.views.camera("a"),
...                          tf=curvipeel.views.tf("a"),
...                          sample_distance=curvipeel.views.sample_distance("a"))
"""

import json

from . import _curvipeel

#: Table 1's rows: (a) Blunt Fin, (b) LOX Post, (c) the Delta Wing
#: stand-in, (d) Neghip.
ROWS = ("a", "b", "c", "d")


def dataset(view):
    """The dataset of a row, as :func:`curvipeel.datasets.load` names it."""
    return _curvipeel.view_files(view)[0]


def camera(view):
    """The row's camera (``reference/views/<row>_<dataset>.json``), parsed."""
    return json.loads(_curvipeel.view_files(view)[1])


def tf(view):
    """The row's transfer function (``reference/tf/<dataset>.json``, a
    ParaView preset), parsed."""
    return json.loads(_curvipeel.view_files(view)[2])


def sample_distance(view):
    """The row's sample distance Δs, as the paper publishes it."""
    return _curvipeel.view_files(view)[3]


def row(view):
    """Everything of a row: ``{"dataset", "camera", "tf",
    "sample_distance", "size"}`` (Table 1 renders at 256²)."""
    return {
        "dataset": dataset(view),
        "camera": camera(view),
        "tf": tf(view),
        "sample_distance": sample_distance(view),
        "size": 256,
    }
