//! The text `render` prints after a frame, built here so that tests and
//! other front ends get the same words: the frame's statistics, the scalar
//! it shows, the published Table 1 row beside it, and `--profile`'s CPU
//! time per thread kind. Each function returns the lines, newline-ended.

use crate::error::Result;
use crate::frame::{FrameStats, LoopPhases, Renderer};
use crate::grid::CurvilinearGrid;
use crate::peel::RepairKind;
use crate::published::{self, View};
use crate::thread_cpu::ThreadCpu;
use std::fmt::Write;

/// `--profile`: each frame's CPU seconds per thread kind and the calling
/// thread's wall seconds per part of the loop, and their sums.
pub fn profile(frames: &[(ThreadCpu, LoopPhases)]) -> String {
    let mut out = String::new();
    for (i, (cpu, phases)) in frames.iter().enumerate() {
        let _ = writeln!(out, "profile frame {i:<3} {}", cpu.describe());
        let _ = writeln!(out, "        loop      {}", phases.describe());
    }
    if let Some((first, rest)) = frames.split_first().filter(|(_, rest)| !rest.is_empty()) {
        let (cpu, phases) = rest
            .iter()
            .fold(*first, |(c, p), (c2, p2)| (c.add(c2), p.add(p2)));
        let _ = writeln!(out, "profile all {:<4} {}", frames.len(), cpu.describe());
        let _ = writeln!(out, "        loop      {}", phases.describe());
    }
    out
}

/// `--profile`: the cost model's unit costs, measured alone, and each
/// frame's terms (`cost_model`).
pub fn cost_models(
    units: &crate::peel::unit_costs::UnitCosts,
    models: &[crate::cost_model::FrameModel],
) -> String {
    let mut out = format!(
        "cost model       {}\n",
        crate::cost_model::describe_units(units)
    );
    for (i, m) in models.iter().enumerate() {
        let _ = writeln!(out, "cost frame {i:<5}");
        out.push_str(&m.describe("        "));
    }
    out
}

/// `render --replay`: the frame beside its GL and CPU parts, each alone.
pub fn replay(r: &crate::frame::ReplayTimes) -> String {
    let mut out = String::new();
    let _ =
        writeln!(
        out,
        "replay           {} round(s), {} passes recorded ({:.0} MB), medians: GL alone {:.3} s \
         ({:.2} cores), CPU alone {:.3} s ({:.2} cores)",
        r.rounds, r.passes, r.recording_mb, r.gl_alone_s, r.gl_alone_cores, r.cpu_alone_s,
        r.cpu_alone_cores
    );
    let _ = writeln!(
        out,
        "                 frame {:.3} s = {:.2} × max(GL alone, CPU alone); one pass per \
         iteration {:.3} s = {:.2} ×",
        r.frame_s, r.frame_over_bound, r.one_pass_s, r.one_pass_over_bound
    );
    let _ = writeln!(
        out,
        "                 CPU alone's loop {}",
        r.cpu_alone_phases.describe()
    );
    let _ = writeln!(
        out,
        "                 both parts' CPU seconds over {} cores {:.3} s (no overlap of this work \
         is shorter): the frame is {:.2} × that",
        r.cores,
        r.cpu_seconds_floor_s,
        r.frame_s / r.cpu_seconds_floor_s
    );
    out
}

/// The scalar the frame shows; for a grid without a solution, the line
/// that says so and which geometric scalar stands in.
pub fn scalar(grid: &CurvilinearGrid) -> String {
    let (lo, hi) = grid.scalar_range();
    let mut out = format!(
        "scalar           {} (range {lo} to {hi})\n",
        grid.scalar_name()
    );
    if crate::grid::geometric::is_geometric(grid) {
        out.push_str(
            "no solution      no solution was given for this grid: the image shows a geometric \
             scalar, not data\n",
        );
    }
    out
}

