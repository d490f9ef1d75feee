//! Repair: an iteration that advanced no ray. Not in the paper.
//!
//! **Failure.** If no ray advanced, the next iteration draws the same cells,
//! reads the same pixels and advances none again, forever: the loop of
//! Figure 6 never ends (without this repair the core stops there and
//! reports it, `LoopEnd::NoProgress`). Causes: visibility cycles, cracks,
//! ties the edge-tie re-pass left unresolved (reference/stability.md §5,
//! rule B; `stiff::cyclic_overlap`).
//!
//! **Repair.** Draw the render list once more with the filter that keeps
//! at every pixel only the fragments of the cell its own ray holds beyond
//! its position (the re-pass, `repass`, for every active cell and ray), and
//! advance every ray that then sees its own exit face: the GL still finds
//! each intersection. If none advances even then, every remaining ray
//! takes one exact CPU step when that repair is on (`cpu_step`, rule B);
//! what is still left is given up (counted in `FrameStats::stuck_rays`;
//! `stuck_resolutions` counts the iterations).

use super::cpu_step::{exact_steps, ExactSteps};
use super::repair::{Iteration, Repair, Shared};
use super::repass::Cells;
use crate::error::Result;
use super::RepairKind;
use crate::peel::state::{timed, Step};

/// The repair (see the module comment), and its scratch.
#[derive(Default)]
pub struct NoProgress {
    /// The active rays of the iteration it runs in.
    targets: Vec<u32>,
}

impl Repair for NoProgress {
    fn kind(&self) -> RepairKind {
        RepairKind::NoProgress
    }

    /// It takes no ray in stage 1.
    fn takes(&self, _step: Step) -> bool {
        false
    }

    fn after_repass(&mut self, it: &mut Iteration, sh: &mut Shared) -> Result<()> {
        if sh.advanced + sh.repaired > 0 {
            return Ok(());
        }
        // The RLE is updated before the test, which looks at the rays still
        // active (the re-pass may have given rays up). Only here: the core
        // updates it after the repairs in any case.
        let (rays, rle) = (&*it.rays, &mut *it.rle);
        timed(&mut it.work.cpu_time, || {
            rle.retain(|r| rays.rays[r as usize].is_active())
        });
        if it.rle.is_empty() {
            return Ok(());
        }
        sh.log.snapshot(it.rays, it.rle.rays());
        self.targets.clear();
        self.targets.extend(it.rle.rays());
        let (drawn, mut advanced) = sh.scratch.own_cell_pass(
            it.passes,
            it.input,
            it.work,
            it.rays,
            &self.targets,
            Cells::These(&it.buffers.active_cells),
        )?;
        let (rays, rle) = (&mut *it.rays, &mut *it.rle);
        let (view, input, left) = (&it.work.view, it.input, &sh.scratch.left);
        let fallback = sh.exact_fallback;
        let exact = timed(&mut it.work.cpu_time, || {
            rle.retain(|r| rays.rays[r as usize].is_active());
            // Rule B: nothing advanced even in the own-cell pass: every
            // remaining ray (all it left) takes one exact CPU step, so the
            // iteration advances them all.
            if advanced > 0 || rle.is_empty() || !fallback {
                return ExactSteps::default();
            }
            let exact = exact_steps(view, input, rays, left.iter().copied(), |_| {});
            rle.retain(|r| rays.rays[r as usize].is_active());
            exact
        });
        advanced += exact.advanced;
        let mut given_up = exact.given_up;
        if advanced == 0 && !it.rle.is_empty() {
            given_up += it.rays.give_up(it.rle);
        }
        sh.log.log_moved(it.rays, |_| RepairKind::NoProgress);
        sh.repaired += advanced;
        let summary = &mut *it.summary;
        summary.stuck_resolutions += 1;
        summary.stuck_rays += given_up;
        summary.rendered_cells += drawn;
        summary.cpu_steps += exact.taken;
        Ok(())
    }

    fn bytes(&self) -> usize {
        4 * self.targets.capacity()
    }
}
