//! Error against run time: how the image error of a renderer against the
//! EXACT reference (`ReferenceMode::Exact`, no sampling error) trades
//! against its frame time, over the knobs of [`configs`] — the paper's
//! sampled integration over Δs (§3.4) and the closed form, 8-bit or R32F
//! data values, 24-bit or 32F depth, the image size, the paper's pipeline
//! — and, when a Python with `vtk` is named, VTK's Bunyk ray caster and
//! projected tetrahedra on the same axes ([`vtk`]).
//!
//! **Error.** RGB RMSE (the colour over black; VTK reads back RGB only)
//! against the exact reference of the same size, rendered once per size
//! with every entry of every ray integrated and no early termination: the
//! volume integral itself. Every frame of the study runs without early
//! termination too (`termination 1`, as VTK), so the error of a point is
//! that of its knobs alone. Deterministic: the GL renderer gives the same
//! bits for the same inputs, and the sweep checks that each configuration's
//! last frame equals its first.
//!
//! **Time.** As the benchmark kit takes it: curvipeel renders each
//! configuration `frames` times in one process and reports the median of
//! the frames after the first (warm), with their minimum and maximum; VTK
//! the median of frames 1–5 after frame 0 ([`vtk`]).

pub mod configs;
pub mod output;
pub mod pareto;
pub mod vtk;
pub mod vtk_model;

pub use configs::{format_name, point_label, Changes, Setting, FORMATS};
pub use output::{findings, plot, table, write, COLUMNS};

use crate::render::preview;

use super::views::ViewSetup;
use crate::error::{Error, Result};
use crate::frame::{FrameConfig, Image};
use crate::grid::CurvilinearGrid;
use crate::metrics;
use crate::peel::PeelingRenderer;
use crate::preprocess::seams::SeamMode;
use crate::preprocess::PeelingMesh;
use crate::reference::{self, Reentry, ReferenceMode, ReferenceOptions};
use crate::scene::{CameraSpec, TransferFunction};

/// What the study looks at: a grid, its camera, transfer function and
/// sample distance — a Table 1 view ([`ViewSetup`]) or any scene `render`
/// reads (`--xyz/--q`, `--vts`, … with `--camera` and `--tf`).
#[derive(Clone, Debug)]
pub struct StudyScene {
    /// "(a) Blunt Fin", or the grid's name.
    pub label: String,
    pub grid: CurvilinearGrid,
    pub camera: CameraSpec,
    pub transfer: TransferFunction,
    pub sample_distance: f64,
    pub seams: SeamMode,
}

impl StudyScene {
    /// The frame at `width`×`height`, everything else `render`'s default.
    pub fn config(&self, width: usize, height: usize) -> FrameConfig {
        let mut c = FrameConfig::new(width, height, self.camera);
        c.integration.sample_distance = self.sample_distance;
        c
    }

    /// §3.1's mesh of the grid, with its seams as `seams` says.
    pub fn mesh(&self) -> PeelingMesh {
        PeelingMesh::with_seam_mode(&self.grid, self.seams)
    }
}

impl From<&ViewSetup> for StudyScene {
    fn from(v: &ViewSetup) -> StudyScene {
        StudyScene {
            label: v.label(),
            grid: v.grid.clone(),
            camera: v.camera,
            transfer: v.transfer.clone(),
            sample_distance: v.sample_distance,
            seams: v.seams,
        }
    }
}

/// The renderer of curvipeel's points.
pub const CURVIPEEL: &str = "curvipeel";

