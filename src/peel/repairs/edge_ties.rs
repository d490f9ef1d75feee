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
//! more with the filter that keeps at a filtered pixel only the fragments of
//! its ray's cell beyond its position (the re-pass, `repass`); the rays then
//! see what an exact rasteriser would have shown them, their own exit face,
//! and advance as the paper says. The rays on a wait cycle (`wait_cycles`)
//! join the same re-pass. A ray the re-pass shows nothing either takes the
//! exact CPU step when that repair is on (rule B), else it is given up. The
//! backward rays are held back from row 17 by this repair's hook
//! ([`backward`]); without it they advance as the paper says. Counted:
//! `FrameStats::edge_tie_rays`, `edge_tie_passes` (re-passes).

use super::repair::{Iteration, Repair, Shared};
use crate::gl::NO_TRIANGLE;
use super::RepairKind;
use crate::peel::rays::RayState;
use crate::peel::state::{FrameView, OwnExit, PeelInputs, RayRule, Step};

/// The repair (see the module comment).
pub struct EdgeTies;

impl Repair for EdgeTies {
    fn kind(&self) -> RepairKind {
        RepairKind::EdgeTie
    }

    fn hook_rule(&mut self, _reentry: bool, rule: &mut RayRule) {
        rule.hold_back(backward);
    }

    fn takes(&self, step: Step) -> bool {
        matches!(step, Step::Tie | Step::Blind | Step::Backward)
    }

    /// The tied, blind and backward rays go to this iteration's re-pass.
    fn take(&mut self, r: u32, step: Step, it: &mut Iteration, sh: &mut Shared) -> bool {
        if !self.takes(step) {
            return false;
        }
        sh.queue_for_repass(r, RepairKind::EdgeTie);
        it.summary.edge_tie_rays += 1;
        true
    }
}

/// This repair's hold on row 17: the ray's own exit leads straight back
/// into the cell it came from, without depth progress (a face seen
/// edge-on): `Step::Backward`, for the re-pass.
pub fn backward(
    exit: OwnExit,
    ray: &RayState,
    view: &FrameView<'_>,
    input: &PeelInputs<'_>,
) -> Option<Step> {
    let returns = ray.entered_through != NO_TRIANGLE && {
        let back = input.mesh.neighbor_cell(ray.entered_through);
        back.is_some() && input.mesh.neighbor_cell(exit.triangle) == back
    };
    (returns && exit.depth <= ray.depth + view.depth_tolerance).then_some(Step::Backward)
}
