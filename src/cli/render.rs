//! `curvipeel render`: one frame with the paper's parallel peeling. Without
//! arguments it renders Table 1's row (a), Blunt Fin (downloaded into the
//! user cache on first use; the Delta Wing stand-in, with a notice, when it
//! cannot be had) to curvipeel.png and prints the frame's statistics beside the
//! published ones (any Table 1 row rendered as the row is set up gets them).
//!
//! `--literal` runs Figure 6's rules and nothing else (no repair, see
//! `peel::repairs`); `--repairs` picks the repairs one by one. The loop then
//! may stop with rays that never finished (the paper's waits deadlock on
//! real grids): the printout and the statistics say at which iteration, why,
//! and how many rays; the exit status stays 0 (the frame was rendered as
//! asked; the image holds what every ray integrated).
//!
//! `--reference` / `--reference-exact` render the same frame with the CPU
//! reference instead (`curvipeel::reference`, sampled as the GL path samples
//! or without sampling error); `--error` renders with both, the GL path and
//! the exact reference, and prints the error between them beside each run
//! time (`--diff` writes the difference image). The reference follows the
//! re-entry rule of the GL run it stands for: §3.2's first and farthest
//! entries (the GL's GL_LESS / GL_GREATER pair), every entry with the
//! every-reentry repair, the first only with --no-reentry.
//!
//! `--stats` writes the frame's statistics with what repeats the run
//! (`render::record`); `--repeat STATS.json` renders that run again and
//! compares (`cli::repeat`).
use super::common::{repair_set, InputArgs, ViewArgs};
use super::pipeline::PipelineArgs;
use clap::ArgMatches;
use curvipeel::frame::{DepthFormat, ValueFormat};
use curvipeel::metrics::{self, DEFAULT_DIFF_GAIN};
use curvipeel::published::View;
use curvipeel::reference::ReferenceMode;
use curvipeel::render::record::{self, RunRecord};
use curvipeel::render::{self, summary, RenderJob, RendererChoice};
use curvipeel::scene::input::{self as scene_input, parse_size, table1_view};
use curvipeel::{Error, Result};
use std::path::{Path, PathBuf};

