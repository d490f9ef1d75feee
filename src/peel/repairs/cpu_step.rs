//! Repair: the exact CPU step, rules B and C of reference/stability.md §5.
//! Not in the paper.
//!
//! **Failure.** Some rays the GL cannot move on at all:
//!
//! * **C (not beyond).** The ray sees its own cell's exit face *in front of*
//!   its position: a non-convex cell it re-entered (§3.3's "stuck" ray; the
//!   GL_LESS pass shows the cell's first exit again), or a depth tie in a
//!   cell thinner than a depth step.
//! * **B (deadlock).** The filtered own-cell re-pass left it without an
//!   exit (a cell whose faces do not cover its pixel after vertex
//!   snapping, a zero-area face, a cyclic overlap); or no ray advanced in
//!   an iteration even after the own-cell pass (`no_progress`).
//!
//! The watchdog (rule D, `watchdog`) orders the same step.
//! Measurement: reference/stability.md, phase 2, "The exact CPU step" (LOX
//! Post seen straight down its axis: 152 CPU steps in 59,844 rays, 0 given
//! up; 24 were given up without it); on the datasets at their preset views
//! it never runs. Counted: `FrameStats::cpu_steps`, `off_grid_rays`.
//!
//! **Repair.** The reference's peeling step, done for one ray: the ray
//! through the pixel centre (`Camera::pixel_ray`), the watertight test
//! against the 12 triangles of the ray's cell (`raycast`, positions
//! re-centred in f64 on the GL's origin), the exit the nearest back-facing
//! hit at or beyond the ray's distance, the value there by barycentric
//! interpolation (what GL's perspective-correct interpolation computes),
//! the window depth by `Camera::window_depth`; then the same row-17 code
//! as a GL exit (`rule::finish_segment`). Non-convex cells are handled
//! here, by this step, rather than by drawing their tetrahedra
//! (`preprocess::tetra`): on the paper's data no cell is non-convex at the
//! default tolerance, so the tetrahedral GL path would never run, and a ray
//! needs the CPU step only in the iterations where the GL shows it a face
//! behind it. The rays of rule C are held back from row 17 by this repair's
//! hook ([`behind`]); without it they advance as the paper says. The step
//! itself, counted, is [`exact_steps`] (the one loop that counts it).

use super::repair::{Iteration, Repair, Shared};
use super::RepairKind;
use crate::peel::rays::{RayMut, RayState, RayStatus, Rays};
use crate::peel::rule::finish_segment;
use crate::peel::state::{FrameView, OwnExit, PeelInputs, RayRule, Step};
use crate::preprocess::TRIANGLES_PER_CELL;
use crate::raycast::barycentric_value;
use crate::raycast::cells::CellSpace;
use crate::raycast::watertight::RaySpace;

/// The repair (see the module comment).
pub struct CpuStep;

impl Repair for CpuStep {
    fn kind(&self) -> RepairKind {
        RepairKind::CpuStep
    }

    fn hook_rule(&mut self, _reentry: bool, rule: &mut RayRule) {
        rule.hold_back(behind);
    }

    fn takes(&self, step: Step) -> bool {
        step == Step::Behind
    }

    /// Rule C: a ray behind takes the exact CPU step at once.
    fn take(&mut self, r: u32, step: Step, it: &mut Iteration, sh: &mut Shared) -> bool {
        if !self.takes(step) {
            return false;
        }
        let taken = step_exactly(it, sh, r, RepairKind::CpuStep);
        it.summary.cpu_steps += taken;
        true
    }

    /// Rule B: it backs the re-passes.
    fn steps_exactly(&self) -> bool {
        true
    }
}

/// This repair's hold on row 17 (rule C, stability.md §5): the own cell's
/// exit shows *in front of* the ray's position in a non-convex cell (a cell
/// re-entered, §3.3): the GL cannot move the ray on; the exact CPU step
/// does (`Step::Behind`).
pub fn behind(
    exit: OwnExit,
    ray: &RayState,
    view: &FrameView<'_>,
    input: &PeelInputs<'_>,
) -> Option<Step> {
    (exit.depth + view.depth_tolerance < ray.depth
        && input.non_convex.binary_search(&ray.cell).is_ok())
    .then_some(Step::Behind)
}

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

/// The exact CPU step for ray `r`, ordered by `kind` (rule C, or the
/// watchdog's rule D), counted: moved (and logged) or given up. Returns the
/// steps taken (1).
pub fn step_exactly(it: &mut Iteration, sh: &mut Shared, r: u32, kind: RepairKind) -> usize {
    let log = &mut sh.log;
    let n = exact_steps(&it.work.view, it.input, it.rays, [r], |r| log.push(r, kind));
    sh.repaired += n.advanced;
    it.summary.stuck_rays += n.given_up;
    n.taken
}

