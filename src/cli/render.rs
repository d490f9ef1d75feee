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
use super::common::{
    load_scene, repair_set, stand_in_when_data_unreachable, table1_view, InputArgs, ViewArgs,
};
use super::pipeline::PipelineArgs;
use curvipeel::frame::{DepthFormat, FrameConfig, FrameStats, Image, ValueFormat};
use curvipeel::grid::CurvilinearGrid;
use curvipeel::metrics::{self, DEFAULT_DIFF_GAIN};
use curvipeel::peel::{PeelingRenderer, RepairSet};
use curvipeel::preprocess::seams::SeamMode;
use curvipeel::preprocess::PeelingMesh;
use curvipeel::published::{self, View};
use curvipeel::reference::{self, OracleOptions, Reentry, ReferenceMode, ReferenceOptions};
use curvipeel::scene::TransferFunction;
use curvipeel::thread_cpu::ThreadCpu;
use curvipeel::thread_pools::PoolSizes;
use curvipeel::{Error, Result};
use std::path::PathBuf;
use std::time::Instant;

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
    /// The paper's rules and nothing else (Figure 6, §3.3): no repair runs, the same as --repairs none. On real grids the waits then deadlock (rasteriser ties at shared edges): the loop stops at the first iteration in which no ray advances and reports how many rays never finished (exit status 0). Says nothing about drawing: add --pipeline paper for the paper's passes too.
    #[arg(long, conflicts_with = "repairs")]
    literal: bool,
    /// Which repairs run on top of the paper's rules: none (= --literal), default (all but every-reentry), all, or a comma-separated list of edge-ties, wait-cycles, cpu-step, watchdog, no-progress, every-reentry (README "Where this departs from the paper").
    #[arg(long, value_name = "LIST")]
    repairs: Option<String>,
    /// Render this many frames in one process, each turned by --azimuth-step from the last; the statistics report the first frame and the median of the others (the image is the first frame's).
    #[arg(long, value_name = "N", default_value_t = 1)]
    frames: usize,
    /// Threads for both pools of a frame: llvmpipe's raster threads (LP_NUM_THREADS) and the threads that step the rays (default: LP_NUM_THREADS and RAYON_NUM_THREADS where set, else sized for the machine's cores). The image does not depend on it.
    #[arg(long, value_name = "N")]
    threads: Option<usize>,
    /// Print where each frame's CPU time went, per thread: the drawing thread's GL calls (vertex processing, setup, binning), llvmpipe's raster threads, the ray stepping, and the cores used (also in --stats as cores_used and thread_cpu).
    #[arg(long)]
    profile: bool,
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
    /// Ignore re-entries (Figure 3(a)).
    #[arg(long)]
    no_reentry: bool,
    /// Depth buffer: 24 (DEPTH_COMPONENT24, the paper's card) or 32f.
    #[arg(long, value_name = "24|32f", default_value = "24")]
    depth: String,
    /// Data-value target: r32f, or u8 (normalised, as a 2004 card's framebuffer).
    #[arg(long, value_name = "r32f|u8", default_value = "r32f")]
    values: String,
    /// Output image.
    #[arg(long, value_name = "F.png", default_value = "curvipeel.png")]
    out: PathBuf,
    /// Also write the statistics as JSON.
    #[arg(long, value_name = "F.json")]
    stats: Option<PathBuf>,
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

fn depth_format(s: &str) -> Result<DepthFormat> {
    match s {
        "24" => Ok(DepthFormat::Depth24),
        "32f" | "32F" => Ok(DepthFormat::Depth32F),
        other => Err(Error::argument("--depth", "24 or 32f", other)),
    }
}

fn value_format(s: &str) -> Result<ValueFormat> {
    match s {
        "r32f" | "R32F" => Ok(ValueFormat::R32F),
        "u8" | "unorm8" => Ok(ValueFormat::Unorm8),
        other => Err(Error::argument("--values", "r32f or u8", other)),
    }
}

