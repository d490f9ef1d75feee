"""The paper's datasets, through the command's data lookup and cache.

``load("bluntfin")`` is ``curvipeel render --dataset bluntfin``'s grid:
read from ``data_dir``, else ``$CURVIPEEL_DATA_DIR``, else the user cache
(``$XDG_CACHE_HOME/curvipeel/data``), where a missing file is downloaded
once and checked against its registered sha256 (the README's "The
datasets"). The grid carries its Table 1 preset: ``render`` without a
camera, transfer function or sample distance renders the dataset's row.
"""

from . import _curvipeel, _grids

#: The names ``load`` and ``render --dataset`` take: the paper's data
#: files, and the two synthetic scenes built in code.
NAMES = ("bluntfin", "post", "neghip", "deltawing", "shell")


def load(name, *, function=None, data_dir=None):
    """The dataset ``name`` (one of :data:`NAMES`) as a :class:`curvipeel.Grid`.

    ``function`` is a PLOT3D function number (VTK's numbering; Blunt Fin and
    LOX Post: default 100, density), as ``--function``; ``data_dir`` a
    folder holding the files, as ``--data-dir``. Raises FileNotFoundError
    when a file is in no data folder and cannot be downloaded, ValueError
    for an unknown name or a file whose checksum is not the registered one.
    """
    return _grids.load(dataset=name, function=function, data_dir=data_dir)


def folder(data_dir=None):
    """The folder the lookup reads (``curvipeel data path``)."""
    return _curvipeel.data_folder(None if data_dir is None else str(data_dir))
