//! Repair: edge ties, and the filtered re-pass of the rays' own cells. Not
//! in the paper; it keeps the GL as the source of every intersection.
//!
//! **Failure.** A ray legitimately waits for a cell it has already passed
//! (Figure 5's green rays): that cell's exit face lies at or in front of the
//! ray's own position. A face of *another* cell seen *beyond* the ray's
//! position cannot exist in a grid of non-overlapping convex cells: the
//! pixel centre lies within the vertex snapping (1/256 px) of an edge that
//! the ray's true exit face shares with a neighbouring active cell's back
//! face, and the fill rule gave the pixel to the neighbour. Waiting on it
//! deadlocks (the neighbour's rays wait for this ray's cell, whose exit
//! face coincides with their entry). Measured at 256² with the presets
//! (stability phase 1): Blunt Fin 28 such rays, LOX Post 74, Neghip 165.
//! Without any repair (`render --literal --dataset X`, default views, 256²)
//! the loop deadlocks: Blunt Fin stops at iteration 72 with 4,176 of its
//! 19,077 rays (22 %) unfinished, LOX Post at 122 with 60,491 of 63,665
//! (95 %), Neghip at 77 with 42,048 of 42,801 (98 %); with the default
//! repairs every ray finishes (tests/pinned_renders.rs). Two more kinds of
//! rays could never move on their own: *blind* rays, which see nothing at
//! all although their own cell was drawn (a tie put them into a cell that
//! does not cover their pixel), and *backward* rays, whose own exit leads
//! straight back into the cell they came from without depth progress (a
//! face seen edge-on; reference/stability.md phase 2 §1:
//! `stiff::dented_interior`, 32 rays at 8° elevation).
//!
//! **Repair.** In the same iteration, draw only those rays' own cells once
//! more, ID and value passes, without culling, with a per-pixel cell filter
//! that keeps at a filtered pixel only the fragments of its ray's cell
//! beyond its position (`filtered`); the rays then see what an exact
//! rasteriser would have shown them, their own exit face, and advance as
//! the paper says. The rays on a wait cycle (`wait_cycles`) join the same
//! re-pass. A ray the re-pass shows nothing either takes the exact CPU
//! step when that repair is on (rule B), else it is given up. Counted:
//! `FrameStats::edge_tie_rays`, `edge_tie_passes` (re-passes).

use super::cpu_step::cpu_step;
use super::filtered::PixelFilter;
use crate::error::Result;
use crate::peel::geometry::TriangleList;
use crate::peel::pass_state::PassState;
use crate::peel::passes::GridPasses;
use crate::peel::rays::{RayStatus, Rays};
use crate::peel::rule::{step_ray, Step};
use crate::peel::state::{timed, CellSet, FrameWork, PeelInputs};

/// What a re-pass did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Repass {
    pub advanced: usize,
    pub rendered_cells: usize,
    /// Rays that saw nothing even in their own cell, and whose exact CPU
    /// step (if on) found no exit either: given up.
    pub given_up: usize,
    /// Rays the exact CPU step moved on (rule B).
    pub cpu_steps: usize,
}

/// Scratch of the re-pass, reused from iteration to iteration.
#[derive(Default)]
pub struct RepassBuffers {
    pub cells: Vec<u32>,
    pub list: TriangleList,
    pub filter: PixelFilter,
}

impl RepassBuffers {
    pub fn bytes(&self) -> usize {
        4 * self.cells.capacity() + self.list.bytes() + self.filter.bytes()
    }
}

/// The re-pass (see the module comment) for the rays `ties`.
#[allow(clippy::too_many_arguments)]
pub fn repass(
    passes: &mut GridPasses,
    input: &PeelInputs<'_>,
    work: &mut FrameWork<'_>,
    rays: &mut Rays,
    cell_set: &mut CellSet,
    ties: &[u32],
    scratch: &mut RepassBuffers,
) -> Result<Repass> {
    timed(&mut work.cpu_time, || {
        cell_set.collect(rays, ties.iter().copied(), &mut scratch.cells);
        scratch.list.clear();
        for &cell in &scratch.cells {
            scratch.list.push_cell(input.geometry, cell);
        }
        scratch.filter.fill(
            passes.ids.len(),
            work.view.depth_tolerance,
            ties.iter().map(|&r| &rays.rays[r as usize]),
            |ray| ray.cell,
        );
    });
    scratch
        .filter
        .draw(passes, work, &scratch.list, PassState::OWN_CELL)?;
    // Only the tied rays read this pass: every other pixel was unfiltered
    // and saw just the few tie cells.
    let mut outcome = Repass {
        rendered_cells: scratch.cells.len(),
        ..Repass::default()
    };
    timed(&mut work.cpu_time, || {
        for &r in ties {
            match step_ray(&passes.readback(), &work.view, input, rays.get_mut(r)) {
                Step::Advanced => outcome.advanced += 1,
                // Filtered, the pixel shows its own cell or nothing: rule B,
                // the exact CPU step (or give up when it is off).
                _ if input.repairs.cpu_step => {
                    outcome.cpu_steps += 1;
                    if cpu_step(&work.view, input, rays.get_mut(r)) == Step::Advanced {
                        outcome.advanced += 1;
                    } else {
                        outcome.given_up += 1;
                    }
                }
                _ => {
                    rays.rays[r as usize].status = RayStatus::Stuck;
                    outcome.given_up += 1;
                }
            }
        }
    });
    Ok(outcome)
}
