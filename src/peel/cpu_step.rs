//! The exact CPU step (issue 6, rules B–D of reference/stability.md §5):
//! one segment of one ray computed in f64 instead of read from the GL,
//! for the rays the rasteriser cannot move on.
//!
//! Not in the paper. The GL loop hands a ray here only when the GL's
//! answer cannot advance it:
//!
//! * **C (not beyond).** The ray sees its own cell's exit face *in front of*
//!   its position: a non-convex cell it re-entered (§3.3's "stuck" ray; the
//!   GL_LESS pass shows the cell's first exit again), or a depth tie in a
//!   cell thinner than a depth step.
//! * **B (deadlock).** The filtered own-cell re-pass left it without an
//!   exit (a cell whose faces do not cover its pixel after vertex
//!   snapping, a zero-area face, a cyclic overlap).
//! * **D (watchdog).** It has waited more iterations than the grid's
//!   Manhattan size (see `peeling::watchdog_waits`).
//!
//! The step is the reference's peeling step, done for one ray: the ray
//! through the pixel centre (`Camera::pixel_ray`), the watertight test
//! against the 12 triangles of the ray's cell (positions re-centred in f64
//! on the GL's origin), the exit the nearest back-facing hit at or beyond
//! the ray's distance, the value there by barycentric interpolation (what
//! GL's perspective-correct interpolation computes), the window depth by
//! `Camera::window_depth`. Non-convex cells are handled here, by this step,
//! rather than by drawing their tetrahedra (`preprocess::tetra`): on the
//! paper's data no cell is non-convex at the default tolerance, so the
//! tetrahedral GL path would never run, and a ray needs the CPU step only
//! in the iterations where the GL shows it a face behind it.

use super::peeling::{finish_segment, PeelInputs, Step};
use super::rays::{RayMut, RayStatus};
use super::FrameView;
use crate::preprocess::TRIANGLES_PER_CELL;
use crate::reference::watertight::{intersect, Facing, RaySpace};

/// Advances ray `r` by one exact segment (`Step::Advanced`). A ray whose
/// line misses its cell is looked for in the 26 cells around it, then in
/// every cell; one that is in no cell at its distance leaves the grid
/// there (`RayState::ended_off_grid`).
pub fn cpu_step(view: &FrameView<'_>, input: &PeelInputs<'_>, target: RayMut<'_>) -> Step {
    let ray = *target.state;
    let (px, py) = view.grid_xy(ray.pixel as usize);
    let (origin, dir) = view.camera.pixel_ray(px, py);
    let rs = RaySpace::new(origin, dir);
    // Hits a hair before the ray's position (rounding of the GL's depth)
    // still count as ahead: 1e-9 of the depth range.
    let slack = 1e-9 * (view.camera.far - view.camera.near).abs();
    let mut found = exit_of(input, view, &rs, ray.cell, ray.distance, slack, true);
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
        // hit at or before it, a back hit at or after it), nearest exit.
        let [ci, cj, ck] = input.mesh.lattice.cell_coords(ray.cell);
        let dims = input.mesh.lattice.cells;
        let around = (0..27).filter_map(|n| {
            let (i, j, k) = (ci + n % 3, cj + (n / 3) % 3, ck + n / 9);
            // (i, j, k) − 1 is the neighbour; skip those off the lattice.
            let inside = (1..=dims[0]).contains(&i)
                && (1..=dims[1]).contains(&j)
                && (1..=dims[2]).contains(&k);
            inside.then(|| input.mesh.lattice.cell_id(i - 1, j - 1, k - 1))
        });
        found = nearest_exit_among(
            around.filter(|&c| c != ray.cell),
            input,
            view,
            &rs,
            ray.distance,
            containment_slack,
        );
    }
    if found.is_none() {
        // Rare (a handful of rays per frame on LOX Post seen down its
        // axis): every cell, O(N) triangle tests.
        found = nearest_exit_among(
            0..input.mesh.cell_count() as u32,
            input,
            view,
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
            next_hull_entry(input, view, &rs, ray.distance - containment_slack).filter(
                |&(tri, t, _)| tri != ray.entered_through || t > ray.distance + containment_slack,
            )
        } else {
            None
        };
        if let Some((entry, t, bary)) = entry {
            let scalars = input.grid.scalars();
            let nodes = input.mesh.triangle_nodes(entry);
            let value = (0..3)
                .map(|k| bary[k] * scalars[nodes[k]] as f64)
                .sum::<f64>() as f32;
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
        // through the hull (its re-entry, if any, is still ahead), counted.
        let ray = &mut *target.state;
        ray.ended_off_grid = true;
        ray.waited = 0;
        match ray.reentry.take() {
            Some(re) if !input.all_reentries && re.distance > ray.distance => {
                ray.cell = re.triangle / TRIANGLES_PER_CELL;
                ray.entered_through = re.triangle;
                ray.distance = re.distance;
                ray.depth = re.depth;
                ray.value = re.value;
            }
            _ => {
                ray.status = RayStatus::Exited;
                ray.seeking_entry = input.all_reentries;
            }
        }
        return Step::Advanced;
    };
    let scalars = input.grid.scalars();
    let nodes = input.mesh.triangle_nodes(tri);
    let value = (0..3)
        .map(|k| bary[k] * scalars[nodes[k]] as f64)
        .sum::<f64>() as f32;
    let t = t.max(ray.distance);
    let depth = view.camera.window_depth(origin + dir * t) as f32;
    target.state.cell = tri / TRIANGLES_PER_CELL;
    finish_segment(view, input, target, tri, t, depth.max(ray.depth), value)
}

