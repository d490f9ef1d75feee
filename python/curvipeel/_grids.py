"""What `render` takes as a grid, turned into a :class:`curvipeel.Grid`.

- a path (``str`` or ``os.PathLike``): read by the command's readers, the
  format from the file name's ending (the input formats' table:
  ``.vts``, ``.pvts``, ``.vtk``, ``.p3d``, ``.slc``, ``.raw`` or anything
  with ``dims=``, PLOT3D's ``.xyz``, ``.x``, ``.g``, ``.bin``), with the
  command's input flags as keywords (``q=``, ``function=``, ``array=``, ...);
- numpy arrays: nodes ``(ni, nj, nk, 3)`` and node scalars ``(ni, nj, nk)``
  (``nodes[i, j, k]`` is node (i, j, k));
- a ``pyvista.StructuredGrid`` or a ``vtkStructuredGrid``, taken by duck
  typing (``dimensions`` and ``points``, or ``GetDimensions`` and
  ``GetPoints``): no VTK dependency;
- a list of blocks, each one of the above or a ``(nodes, scalars)`` pair or
  a ``{"nodes": ..., "scalars": ...}`` dict: rendered as one scene, the
  blocks' shared faces joined as the multi-block readers join them;
- a :class:`curvipeel.Grid` (from :func:`curvipeel.load`,
  :func:`curvipeel.datasets.load` or an earlier call), as it is.

Shapes, dtypes and values are checked here, each error naming the block,
the array, what was expected and what was found.
"""

import os

import numpy as np

from . import _curvipeel

def _input_flags():
    """The command's input flags, from the input formats' table
    (``grid::formats``): keyword → (flag name, what it takes, format)."""
    flags = {"dataset": ("dataset", "text", None), "data_dir": ("data-dir", "file", None)}
    for name, takes, format_name, _ in _curvipeel.input_flags():
        flags[name.replace("-", "_")] = (name, takes, format_name)
    return flags


#: The command's input flags as keywords (``function_file`` is
#: ``--function-file``): ``dataset``, ``data_dir``, each format's file flag
#: (``xyz``, ``p3d``, ``raw``, ``slc``, ``vts``, ``vtk``, ``pvts``) and the
#: options (``q``, ``function``, ``function_file``, ``variable``, ``dims``,
#: ``type``, ``array``).
INPUT_FLAGS = _input_flags()


def load(path=None, **flags):
    """Reads a grid as ``curvipeel render`` reads it.

    ``path`` is a grid file in the format its name's ending says (``.vts``,
    ``.pvts``, ``.vtk``, ``.p3d``, ``.slc``, ``.raw``, PLOT3D's ``.xyz``,
    ``.x``, ``.g``, ``.bin``; a raw volume whenever ``dims`` is given), or
    name it with its format's flag instead (``xyz="fin"``); ``flags`` are
    the command's input flags by name with ``_`` for ``-`` (``dataset``,
    ``data_dir``, ``q``, ``function``, ``function_file``, ``variable``,
    ``dims``, ``type``, ``array``, ...), e.g. ``load("fin.bin",
    q="finq.bin", function=100)`` or ``load(dataset="post")``.
    """
    unknown = sorted(set(flags) - set(INPUT_FLAGS))
    if unknown:
        raise TypeError(
            f"load: unknown keyword(s) {', '.join(unknown)}; the input keywords are "
            f"{', '.join(INPUT_FLAGS)}"
        )
    flags = {k: v for k, v in flags.items() if v is not None}
    dataset, data_dir = flags.pop("dataset", None), flags.pop("data_dir", None)
    files = [(INPUT_FLAGS[k][0], os.fspath(v)) for k, v in flags.items() if INPUT_FLAGS[k][2]]
    if path is not None:
        files.insert(0, ("raw" if "dims" in flags else None, os.fspath(path)))
    if len(files) > 1:
        raise ValueError(
            "grid: expected one grid file, found "
            + " and ".join(repr(p) if f is None else f"{f}={p!r}" for f, p in files)
        )
    options = []
    for k, v in flags.items():
        name, takes, format_name = INPUT_FLAGS[k]
        if format_name:
            continue
        if takes == "file":
            v = os.fspath(v)
        elif takes == "number":
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 0:
                raise ValueError(f"{k}: expected a whole number ≥ 0, found {v!r}")
            v = int(v)
        elif k == "dims" and not isinstance(v, str):
            v = ",".join(str(int(d)) for d in v)
        else:
            v = str(v)
        options.append((name, v))
    return _curvipeel.load(
        dataset=dataset,
        data_dir=None if data_dir is None else os.fspath(data_dir),
        file=files[0] if files else None,
        options=options,
    )