/// The frame's statistics of grid `name`, one line per subject.
pub fn statistics(name: &str, s: &FrameStats) -> String {
    let mut out = String::new();
    let o = &mut out;
    let reference = s.renderer == Renderer::CpuReference;
    let p = &s.peel;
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
    let _ = writeln!(o, "grid             {name}");
    let _ = writeln!(o, "image size       {}x{}", s.width, s.height);
    let _ = writeln!(o, "iterations       {} ({loop_counts})", p.iterations);
    let _ = writeln!(
        o,
        "rendered cells   {} ({} distinct; {loop_counts})",
        p.rendered_cells, p.distinct_cells
    );
    let _ = writeln!(
        o,
        "rays             {} ({} with re-entry; {ray_counts})",
        s.rays, s.rays_with_reentry
    );
    let error = match (s.error_rmse, s.error_max) {
        (Some(rmse), Some(max)) => format!("   error rmse {rmse:.3e}, max {max:.3e} (RGBA)"),
        _ => String::new(),
    };
    let _ = writeln!(o, "renderer         {}", s.renderer);
    if reference {
        let _ = writeln!(
            o,
            "time             {:.3} s (rays {:.3} s)",
            s.total_s, s.cpu_s
        );
    } else {
        let _ = writeln!(
            o,
            "time             {:.3} s (GL {:.3} s = {:.1} %, CPU {:.3} s = {:.1} %){error}",
            s.total_s, s.gl_s, s.gl_percent, s.cpu_s, s.cpu_percent
        );
    }
    if let Some(f) = &s.frames {
        let _ = writeln!(
            o,
            "frames           {} in one process: first {:.3} s, median of the others {:.3} s",
            f.count, f.first_s, f.median_s
        );
    }
    if !s.pipeline.is_empty() {
        let _ = writeln!(o, "pipeline         {}", s.pipeline);
    }
    if !reference {
        let _ = writeln!(
            o,
            "threads          {} ray threads, {} llvmpipe raster threads; {:.2} cores used",
            s.cpu_threads, s.gl_threads, s.cores_used
        );
    }
    let _ = writeln!(o, "repairs          {}", s.repairs);
    if !reference {
        // Every counter of what ran besides the paper's rules, repair by
        // repair as their table lists them (all 0 with --literal but the
        // neighbour cycles, a bound that always holds).
        let by_repair: Vec<String> = RepairKind::ALL
            .iter()
            .map(|k| {
                let counts: Vec<String> = k
                    .counters(p)
                    .into_iter()
                    .map(|(_, words, n)| format!("{words} {n}"))
                    .collect();
                format!("{}: {}", k.name(), counts.join(", "))
            })
            .collect();
        let _ = writeln!(
            o,
            "                 {}; given up {}, rays ended on neighbour cycles {}",
            by_repair.join("; "),
            p.stuck_rays,
            p.cycled_rays
        );
        let _ = writeln!(o, "loop             {}", p.end.describe());
    }
    let t = &s.setup;
    let _ = writeln!(
        o,
        "outside frame    read {:.3} s, pre-processing {:.3} s, EGL context {:.3} s, shaders {:.3} s, vertex upload {:.3} s, warm-up {:.3} s",
        t.read_s, t.preprocess_s, t.context_s, t.compile_s, t.upload_s, t.warmup_s
    );
    if let Some(t) = s.reference_s {
        let _ = writeln!(
            o,
            "reference        {t:.3} s (exact CPU reference with the GL run's re-entry rule, \
             the truth of the error)"
        );
    }
    let _ = writeln!(o, "sample distance  {}", s.sample_distance);
    let _ = writeln!(
        o,
        "memory           {:.2} MB (peak RSS {:.1} MB)",
        s.memory_mb, s.peak_rss_mb
    );
    for skip in &s.skipped {
        let _ = writeln!(o, "skipped          {skip}");
    }
    out
}

/// The published Table 1 row beside this frame's numbers; when settings
/// (`changed`, the flags that changed them) moved the frame off the row's
/// setup, only a line that says which. Rendered cells are given in both
/// readings `fit-view` scores (reference/views/README.md): the loop's cells
/// (rows 10–19), and those plus the two entry passes' render lists of
/// `outer_cells` (rows 3 and 9).
pub fn beside_table1(
    view: View,
    changed: &[&str],
    s: &FrameStats,
    outer_cells: usize,
) -> Result<String> {
    let table = published::table1()?;
    let p = table.row(view)?;
    let label = format!("Table 1 ({}) {}", view.letter(), view.dataset_name());
    let mut out = String::new();
    if !changed.is_empty() {
        let _ = writeln!(
            out,
            "published        {label}: not compared, {} changed the row's setup",
            changed.join(", ")
        );
        return Ok(out);
    }
    // Whose the numbers are: the GL run's, or the oracle's prediction on
    // the reference's paths.
    let whose = if s.renderer == Renderer::CpuReference {
        "oracle"
    } else {
        "this run"
    };
    let _ = writeln!(out, "\n{label:<28} {:>12} {:>12}", whose, "paper");
    let mut row = |what: &str, ours: String, theirs: String| {
        let _ = writeln!(out, "{what:<28} {ours:>12} {theirs:>12}");
    };
    let ours = &s.peel;
    row(
        "iterations",
        ours.iterations.to_string(),
        p.iterations.to_string(),
    );
    row(
        "rendered cells",
        ours.rendered_cells.to_string(),
        p.rendered_cells.to_string(),
    );
    row(
        "  + entry passes' cells",
        (ours.rendered_cells + 2 * outer_cells).to_string(),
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
    let _ = writeln!(
        out,
        "(the paper's times are a GeForce4 4200 Go's of 2004; this run's are renderer {} \
         on this machine; rendered cells: the loop's, rows 10–19, and with the two entry \
         passes' {outer_cells} outer cells each, rows 3 and 9: the paper does not say which it \
         counts, see reference/views/README.md)",
        s.renderer
    );
    Ok(out)
}
