//! The filtered own-cell re-pass, the one means of the edge ties, the wait
//! cycles and the no-progress repair, written once. Not in the paper.
//!
//! **The re-pass** ([`RepassBuffers::own_cell_pass`]) draws some cells once
//! more, ID and value passes, without culling, with a per-pixel cell filter
//! (`filtered`) that keeps at the pixel of each of its rays only the
//! fragments of the ray's own cell beyond its position; then row 17 again
//! for those rays: they see what an exact rasteriser would have shown
//! them, and the GL still finds each intersection. The edge ties and the
//! wait cycles draw it for their rays' own cells ([`repass_queued`], stage
//! 3 of `RepairList`), the no-progress repair for every active cell and ray.
//! A ray it leaves without an exit takes the exact CPU step when that
//! repair is on (rule B of reference/stability.md §5;
//! `cpu_step::exact_steps`, the one counted loop of the CPU step).

use super::filtered::PixelFilter;
use crate::error::Result;
use crate::peel::geometry::TriangleList;
use crate::peel::pass_backend::PassBackend;
use crate::peel::pass_state::PassState;
use crate::peel::rays::Rays;
use crate::peel::rule::step_ray;
use crate::peel::state::{timed, CellSet, FrameWork, PeelInputs, Step};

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
        passes: &mut dyn PassBackend,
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
                (work.view.camera.width, work.view.camera.height),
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