#[derive(clap::Args)]
pub struct RenderArgs {
    #[command(flatten)]
    input: InputArgs,
    #[command(flatten)]
    view: ViewArgs,
    #[command(flatten)]
    pipeline: PipelineArgs,
    #[command(flatten)]
    seams: super::common::SeamArgs,
    #[command(flatten)]
    gl: super::common::GlArgs,
    /// The paper's rules and nothing else (Figure 6, §3.3): no repair runs, the same as --repairs none. On real grids the waits then deadlock (rasteriser ties at shared edges): the loop stops at the first iteration in which no ray advances and reports how many rays never finished (exit status 0). Says nothing about drawing: add --pipeline paper for the paper's passes too.
    #[arg(long, conflicts_with = "repairs")]
    literal: bool,
    /// Which repairs run on top of the paper's rules: none (= --literal), default (all but every-reentry), all, or a comma-separated list of edge-ties, wait-cycles, cpu-step, watchdog, no-progress, every-reentry (README "Where this departs from the paper").
    #[arg(long, value_name = "LIST")]
    repairs: Option<String>,
    /// Render this many frames in one process, each turned by --azimuth-step from the last; the statistics report the first frame and the median of the others (the image is the first frame's).
    #[arg(long, value_name = "N", default_value_t = 1)]
    frames: usize,
    /// Threads for both pools of a frame: llvmpipe's raster threads (LP_NUM_THREADS) and the threads that step the rays (default: LP_NUM_THREADS and RAYON_NUM_THREADS where set, else a ray thread per core and one raster thread more). The image does not depend on it.
    #[arg(long, value_name = "N")]
    threads: Option<usize>,
    /// Print where each frame's CPU time went, per thread: the drawing thread's GL calls (vertex processing, setup, binning), llvmpipe's raster threads, the ray stepping, and the cores used (also in --stats as cores_used and thread_cpu).
    #[arg(long)]
    profile: bool,
    /// Measure the frame's GL part and CPU part each alone, R rounds: the first view recorded one pass per iteration, its GL calls made again with no ray work (GL alone), and its ray work answered from the recorded readbacks with no GL (CPU alone); printed beside the frame, and in --stats as replay.
    #[arg(long, value_name = "R", num_args = 0..=1, default_missing_value = "1")]
    replay: Option<usize>,
    /// Azimuth step between the frames of --frames (degrees, vtkCamera::Azimuth).
    #[arg(
        long,
        value_name = "D",
        default_value_t = 0.0,
        allow_negative_numbers = true
    )]
    azimuth_step: f64,
    /// Global sample distance Δs in world units (default: the dataset's preset).
    #[arg(long, value_name = "D", allow_negative_numbers = true)]
    sample_distance: Option<f64>,
    /// Use the transfer function's opacity as is per sample (the paper's literal §3.4).
    #[arg(long)]
    no_opacity_correction: bool,
    /// Early ray termination at this accumulated opacity.
    #[arg(
        long,
        value_name = "A",
        default_value_t = 0.99,
        allow_negative_numbers = true
    )]
    termination: f64,
    /// A fast preview, as VTK's ImageSampleDistance: render at 1/N of the pixels per side (same camera) and upsample bilinearly to --size. 1: the full frame. Its error is in error-vs-time's preview points.
    #[arg(long, value_name = "N", default_value_t = 1)]
    image_sample_distance: usize,
    /// Ignore re-entries (Figure 3(a)).
    #[arg(long)]
    no_reentry: bool,
    /// Depth buffer: 24 (DEPTH_COMPONENT24, the paper's card) or 32f.
    #[arg(long, value_enum, value_name = "24|32f", default_value = "24")]
    depth: Depth,
    /// Data-value target: r32f, or u8 (normalised, as a 2004 card's framebuffer).
    #[arg(long, value_enum, value_name = "r32f|u8", default_value = "r32f")]
    values: Values,
    /// Output image.
    #[arg(long, value_name = "F.png", default_value = "curvipeel.png")]
    out: PathBuf,
    /// Also write the statistics as JSON, with what repeats the run: the inputs and their sha256, camera, transfer function, every option, the GL driver, the crate's version and commit, the image's sha256 (see --repeat).
    #[arg(long, value_name = "F.json")]
    stats: Option<PathBuf>,
    /// Render the run a --stats JSON records again (its options, inputs checked against their sha256) and say whether the image bits and every count are the same; exit status 1 if not. Only --out and --stats go with it (the image and statistics of the repeat are written only where asked).
    #[arg(long, value_name = "STATS.json")]
    repeat: Option<PathBuf>,
    /// Render with the CPU reference instead of GL (sampled exactly as the GL
    /// path samples; every re-entry integrated unless --no-reentry).
    #[arg(long, conflicts_with_all = ["reference_exact", "error"])]
    reference: bool,
    /// Render with the CPU reference in its exact mode (no sampling error).
    #[arg(long, conflicts_with = "error")]
    reference_exact: bool,
    /// Render with GL and with the exact CPU reference; print the error
    /// (RMSE, max over RGBA) beside each run time. The reference joins the
    /// periodic seam whatever --seams says (the data's grid is periodic):
    /// with --seams off the error is what leaving it open costs.
    #[arg(long)]
    error: bool,
    /// With --error: write the difference image (grey, max |GL − reference|
    /// over RGBA × 16) here.
    #[arg(long, value_name = "F.png", requires = "error")]
    diff: Option<PathBuf>,
}

