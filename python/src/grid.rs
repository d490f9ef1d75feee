//! `curvipeel.Grid`: a grid `render` takes as is, read by the command's
//! readers (`scene::input::load_grid`: the same lookup, cache, formats and
//! messages as `render --dataset/--xyz/--vts/…`) or built from arrays
//! (`grid::multiblock::assemble`, one block or several stacked), and the
//! preset `render` would pick for it: a Table 1 dataset's view, transfer
//! function and sample distance, or the generic ones of any other grid.

use crate::errors::{setting, OrPy};
use curvipeel::grid::multiblock::{self, BlockData};
use curvipeel::grid::{CurvilinearGrid, GridKind};
use curvipeel::scene::input::{load_grid, GridInput};
use curvipeel::scene::presets::PresetKind;
use glam::DVec3;
use numpy::ndarray::{Array3, Array4};
use numpy::{IntoPyArray, PyArray3, PyArray4, PyReadonlyArray3, PyReadonlyArray4};
use pyo3::prelude::*;
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

/// A grid with what `render` needs beside it.
#[pyclass(module = "curvipeel", name = "Grid", frozen)]
pub struct Grid {
    pub grid: Arc<CurvilinearGrid>,
    /// The preset `render` picks for it (camera, transfer function, Δs).
    pub preset: PresetKind,
    /// The command's input flags that read it (for the record of a run:
    /// its files and their sha256); `None` for a grid built from arrays.
    pub input: Option<GridInput>,
    /// Seconds the grid took to read (or build), reported as a frame's
    /// `setup.read_s`.
    pub read_s: f64,
}

/// `curvipeel._curvipeel.load`: the grid the command's input flags name
/// (keywords as the flags, `type` for `--type`), read with the GIL
/// released (a first use may download a data file).
#[pyfunction]
#[pyo3(signature = (*, dataset=None, data_dir=None, xyz=None, q=None, function=None,
    function_file=None, variable=None, p3d=None, raw=None, dims=None, r#type=None, vts=None,
    vtk=None, pvts=None, array=None))]
#[allow(clippy::too_many_arguments)]
pub fn load(
    py: Python<'_>,
    dataset: Option<String>,
    data_dir: Option<PathBuf>,
    xyz: Option<PathBuf>,
    q: Option<PathBuf>,
    function: Option<u32>,
    function_file: Option<PathBuf>,
    variable: Option<usize>,
    p3d: Option<PathBuf>,
    raw: Option<PathBuf>,
    dims: Option<String>,
    r#type: Option<String>,
    vts: Option<PathBuf>,
    vtk: Option<PathBuf>,
    pvts: Option<PathBuf>,
    array: Option<String>,
) -> PyResult<Grid> {
    let input = GridInput {
        dataset,
        data_dir,
        xyz,
        q,
        function,
        function_file,
        variable,
        p3d,
        raw,
        dims,
        raw_type: r#type,
        vts,
        vtk,
        pvts,
        array,
    };
    if !input.names_an_input() {
        return Err(setting(
            "grid",
            "a dataset name or a grid file (dataset, xyz, p3d, raw, vts, vtk or pvts)",
            "none",
        ));
    }
    let started = Instant::now();
    let (grid, preset) = py.detach(|| load_grid(&input)).or_py()?;
    Ok(Grid {
        grid: Arc::new(grid),
        preset,
        input: Some(input),
        read_s: started.elapsed().as_secs_f64(),
    })
}

/// One block's nodes `(ni, nj, nk, 3)` and scalars `(ni, nj, nk)` in the
/// library's order (i fastest). The shapes were checked by the caller
/// (`curvipeel._grids`); they are checked again here, so that a call from
/// elsewhere cannot index out of bounds.
fn block_of(
    b: usize,
    nodes: &PyReadonlyArray4<'_, f64>,
    scalars: &PyReadonlyArray3<'_, f32>,
) -> PyResult<BlockData> {
    let nodes = nodes.as_array();
    let scalars = scalars.as_array();
    let (ni, nj, nk, three) = nodes.dim();
    if three != 3 || scalars.dim() != (ni, nj, nk) {
        return Err(setting(
            "scalars",
            &format!(
                "block {b}: scalars of shape {:?} for nodes {:?}",
                (ni, nj, nk),
                nodes.dim()
            ),
            format!("{:?}", scalars.dim()),
        ));
    }
    let mut positions = Vec::with_capacity(ni * nj * nk);
    let mut values = Vec::with_capacity(ni * nj * nk);
    for k in 0..nk {
        for j in 0..nj {
            for i in 0..ni {
                positions.push(DVec3::new(
                    nodes[[i, j, k, 0]],
                    nodes[[i, j, k, 1]],
                    nodes[[i, j, k, 2]],
                ));
                values.push(scalars[[i, j, k]]);
            }
        }
    }
    Ok(BlockData {
        node_dims: [ni, nj, nk],
        positions,
        scalars: values,
        iblank: None,
    })
}

/// `curvipeel._curvipeel.from_blocks`: a grid of one or more blocks from
/// arrays, assembled as the multi-block readers assemble theirs and with
/// the copies of the nodes that joined faces share welded, as
/// `scene::input::load_grid` welds a grid read from files.
#[pyfunction]
#[pyo3(signature = (name, blocks, scalar_name="scalars"))]
pub fn from_blocks(
    py: Python<'_>,
    name: String,
    blocks: Vec<(PyReadonlyArray4<'_, f64>, PyReadonlyArray3<'_, f32>)>,
    scalar_name: &str,
) -> PyResult<Grid> {
    let started = Instant::now();
    let data = blocks
        .iter()
        .enumerate()
        .map(|(b, (nodes, scalars))| block_of(b, nodes, scalars))
        .collect::<PyResult<Vec<_>>>()?;
    let grid = py
        .detach(|| {
            let mut grid = multiblock::assemble(&name, GridKind::Curvilinear, data, scalar_name)?;
            curvipeel::preprocess::seams::weld(&mut grid);
            Ok(grid)
        })
        .or_py()?;
    Ok(Grid {
        grid: Arc::new(grid),
        preset: PresetKind::Generic,
        input: None,
        read_s: started.elapsed().as_secs_f64(),
    })
}