pub fn run(mut args: RenderArgs) -> Result<()> {
    if let Some(notice) = stand_in_when_data_unreachable(&mut args.input)? {
        println!("{notice}");
    }
    let depth = depth_format(&args.depth)?;
    let values = value_format(&args.values)?;
    let (pipeline, method) = args.pipeline.resolve()?;
    let repairs = repair_set(args.literal, args.repairs.as_deref())?;
    if args.frames == 0 {
        return Err(Error::argument("--frames", "a frame count ≥ 1", "0"));
    }
    // Before any GL context: Mesa reads LP_NUM_THREADS once, at the display.
    match args.threads {
        Some(0) => return Err(Error::argument("--threads", "a thread count ≥ 1", "0")),
        Some(n) => PoolSizes::for_threads(n).apply()?,
        None => {}
    }
    let read_started = Instant::now();
    let scene = load_scene(&args.input, &args.view)?;
    let read_s = read_started.elapsed().as_secs_f64();
    let row = table1_view(&args.input).map(|v| (v, flags_off_table1(&args)));
    let mut config = FrameConfig::new(scene.width, scene.height, scene.camera);
    config.integration.method = method;
    config.integration.sample_distance = args.sample_distance.unwrap_or(scene.sample_distance);
    config.integration.opacity_correction = !args.no_opacity_correction;
    config.integration.termination_opacity = args.termination;
    config.reentry = !args.no_reentry;
    config.depth_format = depth;
    config.value_format = values;

    refuse_eye_inside_multi_block(&scene.grid, &config)?;
    let preprocess_started = Instant::now();
    let mesh = PeelingMesh::with_seam_mode(&scene.grid, args.seams.mode()?);
    let mut preprocess_s = preprocess_started.elapsed().as_secs_f64();
    // §3.1's outer cells (the entry passes' render list), for the second
    // reading of Table 1's rendered cells; only a Table 1 row is compared.
    let outer_cells = row.as_ref().map(|_| mesh.lattice.outer_cell_count());
    let reference_mode = if args.reference_exact {
        Some(ReferenceMode::Exact)
    } else if args.reference {
        Some(ReferenceMode::Sampled)
    } else {
        None
    };
    // The re-entry rule of the GL run, for the reference that stands for it.
    let reentry = reentry_rule(&config, repairs);
    let (image, stats) = match reference_mode {
        Some(mode) => {
            render_reference(&scene.grid, &mesh, &scene.transfer, &config, mode, reentry)?
        }
        None => {
            let truth = if args.error {
                // The truth first: the GL renderer takes the mesh.
                let options = ReferenceOptions {
                    keep_paths: false,
                    ..ReferenceOptions::new(ReferenceMode::Exact).with_reentry(reentry)
                };
                // The truth joins the seam whatever --seams says: the data's
                // grid is periodic, so --seams off is measured against it.
                let joined;
                let truth_mesh = if mesh.seam_mode() == SeamMode::On {
                    &mesh
                } else {
                    joined = PeelingMesh::with_seams(&scene.grid);
                    &joined
                };
                Some(reference::render_with(
                    &scene.grid,
                    truth_mesh,
                    &scene.transfer,
                    &config,
                    &options,
                )?)
            } else {
                None
            };
            let started = Instant::now();
            let mut renderer = PeelingRenderer::new(&scene.grid, mesh)?;
            let gl = renderer.gl_setup();
            // The renderer's own pre-processing (static geometry, hull,
            // convexity): its construction less the GL set-up.
            preprocess_s +=
                (started.elapsed().as_secs_f64() - gl.context_s - gl.compile_s - gl.upload_s)
                    .max(0.0);
            renderer.set_pipeline(pipeline);
            renderer.set_repairs(repairs);
            let (image, mut stats) = renderer.render(&config, &scene.transfer)?;
            // The warm-up ran in the first frame's prepare.
            stats.setup.warmup_s = renderer.gl_setup().warmup_s;
            let mut profiles = vec![stats.thread_cpu];
            if args.frames > 1 {
                let mut later = Vec::with_capacity(args.frames - 1);
                let mut camera = config.camera;
                for _ in 1..args.frames {
                    camera = camera.azimuth(args.azimuth_step);
                    let mut turned = config.clone();
                    turned.camera = camera;
                    let frame = renderer.render(&turned, &scene.transfer)?.1;
                    later.push(frame.total_s);
                    profiles.push(frame.thread_cpu);
                }
                stats.frames = Some(curvipeel::frame::FrameSeries::new(stats.total_s, later));
            }
            if args.profile {
                print_profile(&profiles);
            }
            if let Some(truth) = truth {
                let e = metrics::compare(&image, &truth.image)?;
                stats.error_rmse = Some(e.rgba.rmse);
                stats.error_max = Some(e.rgba.max_abs);
                stats.reference_s = Some(truth.stats.total_s);
                if let Some(path) = &args.diff {
                    metrics::save_difference_png(&image, &truth.image, DEFAULT_DIFF_GAIN, path)?;
                }
            }
            (image, stats)
        }
    };
    let mut stats = stats;
    stats.setup.read_s = read_s;
    stats.setup.preprocess_s = preprocess_s;
    image.save_png(&args.out)?;
    print_stats(scene.grid.name(), &stats);
    print_scalar(&scene.grid);
    if let (Some((view, changed)), Some(outer_cells)) = (row, outer_cells) {
        print_published(view, &changed, &stats, outer_cells)?;
    }
    println!("image            {}", args.out.display());
    if let Some(path) = &args.diff {
        println!("difference image {}", path.display());
    }
    if let Some(path) = &args.stats {
        let json = serde_json::to_string_pretty(&stats).expect("FrameStats serialises");
        std::fs::write(path, json + "\n").map_err(|e| Error::io(path, e))?;
        println!("statistics       {}", path.display());
    }
    Ok(())
}