impl RenderArgs {
    /// `--out` where the command line gives it (a repeat writes no image
    /// unless asked).
    pub(super) fn out_given(&self, matches: Option<&ArgMatches>) -> Option<&Path> {
        matches
            .is_some_and(|m| m.value_source("out") == Some(clap::parser::ValueSource::CommandLine))
            .then_some(self.out.as_path())
    }

    /// `--stats`.
    pub(super) fn stats_path(&self) -> Option<&Path> {
        self.stats.as_deref()
    }
}

/// `--replay [R]`: the GL renderer only, R ≥ 1.
fn replay_rounds(replay: Option<usize>, renderer: RendererChoice) -> Result<usize> {
    match replay {
        None => Ok(0),
        Some(0) => Err(Error::argument("--replay", "a round count ≥ 1", "0")),
        Some(_) if renderer != RendererChoice::Gl => Err(Error::argument(
            "--replay",
            "the GL renderer (the replays measure its GL and CPU parts)",
            "--reference or --reference-exact",
        )),
        Some(rounds) => Ok(rounds),
    }
}

/// `--depth`: the depth buffer's format.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
enum Depth {
    #[value(name = "24")]
    D24,
    #[value(name = "32f", alias = "32F")]
    D32F,
}

/// `--values`: the data-value target's format.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
enum Values {
    #[value(name = "r32f", alias = "R32F")]
    R32F,
    #[value(name = "u8", alias = "unorm8")]
    U8,
}

impl Depth {
    fn format(self) -> DepthFormat {
        match self {
            Depth::D24 => DepthFormat::Depth24,
            Depth::D32F => DepthFormat::Depth32F,
        }
    }
}

impl Values {
    fn format(self) -> ValueFormat {
        match self {
            Values::R32F => ValueFormat::R32F,
            Values::U8 => ValueFormat::Unorm8,
        }
    }
}

