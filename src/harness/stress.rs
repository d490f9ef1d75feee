//! The stress table of reference/stability.md: every stiff or extreme case rendered by the GL
//! peeling loop and by the exact CPU reference (same frame, same mesh),
//! with the image error, the iterations against their stated bound, the
//! exact CPU steps the loop needed and the time. Shared by `curvipeel
//! stress` and tests/stress_suite.rs.
//!
//! Each case states its error bound (`max_abs`, the largest difference of
//! one premultiplied RGBA channel) and why; a case *fails* when the frame
//! errors, panics, exceeds its iteration bound, gives up a ray, or exceeds
//! its error bound. The cases themselves are in `cases`.

mod cases;

pub use cases::{cases, cases_with_seams, offset_pair};

use crate::frame::{FrameConfig, Image};
use crate::grid::CurvilinearGrid;
use crate::metrics;
use crate::peel::PeelingRenderer;
use crate::preprocess::{convexity, PeelingMesh};
use crate::reference::{self, Reentry, ReferenceMode, ReferenceOptions};
use crate::scene::TransferFunction;
use std::time::Instant;

/// One stress case: a grid, a frame and what the answer must satisfy.
pub struct StressCase {
    /// Section of reference/stability.md (1–7).
    pub item: u8,
    pub name: String,
    pub grid: CurvilinearGrid,
    pub mesh: PeelingMesh,
    pub config: FrameConfig,
    pub tf: TransferFunction,
    /// GL: every re-entry by the hull entry peel (the every-reentry repair).
    pub every_reentry: bool,
    /// Which entries the reference integrates (the GL's pair, or all).
    pub reference_reentry: Reentry,
    /// Largest allowed |GL − reference| of one RGBA channel.
    pub max_abs: f64,
    pub why: &'static str,
}

/// One row of the table.
#[derive(Clone, Debug, Default)]
pub struct StressRow {
    pub item: u8,
    pub name: String,
    pub rmse: f64,
    pub max_abs: f64,
    pub bound: f64,
    pub iterations: usize,
    /// Table 1's "rendered cells": the cells drawn, summed over iterations.
    pub rendered_cells: usize,
    pub iteration_bound: usize,
    /// The reference's longest path (cells crossed): iterations ≥ this.
    pub max_path: usize,
    /// Rays moved by the GL's own-cell re-pass with a depth floor (edge
    /// ties, rays back at a face they came through, wait cycles).
    pub repass_rays: usize,
    pub cpu_steps: usize,
    pub watchdog_steps: usize,
    pub reentries: usize,
    pub stuck_rays: usize,
    /// Rays ended on a neighbour cycle, and by the CPU step off the grid.
    pub cycled_rays: usize,
    pub off_grid_rays: usize,
    pub rays: usize,
    pub gl_s: f64,
    pub reference_s: f64,
    /// Why the case failed, if it did.
    pub failure: Option<String>,
}

impl StressRow {
    pub fn passed(&self) -> bool {
        self.failure.is_none()
    }
}

/// Renders one case with the GL and the reference and fills its row.
pub fn run_case(case: &StressCase) -> StressRow {
    let mut row = StressRow {
        item: case.item,
        name: case.name.clone(),
        bound: case.max_abs,
        ..Default::default()
    };
    let outcome =
        std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| run_inner(case, &mut row)));
    match outcome {
        Ok(Ok(())) => {}
        Ok(Err(e)) => row.failure = Some(e.to_string()),
        Err(p) => {
            let msg = p
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_else(|| "panic".into());
            row.failure = Some(format!("panicked: {msg}"));
        }
    }
    row
}

/// The GL image of a case (and its renderer, for counts).
pub fn render_gl(
    case: &StressCase,
) -> crate::Result<(Image, PeelingRenderer, crate::frame::FrameStats)> {
    let mut gl = PeelingRenderer::new(
        &case.grid,
        PeelingMesh::with_seam_mode(&case.grid, case.mesh.seam_mode()),
    )?;
    gl.set_every_reentry(case.every_reentry);
    let (image, stats) = gl.render(&case.config, &case.tf)?;
    Ok((image, gl, stats))
}