/// A multi-block grid is one lattice with void cells between its blocks
/// (`grid::multiblock`). With the eye inside the grid's bounds the peeling
/// loop's entry pass draws every lattice cell (§3.2, footnote 2), void ones
/// too, so rays could start in the space between blocks: refused, not
/// rendered wrong.
fn refuse_eye_inside_multi_block(grid: &CurvilinearGrid, config: &FrameConfig) -> Result<()> {
    let bounds = grid.bounds();
    if grid.blocks().is_empty() || !reference::frame_camera(grid, config).eye_inside(&bounds) {
        return Ok(());
    }
    Err(Error::argument(
        "--camera/--azimuth/--elevation/--zoom",
        format!(
            "an eye outside the bounding box {:?}..{:?} of the multi-block grid {} (inside it, \
             the entry pass would also draw the void cells between its blocks)",
            bounds.min.to_array(),
            bounds.max.to_array(),
            grid.name()
        ),
        format!("the eye at {:?}", config.camera.position),
    ))
}

/// The flags that make this frame differ from its Table 1 row's setup
/// (`harness::views::ViewSetup::config`: the preset view at 256×256, D24
/// depth, R32F values, re-entry on, termination 0.99, opacity correction).
fn flags_off_table1(args: &RenderArgs) -> Vec<&'static str> {
    let v = &args.view;
    let mut off = Vec::new();
    let size_256 = super::common::parse_size(&v.size).is_ok_and(|s| s == (256, 256));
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
        ("--depth", args.depth != "24"),
        ("--values", !matches!(args.values.as_str(), "r32f" | "R32F")),
        ("--function", args.input.function.is_some()),
        ("--literal", args.literal),
        ("--repairs", args.repairs.is_some()),
    ] {
        if changed {
            off.push(flag);
        }
    }
    off
}

/// The published Table 1 row beside this frame's numbers; when flags
/// changed the row's setup, only a line that says which. Rendered cells are
/// given in both readings `fit-view` scores (reference/views/README.md): the
/// loop's cells (rows 10–19), and those plus the two entry passes' render
/// lists of `outer_cells` (rows 3 and 9).
fn print_published(view: View, changed: &[&str], s: &FrameStats, outer_cells: usize) -> Result<()> {
    let table = published::table1()?;
    let p = table.row(view)?;
    let label = format!("Table 1 ({}) {}", view.letter(), view.dataset_name());
    if !changed.is_empty() {
        println!(
            "published        {label}: not compared, {} changed the row's setup",
            changed.join(", ")
        );
        return Ok(());
    }
    // Whose the numbers are: the GL run's, or the oracle's prediction on
    // the reference's paths.
    let whose = if s.renderer == curvipeel::frame::Renderer::CpuReference {
        "oracle"
    } else {
        "this run"
    };
    println!("\n{label:<28} {:>12} {:>12}", whose, "paper");
    let row = |what: &str, ours: String, theirs: String| {
        println!("{what:<28} {ours:>12} {theirs:>12}");
    };
    row(
        "iterations",
        s.peel.iterations.to_string(),
        p.iterations.to_string(),
    );
    row(
        "rendered cells",
        s.peel.rendered_cells.to_string(),
        p.rendered_cells.to_string(),
    );
    row(
        "  + entry passes' cells",
        (s.peel.rendered_cells + 2 * outer_cells).to_string(),
        p.rendered_cells.to_string(),
    );
    row(
        "time s",
        format!("{:.3}", s.total_s),
        format!("{:.2}", p.time_s),
    );
    row(
        "GL (paper: GPU) %",
        format!("{:.1}", s.gl_percent),
        format!("{:.1}", p.gpu_percent),
    );
    row(
        "sample distance",
        format!("{}", s.sample_distance),
        format!("{}", p.sample_distance),
    );
    row(
        "memory MB",
        format!("{:.2}", s.memory_mb),
        format!("{:.2}", p.memory_mb),
    );
    println!(
        "(the paper's times are a GeForce4 4200 Go's of 2004; this run's are renderer {} \
         on this machine; rendered cells: the loop's, rows 10–19, and with the two entry \
         passes' {outer_cells} outer cells each, rows 3 and 9: the paper does not say which it \
         counts, see reference/views/README.md)",
        s.renderer
    );
    Ok(())
}

