//! Repair: the watchdog, rule D of reference/stability.md §5. Not in the
//! paper.
//!
//! **Failure.** Nothing in Figure 6 bounds how long a ray waits: a wait that
//! no cycle explains (a ray behind a cell that some broken geometry keeps
//! active) could last for ever, and without a bound on every wait the loop
//! has no stated bound on its iterations.
//!
//! **Repair.** A ray that has waited more than W consecutive iterations
//! takes one exact CPU step (`cpu_step`); without the edge-tie repair, a
//! tied, blind or backward ray's wait counts too (with it those rays never
//! wait: they are re-passed in the same iteration). W = c_i + c_j + c_k, the cells
//! along the index axes ([`watchdog_waits`]): the paper's §4.1 bound on
//! iterations for rectilinear grids, so no wait of a well-conditioned scene
//! reaches it and the paper's schedule is unchanged there (it never fires
//! on the datasets at their preset views; the stress table counts it,
//! column `wd`). With it, [`iteration_bound`] = (W + 1)·(6·N + H)
//! holds, so the loop reports an error past that bound ([`past_bound`]: a
//! bug, never a hang; the core asks `RepairList::bounds_every_wait`). Counted: `FrameStats::watchdog_steps`.

use super::cpu_step::step_exactly;
use super::repair::{Iteration, Repair, Shared};
use crate::error::Error;
use super::RepairKind;
use crate::peel::rays::RayState;
use crate::peel::state::{max_segments, Step};

/// The repair (see the module comment).
pub struct Watchdog;

impl Repair for Watchdog {
    fn kind(&self) -> RepairKind {
        RepairKind::Watchdog
    }

    fn takes(&self, step: Step) -> bool {
        matches!(
            step,
            Step::WaitsFor(_) | Step::Tie | Step::Blind | Step::Backward
        )
    }

    /// Every wait no earlier repair took is counted; an overdue one takes
    /// the exact CPU step (rule D).
    fn take(&mut self, r: u32, step: Step, it: &mut Iteration, sh: &mut Shared) -> bool {
        if !self.takes(step) || !overdue(&mut it.rays.rays[r as usize], it.input.watchdog_waits) {
            return false;
        }
        let taken = step_exactly(it, sh, r, RepairKind::Watchdog);
        it.summary.watchdog_steps += taken;
        true
    }

    fn bounds_every_wait(&self) -> bool {
        true
    }
}

/// Counts one more wait of `ray`; whether it has now waited more than `w`
/// iterations (then it takes the CPU step).
pub fn overdue(ray: &mut RayState, w: u32) -> bool {
    ray.waited += 1;
    ray.waited > w
}

/// The error of a frame past [`iteration_bound`] with the watchdog on: the
/// bound is a theorem then, so past it is a bug, never a hang.
pub fn past_bound(bound: usize, active_rays: usize) -> Error {
    Error::Other(format!(
        "peeling did not finish within its bound of {bound} iterations ({active_rays} rays still \
         active): a broken grid or a bug in the repairs"
    ))
}

/// The stated bound on iterations (stability.md §5): every iteration
/// advances at least one ray by one segment (rule A, or B/C by the CPU
/// step), and with the watchdog every active ray advances at least once in
/// W + 1 iterations, so iterations ≤ (W + 1) · max_r n_r. A line crosses a
/// cell bounded by 12 planar triangles at most 6 times (two triangles per
/// pass), so n_r ≤ 6 · N · (1 + number of its entries ≤ hull triangles);
/// we state it with n_r ≤ 6·N + hull: the cells crossed plus one entry step
/// per hull face.
pub fn iteration_bound(cells: usize, hull_triangles: usize, watchdog_waits: u32) -> usize {
    (watchdog_waits as usize + 1).saturating_mul(max_segments(cells, hull_triangles))
}

/// Rule D's W: the cells along the three index axes (the paper's §4.1
/// bound on iterations for rectilinear grids, the largest Manhattan
/// distance), so no wait of a well-conditioned scene reaches it.
pub fn watchdog_waits(cell_dims: [usize; 3]) -> u32 {
    (cell_dims[0] + cell_dims[1] + cell_dims[2]) as u32
}
