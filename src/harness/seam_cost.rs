//! What leaving the periodic seam open costs (`sweep --seam-cost`): per
//! frame of a rotation, the GL loop with the seam joined and with it off
//! (its faces on §3.1's index-space hull, as the paper's grid has them),
//! each one's image error against the exact reference *with* the seam
//! joined (the data's grid is periodic, so that is the truth), and the rays
//! whose integrated run ends at the seam (the exact reference's paths on the
//! seams-off mesh, with the GL's one re-entry, §3.2).

use super::report::Table;
use super::views::ViewSetup;
use crate::error::Result;
use crate::metrics;
use crate::peel::PeelingRenderer;
use crate::preprocess::seams::SeamMode;
use crate::preprocess::PeelingMesh;
use crate::reference::{self, Reentry, ReferenceMode, ReferenceOptions};

/// One frame, both seam modes.
#[derive(Clone, Debug, PartialEq)]
pub struct SeamCostFrame {
    pub angle_deg: f64,
    /// Iterations and rendered cells (the loop's), seams on / off.
    pub iterations: [usize; 2],
    pub rendered_cells: [usize; 2],
    /// RGBA RMSE and max abs against the exact reference with the seam, seams on / off.
    pub rmse: [f64; 2],
    pub max_abs: [f64; 2],
    /// Rays that end at the seam with it off.
    pub seam_rays: usize,
    /// Of those, rays whose next run re-enters on the other side of the seam.
    pub seam_reentries: usize,
    /// Rays that see the grid.
    pub rays: usize,
}

/// Renders the rotation of `setup` (its own seam mode is ignored: both are
/// rendered) at `size`² over `angles`; `progress` after each frame.
pub fn seam_cost(
    setup: &ViewSetup,
    size: usize,
    angles: &[f64],
    progress: &mut dyn FnMut(&SeamCostFrame),
) -> Result<Vec<SeamCostFrame>> {
    let joined = PeelingMesh::with_seam_mode(&setup.grid, SeamMode::On);
    let open = PeelingMesh::with_seam_mode(&setup.grid, SeamMode::Off);
    let mut gl = [
        PeelingRenderer::new(
            &setup.grid,
            PeelingMesh::with_seam_mode(&setup.grid, SeamMode::On),
        )?,
        PeelingRenderer::new(
            &setup.grid,
            PeelingMesh::with_seam_mode(&setup.grid, SeamMode::Off),
        )?,
    ];
    let exact = ReferenceOptions {
        keep_paths: false,
        ..ReferenceOptions::new(ReferenceMode::Exact)
    };
    let paths = ReferenceOptions::new(ReferenceMode::Exact).with_reentry(Reentry::GlSingle);
    let mut frames = Vec::with_capacity(angles.len());
    for &angle in angles {
        let mut config = setup.config(size, size);
        config.camera = setup.camera.azimuth(angle);
        let truth = reference::render_with(&setup.grid, &joined, &setup.transfer, &config, &exact)?;
        let traced = reference::render_with(&setup.grid, &open, &setup.transfer, &config, &paths)?;
        let (mut seam_rays, mut seam_reentries) = (0, 0);
        for p in traced.paths.iter().flatten() {
            seam_rays += usize::from(reference::ends_at_open_seam(p, &open));
            seam_reentries += usize::from(reference::reenters_at_open_seam(p, &open));
        }
        let mut f = SeamCostFrame {
            angle_deg: angle,
            iterations: [0; 2],
            rendered_cells: [0; 2],
            rmse: [0.0; 2],
            max_abs: [0.0; 2],
            seam_rays,
            seam_reentries,
            rays: 0,
        };
        for (m, renderer) in gl.iter_mut().enumerate() {
            let (image, s) = renderer.render(&config, &setup.transfer)?;
            let e = metrics::compare(&image, &truth.image)?;
            f.iterations[m] = s.peel.iterations;
            f.rendered_cells[m] = s.peel.rendered_cells;
            f.rmse[m] = e.rgba.rmse;
            f.max_abs[m] = e.rgba.max_abs;
            f.rays = s.rays;
        }
        progress(&f);
        frames.push(f);
    }
    Ok(frames)
}

/// The CSV columns of [`table`].
pub const COLUMNS: [&str; 12] = [
    "angle_deg",
    "iterations_seams_on",
    "iterations_seams_off",
    "rendered_cells_seams_on",
    "rendered_cells_seams_off",
    "rmse_seams_on",
    "rmse_seams_off",
    "max_abs_seams_on",
    "max_abs_seams_off",
    "seam_rays",
    "seam_reentries",
    "rays",
];

/// The frames as a table, with a summary note (means and extremes).
pub fn table(label: &str, size: usize, frames: &[SeamCostFrame]) -> Result<Table> {
    let mut t = Table::new(
        format!("The open seam's cost over a rotation of {label}, {size}²"),
        COLUMNS,
    );
    for f in frames {
        t.push_row([
            f.angle_deg.to_string(),
            f.iterations[0].to_string(),
            f.iterations[1].to_string(),
            f.rendered_cells[0].to_string(),
            f.rendered_cells[1].to_string(),
            format!("{:.3e}", f.rmse[0]),
            format!("{:.3e}", f.rmse[1]),
            format!("{:.3e}", f.max_abs[0]),
            format!("{:.3e}", f.max_abs[1]),
            f.seam_rays.to_string(),
            f.seam_reentries.to_string(),
            f.rays.to_string(),
        ])?;
    }
    Ok(t.with_note(summary(frames)))
}

/// Means over the frames, and the worst frame, in one sentence.
pub fn summary(frames: &[SeamCostFrame]) -> String {
    let n = frames.len().max(1) as f64;
    let mean = |g: &dyn Fn(&SeamCostFrame) -> f64| frames.iter().map(g).sum::<f64>() / n;
    let worst = frames.iter().max_by(|a, b| a.rmse[1].total_cmp(&b.rmse[1]));
    format!(
        "{} frames; mean RMSE against the exact reference with the seam: {:.3e} seams on, {:.3e} \
         seams off; mean rays ending at the seam {:.0} of {:.0} ({:.0} re-entering there); mean \
         iterations {:.1} on, {:.1} off; mean rendered cells {:.0} on, {:.0} off{}",
        frames.len(),
        mean(&|f| f.rmse[0]),
        mean(&|f| f.rmse[1]),
        mean(&|f| f.seam_rays as f64),
        mean(&|f| f.rays as f64),
        mean(&|f| f.seam_reentries as f64),
        mean(&|f| f.iterations[0] as f64),
        mean(&|f| f.iterations[1] as f64),
        mean(&|f| f.rendered_cells[0] as f64),
        mean(&|f| f.rendered_cells[1] as f64),
        worst.map_or(String::new(), |w| format!(
            "; worst frame {}°: RMSE {:.3e} (max {:.3e}), {} rays at the seam",
            w.angle_deg, w.rmse[1], w.max_abs[1], w.seam_rays
        ))
    )
}