/// One measured point: a configuration of one renderer at one size.
#[derive(Clone, Debug, PartialEq)]
pub struct Point {
    /// "curvipeel", "VTK Bunyk", "VTK PT".
    pub renderer: String,
    /// The curve it belongs to ([`configs`] for curvipeel's).
    pub curve: String,
    /// Its label in the plot: (Δs, format).
    pub label: String,
    pub size: usize,
    pub changes: Changes,
    /// The sample distance (world units) of a sampled frame, VTK's image
    /// sample distance (pixels) for Bunyk; `None` where none applies.
    pub sample_distance: Option<f64>,
    /// The configuration in flags.
    pub flags: String,
    pub time_median_s: f64,
    pub time_min_s: f64,
    pub time_max_s: f64,
    /// Frames timed (after the untimed or separately reported first).
    pub timed_frames: usize,
    /// GL loop counters (curvipeel only).
    pub iterations: Option<usize>,
    pub stuck_rays: Option<usize>,
    /// RGB error against the exact reference.
    pub rmse: f64,
    pub max_abs: f64,
    /// RGB RMSE against the brute-force reference of VTK's model (256² only).
    pub rmse_vtk_model: Option<f64>,
}

/// What is swept.
#[derive(Clone, Debug)]
pub struct Study {
    pub sizes: Vec<usize>,
    pub factors: Vec<f64>,
    /// Frames per configuration in one process (≥ 2: the first, then the
    /// warm ones whose median is the time).
    pub frames: usize,
}

/// The size at which the brute-force reference of VTK's model is computed.
pub const VTK_MODEL_SIZE: usize = 256;

/// The study's frame of `setup` at `size`: the view's own, without early
/// ray termination (see the module docs).
pub fn frame_config(setup: &StudyScene, size: usize) -> FrameConfig {
    let mut c = setup.config(size, size);
    c.integration.termination_opacity = 1.0;
    c
}

/// The truth at one size: the exact reference (every entry, no early
/// termination) and, with `keep_paths`, each pixel's path through the grid.
pub fn exact_reference(
    setup: &StudyScene,
    mesh: &PeelingMesh,
    size: usize,
    keep_paths: bool,
) -> Result<reference::ReferenceFrame> {
    let options = ReferenceOptions {
        keep_paths,
        ..ReferenceOptions::new(ReferenceMode::Exact).with_reentry(Reentry::All)
    };
    reference::render_with(
        &setup.grid,
        mesh,
        &setup.transfer,
        &frame_config(setup, size),
        &options,
    )
}

/// RGB RMSE and max |difference| of `image` against `truth`.
pub fn rgb_error(image: &Image, truth: &Image) -> Result<(f64, f64)> {
    let e = metrics::compare(image, truth)?;
    Ok((e.rgb.rmse, e.rgb.max_abs))
}

/// Renders every configuration of `study` at `size` with the GL renderer
/// against `truth` (the exact reference at that size) and, when given, the
/// reference of VTK's model.
pub fn sweep_size(
    setup: &StudyScene,
    renderer: &mut PeelingRenderer,
    study: &Study,
    size: usize,
    truth: &Image,
    vtk_model: Option<&Image>,
    progress: &mut dyn FnMut(&Point),
) -> Result<Vec<Point>> {
    if study.frames < 2 {
        return Err(Error::argument(
            "--frames",
            "at least 2 frames (the first, then the warm ones that are timed)",
            study.frames.to_string(),
        ));
    }
    let base = frame_config(setup, size);
    let mut out = Vec::new();
    let mut default_image: Option<Image> = None;
    for s in configs::settings(&[size], &study.factors) {
        let mut config = base.clone();
        config.integration.method = s.method;
        config.integration.sample_distance = setup.sample_distance * s.factor;
        config.depth_format = s.depth;
        config.value_format = s.values;
        config.integration.termination_opacity = s.termination;
        renderer.set_pipeline(s.pipeline);
        let k = s.image_sample_distance;
        let (image, stats) = preview::render(renderer, &config, &setup.transfer, k)?;
        let mut warm = Vec::with_capacity(study.frames - 1);
        let mut last = image.clone();
        for _ in 1..study.frames {
            let (im, st) = preview::render(renderer, &config, &setup.transfer, k)?;
            warm.push(st.total_s);
            last = im;
        }
        if last != image {
            return Err(Error::Other(format!(
                "error-vs-time: {} {}² gave different images in two frames of one \
                 process (the renderer must be deterministic)",
                s.curve, size
            )));
        }
        let is_default = s.method == crate::integrate::IntegrationMethod::ClosedForm
            && (s.depth, s.values) == FORMATS[0]
            && s.pipeline == crate::peel::Pipeline::default()
            && s.image_sample_distance == 1
            && s.termination == 1.0;
        let mut changes = s.changes;
        if is_default {
            default_image = Some(image.clone());
        } else if s.changes == Changes::TimeOnly && default_image.as_ref() != Some(&image) {
            // Not what it claims: it is reported as changing the error.
            changes = Changes::Error;
        }
        let (rmse, max_abs) = rgb_error(&image, truth)?;
        let rmse_vtk_model = vtk_model
            .map(|m| rgb_error(&image, m).map(|e| e.0))
            .transpose()?;
        warm.sort_by(f64::total_cmp);
        let n = warm.len();
        let median = 0.5 * (warm[(n - 1) / 2] + warm[n / 2]);
        let p = Point {
            renderer: CURVIPEEL.into(),
            curve: s.curve.into(),
            label: point_label(&s),
            size,
            changes,
            sample_distance: (s.method == crate::integrate::IntegrationMethod::Sampled)
                .then_some(config.integration.sample_distance),
            flags: flags(&s, config.integration.sample_distance),
            time_median_s: median,
            time_min_s: warm[0],
            time_max_s: warm[warm.len() - 1],
            timed_frames: warm.len(),
            iterations: Some(stats.peel.iterations),
            stuck_rays: Some(stats.peel.stuck_rays),
            rmse,
            max_abs,
            rmse_vtk_model,
        };
        progress(&p);
        out.push(p);
    }
    Ok(out)
}

