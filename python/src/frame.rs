//! `curvipeel._curvipeel.render`: one frame of `curvipeel render`, on a
//! [`Grid`], with the camera and transfer function given as JSON text or
//! as files. The scene is built the way `scene::input::load_scene` builds
//! the command's (the same size, zoom and angle checks, the preset's
//! camera, transfer function and sample distance where none is given),
//! the frame is `render::run_scene`'s with the job the settings describe,
//! and the statistics are the `--stats` JSON (`render::record`), so the
//! image bits and every count are the command's for the same view. The
//! GIL is released from the scene's set-up to the statistics.

use crate::errors::{setting, OrPy};
use crate::grid::Grid;
use curvipeel::frame::{DepthFormat, ValueFormat};
use curvipeel::gl::Rasterizer;
use curvipeel::integrate::IntegrationMethod;
use curvipeel::peel::{Pipeline, RepairSet};
use curvipeel::preprocess::seams::SeamMode;
use curvipeel::reference::ReferenceMode;
use curvipeel::render::record::{self, InputFile, RunRecord};
use curvipeel::render::{self, summary, RenderJob, RendererChoice};
use curvipeel::scene::input::{check_zoom, parse_size, table1_view, GridInput, Scene, ViewInput};
use curvipeel::scene::presets::{self, ScenePreset};
use curvipeel::scene::{CameraSpec, TransferFunction};
use curvipeel::thread_pools::PoolSizes;
use curvipeel::{Error, Result};
use numpy::ndarray::Array3;
use numpy::{IntoPyArray, PyArray3};
use pyo3::prelude::*;
use pyo3::types::PyBytes;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// A camera or transfer function: the parsed JSON of its file (as JSON
/// text again), or the file.
pub enum ViewPart {
    Json(String),
    File(PathBuf),
}

impl ViewPart {
    /// The part given as JSON text or as a file (the caller passes one).
    pub fn of(json: Option<String>, file: Option<PathBuf>) -> Option<ViewPart> {
        match (json, file) {
            (Some(text), _) => Some(ViewPart::Json(text)),
            (None, Some(path)) => Some(ViewPart::File(path)),
            (None, None) => None,
        }
    }
}

/// Every setting of one frame, a dict of the Python package's making
/// (`curvipeel.render` fills every key; the defaults are the command's).
#[derive(FromPyObject)]
#[pyo3(from_item_all)]
pub struct Settings {
    /// The camera as JSON text, or its file (None, None: the preset's).
    pub camera: Option<String>,
    pub camera_file: Option<PathBuf>,
    /// The transfer function likewise.
    pub tf: Option<String>,
    pub tf_file: Option<PathBuf>,
    /// `W` or `WxH`.
    pub size: String,
    pub azimuth: f64,
    pub elevation: f64,
    pub zoom: f64,
    pub sample_distance: Option<f64>,
    pub termination: f64,
    pub repairs: Option<String>,
    pub literal: bool,
    pub seams: String,
    /// None (GL), "sampled" or "exact".
    pub reference: Option<String>,
    pub error: bool,
    pub reentry: bool,
    pub opacity_correction: bool,
    pub depth: String,
    pub values: String,
    pub pipeline: Option<String>,
    pub integration: Option<String>,
    pub threads: Option<usize>,
    pub rasterizer: Option<String>,
    /// The call's keywords for the record (`options`, JSON text) and
    /// those the caller gave (`options_given`).
    pub options: String,
    pub options_given: Vec<String>,
}

/// What `render` hands back to the Python package: the image, the
/// `--stats` JSON, the command's printout, the joins' warnings, and the
/// exact reference's image where `error` asked for it.
type FrameParts = (FrameImage, String, String, Vec<String>, Option<FrameImage>);

