//! Repair: an iteration that advanced no ray. Not in the paper.
//!
//! **Failure.** If no ray advanced, the next iteration draws the same cells,
//! reads the same pixels and advances none again, forever: the loop of
//! Figure 6 never ends (without this repair the core stops there and
//! reports it, `LoopEnd::NoProgress`). Causes: visibility cycles, cracks,
//! ties the edge-tie re-pass left unresolved (reference/stability.md §5,
//! rule B; `stiff::cyclic_overlap`).
//!
//! **Repair.** Draw the render list once more, ID and value passes, keeping
//! at every pixel only the fragments of the cell its own ray holds beyond
//! its position (`filtered`), and advance every ray that then sees its own
//! exit face: the GL still finds each intersection. If none advances even
//! then, every remaining ray takes one exact CPU step when that repair is
//! on (`cpu_step`, rule B); what is still left is given up (counted in
//! `FrameStats::stuck_rays`; `stuck_resolutions` counts the iterations).

use super::cpu_step::cpu_step;
use super::edge_ties::RepassBuffers;
use crate::error::Result;
use crate::peel::pass_state::PassState;
use crate::peel::passes::GridPasses;
use crate::peel::rays::Rays;
use crate::peel::rle::ImageRle;
use crate::peel::rule::{step_ray, Step};
use crate::peel::state::{timed, FrameWork, PeelInputs};

/// What the repair did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct NoProgress {
    /// Rays it advanced (the loop goes on when > 0).
    pub advanced: usize,
    /// Rays it gave up on.
    pub given_up: usize,
    /// Cells it drew.
    pub rendered_cells: usize,
    /// Rays the exact CPU step moved on (rule B).
    pub cpu_steps: usize,
}

/// The repair for the active rays of `rle`, which advanced none in an
/// iteration that drew `active_cells`.
#[allow(clippy::too_many_arguments)]
pub fn resolve(
    passes: &mut GridPasses,
    input: &PeelInputs<'_>,
    work: &mut FrameWork<'_>,
    rays: &mut Rays,
    rle: &mut ImageRle,
    active_cells: &[u32],
    scratch: &mut RepassBuffers,
) -> Result<NoProgress> {
    let mut outcome = NoProgress::default();
    timed(&mut work.cpu_time, || {
        scratch.filter.fill(
            passes.ids.len(),
            work.view.depth_tolerance,
            rle.rays().map(|r| &rays.rays[r as usize]),
            |ray| ray.cell,
        );
        // All twelve triangles of every active cell: this pass does not
        // cull, so the CPU cull's list would lack the front faces.
        scratch.list.clear();
        for &cell in active_cells {
            scratch.list.push_cell(input.geometry, cell);
        }
    });
    scratch
        .filter
        .draw(passes, work, &scratch.list, PassState::OWN_CELL)?;
    outcome.rendered_cells = active_cells.len();
    outcome.advanced = timed(&mut work.cpu_time, || {
        let mut advanced = 0;
        for r in rle.rays() {
            if step_ray(&passes.readback(), &work.view, input, rays.get_mut(r)) == Step::Advanced {
                advanced += 1;
            }
        }
        rle.retain(|r| rays.rays[r as usize].is_active());
        advanced
    });
    // Rule B: nothing advanced even in the own-cell pass: every remaining
    // ray takes one exact CPU step, so the iteration advances them all.
    if outcome.advanced == 0 && !rle.is_empty() && input.repairs.cpu_step {
        timed(&mut work.cpu_time, || {
            for r in rle.rays().collect::<Vec<_>>() {
                outcome.cpu_steps += 1;
                if cpu_step(&work.view, input, rays.get_mut(r)) == Step::Advanced {
                    outcome.advanced += 1;
                } else {
                    outcome.given_up += 1;
                }
            }
            rle.retain(|r| rays.rays[r as usize].is_active());
        });
    }
    if outcome.advanced == 0 && !rle.is_empty() {
        outcome.given_up += rays.give_up(rle);
    }
    Ok(outcome)
}