/// The exit of `cell` for the ray at distance `from`: the nearest
/// back-facing hit at or beyond it; with `own` (the ray's own cell), if
/// rounding put every exit a hair before, the last one (the reference's
/// rule); otherwise the cell must contain the ray there (a front hit at or
/// before `from`).
fn exit_of(
    input: &PeelInputs<'_>,
    view: &FrameView<'_>,
    rs: &RaySpace,
    cell: u32,
    from: f64,
    slack: f64,
    own: bool,
) -> Option<(u32, f64, [f64; 3])> {
    let positions = input.grid.positions();
    let shift = view.camera.origin;
    let mut best: Option<(u32, f64, [f64; 3])> = None;
    let mut last: Option<(u32, f64, [f64; 3])> = None;
    let mut entered = false;
    for rel in 0..TRIANGLES_PER_CELL {
        let tri = cell * TRIANGLES_PER_CELL + rel;
        let nodes = input.mesh.triangle_nodes(tri);
        let v = nodes.map(|n| rs.vertex(positions[n] - shift));
        let Some(hit) = intersect(v[0], v[1], v[2]) else {
            continue;
        };
        if hit.facing == Facing::Front {
            entered |= hit.t <= from + slack;
            continue;
        }
        if hit.t + slack < from {
            if last.is_none_or(|(_, t, _)| hit.t > t) {
                last = Some((tri, hit.t, hit.bary));
            }
        } else if best.is_none_or(|(_, t, _)| hit.t < t) {
            best = Some((tri, hit.t, hit.bary));
        }
    }
    if own {
        best.or(last)
    } else if entered {
        best
    } else {
        None
    }
}

/// The nearest front-facing hull triangle the ray crosses at or beyond
/// `from`: where a ray the GL misplaced at a hull edge really enters.
fn next_hull_entry(
    input: &PeelInputs<'_>,
    view: &FrameView<'_>,
    rs: &RaySpace,
    from: f64,
) -> Option<(u32, f64, [f64; 3])> {
    let positions = input.grid.positions();
    let shift = view.camera.origin;
    let mut best: Option<(u32, f64, [f64; 3])> = None;
    for tri in input.mesh.hull_triangles() {
        let nodes = input.mesh.triangle_nodes(tri);
        let v = nodes.map(|n| rs.vertex(positions[n] - shift));
        let Some(hit) = intersect(v[0], v[1], v[2]) else {
            continue;
        };
        if hit.facing == Facing::Front && hit.t >= from && best.is_none_or(|(_, t, _)| hit.t < t) {
            best = Some((tri, hit.t, hit.bary));
        }
    }
    best
}

/// Among `cells`, the one that holds the ray at distance `from` (entered at
/// or before it) with the nearest exit beyond it.
fn nearest_exit_among(
    cells: impl Iterator<Item = u32>,
    input: &PeelInputs<'_>,
    view: &FrameView<'_>,
    rs: &RaySpace,
    from: f64,
    slack: f64,
) -> Option<(u32, f64, [f64; 3])> {
    cells
        .filter_map(|cell| exit_of(input, view, rs, cell, from, slack, false))
        .fold(None, |best: Option<(u32, f64, [f64; 3])>, hit| match best {
            Some(b) if b.1 <= hit.1 => Some(b),
            _ => Some(hit),
        })
}
