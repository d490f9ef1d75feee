//! One `render` job: the frame a front end asks for, rendered by the GL
//! peeling loop (§3) or by the CPU reference, with the exact reference's
//! error beside it on request, over one or more frames in one process.
//! `curvipeel render` fills a [`RenderJob`] from its flags, calls [`run`]
//! and prints what [`summary`] writes; tests and other front ends call the
//! same functions.
//!
//! - the renderer: [`RendererChoice`] (GL, or the CPU reference sampled as
//!   the GL path samples or without sampling error);
//! - `error`: the GL frame and the exact reference, and the error between
//!   them (the truth joins the periodic seam whatever the job's seams say);
//! - `frames`: later frames turned by `azimuth_step`, their times in
//!   [`FrameSeries`](crate::frame::FrameSeries);
//! - a multi-block grid seen from inside its bounds is refused;
//! - the reference follows the re-entry rule of the GL run it stands for
//!   ([`reentry_rule`]).

pub mod preview;
pub mod record;
pub mod replay;
pub mod summary;
mod truth;

#[cfg(test)]
mod tests;

pub use truth::{describe_reentry, reentry_rule};

use crate::error::{Error, Result};
use crate::frame::{
    DepthFormat, FrameConfig, FrameSeries, FrameStats, Image, LoopPhases, ValueFormat,
};
use crate::grid::CurvilinearGrid;
use crate::integrate::IntegrationMethod;
use crate::metrics;
use crate::peel::{PeelingRenderer, Pipeline, RepairSet};
use crate::preprocess::joins::JoinReport;
use crate::preprocess::seams::SeamMode;
use crate::preprocess::{overlap, PeelingMesh};
use crate::reference::{self, ReferenceMode};
use crate::scene::input::{load_scene, GridInput, Scene, ViewInput};
use crate::thread_cpu::ThreadCpu;
use crate::thread_pools::PoolSizes;
use std::time::Instant;

/// Which renderer draws the frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RendererChoice {
    /// The paper's parallel peeling on the GL.
    Gl,
    /// The CPU reference (`reference`), sampled as the GL path samples
    /// (`Sampled`) or exact per segment (`Exact`).
    Reference(ReferenceMode),
}

/// Everything one `render` run needs: the scene, the frame's settings, the
/// renderer and what to measure.
#[derive(Clone, Debug)]
pub struct RenderJob {
    pub input: GridInput,
    pub view: ViewInput,
    /// The periodic seam joined or open (`preprocess::seams`).
    pub seams: SeamMode,
    pub pipeline: Pipeline,
    pub method: IntegrationMethod,
    pub repairs: RepairSet,
    pub renderer: RendererChoice,
    /// With the GL renderer: also render the exact reference and record
    /// the error between the two (`FrameStats::error_rmse`, `error_max`).
    pub error: bool,
    /// Frames rendered in one process (≥ 1), each turned by `azimuth_step`
    /// degrees from the last (GL renderer).
    pub frames: usize,
    pub azimuth_step: f64,
    /// Threads of both pools of a frame (`thread_pools`); `None`: the
    /// environment's or the machine's default.
    pub threads: Option<usize>,
    /// Mesa's software rasteriser (`gl::Rasterizer`); `None`: the driver
    /// EGL gives.
    pub rasterizer: Option<crate::gl::Rasterizer>,
    /// Δs in world units; `None`: the scene preset's.
    pub sample_distance: Option<f64>,
    pub opacity_correction: bool,
    pub termination: f64,
    /// §3.2's re-entry (off: Figure 3(a)).
    pub reentry: bool,
    pub depth: DepthFormat,
    pub values: ValueFormat,
    /// With the GL renderer: this many rounds of the frame's GL part and
    /// CPU part, each alone on a recording of the first view ([`replay`];
    /// `FrameStats::replay`); 0: none.
    pub replay_rounds: usize,
    /// With the GL renderer: measure the cost model's unit costs alone
    /// after the frames and model each frame (`cost_model`; `render
    /// --profile`).
    pub cost_model: bool,
    /// A preview at 1/k of the pixels per side, upsampled (`preview`); 1:
    /// the frame itself.
    pub image_sample_distance: usize,
}

