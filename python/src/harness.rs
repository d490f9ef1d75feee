//! The results harness from Python: Tables 1 and 2 as the `table1 --json`
//! and `table2` commands compute them, the paper's published tables, the
//! Table 1 views' camera and transfer function files, and `trace`, one
//! frame iteration by iteration with its web page.

use crate::errors::{setting, OrPy};
use crate::frame::{apply_pool_sizes_once, scene_of, Look, ViewPart};
use crate::grid::Grid;
use curvipeel::data::DataLookup;
use curvipeel::frame::FrameConfig;
use curvipeel::gl::Rasterizer;
use curvipeel::harness::trace::{self, images, page, walkthrough};
use curvipeel::harness::views::ViewSetup;
use curvipeel::harness::{check, table1 as t1, table2 as t2};
use curvipeel::peel::RepairSet;
use curvipeel::preprocess::seams::SeamMode;
use curvipeel::published::{self, View};
use curvipeel::scene::presets::PresetKind;
use curvipeel::Result;
use numpy::ndarray::Array3;
use numpy::{IntoPyArray, PyArray3};
use pyo3::prelude::*;
use std::path::PathBuf;
use std::sync::Arc;

fn rasterizer(name: Option<&str>) -> PyResult<Option<Rasterizer>> {
    match name {
        None => Ok(None),
        Some("llvmpipe") => Ok(Some(Rasterizer::Llvmpipe)),
        Some("softpipe") => Ok(Some(Rasterizer::Softpipe)),
        Some(other) => Err(setting("rasterizer", "\"llvmpipe\" or \"softpipe\"", other)),
    }
}

/// The thread pools and the rasteriser, before the first GL context.
fn prepare_gl(r: Option<Rasterizer>) -> Result<()> {
    apply_pool_sizes_once(None)?;
    r.map_or(Ok(()), Rasterizer::select)
}

/// `table1 --json` as JSON text: the views measured at `size`² (GL and the
/// exact reference), the rows with the seam off that `fitted.json` records
/// under their rows, and with `check` each count against its recorded
/// bound (`table1 --check`'s lines, under each row's `check`).
#[pyfunction]
#[pyo3(signature = (views="a,b,c,d", size=256, data_dir=None, seams="on", check=false,
    rasterizer=None))]
pub fn table1(
    py: Python<'_>,
    views: &str,
    size: usize,
    data_dir: Option<PathBuf>,
    seams: &str,
    check: bool,
    rasterizer: Option<&str>,
) -> PyResult<String> {
    let r = self::rasterizer(rasterizer)?;
    let seams = SeamMode::parse(seams, "seams").or_py()?;
    let views = views
        .split(',')
        .map(View::parse)
        .collect::<Result<Vec<_>>>()
        .or_py()?;
    if check && seams == SeamMode::Off {
        return Err(setting(
            "check",
            "the seams on (the counts were recorded with the periodic seam joined)",
            "seams=\"off\"",
        ));
    }
    py.detach(|| -> Result<String> {
        prepare_gl(r)?;
        let data = DataLookup::from_flag(data_dir.as_deref());
        let recorded = match check {
            true => Some(check::table1_recorded()?.for_frame(size, 0.0, 0.0)?),
            false => None,
        };
        let mut rows = Vec::new();
        for &v in &views {
            rows.push(t1::measure(
                &ViewSetup::load(v, &data)?.with_seams(seams),
                size,
            )?);
        }
        if seams == SeamMode::On {
            t1::insert_seams_off_rows(&mut rows, &views, &data, size)?;
        }
        let lines = match &recorded {
            Some(recorded) => t1::check_rows(recorded, &rows)?,
            None => Vec::new(),
        };
        Ok(t1::to_json(&rows, size, &lines)?.to_string())
    })
    .or_py()
}

/// `table2` as JSON text: every dataset loaded through the data lookup,
/// its cells and grid type beside the published ones.
#[pyfunction]
#[pyo3(signature = (data_dir=None))]
pub fn table2(py: Python<'_>, data_dir: Option<PathBuf>) -> PyResult<String> {
    py.detach(|| -> Result<String> {
        let rows = t2::table2(&DataLookup::from_flag(data_dir.as_deref()))?;
        Ok(serde_json::to_string(&rows).expect("Table 2 serialises"))
    })
    .or_py()
}

