"""curvipeel: the parallel peeling of curvilinear grids (Grimm, Meissner,
Kanitsar, Gröller 2004) on headless OpenGL (Mesa's llvmpipe through EGL),
from Python, with the same bits as the ``curvipeel`` command.

>>> import curvipeel
>>> frame = curvipeel.render(curvipeel.datasets.load("bluntfin"))  # Table 1 (a)
>>> frame.iterations, frame.image.shape
(75, (256, 256, 4))

- :func:`render`: one frame of a path, numpy arrays, a pyvista or VTK
  structured grid, a list of blocks or a :class:`Grid`; a :class:`Frame`;
- :func:`load`: a grid read as the command reads it (``Grid``);
  :func:`as_grid`: anything :func:`render` takes, as a ``Grid``;
- :mod:`curvipeel.datasets`: the paper's datasets, through the command's
  data lookup and cache; :mod:`curvipeel.views`: Table 1's cameras and
  transfer functions;
- :func:`table1`, :func:`table2`: the tables as the command measures them;
  :class:`published`: the paper's numbers;
- :func:`trace`: one frame iteration by iteration, with its web page;
- :class:`GLError`: EGL or Mesa missing, or a GL call failing.
"""

from ._curvipeel import COMMIT, GLError, Grid, __version__
from ._frame import Frame, render
from ._grids import as_grid, load
from ._harness import Trace, published, table1, table2, trace
from . import datasets, views

__all__ = [
    "COMMIT",
    "Frame",
    "GLError",
    "Grid",
    "Trace",
    "__version__",
    "as_grid",
    "datasets",
    "load",
    "published",
    "render",
    "table1",
    "table2",
    "trace",
    "views",
]