impl RenderJob {
    /// The job of `render` without flags for `input` seen as `view`: the GL
    /// renderer, default pipeline and repairs, one frame.
    pub fn new(input: GridInput, view: ViewInput) -> RenderJob {
        RenderJob {
            input,
            view,
            seams: SeamMode::On,
            pipeline: Pipeline::default(),
            method: IntegrationMethod::ClosedForm,
            repairs: RepairSet::default(),
            renderer: RendererChoice::Gl,
            error: false,
            frames: 1,
            azimuth_step: 0.0,
            threads: None,
            rasterizer: None,
            sample_distance: None,
            opacity_correction: true,
            termination: 0.99,
            reentry: true,
            depth: DepthFormat::Depth24,
            values: ValueFormat::R32F,
            replay_rounds: 0,
            cost_model: false,
            image_sample_distance: 1,
        }
    }
}

/// What a job gave: the (first) frame's image and statistics, and what the
/// summary and the front end need besides.
pub struct RenderOutcome {
    pub scene: Scene,
    pub image: Image,
    pub stats: FrameStats,
    /// `error`: the exact reference's image (the truth of the error).
    pub truth: Option<Image>,
    /// Each frame's CPU seconds per thread kind (GL renderer; empty for
    /// the CPU reference).
    pub profiles: Vec<(ThreadCpu, LoopPhases)>,
    /// `RenderJob::cost_model`: the unit costs measured alone, and each
    /// frame's model (empty without).
    pub unit_costs: Option<crate::peel::unit_costs::UnitCosts>,
    pub cost_models: Vec<crate::cost_model::FrameModel>,
    /// §3.1's outer cells (the entry passes' render list), for the second
    /// reading of Table 1's rendered cells.
    pub outer_cells: usize,
    /// The GL driver that drew (None for the CPU reference), for the
    /// record of the run (`record`).
    pub gl: Option<crate::gl::GlInfo>,
}

/// Loads the scene, renders the job's frames and measures what it asks.
pub fn run(job: &RenderJob) -> Result<RenderOutcome> {
    apply_process_settings(job)?;
    let read_started = Instant::now();
    let scene = load_scene(&job.input, &job.view)?;
    render_scene(job, scene, read_started.elapsed().as_secs_f64())
}

/// [`run`] on a scene the front end has already loaded or built (a grid
/// from memory, a camera and transfer function given as values): the job's
/// `input` and `view` are not read, and `read_s` is reported as the time
/// the scene took to read.
pub fn run_scene(job: &RenderJob, scene: Scene, read_s: f64) -> Result<RenderOutcome> {
    apply_process_settings(job)?;
    render_scene(job, scene, read_s)
}

/// The frame count checked, and what the process must set before its
/// first GL context: the thread pools and the rasteriser.
fn apply_process_settings(job: &RenderJob) -> Result<()> {
    if job.frames == 0 {
        return Err(Error::setting("frames", "a frame count ≥ 1", "0"));
    }
    preview::check_image_sample_distance(job.image_sample_distance)?;
    // Before any GL context: Mesa reads LP_NUM_THREADS and GALLIUM_DRIVER
    // once, at the display.
    match job.threads {
        Some(0) => return Err(Error::setting("threads", "a thread count ≥ 1", "0")),
        Some(n) => PoolSizes::for_threads(n).apply()?,
        None => {}
    }
    if let Some(r) = job.rasterizer {
        r.select()?;
    }
    Ok(())
}