#[pyfunction]
#[pyo3(name = "render")]
pub fn render_frame(py: Python<'_>, grid: &Grid, settings: Settings) -> PyResult<FrameParts> {
    let mut job = job_of(grid, &settings)?;
    let options: BTreeMap<String, serde_json::Value> = serde_json::from_str(&settings.options)
        .map_err(|e| {
            setting(
                "options",
                "a JSON object of the call's keywords",
                e.to_string(),
            )
        })?;
    let (outcome, stats, text) = py
        .detach(|| -> Result<_> {
            job.threads = apply_pool_sizes_once(job.threads)?;
            let scene = scene_of(grid, &settings.look())?;
            let outcome = render::run_scene(&job, scene, grid.read_s)?;
            let inputs = match &grid.input {
                Some(input) => record::input_files(input, &job.view)?,
                None => view_files(&job.view)?,
            };
            let record = RunRecord::new(
                inputs,
                outcome.scene.camera,
                &outcome.scene.transfer,
                &outcome.image,
                None,
                options,
                settings.options_given.clone(),
                outcome.gl.clone(),
            )?;
            let stats = record.stats_json(&outcome.stats).to_string();
            let text = printout(grid, &settings, &outcome)?;
            Ok((outcome, stats, text))
        })
        .or_py()?;
    let warnings = outcome
        .stats
        .joins
        .as_ref()
        .map(|j| j.warnings())
        .unwrap_or_default();
    Ok((
        FrameImage(outcome.image),
        stats,
        text,
        warnings,
        outcome.truth.map(FrameImage),
    ))
}

/// A rendered image (premultiplied RGBA floats, as the renderer leaves it).
#[pyclass(module = "curvipeel", name = "_Image", frozen)]
pub struct FrameImage(curvipeel::frame::Image);

#[pymethods]
impl FrameImage {
    /// uint8 (H, W, 4), premultiplied RGBA, top row first; its RGB is the
    /// PNG's (`Image::to_rgba8`, the same rounding as `render --out`).
    fn rgba8<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray3<u8>> {
        let image = &self.0;
        Array3::from_shape_vec((image.height, image.width, 4), image.to_rgba8().into_raw())
            .expect("the image's bytes are H×W×4")
            .into_pyarray(py)
    }

    /// float32 (H, W, 4), premultiplied RGBA, top row first: the bits
    /// `--stats` hashes (`image.sha256`).
    fn rgba<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray3<f32>> {
        let image = &self.0;
        let (w, h) = (image.width, image.height);
        Array3::from_shape_fn((h, w, 4), |(y, x, c)| image.rgba[(h - 1 - y) * w + x][c])
            .into_pyarray(py)
    }

    /// The bytes of the PNG `render --out` writes (RGB over black).
    fn png<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyBytes>> {
        let mut bytes = std::io::Cursor::new(Vec::new());
        self.0
            .to_rgb8()
            .write_to(&mut bytes, image::ImageFormat::Png)
            .map_err(|e| setting("png", "an image PNG can encode", e.to_string()))?;
        Ok(PyBytes::new(py, bytes.get_ref()))
    }

    /// sha256 of the float RGBA bits (`--stats`' `image.sha256`).
    fn sha256(&self) -> String {
        record::image_sha256(&self.0)
    }
}

/// The thread pools, sized as the command sizes them first
/// (`LP_NUM_THREADS`, `RAYON_NUM_THREADS` where set, else the machine's)
/// or by `threads`, before this process's first GL context, once, under a
/// lock (frames may start from several threads). Returns the `threads` the
/// job must still apply: none when they are in effect; a count that
/// differs from the one in effect is left to the library, which refuses it
/// with its message (Mesa has read `LP_NUM_THREADS` by then).
pub fn apply_pool_sizes_once(threads: Option<usize>) -> Result<Option<usize>> {
    static APPLIED: Mutex<Option<Option<usize>>> = Mutex::new(None);
    let mut applied = APPLIED.lock().unwrap_or_else(|p| p.into_inner());
    match *applied {
        None if !curvipeel::gl::context::display_is_open() => {
            match threads {
                Some(0) => return Err(Error::setting("threads", "a thread count ≥ 1", "0")),
                Some(n) => PoolSizes::for_threads(n).apply()?,
                None => PoolSizes::from_environment().apply()?,
            }
            *applied = Some(threads);
            Ok(None)
        }
        Some(in_effect) if threads.is_none() || threads == in_effect => Ok(None),
        _ => Ok(threads),
    }
}