/// The `render` flags of a configuration (on top of the view's own).
fn flags(s: &Setting, sample_distance: f64) -> String {
    use crate::frame::{DepthFormat, ValueFormat};
    use crate::peel::{PassCount, Pipeline};
    let mut f = vec![format!("--size {}", s.size)];
    if s.pipeline == Pipeline::LITERAL {
        f.push("--pipeline paper".into());
    } else {
        f.push(format!("--integration {}", s.method.name()));
        if s.pipeline.passes == PassCount::Two {
            f.push("--passes 2".into());
        }
        if !s.pipeline.cpu_cull {
            f.push("--cpu-cull off".into());
        }
        if !s.pipeline.scissor {
            f.push("--scissor off".into());
        }
    }
    if s.method == crate::integrate::IntegrationMethod::Sampled {
        f.push(format!("--sample-distance {sample_distance}"));
    }
    if s.depth == DepthFormat::Depth32F {
        f.push("--depth 32f".into());
    }
    if s.values == ValueFormat::Unorm8 {
        f.push("--values u8".into());
    }
    if s.image_sample_distance > 1 {
        f.push(format!(
            "--image-sample-distance {}",
            s.image_sample_distance
        ));
    }
    f.push(format!("--termination {}", s.termination));
    f.join(" ")
}

/// Where VTK runs: a Python with `vtk`, the script, a scratch folder.
#[derive(Clone, Debug)]
pub struct VtkSetup {
    pub python: std::path::PathBuf,
    pub script: std::path::PathBuf,
    pub work: std::path::PathBuf,
}

/// The share of probe points at which this module's interpolant must agree
/// with VTK's to within [`PROBE_TOLERANCE`] × the scalar range: the others
/// lie in the slivers of the module docs of [`vtk_model`].
pub const PROBE_AGREEMENT: f64 = 0.9;
/// f32 scalars interpolated in f64 (ours) and f32 (VTK's probe): 1e-5 of
/// the range is a few f32 ulps of the larger values.
pub const PROBE_TOLERANCE: f64 = 1e-5;

/// What the study gives: every point, and sentences on how the references
/// were checked.
pub struct Outcome {
    pub points: Vec<Point>,
    pub notes: Vec<String>,
}

