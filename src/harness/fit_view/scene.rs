//! A dataset ready for the fit ([`FitScene`]) and what the schedule oracle
//! counts of one view ([`ViewCounts`], read two ways by [`CellReading`]);
//! the transfer function with its opacity scaled, and the GL loop's own
//! counts to set beside the oracle's.

use super::ViewParams;
use crate::error::Result;
use crate::frame::FrameConfig;
use crate::grid::CurvilinearGrid;
use crate::preprocess::PeelingMesh;
use crate::reference::{self, oracle, Reentry, ReferenceMode, ReferenceOptions};
use crate::scene::TransferFunction;
use serde::Serialize;

/// What the oracle says of one view, with the alternative ways to count
/// "rendered cells" that the paper's number might mean.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct ViewCounts {
    pub iterations: usize,
    /// Active cells summed over iterations (this project's and, by §4.1's
    /// "rendered more than once", the paper's count).
    pub rendered_cells: usize,
    /// Cells drawn at least once.
    pub distinct_cells: usize,
    /// Active cells of the first iteration (the entry cells).
    pub first_iteration_cells: usize,
    /// Integrated ray–cell crossings summed over rays.
    pub crossings: usize,
    /// Cells of the longest ray (a lower bound of the iterations).
    pub longest_ray: usize,
    /// Rays that ended by early ray termination.
    pub terminated_rays: usize,
    /// Share of the image's pixels whose ray crossed a cell.
    pub coverage: f64,
    /// Some ray on the image border crossed a cell: the grid is cut off.
    pub cropped: bool,
    pub deadlocked_rays: usize,
    /// The grid's outer cells (`CellLattice::outer_cell_count`), for [`CellReading`].
    pub outer_cells: usize,
    /// Rays whose integrated run ends at an unjoined seam face (seams off;
    /// always 0 with the seams on).
    pub seam_rays: usize,
}

/// Two readings of Table 1's "# Rendered cells", scored side by side.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum CellReading {
    /// Active cells summed over the loop's iterations, Figure 6 rows 12–18
    /// (what `render` and `table1` report).
    Loop,
    /// The same plus the two render lists of the entry passes, the outer
    /// cells drawn in Figure 6 row 3 and again in row 9: every render list
    /// of the frame counted once.
    WithEntryPasses,
}

impl CellReading {
    pub const ALL: [CellReading; 2] = [CellReading::Loop, CellReading::WithEntryPasses];

    pub fn cells(self, c: &ViewCounts) -> usize {
        match self {
            CellReading::Loop => c.rendered_cells,
            CellReading::WithEntryPasses => c.rendered_cells + 2 * c.outer_cells,
        }
    }

    pub fn describe(self) -> &'static str {
        match self {
            CellReading::Loop => "the loop's active cells (Figure 6 rows 12–18)",
            CellReading::WithEntryPasses => {
                "the loop's active cells + 2 × the outer cells of the entry passes (rows 3 and 9)"
            }
        }
    }
}

/// A dataset with everything a view needs besides its camera.
pub struct FitScene<'a> {
    pub grid: &'a CurvilinearGrid,
    pub mesh: &'a PeelingMesh,
    pub transfer: &'a TransferFunction,
    pub size: usize,
    pub sample_distance: f64,
}

impl FitScene<'_> {
    /// The frame of `view` exactly as `render` would draw it (closed-form
    /// integration, termination at 0.99, re-entry on).
    pub fn config(&self, view: &ViewParams) -> FrameConfig {
        let mut c = FrameConfig::new(self.size, self.size, view.camera(&self.grid.bounds()));
        c.integration.sample_distance = self.sample_distance;
        c
    }

    /// The oracle's schedule of `view`: the reference traced with the GL's
    /// one re-entry (`Reentry::GlSingle`) and the same integration, so rays
    /// terminate where the GL's do.
    pub fn evaluate(&self, view: &ViewParams) -> Result<ViewCounts> {
        let config = self.config(view);
        let options = ReferenceOptions::new(ReferenceMode::Sampled).with_reentry(Reentry::GlSingle);
        let frame = reference::render_with(self.grid, self.mesh, self.transfer, &config, &options)?;
        let s = oracle::simulate(&frame.paths, &oracle::OracleOptions::as_rendered());
        let n = self.size;
        let mut hit = 0;
        let mut cropped = false;
        let mut crossings = 0;
        let mut terminated = 0;
        let mut seam_rays = 0;
        for (index, path) in frame.paths.iter().enumerate() {
            let Some(p) = path else { continue };
            hit += 1;
            seam_rays += usize::from(crate::reference::ends_at_open_seam(p, self.mesh));
            crossings += p.followed_cells().count();
            terminated += usize::from(p.terminated);
            let (x, y) = (index % n, index / n);
            cropped |= x == 0 || y == 0 || x + 1 == n || y + 1 == n;
        }
        Ok(ViewCounts {
            iterations: s.iterations,
            rendered_cells: s.rendered_cells,
            distinct_cells: s.distinct_cells,
            first_iteration_cells: s.active_per_iteration.first().copied().unwrap_or(0),
            crossings,
            longest_ray: s.longest_ray,
            terminated_rays: terminated,
            coverage: hit as f64 / (n * n) as f64,
            cropped,
            deadlocked_rays: s.deadlocked_rays,
            outer_cells: self.mesh.lattice.outer_cell_count(),
            seam_rays,
        })
    }
}

/// The transfer function with its opacity scaled by `factor` (extinction
/// per world length × factor, done through the unit length so that opacity
/// stays in [0, 1]); `factor` 0 gives a transparent function (geometry
/// only: no ray terminates early).
pub fn scale_opacity(tf: &TransferFunction, factor: f64) -> TransferFunction {
    if factor <= 0.0 {
        return TransferFunction {
            opacity_points: tf.opacity_points.iter().map(|&(x, _)| (x, 0.0)).collect(),
            ..tf.clone()
        };
    }
    TransferFunction {
        unit_length: tf.unit_length / factor,
        ..tf.clone()
    }
}

/// The GL loop's own counts on `views` (one renderer, the mesh built as
/// `render` builds it, with the scene mesh's seam mode), to set beside the
/// oracle's.
pub fn gl_counts(scene: &FitScene, views: &[ViewParams]) -> Result<Vec<crate::frame::FrameStats>> {
    let mesh = PeelingMesh::with_seam_mode(scene.grid, scene.mesh.seam_mode());
    let mut renderer = crate::peel::PeelingRenderer::new(scene.grid, mesh)?;
    views
        .iter()
        .map(|v| Ok(renderer.render(&scene.config(v), scene.transfer)?.1))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Scaling opacity: 0 is transparent; a factor κ multiplies the
    /// extinction (the unit length is divided by it).
    #[test]
    fn opacity_scaling() {
        let tf = TransferFunction::default_for_range(0.0, 1.0, 2.0, 0.5);
        assert!(scale_opacity(&tf, 0.0).is_transparent());
        assert_eq!(scale_opacity(&tf, 4.0).unit_length, 0.5);
        assert_eq!(scale_opacity(&tf, 4.0).opacity_points, tf.opacity_points);
    }
}
