//! `curvipeel.Grid`: a grid `render` takes as is, read by the command's
//! readers (`scene::input::load_grid`: the same lookup, cache, formats and
//! messages as `render --dataset/--xyz/--vts/…`) or built from arrays
//! (`grid::multiblock::assemble`, one block or several stacked), and the
//! preset `render` would pick for it: a Table 1 dataset's view, transfer
//! function and sample distance, or the generic ones of any other grid.

use crate::errors::{setting, OrPy};
use curvipeel::grid::formats::{self, Takes};
use curvipeel::grid::multiblock::{self, BlockData};
use curvipeel::grid::{CurvilinearGrid, GridKind};
use curvipeel::scene::input::{load_grid, GridInput, InputValue};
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

/// `curvipeel._curvipeel.input_flags`: the command's input flags as the
/// input formats' table (`grid::formats`) makes them: (name, what it takes:
/// `"file"`, `"number"` or `"text"`, the format whose file it names or
/// None for an option, the file names' endings of that format).
#[pyfunction]
pub fn input_flags() -> Vec<(
    &'static str,
    &'static str,
    Option<&'static str>,
    Vec<&'static str>,
)> {
    let takes = |t: Takes| match t {
        Takes::File => "file",
        Takes::Number => "number",
        Takes::Text => "text",
    };
    let files = formats::FORMATS.iter().map(|f| {
        (
            f.file.name,
            takes(f.file.takes),
            Some(f.name),
            f.endings.to_vec(),
        )
    });
    let options = formats::all_options()
        .into_iter()
        .map(|o| (o.name, takes(o.takes), None, Vec::new()));
    files.chain(options).collect()
}

/// `curvipeel._curvipeel.load`: the grid the command's input flags name,
/// read with the GIL released (a first use may download a data file):
/// `dataset` (`--dataset`) and `data_dir` (`--data-dir`), `file` a grid
/// file with the flag of its format (`"vts"`; None: the format its name's
/// ending says), `options` the other input flags by their names
/// (`"function-file"`), each value of the kind its flag takes.
#[pyfunction]
#[pyo3(signature = (*, dataset=None, data_dir=None, file=None, options=Vec::new()))]
pub fn load(
    py: Python<'_>,
    dataset: Option<String>,
    data_dir: Option<PathBuf>,
    file: Option<(Option<String>, PathBuf)>,
    options: Vec<(String, Bound<'_, PyAny>)>,
) -> PyResult<Grid> {
    let mut input = match file {
        Some((Some(flag), path)) => GridInput::file(&flag, path).or_py()?,
        Some((None, path)) => GridInput::detect(path).or_py()?,
        None => GridInput::default(),
    };
    input.dataset = dataset;
    input.data_dir = data_dir;
    for (name, value) in options {
        let Some(flag) = formats::all_options().into_iter().find(|o| o.name == name) else {
            let names: Vec<&str> = formats::all_options().iter().map(|o| o.name).collect();
            return Err(setting(
                &name,
                &format!("an input option ({})", names.join(", ")),
                "an unknown name",
            ));
        };
        let value = match flag.takes {
            Takes::File => InputValue::File(value.extract::<PathBuf>()?),
            Takes::Number => InputValue::Number(value.extract::<u64>()?),
            Takes::Text => InputValue::Text(value.extract::<String>()?),
        };
        input = input.with(flag.name, value);
    }
    if !input.names_an_input() {
        let files: Vec<&str> = formats::FORMATS.iter().map(|f| f.file.name).collect();
        return Err(setting(
            "grid",
            &format!("a dataset name or a grid file ({})", files.join(", ")),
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
    fn input_flags(&self) -> BTreeMap<String, String> {
        let Some(i) = &self.input else {
            return BTreeMap::new();
        };
        let path = |p: &std::path::Path| {
            std::path::absolute(p)
                .unwrap_or_else(|_| p.to_path_buf())
                .display()
                .to_string()
        };
        let mut flags = BTreeMap::new();
        if let Some(d) = &i.dataset {
            flags.insert("dataset".to_string(), d.clone());
        }
        if let Some(d) = &i.data_dir {
            flags.insert("data-dir".to_string(), path(d));
        }
        if let Some((format, p)) = &i.file {
            flags.insert(format.file.name.to_string(), path(p));
        }
        for (name, value) in &i.options {
            let text = match value {
                InputValue::File(p) => path(p),
                InputValue::Number(n) => n.to_string(),
                InputValue::Text(t) => t.clone(),
            };
            flags.insert(name.clone(), text);
        }
        flags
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