/// The job of `render` with these settings (the command's defaults where
/// a setting is its default).
fn job_of(grid: &Grid, s: &Settings) -> PyResult<RenderJob> {
    let repairs = match (s.literal, &s.repairs) {
        (true, Some(_)) => {
            return Err(setting(
                "literal",
                "literal=True or repairs=…, not both (literal is repairs=\"none\")",
                "both",
            ))
        }
        (true, None) => RepairSet::NONE,
        (false, Some(list)) => RepairSet::parse(list).or_py()?,
        (false, None) => RepairSet::default(),
    };
    let renderer = match s.reference.as_deref() {
        None => RendererChoice::Gl,
        Some("sampled") => RendererChoice::Reference(ReferenceMode::Sampled),
        Some("exact") => RendererChoice::Reference(ReferenceMode::Exact),
        Some(other) => {
            return Err(setting(
                "reference",
                "False, True or \"sampled\" (sampled as the GL path samples), or \"exact\"",
                other,
            ))
        }
    };
    if s.error && renderer != RendererChoice::Gl {
        return Err(setting(
            "error",
            "the GL renderer (error renders with GL and with the exact reference)",
            "reference too",
        ));
    }
    let (pipeline, mut method) = match s.pipeline.as_deref() {
        None | Some("fast") => (Pipeline::default(), IntegrationMethod::ClosedForm),
        Some("paper") => (Pipeline::LITERAL, IntegrationMethod::Sampled),
        Some(other) => return Err(setting("pipeline", "\"fast\" or \"paper\"", other)),
    };
    match s.integration.as_deref() {
        None => {}
        Some("closed-form") => method = IntegrationMethod::ClosedForm,
        Some("sampled") => method = IntegrationMethod::Sampled,
        Some(other) => {
            return Err(setting(
                "integration",
                "\"closed-form\" or \"sampled\"",
                other,
            ))
        }
    }
    let rasterizer = match s.rasterizer.as_deref() {
        None => None,
        Some("llvmpipe") => Some(Rasterizer::Llvmpipe),
        Some("softpipe") => Some(Rasterizer::Softpipe),
        Some(other) => return Err(setting("rasterizer", "\"llvmpipe\" or \"softpipe\"", other)),
    };
    let depth = match s.depth.as_str() {
        "24" => DepthFormat::Depth24,
        "32f" | "32F" => DepthFormat::Depth32F,
        other => return Err(setting("depth", "\"24\" or \"32f\"", other)),
    };
    let values = match s.values.as_str() {
        "r32f" | "R32F" => ValueFormat::R32F,
        "u8" | "unorm8" => ValueFormat::Unorm8,
        other => return Err(setting("values", "\"r32f\" or \"u8\"", other)),
    };
    // The files, for the record (hashed as the command hashes them).
    let view = ViewInput {
        camera: s.camera_file.clone().filter(|_| s.camera.is_none()),
        azimuth: s.azimuth,
        elevation: s.elevation,
        zoom: s.zoom,
        tf: s.tf_file.clone().filter(|_| s.tf.is_none()),
        size: s.size.clone(),
    };
    Ok(RenderJob {
        seams: SeamMode::parse(&s.seams, "seams").or_py()?,
        pipeline,
        method,
        repairs,
        renderer,
        error: s.error,
        threads: s.threads,
        rasterizer,
        sample_distance: s.sample_distance,
        opacity_correction: s.opacity_correction,
        termination: s.termination,
        reentry: s.reentry,
        depth,
        values,
        ..RenderJob::new(grid.input.clone().unwrap_or_default(), view)
    })
}

/// How a scene is looked at: the camera and transfer function (None: the
/// preset's), the size `W` or `WxH`, and the turns and zoom of the camera.
pub struct Look<'a> {
    pub camera: Option<ViewPart>,
    pub tf: Option<ViewPart>,
    pub size: &'a str,
    pub azimuth: f64,
    pub elevation: f64,
    pub zoom: f64,
}

impl Settings {
    fn look(&self) -> Look<'_> {
        Look {
            camera: ViewPart::of(self.camera.clone(), self.camera_file.clone()),
            tf: ViewPart::of(self.tf.clone(), self.tf_file.clone()),
            size: &self.size,
            azimuth: self.azimuth,
            elevation: self.elevation,
            zoom: self.zoom,
        }
    }
}