/// The re-entry rule of a GL run: none with --no-reentry, every entry with
/// the every-reentry repair, else §3.2's single GL_GREATER re-entry.
fn reentry_rule(config: &FrameConfig, repairs: RepairSet) -> Reentry {
    if !config.reentry {
        Reentry::FirstOnly
    } else if repairs.every_reentry {
        Reentry::All
    } else {
        Reentry::GlSingle
    }
}

/// In words, for the statistics.
fn describe_reentry(rule: Reentry) -> &'static str {
    match rule {
        Reentry::FirstOnly => "the first entry only (--no-reentry)",
        Reentry::GlSingle => "the first and the farthest entry, as the GL's §3.2 passes",
        Reentry::All => "every entry, as the GL's every-reentry repair",
    }
}

/// One frame with the CPU reference, integrating the entries `reentry`
/// selects (the GL run's rule); the schedule columns (iterations, rendered
/// and distinct cells) are the oracle's prediction of the GL loop on the
/// reference's paths as rendered (`reference::oracle`).
fn render_reference(
    grid: &CurvilinearGrid,
    mesh: &PeelingMesh,
    tf: &TransferFunction,
    config: &FrameConfig,
    mode: ReferenceMode,
    reentry: Reentry,
) -> Result<(Image, FrameStats)> {
    let options = ReferenceOptions::new(mode).with_reentry(reentry);
    let frame = reference::render_with(grid, mesh, tf, config, &options)?;
    let schedule = reference::simulate(&frame.paths, &OracleOptions::as_rendered());
    let mut stats = frame.stats;
    stats.peel.iterations = schedule.iterations;
    stats.peel.rendered_cells = schedule.rendered_cells;
    stats.peel.distinct_cells = schedule.distinct_cells;
    stats.renderer = curvipeel::frame::Renderer::CpuReference;
    stats.pipeline = format!("CPU reference, re-entries: {}", describe_reentry(reentry));
    stats.repairs = "none: exact paths (the repairs are the GL loop's)".into();
    if mode == ReferenceMode::Exact {
        stats.skipped.push(
            "sampling: exact integral per segment (--reference-exact), sample distance unused"
                .into(),
        );
    }
    Ok((frame.image, stats))
}

/// `--profile`: each frame's CPU seconds per thread kind, and their sum.
fn print_profile(frames: &[ThreadCpu]) {
    for (i, p) in frames.iter().enumerate() {
        println!("profile frame {i:<3} {}", p.describe());
    }
    if frames.len() > 1 {
        let sum = frames[1..].iter().fold(frames[0], |a, b| a.add(b));
        println!("profile all {:<4} {}", frames.len(), sum.describe());
    }
}

/// The scalar the frame shows; for a grid without a solution, the line
/// that says so and which geometric scalar stands in.
fn print_scalar(grid: &curvipeel::grid::CurvilinearGrid) {
    let (lo, hi) = grid.scalar_range();
    println!(
        "scalar           {} (range {lo} to {hi})",
        grid.scalar_name()
    );
    if curvipeel::grid::geometric::is_geometric(grid) {
        println!(
            "no solution      no solution was given for this grid: the image shows a geometric \
             scalar, not data"
        );
    }
}