/// The study: at each size the exact reference, curvipeel's configurations
/// and, with `vtk`, VTK's mappers; at [`VTK_MODEL_SIZE`] with `vtk` also
/// the brute-force reference of VTK's model, checked against VTK's probe.
pub fn sweep(
    setup: impl Into<StudyScene>,
    study: &Study,
    vtk: Option<&VtkSetup>,
    progress: &mut dyn FnMut(&Point),
) -> Result<Outcome> {
    let setup = &setup.into();
    let mesh = setup.mesh();
    let mut renderer = PeelingRenderer::new(&setup.grid, setup.mesh())?;
    let vtk_tf = vtk_model::VtkTransfer::from_curvipeel(&setup.transfer);
    let mut out = Outcome {
        points: Vec::new(),
        notes: Vec::new(),
    };
    for &size in &study.sizes {
        let model = vtk.is_some() && size == VTK_MODEL_SIZE;
        let mut exact = exact_reference(setup, &mesh, size, model)?;
        let (vtk_image, probe) = if model {
            let started = std::time::Instant::now();
            let image = vtk_model::render(&setup.grid, &mesh, &exact, &vtk_tf);
            let (rmse, max) = rgb_error(&image, &exact.image)?;
            out.notes.push(format!(
                "The brute-force reference of VTK's model at {size}² ({} samples per ray, \
                 {:.1} s †) differs from the exact reference by RGB RMSE {rmse:.3e} (max \
                 {max:.3e}): the two models' interpolants inside a cell.",
                vtk_model::STEPS,
                started.elapsed().as_secs_f64()
            ));
            let probe = vtk_model::probe_points(&setup.grid, &mesh, &exact, 4, 64);
            (Some(image), probe)
        } else {
            (None, Vec::new())
        };
        exact.paths = Vec::new();
        out.points.extend(sweep_size(
            setup,
            &mut renderer,
            study,
            size,
            &exact.image,
            vtk_image.as_ref(),
            progress,
        )?);
        let Some(v) = vtk else { continue };
        let positions: Vec<_> = probe.iter().map(|p| p.0).collect();
        let camera = frame_config(setup, size).camera;
        let outcome = vtk::run(
            &v.python,
            &v.script,
            &setup.grid,
            &camera,
            &vtk_tf,
            size,
            &positions,
            &v.work.join(format!("{size}")),
        )?;
        if !probe.is_empty() {
            let (lo, hi) = setup.grid.scalar_range();
            let tolerance = PROBE_TOLERANCE * (hi - lo).max(f32::MIN_POSITIVE) as f64;
            let c = vtk_model::check_probe(&probe, &outcome.probe, tolerance);
            if c.inside == 0 || c.share < PROBE_AGREEMENT || c.share <= c.share_flipped {
                return Err(Error::Other(format!(
                    "error-vs-time: the 5-tetrahedra interpolant of the VTK-model reference \
                     agrees with VTK {}'s vtkProbeFilter at only {:.1} % of {} points (need \
                     {:.0} %, and more than the {:.1} % of the opposite split; largest \
                     difference {:.3e}): the split is not VTK's",
                    outcome.version,
                    100.0 * c.share,
                    c.inside,
                    100.0 * PROBE_AGREEMENT,
                    100.0 * c.share_flipped,
                    c.max
                )));
            }
            out.notes.push(format!(
                "VTK {} ({} tetrahedra): its vtkProbeFilter and the VTK-model reference's \
                 interpolant agree within {PROBE_TOLERANCE:e} of the scalar range at {:.1} % of \
                 {} points along up to {} rays (the opposite parity's split: {:.1} %; largest \
                 difference {:.3e}, at points beside faces that the cell walk and VTK's split \
                 cut along different diagonals).",
                outcome.version,
                outcome.tets,
                100.0 * c.share,
                c.inside,
                probe.len().div_ceil(64),
                100.0 * c.share_flipped,
                c.max
            ));
        }
        for p in vtk::score(outcome.runs, &exact.image, vtk_image.as_ref())? {
            progress(&p);
            out.points.push(p);
        }
    }
    Ok(out)
}
