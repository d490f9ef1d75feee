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
//! along the index axes (`state::watchdog_waits`): the paper's §4.1 bound on
//! iterations for rectilinear grids, so no wait of a well-conditioned scene
//! reaches it and the paper's schedule is unchanged there (it never fires
//! on the datasets at their preset views; the stress table counts it,
//! column `wd`). With it, `state::iteration_bound` = (W + 1)·(6·N + H)
//! holds, so the loop reports an error past that bound (a bug, never a
//! hang). Counted: `FrameStats::watchdog_steps`.

use crate::peel::rays::RayState;

/// Counts one more wait of `ray`; whether it has now waited more than `w`
/// iterations (then it takes the CPU step).
pub fn overdue(ray: &mut RayState, w: u32) -> bool {
    ray.waited += 1;
    ray.waited > w
}