/// The paper's Table 1 as published (`reference/table1_published.json`).
#[pyfunction]
pub fn published_table1() -> PyResult<String> {
    let t = published::table1().or_py()?;
    Ok(serde_json::to_string(&t).expect("Table 1 serialises"))
}

/// The paper's Table 2 as published (`reference/table2.json`).
#[pyfunction]
pub fn published_table2() -> PyResult<String> {
    let rows = t2::published().or_py()?;
    Ok(serde_json::to_string(&rows).expect("Table 2 serialises"))
}

/// The files `render --camera` and `--tf` read for a Table 1 row, as the
/// crate embeds them (`scene::presets` embeds the same files): (dataset,
/// camera JSON text, transfer function JSON text, sample distance).
#[pyfunction]
pub fn view_files(view: &str) -> PyResult<(&'static str, &'static str, &'static str, f64)> {
    let v = View::parse(view).or_py()?;
    let (camera, tf) = match v {
        View::A => (
            include_str!("../../reference/views/a_bluntfin.json"),
            include_str!("../../reference/tf/bluntfin.json"),
        ),
        View::B => (
            include_str!("../../reference/views/b_post.json"),
            include_str!("../../reference/tf/post.json"),
        ),
        View::C => (
            include_str!("../../reference/views/c_deltawing.json"),
            include_str!("../../reference/tf/deltawing.json"),
        ),
        View::D => (
            include_str!("../../reference/views/d_neghip.json"),
            include_str!("../../reference/tf/neghip.json"),
        ),
    };
    let sample_distance = published::table1().or_py()?.row(v).or_py()?.sample_distance;
    Ok((v.dataset_key(), camera, tf, sample_distance))
}

/// The folder the data lookup reads (`data path`).
#[pyfunction]
#[pyo3(signature = (data_dir=None))]
pub fn data_folder(data_dir: Option<PathBuf>) -> PathBuf {
    DataLookup::from_flag(data_dir.as_deref())
        .folder_path()
        .to_path_buf()
}

/// One traced frame (`curvipeel trace`): its counts, every iteration's
/// pictures, the chosen rays' stories and the web page.
#[pyclass(module = "curvipeel", name = "_Trace", frozen)]
pub struct Trace {
    trace: trace::Trace,
}

/// `curvipeel trace` on a grid (None: the synthetic warped grid of
/// `cells`, the command's default), with the rays of the pixels `rays`
/// recorded (every ray too at up to 128² pixels).
#[pyfunction]
#[pyo3(name = "trace", signature = (grid, *, camera=None, camera_file=None, tf=None,
    tf_file=None, size="64".to_string(), azimuth=0.0,
    elevation=0.0, zoom=1.0, repairs=None, literal=false, rays=Vec::new(),
    seams="on".to_string(), cells=(3, 3, 3), rasterizer=None))]
#[allow(clippy::too_many_arguments)]
pub fn trace_frame(
    py: Python<'_>,
    grid: Option<&Grid>,
    camera: Option<String>,
    camera_file: Option<PathBuf>,
    tf: Option<String>,
    tf_file: Option<PathBuf>,
    size: String,
    azimuth: f64,
    elevation: f64,
    zoom: f64,
    repairs: Option<String>,
    literal: bool,
    rays: Vec<(usize, usize)>,
    seams: String,
    cells: (usize, usize, usize),
    rasterizer: Option<&str>,
) -> PyResult<Trace> {
    let r = self::rasterizer(rasterizer)?;
    let repairs = match (literal, &repairs) {
        (true, Some(_)) => return Err(setting("literal", "literal or repairs, not both", "both")),
        (true, None) => RepairSet::NONE,
        (false, Some(list)) => RepairSet::parse(list).or_py()?,
        (false, None) => RepairSet::default(),
    };
    let seams = SeamMode::parse(&seams, "seams").or_py()?;
    let synthetic;
    let grid = match grid {
        Some(g) => g,
        None => {
            let (x, y, z) = cells;
            if x == 0 || y == 0 || z == 0 {
                return Err(setting(
                    "cells",
                    "cell counts (x, y, z) ≥ 1",
                    format!("{cells:?}"),
                ));
            }
            synthetic = Grid {
                grid: Arc::new(walkthrough::example_grid([x, y, z])),
                preset: PresetKind::Generic,
                input: None,
                read_s: 0.0,
            };
            &synthetic
        }
    };
    let look = Look {
        camera: ViewPart::of(camera, camera_file),
        tf: ViewPart::of(tf, tf_file),
        size: &size,
        azimuth,
        elevation,
        zoom,
    };
    let traced = py
        .detach(|| -> Result<trace::Trace> {
            prepare_gl(r)?;
            let scene = scene_of(grid, &look)?;
            let mut config = FrameConfig::new(scene.width, scene.height, scene.camera);
            config.integration.sample_distance = scene.sample_distance;
            trace::trace_every_ray(&scene.grid, &config, &scene.transfer, repairs, &rays, seams)
        })
        .or_py()?;
    Ok(Trace { trace: traced })
}