fn run_inner(case: &StressCase, row: &mut StressRow) -> crate::Result<()> {
    let t = Instant::now();
    let (image, gl, stats) = render_gl(case)?;
    row.gl_s = t.elapsed().as_secs_f64();
    let s = gl.last_summary();
    row.iterations = stats.peel.iterations;
    row.rendered_cells = stats.peel.rendered_cells;
    row.iteration_bound = gl.iteration_bound();
    row.cpu_steps = s.cpu_steps;
    row.repass_rays = stats.peel.edge_tie_rays + stats.peel.deadlocked_rays;
    row.watchdog_steps = s.watchdog_steps;
    row.reentries = s.reentries;
    row.stuck_rays = stats.peel.stuck_rays;
    row.cycled_rays = s.cycled_rays;
    row.off_grid_rays = s.off_grid_rays;
    row.rays = stats.rays;
    let t = Instant::now();
    let options =
        ReferenceOptions::new(ReferenceMode::Sampled).with_reentry(case.reference_reentry);
    let r = reference::render_with(&case.grid, &case.mesh, &case.tf, &case.config, &options)?;
    row.reference_s = t.elapsed().as_secs_f64();
    row.max_path = r.summary.max_crossings_per_ray;
    let e = metrics::compare(&image, &r.image)?;
    row.rmse = e.rgba.rmse;
    row.max_abs = e.rgba.max_abs;
    let mut why = Vec::new();
    if row.max_abs > case.max_abs {
        why.push(format!(
            "error {:.2e} above its bound {:.2e} ({})",
            row.max_abs, case.max_abs, case.why
        ));
    }
    if row.cycled_rays > 0 && case.max_abs.is_finite() {
        why.push(format!(
            "{} rays ended on a neighbour cycle",
            row.cycled_rays
        ));
    }
    if row.stuck_rays > 0 {
        why.push(format!("{} rays given up", row.stuck_rays));
    }
    if row.iterations > row.iteration_bound {
        why.push("iterations above the bound".into());
    }
    if r.summary.lost_rays > 0 {
        why.push(format!(
            "the reference lost {} rays (crack)",
            r.summary.lost_rays
        ));
    }
    if !why.is_empty() {
        row.failure = Some(why.join("; "));
    }
    Ok(())
}

/// reference/stability.md §1's counts: cells flagged non-convex at the default tolerance
/// and at 1e-6 (relative violation).
pub fn non_convex_counts(grid: &CurvilinearGrid) -> (usize, usize) {
    let mesh = PeelingMesh::new(grid);
    let default = convexity::classify(
        grid,
        &mesh,
        convexity::ConvexityTolerance::for_grid(
            grid,
            convexity::ConvexityTolerance::DEFAULT_RELATIVE,
        ),
    );
    (default.non_convex.len(), default.count_above(1e-6))
}

/// The table as text (one line per case, then the failures).
pub fn table(rows: &[StressRow]) -> String {
    let mut s = format!(
        "{:<2} {:<52} {:>9} {:>9} {:>8} {:>6} {:>7} {:>6} {:>9} {:>6} {:>5} {:>5} {:>5} {:>7} {:>7}\n",
        "#",
        "case",
        "max|d|",
        "rmse",
        "bound",
        "iter",
        "cells",
        "path",
        "bound",
        "repass",
        "cpu",
        "wdog",
        "reent",
        "gl s",
        "ref s"
    );
    s = s.trim_end().to_string() + "  cyc/off\n";
    for r in rows {
        s += &format!(
            "{:<2} {:<52} {:>9.2e} {:>9.2e} {:>8.1e} {:>6} {:>7} {:>6} {:>9.1e} {:>6} {:>5} {:>5} {:>5} {:>7.3} {:>7.3}{}{}\n",
            r.item,
            r.name,
            r.max_abs,
            r.rmse,
            r.bound,
            r.iterations,
            r.rendered_cells,
            r.max_path,
            r.iteration_bound as f64,
            r.repass_rays,
            r.cpu_steps,
            r.watchdog_steps,
            r.reentries,
            r.gl_s,
            r.reference_s,
            if r.cycled_rays + r.off_grid_rays > 0 {
                format!("  {}/{}", r.cycled_rays, r.off_grid_rays)
            } else {
                String::new()
            },
            if r.passed() { "" } else { "  FAIL" }
        );
    }
    for r in rows.iter().filter(|r| !r.passed()) {
        s += &format!("FAIL {}: {}\n", r.name, r.failure.as_deref().unwrap_or(""));
    }
    s
}