/// Advances one ray by one exact segment (`Step::Advanced`). A ray whose
/// line misses its cell is looked for in the 26 cells around it, then in
/// every cell; one that is in no cell at its distance leaves the grid
/// there (`RayState::ended_off_grid`).
pub fn cpu_step(view: &FrameView<'_>, input: &PeelInputs<'_>, target: RayMut<'_>) -> Step {
    let ray = *target.state;
    let space = CellSpace {
        mesh: input.mesh,
        positions: input.grid.positions(),
        shift: view.camera.origin,
    };
    let (px, py) = view.grid_xy(ray.pixel as usize);
    let (origin, dir) = view.camera.pixel_ray(px, py);
    let rs = RaySpace::new(origin, dir);
    // Hits a hair before the ray's position (rounding of the GL's depth)
    // still count as ahead: 1e-9 of the depth range.
    let slack = 1e-9 * (view.camera.far - view.camera.near).abs();
    let mut found = space.exit_of(&rs, ray.cell, ray.distance, slack, true);
    // A neighbour cell counts as holding the ray when the ray entered it at
    // or before its distance *as the depth buffer read it*: the GL's entry
    // distance is quantised to a 24-bit depth step, so the containment test
    // allows four such steps (a stricter 1e-9 slack sent rays entering at a
    // snapped hull edge off the grid on their first step).
    let depth_step = 4.0 / f64::from(1u32 << 24);
    let quantised =
        (view
            .camera
            .depth_to_distance(px, py, (f64::from(ray.depth) + depth_step).min(1.0))
            - ray.distance)
            .abs();
    let containment_slack = slack.max(quantised);
    if found.is_none() {
        // The ray's line misses its cell: a rasteriser tie at a grazing
        // edge gave it a neighbour's face earlier. It is in one of the 26
        // cells around: the one it is inside of at its distance (a front
        // hit at or before it, a back hit at or after it), nearest exit
        // ahead of it (not the cell it has just left, whose exit lies a
        // hair behind: that sent rays round a pair of cells).
        found = space.nearest_exit_among(
            space.cells_around(ray.cell),
            &rs,
            ray.distance,
            containment_slack,
        );
    }
    if found.is_none() {
        // Rare (a handful of rays per frame on LOX Post seen down its
        // axis): every cell, O(N) triangle tests.
        found = space.nearest_exit_among(
            0..input.mesh.cell_count() as u32,
            &rs,
            ray.distance,
            containment_slack,
        );
    }
    if found.is_none() {
        // The GL placed the ray on a hull face its exact line does not
        // cross (vertex snapping at a hull edge or corner): the exact line
        // is outside the grid here. It enters (again) at the nearest
        // front-facing hull triangle ahead, as the reference's entry search
        // finds it; the gap between is empty space and adds nothing.
        // Only for a ray that has not crossed a cell yet (the GL's first
        // entry was misplaced), and only with progress: a ray standing on
        // the entry found again, or one already inside the grid and grazing
        // a wall, would cycle here for many iterations (measured: 638,000
        // on LOX Post seen down its axis); those leave the grid below.
        let entry = if ray.visits == 0 {
            space
                .next_hull_entry(&rs, ray.distance - containment_slack)
                .filter(|&(tri, t, _)| {
                    tri != ray.entered_through || t > ray.distance + containment_slack
                })
        } else {
            None
        };
        if let Some((entry, t, bary)) = entry {
            let value = barycentric_value(input.mesh, input.grid.scalars(), entry, bary) as f32;
            let t = t.max(ray.distance);
            let ray = &mut *target.state;
            ray.cell = entry / TRIANGLES_PER_CELL;
            ray.entered_through = entry;
            ray.distance = t;
            ray.depth = (view.camera.window_depth(origin + dir * t) as f32).max(ray.depth);
            ray.value = value;
            ray.waited = 0;
            return Step::Advanced;
        }
    }
    let Some((tri, t, bary)) = found else {
        // No cell holds the ray: its line has left the grid there (a
        // grazing ray the rasteriser kept one face too long). It leaves as
        // through the hull, where it is (its re-entry, if any, is still
        // ahead; or the hull exit of the repair that takes them), counted.
        let ray = &mut *target.state;
        ray.ended_off_grid = true;
        ray.waited = 0;
        match (input.rule.hull_exit, ray.reentry.take()) {
            (Some(leave), _) => leave(ray, ray.distance, ray.depth),
            (None, Some(re)) if re.distance > ray.distance => {
                ray.cell = re.triangle / TRIANGLES_PER_CELL;
                ray.entered_through = re.triangle;
                ray.distance = re.distance;
                ray.depth = re.depth;
                ray.value = re.value;
            }
            (None, _) => ray.status = RayStatus::Exited,
        }
        return Step::Advanced;
    };
    let value = barycentric_value(input.mesh, input.grid.scalars(), tri, bary) as f32;
    let t = t.max(ray.distance);
    let depth = view.camera.window_depth(origin + dir * t) as f32;
    target.state.cell = tri / TRIANGLES_PER_CELL;
    finish_segment(view, input, target, tri, t, depth.max(ray.depth), value)
}