def as_grid(grid, scalars=None, *, name=None, **flags):
    """``grid`` (anything the module doc lists) as a :class:`curvipeel.Grid`."""
    if isinstance(grid, _curvipeel.Grid):
        if scalars is not None or flags:
            raise ValueError(
                "scalars: expected none with a curvipeel.Grid (it has its scalar), found "
                + ("scalars" if scalars is not None else ", ".join(sorted(flags)))
            )
        return grid
    if isinstance(grid, (str, os.PathLike)) or (grid is None and flags):
        if scalars is not None:
            raise ValueError(
                "scalars: expected none with a grid file (name its scalar with q=/function= "
                "or array=), found an array"
            )
        return load(grid, **flags)
    if flags:
        raise TypeError(
            f"render: the input keywords ({', '.join(sorted(flags))}) go with a grid file, "
            f"not with {type(grid).__name__}"
        )
    if grid is None:
        raise ValueError(
            "grid: expected a path, numpy nodes (ni, nj, nk, 3), a pyvista or VTK structured "
            "grid, a list of blocks or a curvipeel.Grid, found None"
        )
    if isinstance(grid, (list, tuple)):
        blocks = _blocks_of_list(grid, scalars)
    else:
        blocks = [_block(grid, scalars, None)]
    if name is None:
        name = _default_name(grid)
    return _curvipeel.from_blocks(name, blocks)


def _default_name(grid):
    kind = "blocks" if isinstance(grid, (list, tuple)) else type(grid).__name__
    return f"{kind} (from Python)"


def _blocks_of_list(grid, scalars):
    if len(grid) == 0:
        raise ValueError("grid: expected at least one block, found an empty list")
    if scalars is not None and (not isinstance(scalars, (list, tuple)) or len(scalars) != len(grid)):
        raise ValueError(
            f"scalars: expected a list of {len(grid)} arrays (one per block) or None, found "
            f"{_describe(scalars)}"
        )
    return [
        _block(b, None if scalars is None else scalars[i], i) for i, b in enumerate(grid)
    ]


def _describe(value):
    if isinstance(value, np.ndarray):
        return f"an array of shape {value.shape} ({value.dtype})"
    if isinstance(value, (list, tuple)):
        return f"a {type(value).__name__} of {len(value)}"
    return type(value).__name__


def _where(b, what):
    return what if b is None else f"block {b}: {what}"


def _block(obj, scalars, b):
    """One block's (nodes float64 (ni, nj, nk, 3), scalars float32 (ni, nj, nk))."""
    if isinstance(obj, dict):
        if "nodes" not in obj:
            raise ValueError(_where(b, f"expected a dict with nodes and scalars, found keys {sorted(obj)}"))
        nodes, own = obj["nodes"], obj.get("scalars")
    elif isinstance(obj, tuple) and len(obj) == 2:
        nodes, own = obj
    elif _is_pyvista(obj):
        nodes, own = _pyvista_block(obj, scalars, b)
        scalars = None
    elif _is_vtk(obj):
        nodes, own = _vtk_block(obj, scalars, b)
        scalars = None
    else:
        nodes, own = obj, None
    if own is not None and scalars is not None:
        raise ValueError(_where(b, "scalars: expected them once (in the block or in scalars=), found both"))
    return _checked(nodes, own if own is not None else scalars, b)


def _checked(nodes, scalars, b):
    try:
        nodes = np.asarray(nodes)
    except Exception as e:  # an object numpy cannot take as an array
        raise TypeError(_where(b, f"nodes: expected an array (ni, nj, nk, 3), found {type(nodes).__name__} ({e})")) from None
    if nodes.dtype == object or not np.issubdtype(nodes.dtype, np.number) or np.issubdtype(nodes.dtype, np.complexfloating):
        raise ValueError(_where(b, f"nodes: expected real numbers, found dtype {nodes.dtype}"))
    if nodes.ndim != 4 or nodes.shape[3] != 3:
        raise ValueError(
            _where(b, f"nodes: expected an array of shape (ni, nj, nk, 3), found shape {nodes.shape}")
        )
    dims = nodes.shape[:3]
    if min(dims) < 2:
        raise ValueError(
            _where(b, f"nodes: expected at least 2 nodes along each axis (one cell), found {dims}")
        )
    nodes = np.ascontiguousarray(nodes, dtype=np.float64)
    bad = np.argwhere(~np.isfinite(nodes))
    if len(bad):
        i, j, k, c = (int(v) for v in bad[0])
        raise ValueError(
            _where(
                b,
                f"nodes: expected finite coordinates, found {nodes[i, j, k, c]} at node "
                f"(i, j, k) = ({i}, {j}, {k}), coordinate {'xyz'[c]} ({len(bad)} in all)",
            )
        )
    if scalars is None:
        raise ValueError(
            _where(b, f"scalars: expected node scalars of shape {dims}, found none")
        )
    scalars = np.asarray(scalars)
    if scalars.dtype == object or not np.issubdtype(scalars.dtype, np.number) or np.issubdtype(scalars.dtype, np.complexfloating):
        raise ValueError(_where(b, f"scalars: expected real numbers, found dtype {scalars.dtype}"))
    if scalars.shape != dims:
        n = int(np.prod(dims))
        if scalars.ndim == 1 and scalars.size != n:
            raise ValueError(
                _where(
                    b,
                    f"scalars: expected {n} values (one per node of {dims[0]}×{dims[1]}×{dims[2]}), "
                    f"found {scalars.size}",
                )
            )
        raise ValueError(
            _where(b, f"scalars: expected an array of shape {dims} (one per node), found shape {scalars.shape}")
        )
    with np.errstate(over="ignore", invalid="ignore"):
        values = np.ascontiguousarray(scalars, dtype=np.float32)
    bad = np.argwhere(~np.isfinite(values))
    if len(bad):
        i, j, k = (int(v) for v in bad[0])
        raise ValueError(
            _where(
                b,
                f"scalars: expected finite float32 values, found {scalars[i, j, k]} at node "
                f"(i, j, k) = ({i}, {j}, {k}) ({len(bad)} in all)",
            )
        )
    return nodes, values