fn print_stats(name: &str, s: &FrameStats) {
    let reference = s.renderer == curvipeel::frame::Renderer::CpuReference;
    // Whose each count is: the GL loop's own, or, for --reference, the
    // oracle's prediction of the GL loop on the reference's exact paths.
    let (loop_counts, ray_counts) = if reference {
        (
            "oracle: the GL loop predicted on the reference's paths",
            "reference",
        )
    } else {
        ("GL loop", "GL entry passes")
    };
    println!("grid             {name}");
    println!("image size       {}x{}", s.width, s.height);
    println!("iterations       {} ({loop_counts})", s.peel.iterations);
    println!(
        "rendered cells   {} ({} distinct; {loop_counts})",
        s.peel.rendered_cells, s.peel.distinct_cells
    );
    println!(
        "rays             {} ({} with re-entry; {ray_counts})",
        s.rays, s.rays_with_reentry
    );
    let error = match (s.error_rmse, s.error_max) {
        (Some(rmse), Some(max)) => format!("   error rmse {rmse:.3e}, max {max:.3e} (RGBA)"),
        _ => String::new(),
    };
    if reference {
        println!("renderer         cpu-reference");
        println!(
            "time             {:.3} s (rays {:.3} s)",
            s.total_s, s.cpu_s
        );
    } else {
        println!("renderer         {}", s.renderer);
        println!(
            "time             {:.3} s (GL {:.3} s = {:.1} %, CPU {:.3} s = {:.1} %){error}",
            s.total_s, s.gl_s, s.gl_percent, s.cpu_s, s.cpu_percent
        );
    }
    if let Some(f) = &s.frames {
        println!(
            "frames           {} in one process: first {:.3} s, median of the others {:.3} s",
            f.count, f.first_s, f.median_s
        );
    }
    if !s.pipeline.is_empty() {
        println!("pipeline         {}", s.pipeline);
    }
    if !reference {
        println!(
            "threads          {} ray threads, {} llvmpipe raster threads; {:.2} cores used",
            s.cpu_threads, s.gl_threads, s.cores_used
        );
    }
    println!("repairs          {}", s.repairs);
    if !reference {
        // Every counter of what ran besides the paper's rules (all 0 with
        // --literal but the neighbour cycles, a bound that always holds).
        println!(
            "                 re-passes {} (rays: {} ties or edge-on faces, {} on wait cycles), \
             CPU steps {} (rules B, C) + {} by the watchdog (rule D), off-grid look-ups {}, \
             no-progress iterations {}, given up {}, re-entries by the entry peel {}, \
             rays ended on neighbour cycles {}",
            s.peel.edge_tie_passes,
            s.peel.edge_tie_rays,
            s.peel.deadlocked_rays,
            s.peel.cpu_steps,
            s.peel.watchdog_steps,
            s.peel.off_grid_rays,
            s.peel.stuck_resolutions,
            s.peel.stuck_rays,
            s.peel.reentries,
            s.peel.cycled_rays
        );
        println!("loop             {}", s.peel.end.describe());
    }
    let t = &s.setup;
    println!(
        "outside frame    read {:.3} s, pre-processing {:.3} s, EGL context {:.3} s, shaders {:.3} s, vertex upload {:.3} s, warm-up {:.3} s",
        t.read_s, t.preprocess_s, t.context_s, t.compile_s, t.upload_s, t.warmup_s
    );
    if let Some(t) = s.reference_s {
        println!(
            "reference        {t:.3} s (exact CPU reference with the GL run's re-entry rule, \
             the truth of the error)"
        );
    }
    println!("sample distance  {}", s.sample_distance);
    println!(
        "memory           {:.2} MB (peak RSS {:.1} MB)",
        s.memory_mb, s.peak_rss_mb
    );
    for skip in &s.skipped {
        println!("skipped          {skip}");
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use curvipeel::scene::CameraSpec;
    use glam::DVec3;

    /// `--reference` and `--error` integrate the entries the GL run does:
    /// §3.2's first and farthest by default, every entry with the
    /// every-reentry repair, the first only with --no-reentry (a reference
    /// with every entry beside a GL run with one compares unlike frames).
    #[test]
    fn the_reference_takes_the_gl_runs_reentry_rule() {
        let bounds = curvipeel::grid::Bounds {
            min: DVec3::ZERO,
            max: DVec3::ONE,
        };
        let mut config = FrameConfig::new(8, 8, CameraSpec::framing(&bounds));
        assert_eq!(
            reentry_rule(&config, RepairSet::default()),
            Reentry::GlSingle
        );
        assert_eq!(reentry_rule(&config, RepairSet::NONE), Reentry::GlSingle);
        assert_eq!(reentry_rule(&config, RepairSet::ALL), Reentry::All);
        config.reentry = false;
        assert_eq!(reentry_rule(&config, RepairSet::ALL), Reentry::FirstOnly);
    }
}
