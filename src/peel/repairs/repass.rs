//! The two means the repairs share, each written once: the filtered
//! own-cell re-pass, and the exact CPU step that backs it (rule B of
//! reference/stability.md §5). Not in the paper.
//!
//! **The re-pass** ([`RepassBuffers::own_cell_pass`]) draws some cells once
//! more, ID and value passes, without culling, with a per-pixel cell filter
//! (`filtered`) that keeps at the pixel of each of its rays only the
//! fragments of the ray's own cell beyond its position; then row 17 again
//! for those rays: they see what an exact rasteriser would have shown
//! them, and the GL still finds each intersection. The edge ties and the
//! wait cycles draw it for their rays' own cells ([`repass_queued`], stage
//! 3 of `RepairList`), the no-progress repair for every active cell and ray.
//!
//! **The exact CPU step** ([`exact_steps`], `cpu_step`) moves the rays the
//! GL cannot: those the re-pass leaves without an exit (when the CPU-step
//! repair is on), the rays behind (rule C) and the overdue waits (rule D).

use super::cpu_step::cpu_step;
use super::filtered::PixelFilter;
use super::{Iteration, Shared};
use crate::error::Result;
use crate::peel::geometry::TriangleList;
use crate::peel::pass_state::PassState;
use crate::peel::passes::GridPasses;
use crate::peel::rays::{RayStatus, Rays};
use crate::peel::rule::step_ray;
use crate::peel::state::{timed, CellSet, FrameView, FrameWork, PeelInputs, Step};

/// What the exact CPU steps of some rays did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ExactSteps {
    /// Steps taken (one per ray).
    pub taken: usize,
    /// Rays moved on.
    pub advanced: usize,
    /// Rays for which it found no exit (given up).
    pub given_up: usize,
}

/// The exact CPU step (`cpu_step`) for each ray of `targets`, in order,
/// counted; `moved(r)` for each ray it advanced.
pub fn exact_steps(
    view: &FrameView<'_>,
    input: &PeelInputs<'_>,
    rays: &mut Rays,
    targets: impl IntoIterator<Item = u32>,
    mut moved: impl FnMut(u32),
) -> ExactSteps {
    let mut n = ExactSteps::default();
    for r in targets {
        n.taken += 1;
        if cpu_step(view, input, rays.get_mut(r)) == Step::Advanced {
            n.advanced += 1;
            moved(r);
        } else {
            n.given_up += 1;
        }
    }
    n
}

/// The cells a re-pass draws.
pub enum Cells<'c> {
    /// The own cells of its rays (collected with this set).
    OwnCells(&'c mut CellSet),
    /// These (every active cell).
    These(&'c [u32]),
}

/// Scratch of the re-pass, reused from iteration to iteration.
#[derive(Default)]
pub struct RepassBuffers {
    cells: Vec<u32>,
    list: TriangleList,
    pub filter: PixelFilter,
    /// The rays the last re-pass did not advance, in order.
    pub left: Vec<u32>,
}

impl RepassBuffers {
    pub fn bytes(&self) -> usize {
        4 * (self.cells.capacity() + self.left.capacity()) + self.list.bytes() + self.filter.bytes()
    }

    /// The re-pass (see the module comment) of `cells` for the rays
    /// `targets`: returns (cells drawn, rays advanced); the rays it did not
    /// advance are left in `self.left`.
    pub fn own_cell_pass(
        &mut self,
        passes: &mut GridPasses,
        input: &PeelInputs<'_>,
        work: &mut FrameWork<'_>,
        rays: &mut Rays,
        targets: &[u32],
        cells: Cells<'_>,
    ) -> Result<(usize, usize)> {
        let drawn = timed(&mut work.cpu_time, || {
            let cells = match cells {
                Cells::OwnCells(set) => {
                    set.collect(rays, targets.iter().copied(), &mut self.cells);
                    &self.cells[..]
                }
                Cells::These(cells) => cells,
            };
            // All twelve triangles of every cell: this pass does not cull,
            // so the CPU cull's list would lack the front faces.
            self.list.clear();
            for &cell in cells {
                self.list.push_cell(input.geometry, cell);
            }
            self.filter.fill(
                passes.ids.len(),
                work.view.depth_tolerance,
                targets.iter().map(|&r| &rays.rays[r as usize]),
                |ray| ray.cell,
            );
            cells.len()
        });
        self.filter
            .draw(passes, work, &self.list, PassState::OWN_CELL)?;
        // Only the target rays read this pass: every other pixel was
        // unfiltered and saw just the few cells drawn.
        let advanced = timed(&mut work.cpu_time, || {
            self.left.clear();
            let mut advanced = 0;
            for &r in targets {
                if step_ray(&passes.readback(), &work.view, input, rays.get_mut(r))
                    == Step::Advanced
                {
                    advanced += 1;
                } else {
                    self.left.push(r);
                }
            }
            advanced
        });
        Ok((drawn, advanced))
    }
}

/// Stage 3 of `RepairList`: the re-pass of the rays the edge ties and the
/// wait cycles queued, their own cells drawn once. Filtered, a pixel shows
/// its own cell or nothing: a ray it leaves without an exit takes the exact
/// CPU step when that repair is on (rule B), else it is given up. Counted:
/// `edge_tie_passes` (the re-passes), the cells drawn, the CPU steps.
pub fn repass_queued(it: &mut Iteration<'_, '_, '_>, sh: &mut Shared) -> Result<()> {
    sh.log.snapshot(it.rays, sh.queue.iter().copied());
    let (drawn, advanced) = sh.scratch.own_cell_pass(
        it.passes,
        it.input,
        it.work,
        it.rays,
        &sh.queue,
        Cells::OwnCells(&mut it.buffers.cells),
    )?;
    let left = &sh.scratch.left;
    let fallback = sh.exact_fallback;
    let exact = timed(&mut it.work.cpu_time, || {
        if fallback {
            exact_steps(
                &it.work.view,
                it.input,
                it.rays,
                left.iter().copied(),
                |_| {},
            )
        } else {
            for &r in left {
                it.rays.rays[r as usize].status = RayStatus::Stuck;
            }
            ExactSteps {
                given_up: left.len(),
                ..ExactSteps::default()
            }
        }
    });
    let queued_by = &sh.queued_by;
    sh.log.log_moved(it.rays, |k| queued_by[k]);
    sh.repaired += advanced + exact.advanced;
    let summary = &mut *it.summary;
    summary.edge_tie_passes += 1;
    summary.rendered_cells += drawn;
    summary.stuck_rays += exact.given_up;
    summary.cpu_steps += exact.taken;
    Ok(())
}