fn render_scene(job: &RenderJob, scene: Scene, read_s: f64) -> Result<RenderOutcome> {
    let config = frame_config(job, &scene);
    refuse_eye_inside_multi_block(&scene.grid, &config)?;
    let preprocess_started = Instant::now();
    let mesh = PeelingMesh::with_seam_mode(&scene.grid, job.seams);
    let joins = JoinReport::new(&scene.grid, &mesh, overlap::detect(&scene.grid, &mesh));
    let mut preprocess_s = preprocess_started.elapsed().as_secs_f64();
    let outer_cells = mesh.lattice.outer_cell_count();
    // The re-entry rule of the GL run, for the reference that stands for it.
    let reentry = reentry_rule(&config, job.repairs);
    let mut gl_info = None;
    let (mut unit_costs, mut cost_models) = (None, Vec::new());
    let (image, mut stats, truth, profiles) = match job.renderer {
        RendererChoice::Reference(mode) => {
            let (image, stats) = truth::reference_frame(&scene, &mesh, &config, mode, reentry)?;
            (image, stats, None, Vec::new())
        }
        RendererChoice::Gl => {
            // The truth first: the GL renderer takes the mesh.
            let truth = match job.error {
                true => Some(truth::exact_truth(&scene, &mesh, &config, reentry)?),
                false => None,
            };
            let started = Instant::now();
            let mut renderer = PeelingRenderer::new(&scene.grid, mesh)?;
            gl_info = Some(renderer.gl_info().clone());
            let gl = renderer.gl_setup();
            // The renderer's own pre-processing (static geometry, hull,
            // convexity): its construction less the GL set-up.
            preprocess_s +=
                (started.elapsed().as_secs_f64() - gl.context_s - gl.compile_s - gl.upload_s)
                    .max(0.0);
            renderer.set_pipeline(job.pipeline);
            renderer.set_repairs(job.repairs);
            let k = job.image_sample_distance;
            let (image, mut stats) = preview::render(&mut renderer, &config, &scene.transfer, k)?;
            // The warm-up ran in the first frame's prepare.
            stats.setup.warmup_s = renderer.gl_setup().warmup_s;
            let mut profiles = vec![(stats.thread_cpu, stats.loop_phases)];
            let mut counts = vec![stats.peel];
            if job.frames > 1 {
                let mut later = Vec::with_capacity(job.frames - 1);
                let mut turned = config.clone();
                for _ in 1..job.frames {
                    turned.camera = turned.camera.azimuth(job.azimuth_step);
                    let frame = preview::render(&mut renderer, &turned, &scene.transfer, k)?.1;
                    later.push(frame.total_s);
                    profiles.push((frame.thread_cpu, frame.loop_phases));
                    counts.push(frame.peel);
                }
                stats.frames = Some(FrameSeries::new(stats.total_s, later));
            }
            if job.cost_model {
                let units = renderer.measure_unit_costs(&config, &scene.transfer)?;
                cost_models = counts
                    .iter()
                    .zip(&profiles)
                    .map(|(peel, (cpu, _))| crate::cost_model::model(peel, cpu, &units))
                    .collect();
                unit_costs = Some(units);
            }
            if job.replay_rounds > 0 {
                stats.replay = Some(replay::measure(
                    &mut renderer,
                    &config,
                    &scene.transfer,
                    job.replay_rounds,
                    stats.frames.as_ref().map_or(stats.total_s, |f| f.median_s),
                )?);
            }
            if let Some(truth) = &truth {
                let e = metrics::compare(&image, &truth.image)?;
                stats.error_rmse = Some(e.rgba.rmse);
                stats.error_max = Some(e.rgba.max_abs);
                stats.reference_s = Some(truth.stats.total_s);
            }
            (image, stats, truth.map(|t| t.image), profiles)
        }
    };
    stats.setup.read_s = read_s;
    stats.setup.preprocess_s = preprocess_s;
    stats.joins = (!joins.is_empty()).then_some(joins);
    Ok(RenderOutcome {
        scene,
        image,
        stats,
        truth,
        profiles,
        unit_costs,
        cost_models,
        outer_cells,
        gl: gl_info,
    })
}

/// The frame the job describes on its scene.
fn frame_config(job: &RenderJob, scene: &Scene) -> FrameConfig {
    let mut config = FrameConfig::new(scene.width, scene.height, scene.camera);
    config.integration.method = job.method;
    config.integration.sample_distance = job.sample_distance.unwrap_or(scene.sample_distance);
    config.integration.opacity_correction = job.opacity_correction;
    config.integration.termination_opacity = job.termination;
    config.reentry = job.reentry;
    config.depth_format = job.depth;
    config.value_format = job.values;
    config
}

/// A multi-block grid is one lattice with void cells between its blocks
/// (`grid::multiblock`). With the eye inside the grid's bounds the peeling
/// loop's entry pass draws every lattice cell (§3.2, footnote 2), void ones
/// too, so rays could start in the space between blocks: refused, not
/// rendered wrong.
pub fn refuse_eye_inside_multi_block(grid: &CurvilinearGrid, config: &FrameConfig) -> Result<()> {
    let bounds = grid.bounds();
    if !grid.has_void_cells() || !reference::frame_camera(grid, config).eye_inside(&bounds) {
        return Ok(());
    }
    Err(Error::setting(
        "camera/azimuth/elevation/zoom",
        format!(
            "an eye outside the bounding box {:?}..{:?} of the multi-block or blanked grid {} \
             (inside it, the entry pass would also draw the void cells between its blocks or \
             in its holes)",
            bounds.min.to_array(),
            bounds.max.to_array(),
            grid.name()
        ),
        format!("the eye at {:?}", config.camera.position),
    ))
}