/// The dataset key of a preset (`render --dataset`), if it is one.
fn preset_name(kind: PresetKind) -> Option<&'static str> {
    match kind {
        PresetKind::BluntFin => Some("bluntfin"),
        PresetKind::LoxPost => Some("post"),
        PresetKind::Neghip => Some("neghip"),
        PresetKind::DeltaWing => Some(curvipeel::grid::deltawing::KEY),
        PresetKind::DefaultScene => Some(curvipeel::grid::synthetic::SHELL_KEY),
        PresetKind::Generic => None,
    }
}

#[pymethods]
impl Grid {
    /// The grid's name as every output shows it.
    #[getter]
    fn name(&self) -> &str {
        self.grid.name()
    }

    /// The named scene whose preset `render` uses (`bluntfin`, `post`,
    /// `neghip`, `deltawing`, `shell`), or None: a grid of the user's, with
    /// the generic view and transfer function.
    #[getter]
    fn dataset(&self) -> Option<&'static str> {
        preset_name(self.preset)
    }

    /// Node counts (ni, nj, nk) of the lattice (all blocks stacked along k).
    #[getter]
    fn dims(&self) -> (usize, usize, usize) {
        let [i, j, k] = self.grid.node_dims();
        (i, j, k)
    }

    /// Cells that hold volume (the void cells between blocks not counted).
    #[getter]
    fn cells(&self) -> usize {
        self.grid.block_cell_count()
    }

    /// "curvilinear" or "rectilinear".
    #[getter]
    fn kind(&self) -> &'static str {
        self.grid.kind().as_str()
    }

    #[getter]
    fn scalar_name(&self) -> &str {
        self.grid.scalar_name()
    }

    /// (min, max) of the node scalars.
    #[getter]
    fn scalar_range(&self) -> (f32, f32) {
        self.grid.scalar_range()
    }

    /// ((xmin, ymin, zmin), (xmax, ymax, zmax)) of the node positions.
    #[getter]
    fn bounds(&self) -> ([f64; 3], [f64; 3]) {
        let b = self.grid.bounds();
        (b.min.to_array(), b.max.to_array())
    }

    /// Each block's (node dims, lattice offset of its node (0, 0, 0));
    /// empty for a single-block grid.
    #[getter]
    fn blocks(&self) -> Vec<([usize; 3], [usize; 3])> {
        self.grid
            .blocks()
            .iter()
            .map(|b| (b.node_dims, b.node_offset))
            .collect()
    }

    /// The command's input flags that read the grid (long names, paths
    /// absolute), for the record of a frame; empty for a grid from arrays.
    #[getter]
    fn input_flags(&self) -> BTreeMap<&'static str, String> {
        let Some(i) = &self.input else {
            return BTreeMap::new();
        };
        let path = |p: &Option<PathBuf>| {
            p.as_ref().map(|p| {
                std::path::absolute(p)
                    .unwrap_or_else(|_| p.clone())
                    .display()
                    .to_string()
            })
        };
        [
            ("dataset", i.dataset.clone()),
            ("data-dir", path(&i.data_dir)),
            ("xyz", path(&i.xyz)),
            ("q", path(&i.q)),
            ("function", i.function.map(|f| f.to_string())),
            ("function-file", path(&i.function_file)),
            ("variable", i.variable.map(|v| v.to_string())),
            ("p3d", path(&i.p3d)),
            ("raw", path(&i.raw)),
            ("dims", i.dims.clone()),
            ("type", i.raw_type.clone()),
            ("vts", path(&i.vts)),
            ("vtk", path(&i.vtk)),
            ("pvts", path(&i.pvts)),
            ("array", i.array.clone()),
        ]
        .into_iter()
        .filter_map(|(k, v)| v.map(|v| (k, v)))
        .collect()
    }

    /// Seconds the grid took to read or build.
    #[getter]
    fn read_s(&self) -> f64 {
        self.read_s
    }

    /// The lattice's node positions, float64, shape (ni, nj, nk, 3).
    #[getter]
    fn nodes<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray4<f64>> {
        let [ni, nj, nk] = self.grid.node_dims();
        let p = self.grid.positions();
        Array4::from_shape_fn((ni, nj, nk, 3), |(i, j, k, c)| {
            p[i + ni * (j + nj * k)].to_array()[c]
        })
        .into_pyarray(py)
    }

    /// The lattice's node scalars, float32, shape (ni, nj, nk).
    #[getter]
    fn scalars<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray3<f32>> {
        let [ni, nj, nk] = self.grid.node_dims();
        let s = self.grid.scalars();
        Array3::from_shape_fn((ni, nj, nk), |(i, j, k)| s[i + ni * (j + nj * k)]).into_pyarray(py)
    }

    fn __repr__(&self) -> String {
        let [i, j, k] = self.grid.node_dims();
        let blocks = match self.grid.blocks().len() {
            0 => String::new(),
            n => format!(", {n} blocks"),
        };
        format!(
            "curvipeel.Grid({:?}, {i}×{j}×{k} nodes, {} cells{blocks}, scalar {:?}{})",
            self.grid.name(),
            self.grid.block_cell_count(),
            self.grid.scalar_name(),
            preset_name(self.preset).map_or(String::new(), |d| format!(", dataset {d:?}")),
        )
    }
}