#[pymethods]
impl Trace {
    #[getter]
    fn grid(&self) -> &str {
        &self.trace.grid
    }
    #[getter]
    fn width(&self) -> usize {
        self.trace.width
    }
    #[getter]
    fn height(&self) -> usize {
        self.trace.height
    }
    #[getter]
    fn repairs(&self) -> &str {
        &self.trace.repairs
    }
    /// Iterations of Figure 6's rows 10–19 (the entry not counted).
    #[getter]
    fn iterations(&self) -> usize {
        self.trace.iterations
    }
    #[getter]
    fn rendered_cells(&self) -> usize {
        self.trace.rendered_cells
    }
    /// "finished", or how the loop stopped.
    #[getter]
    fn end(&self) -> &str {
        &self.trace.end
    }

    /// `trace.json`'s content as JSON text: the per-iteration counters,
    /// the chosen rays' records, the deadlock (if any), the legend, the
    /// active cells per iteration.
    fn json(&self) -> String {
        serde_json::to_string(&self.trace).expect("the trace serialises")
    }

    /// The trace's web page (`index.html` of `trace --out`), self-contained,
    /// its links into the walkthrough going to `walkthrough`.
    fn html(&self, walkthrough: &str) -> PyResult<String> {
        page::html(&self.trace, walkthrough).or_py()
    }

    /// The link from a page in `dir` to the checkout's docs/walkthrough.md.
    #[staticmethod]
    fn walkthrough_href(dir: PathBuf) -> String {
        page::walkthrough_href(&dir)
    }

    /// One picture of iteration `iteration` (0: the entry): `image`,
    /// `ids`, `depth`, `rays` or `cells`, uint8 (H, W, 3), top row first.
    fn layer<'py>(
        &self,
        py: Python<'py>,
        iteration: usize,
        name: &str,
    ) -> PyResult<Bound<'py, PyArray3<u8>>> {
        let Some(img) = self.trace.images.get(iteration) else {
            return Err(setting(
                "iteration",
                &format!(
                    "0 to {} (the entry and each iteration)",
                    self.trace.images.len() - 1
                ),
                iteration.to_string(),
            ));
        };
        let picture = match name {
            "image" => &img.image,
            "ids" => &img.ids,
            "depth" => &img.depth,
            "rays" => &img.rays,
            "cells" => &img.cells,
            other => {
                return Err(setting(
                    "layer",
                    "\"image\", \"ids\", \"depth\", \"rays\" or \"cells\"",
                    other,
                ))
            }
        };
        let (w, h) = (picture.width() as usize, picture.height() as usize);
        let pixels = Array3::from_shape_vec((h, w, 3), picture.as_raw().clone())
            .expect("the picture's bytes are H×W×3");
        Ok(pixels.into_pyarray(py))
    }

    /// Writes what `trace --out DIR` writes (the PNGs of every iteration,
    /// trace.json, the animated trace.png, index.html); returns the paths.
    fn save(&self, py: Python<'_>, dir: PathBuf) -> PyResult<Vec<PathBuf>> {
        py.detach(|| -> Result<Vec<PathBuf>> {
            let mut files = images::write_trace(&self.trace, &dir)?;
            files.push(page::write_page(
                &self.trace,
                &dir,
                &page::walkthrough_href(&dir),
            )?);
            Ok(files)
        })
        .or_py()
    }
}