/// The scene `scene::input::load_scene` builds for the command, on a grid
/// already read: the size, zoom and angles checked as it checks them, the
/// preset's camera and transfer function unless given, turned and zoomed.
pub fn scene_of(grid: &Grid, look: &Look<'_>) -> Result<Scene> {
    let (width, height) = parse_size(look.size)?;
    check_zoom(look.zoom)?;
    for (name, v) in [("azimuth", look.azimuth), ("elevation", look.elevation)] {
        if !v.is_finite() {
            return Err(Error::setting(
                name,
                "a finite angle in degrees",
                format!("{v}"),
            ));
        }
    }
    let ScenePreset {
        camera,
        transfer,
        sample_distance,
    } = presets::preset(grid.preset, &grid.grid);
    let camera = match &look.camera {
        Some(ViewPart::Json(text)) => CameraSpec::parse(text, Path::new("camera"))?,
        Some(ViewPart::File(path)) => CameraSpec::load(path)?,
        None => camera,
    };
    let camera = camera
        .azimuth(look.azimuth)
        .elevation(look.elevation)
        .zoom(look.zoom);
    camera.validate("azimuth/elevation/zoom")?;
    let transfer = match &look.tf {
        Some(ViewPart::Json(text)) => TransferFunction::parse(text, Path::new("tf"))?,
        Some(ViewPart::File(path)) => TransferFunction::load(path)?,
        None => transfer,
    };
    Ok(Scene {
        grid: (*grid.grid).clone(),
        camera,
        transfer,
        sample_distance,
        width,
        height,
    })
}

/// The camera and transfer function files of a grid built in memory (its
/// own inputs are arrays: none to hash).
fn view_files(view: &ViewInput) -> Result<Vec<InputFile>> {
    [("--camera", &view.camera), ("--tf", &view.tf)]
        .into_iter()
        .filter_map(|(role, path)| path.as_ref().map(|p| InputFile::hash(role, p)))
        .collect()
}

/// The keywords that make a frame differ from its Table 1 row's setup
/// (the command's list of flags for the same check, by keyword).
fn changed_from_table1(s: &Settings, input: &GridInput) -> Vec<&'static str> {
    let size_256 = parse_size(&s.size).is_ok_and(|size| size == (256, 256));
    [
        ("camera", s.camera.is_some() || s.camera_file.is_some()),
        ("azimuth", s.azimuth != 0.0),
        ("elevation", s.elevation != 0.0),
        ("zoom", s.zoom != 1.0),
        ("tf", s.tf.is_some() || s.tf_file.is_some()),
        ("size", !size_256),
        ("sample_distance", s.sample_distance.is_some()),
        ("opacity_correction", !s.opacity_correction),
        ("termination", s.termination != 0.99),
        ("reentry", !s.reentry),
        ("depth", s.depth != "24"),
        ("values", !matches!(s.values.as_str(), "r32f" | "R32F")),
        ("literal", s.literal),
        ("repairs", s.repairs.is_some()),
        ("function", input.options.contains_key("function")),
    ]
    .into_iter()
    .filter_map(|(k, changed)| changed.then_some(k))
    .collect()
}

/// What `curvipeel render` prints for the frame: its statistics, the GL
/// driver, the joins, the scalar, and a Table 1 row beside the paper's.
fn printout(grid: &Grid, s: &Settings, outcome: &render::RenderOutcome) -> Result<String> {
    let stats = &outcome.stats;
    let mut text = summary::statistics(outcome.scene.grid.name(), stats);
    if let Some(gl) = &outcome.gl {
        text += &format!("gl               {}, {}\n", gl.renderer, gl.version);
    }
    if let Some(joins) = &stats.joins {
        text += &joins.describe();
    }
    text += &summary::scalar(&outcome.scene.grid);
    // A Table 1 dataset read by name (not a grid of the user's).
    let row = grid.input.as_ref().and_then(|input| {
        input
            .dataset
            .as_ref()
            .and_then(|_| table1_view(input))
            .map(|view| (view, input))
    });
    if let Some((view, input)) = row {
        let changed = changed_from_table1(s, input);
        text += &summary::beside_table1(view, &changed, stats, outcome.outer_cells)?;
    }
    Ok(text)
}