/// A Table 1 row rendered as the row is set up (or the flags that changed
/// its setup), for the published values beside the frame.
pub(super) type Table1Row = Option<(View, Vec<&'static str>)>;

pub fn run(args: RenderArgs, matches: Option<&ArgMatches>) -> Result<()> {
    if let Some(stats) = &args.repeat {
        return super::repeat::run(stats, &args, matches);
    }
    let (job, row) = job_of(&args)?;
    let outcome = render::run(&job)?;
    report(
        &args,
        &job,
        &outcome,
        row,
        Some(&args.out),
        args.stats.as_deref(),
        super::repeat::options_of(matches),
    )?;
    Ok(())
}

/// The job the flags describe (printing the stand-in notice when Blunt
/// Fin cannot be had), and the Table 1 row it renders, if any.
pub(super) fn job_of(args: &RenderArgs) -> Result<(RenderJob, Table1Row)> {
    let mut input = args.input.to_input();
    if let Some(notice) = scene_input::stand_in_when_data_unreachable(&mut input)? {
        println!("{notice}");
    }
    let depth = args.depth.format();
    let values = args.values.format();
    let (pipeline, method) = args.pipeline.resolve()?;
    let repairs = repair_set(args.literal, args.repairs.as_deref())?;
    let row = table1_view(&input).map(|v| (v, flags_off_table1(args)));
    let renderer = if args.reference_exact {
        RendererChoice::Reference(ReferenceMode::Exact)
    } else if args.reference {
        RendererChoice::Reference(ReferenceMode::Sampled)
    } else {
        RendererChoice::Gl
    };
    let job = RenderJob {
        seams: args.seams.mode()?,
        pipeline,
        method,
        repairs,
        renderer,
        error: args.error,
        frames: args.frames,
        azimuth_step: args.azimuth_step,
        threads: args.threads,
        rasterizer: args.gl.rasterizer,
        sample_distance: args.sample_distance,
        opacity_correction: !args.no_opacity_correction,
        termination: args.termination,
        reentry: !args.no_reentry,
        depth,
        values,
        replay_rounds: replay_rounds(args.replay, renderer)?,
        cost_model: args.profile,
        image_sample_distance: args.image_sample_distance,
        ..RenderJob::new(input, args.view.to_input())
    };
    Ok((job, row))
}

/// Prints what the frame gave, writes the image to `out` and the
/// statistics with the run's record (`render::record`) to `stats` where
/// asked, and returns that statistics JSON.
pub(super) fn report(
    args: &RenderArgs,
    job: &RenderJob,
    outcome: &render::RenderOutcome,
    row: Table1Row,
    out: Option<&Path>,
    stats_path: Option<&Path>,
    (options, given): super::repeat::Options,
) -> Result<serde_json::Value> {
    let stats = &outcome.stats;
    if args.profile && !outcome.profiles.is_empty() {
        print!("{}", summary::profile(&outcome.profiles));
    }
    if let Some(units) = &outcome.unit_costs {
        print!("{}", summary::cost_models(units, &outcome.cost_models));
    }
    if let Some(replay) = &stats.replay {
        print!("{}", summary::replay(replay));
    }
    if let (Some(path), Some(truth)) = (&args.diff, &outcome.truth) {
        metrics::save_difference_png(&outcome.image, truth, DEFAULT_DIFF_GAIN, path)?;
    }
    if let Some(out) = out {
        outcome.image.save_png(out)?;
    }
    print!("{}", summary::statistics(outcome.scene.grid.name(), stats));
    if let Some(gl) = &outcome.gl {
        println!("gl               {}, {}", gl.renderer, gl.version);
    }
    if let Some(joins) = &stats.joins {
        print!("{}", joins.describe());
        for warning in joins.warnings() {
            eprintln!("{warning}");
        }
    }
    print!("{}", summary::scalar(&outcome.scene.grid));
    if let Some((view, changed)) = row {
        print!(
            "{}",
            summary::beside_table1(view, &changed, stats, outcome.outer_cells)?
        );
    }
    if let Some(out) = out {
        println!("image            {}", out.display());
    }
    if let Some(path) = &args.diff {
        println!("difference image {}", path.display());
    }
    let record = RunRecord::new(
        record::input_files(&job.input, &job.view)?,
        outcome.scene.camera,
        &outcome.scene.transfer,
        &outcome.image,
        out,
        options,
        given,
        outcome.gl.clone(),
    )?;
    let json = record.stats_json(stats);
    if let Some(path) = stats_path {
        let text = serde_json::to_string_pretty(&json).expect("the statistics serialise");
        std::fs::write(path, text + "\n").map_err(|e| Error::io(path, e))?;
        println!("statistics       {}", path.display());
    }
    Ok(json)
}

/// The flags that make this frame differ from its Table 1 row's setup
/// (`harness::views::ViewSetup::config`: the preset view at 256×256, D24
/// depth, R32F values, re-entry on, termination 0.99, opacity correction).
fn flags_off_table1(args: &RenderArgs) -> Vec<&'static str> {
    let v = &args.view;
    let mut off = Vec::new();
    let size_256 = parse_size(&v.size).is_ok_and(|s| s == (256, 256));
    for (flag, changed) in [
        ("--camera", v.camera.is_some()),
        ("--azimuth", v.azimuth != 0.0),
        ("--elevation", v.elevation != 0.0),
        ("--zoom", v.zoom != 1.0),
        ("--tf", v.tf.is_some()),
        ("--size", !size_256),
        ("--sample-distance", args.sample_distance.is_some()),
        ("--no-opacity-correction", args.no_opacity_correction),
        ("--termination", args.termination != 0.99),
        ("--no-reentry", args.no_reentry),
        ("--image-sample-distance", args.image_sample_distance != 1),
        ("--depth", args.depth != Depth::D24),
        ("--values", args.values != Values::R32F),
        ("--function", args.input.0.options.contains_key("function")),
        ("--literal", args.literal),
        ("--repairs", args.repairs.is_some()),
    ] {
        if changed {
            off.push(flag);
        }
    }
    off
}
