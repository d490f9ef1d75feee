//! The CPU reference's frames in a `render` job: the frame `--reference`
//! shows, and the exact truth `--error` measures the GL frame against, each
//! integrating the entries the GL run it stands for integrates.

use crate::error::Result;
use crate::frame::{FrameConfig, FrameStats, Image, Renderer};
use crate::preprocess::seams::SeamMode;
use crate::preprocess::PeelingMesh;
use crate::reference::{
    self, OracleOptions, Reentry, ReferenceFrame, ReferenceMode, ReferenceOptions,
};
use crate::scene::input::Scene;

/// The re-entry rule of a GL run: none with re-entry off (`--no-reentry`),
/// every entry with the every-reentry repair, else §3.2's single
/// GL_GREATER re-entry.
pub fn reentry_rule(config: &FrameConfig, repairs: crate::peel::RepairSet) -> Reentry {
    if !config.reentry {
        Reentry::FirstOnly
    } else if repairs.contains(crate::peel::RepairKind::EveryReentry) {
        Reentry::All
    } else {
        Reentry::GlSingle
    }
}

/// In words, for the statistics.
pub fn describe_reentry(rule: Reentry) -> &'static str {
    match rule {
        Reentry::FirstOnly => "the first entry only (--no-reentry)",
        Reentry::GlSingle => "the first and the farthest entry, as the GL's §3.2 passes",
        Reentry::All => "every entry, as the GL's every-reentry repair",
    }
}

/// The exact reference of the frame with the GL run's re-entry rule: the
/// truth of the error. It joins the seam whatever `mesh` does: the data's
/// grid is periodic, so an open seam is measured against it.
pub(super) fn exact_truth(
    scene: &Scene,
    mesh: &PeelingMesh,
    config: &FrameConfig,
    reentry: Reentry,
) -> Result<ReferenceFrame> {
    let options = ReferenceOptions {
        keep_paths: false,
        ..ReferenceOptions::new(ReferenceMode::Exact).with_reentry(reentry)
    };
    let joined;
    let truth_mesh = if mesh.seam_mode() == SeamMode::On {
        mesh
    } else {
        joined = PeelingMesh::with_seams(&scene.grid);
        &joined
    };
    reference::render_with(&scene.grid, truth_mesh, &scene.transfer, config, &options)
}

/// One frame with the CPU reference, integrating the entries `reentry`
/// selects (the GL run's rule); the schedule columns (iterations, rendered
/// and distinct cells) are the oracle's prediction of the GL loop on the
/// reference's paths as rendered (`reference::oracle`).
pub(super) fn reference_frame(
    scene: &Scene,
    mesh: &PeelingMesh,
    config: &FrameConfig,
    mode: ReferenceMode,
    reentry: Reentry,
) -> Result<(Image, FrameStats)> {
    let options = ReferenceOptions::new(mode).with_reentry(reentry);
    let frame = reference::render_with(&scene.grid, mesh, &scene.transfer, config, &options)?;
    let schedule = reference::simulate(&frame.paths, &OracleOptions::as_rendered());
    let mut stats = frame.stats;
    stats.peel.iterations = schedule.iterations;
    stats.peel.rendered_cells = schedule.rendered_cells;
    stats.peel.distinct_cells = schedule.distinct_cells;
    stats.renderer = Renderer::CpuReference;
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