# --- pyvista.StructuredGrid, vtkStructuredGrid (duck typed) ---------------


def _is_pyvista(obj):
    return hasattr(obj, "dimensions") and hasattr(obj, "points") and hasattr(obj, "point_data")


def _is_vtk(obj):
    return hasattr(obj, "GetDimensions") and hasattr(obj, "GetPoints")


def _dims3(dims, b, what):
    dims = tuple(int(d) for d in dims)
    if len(dims) != 3:
        raise ValueError(_where(b, f"{what}: expected three dimensions, found {dims}"))
    return dims


def _i_fastest(flat, dims, width, b, what):
    """VTK's point order (i fastest) as (ni, nj, nk[, width])."""
    flat = np.asarray(flat)
    n = int(np.prod(dims))
    if flat.shape[0] != n:
        raise ValueError(
            _where(b, f"{what}: expected {n} points for dimensions {dims}, found {flat.shape[0]}")
        )
    shape = dims[::-1] + ((width,) if width else ())
    axes = (2, 1, 0, 3) if width else (2, 1, 0)
    return flat.reshape(shape).transpose(axes)


def _point_scalars(named, arrays, active, b, grid_name):
    """The scalar a structured grid's point data gives: the array named, the
    active scalars, else its only one-component array (the command's rule
    for ``--array``)."""
    if isinstance(named, str):
        if named not in arrays:
            raise ValueError(
                _where(b, f"scalars: expected a point-data array of {grid_name}, one of "
                f"{sorted(arrays) or 'none'}, found {named!r}")
            )
        return arrays[named]
    if named is not None:
        return named
    if active is not None:
        return active
    single = [k for k, v in arrays.items() if _components(v) == 1]
    if len(single) == 1:
        return arrays[single[0]]
    raise ValueError(
        _where(b, f"scalars: expected the only one-component point-data array of {grid_name} "
        f"or scalars=NAME, found {sorted(single) or 'none'}")
    )


def _components(array):
    if hasattr(array, "GetNumberOfComponents"):
        return array.GetNumberOfComponents()
    a = np.asarray(array)
    return 1 if a.ndim == 1 else int(np.prod(a.shape[1:]))


def _pyvista_block(g, scalars, b):
    dims = _dims3(g.dimensions, b, "dimensions")
    nodes = _i_fastest(np.asarray(g.points), dims, 3, b, "points")
    arrays = {k: np.asarray(g.point_data[k]) for k in g.point_data.keys()}
    active = getattr(g, "active_scalars", None)
    values = _point_scalars(scalars, arrays, active, b, "the pyvista grid")
    return nodes, _node_values(values, dims, b)


def _node_values(values, dims, b):
    """A grid's point scalars as node scalars: one component of a
    one-column array, a flat array (i fastest, as VTK stores points) in the
    nodes' shape; anything else as given, for the shape check after."""
    values = np.asarray(values)
    if values.ndim == 2 and values.shape[1] == 1:
        values = values[:, 0]
    if values.ndim == 1:
        values = _i_fastest(values, dims, 0, b, "scalars")
    return values


def _vtk_array(data):
    """A vtkDataArray as numpy (VTK's numpy_support where VTK is there, else
    tuple by tuple)."""
    try:
        from vtkmodules.util.numpy_support import vtk_to_numpy

        return vtk_to_numpy(data)
    except ImportError:
        n, width = data.GetNumberOfTuples(), data.GetNumberOfComponents()
        return np.array([data.GetTuple(i) for i in range(n)], dtype=np.float64).reshape(n, width)


def _vtk_block(g, scalars, b):
    dims = _dims3(g.GetDimensions(), b, "GetDimensions()")
    points = g.GetPoints()
    if points is None:
        raise ValueError(_where(b, "points: expected the vtkStructuredGrid's points, found none"))
    nodes = _i_fastest(_vtk_array(points.GetData()), dims, 3, b, "points")
    pd = g.GetPointData()
    arrays = {}
    for i in range(pd.GetNumberOfArrays()):
        a = pd.GetArray(i)
        if a is not None:
            arrays[pd.GetArrayName(i)] = a
    active = pd.GetScalars()
    values = _point_scalars(scalars, arrays, active, b, "the vtkStructuredGrid")
    if hasattr(values, "GetNumberOfTuples"):
        values = _vtk_array(values)
    return nodes, _node_values(values, dims, b)
