//! Figure 6 row 17 for one ray: what a ray does with what the last pass
//! showed at its pixel (§3.3).
//!
//! * It sees a triangle of its own cell (Triangle_ID / 12 = Cell_ID): it
//!   integrates from its current (distance, value) to that face's
//!   (distance, value) (§3.4) and moves on to the neighbour through the LUT
//!   (§3.1); through a hull face it takes its re-entry if it has one left
//!   (§3.2), else it is finished. Early ray termination finishes it too.
//! * It sees another cell's triangle, or nothing: it waits (Figure 5's
//!   green rays, blocked by rays that are behind).
//!
//! [`step_ray`] classifies what the ray sees (blind, another cell at or in
//! front of it, another cell beyond it, its own exit at a depth) and says
//! *how* a ray waits ([`Step`]), because some ways of waiting never end on
//! a real grid; what happens to those is the repairs' business
//! (`repairs`), not this rule's. The repairs reach in only through the
//! hooks of `PeelInputs::rule` ([`RayRule`](super::state::RayRule)): a hold on an own-exit
//! sighting (`Step::Backward` for the edge ties, `Step::Behind` for the CPU
//! step) and the way out through the hull (every re-entry). With
//! `RepairSet::NONE` there are none (`RayRule::PAPER`) and this is the
//! paper's rule.

use super::passes::Readback;
use super::rays::{RayMut, RayState, RayStatus, Rays, RunPiece};
use super::rle::ImageRle;
pub use super::state::Step;
use super::state::{FrameView, OwnExit, PeelInputs};
use crate::gl::NO_TRIANGLE;
use crate::preprocess::TRIANGLES_PER_CELL;
use rayon::prelude::*;

/// Row 17 for every ray of the RLE, in parallel over runs of rays (each
/// ray reads its own pixel and changes only itself, so the bits do not
/// depend on the thread count). Returns how many rays advanced; the steps
/// of the others (waits and what the repairs look at) are left in `steps`,
/// in ray order.
pub fn step_all_rays(
    readback: &Readback<'_>,
    view: &FrameView<'_>,
    input: &PeelInputs<'_>,
    rays: &mut Rays,
    rle: &ImageRle,
    steps: &mut Vec<(u32, Step)>,
) -> usize {
    let (advanced, others) = step_pieces(readback, view, input, rays.split_runs(rle.runs()));
    *steps = others;
    advanced
}

/// Row 17 for the rays of `pieces` (runs of rays, in ray order), in
/// parallel: how many advanced, and the steps of the others in ray order.
pub fn step_pieces(
    readback: &Readback<'_>,
    view: &FrameView<'_>,
    input: &PeelInputs<'_>,
    pieces: Vec<RunPiece<'_>>,
) -> (usize, Vec<(u32, Step)>) {
    // Contiguous runs folded per thread, then joined left to right: the
    // order of the rays is kept whatever the split.
    cut_pieces(pieces)
        .into_par_iter()
        .with_max_len(PIECES_PER_TASK)
        .fold(
            || (0usize, Vec::new()),
            |(mut advanced, mut others), (first, states, paths)| {
                let mut paths = paths.map(|p| p.iter_mut());
                for (k, state) in states.iter_mut().enumerate() {
                    let path = paths.as_mut().map(|p| p.next().expect("one path per ray"));
                    match step_ray(readback, view, input, RayMut { state, path }) {
                        Step::Advanced => advanced += 1,
                        step => others.push((first + k as u32, step)),
                    }
                }
                (advanced, others)
            },
        )
        .reduce(
            || (0, Vec::new()),
            |(a, mut left), (b, right)| {
                left.extend(right);
                (a + b, left)
            },
        )
}

/// Row 17's rays are cut into pieces of at most this many rays, and a
/// task steps at most `PIECES_PER_TASK` pieces. A ray's step costs from a
/// pixel read (a waiting ray) to an integration through every piece of the
/// transfer function, and rayon's own split of a few long runs into a few
/// halves left one thread with most of them: measured on LOX Post's
/// Table 1 view at 512², 2 threads stepped only 15 % faster than one.
const RAYS_PER_PIECE: usize = 64;
const PIECES_PER_TASK: usize = 8;

/// `pieces` cut into pieces of at most `RAYS_PER_PIECE` rays, in order.
fn cut_pieces(pieces: Vec<RunPiece<'_>>) -> Vec<RunPiece<'_>> {
    let mut out = Vec::with_capacity(pieces.len());
    for (mut first, mut states, mut paths) in pieces {
        while states.len() > RAYS_PER_PIECE {
            let (head, rest) = std::mem::take(&mut states).split_at_mut(RAYS_PER_PIECE);
            let (head_paths, rest_paths) = match paths.take() {
                Some(p) => {
                    let (a, b) = p.split_at_mut(RAYS_PER_PIECE);
                    (Some(a), Some(b))
                }
                None => (None, None),
            };
            out.push((first, head, head_paths));
            first += RAYS_PER_PIECE as u32;
            states = rest;
            paths = rest_paths;
        }
        out.push((first, states, paths));
    }
    out
}

/// Row 17 for one ray from the last readbacks (`ids/depth/values`): if it
/// sees its own cell's exit face it integrates up to it (§3.4) and moves
/// on through the LUT, or takes its re-entry, or finishes.
pub fn step_ray(
    passes: &Readback<'_>,
    view: &FrameView<'_>,
    input: &PeelInputs<'_>,
    target: RayMut<'_>,
) -> Step {
    let ray: &RayState = target.state;
    let pixel = ray.pixel as usize;
    let seen = passes.id(pixel);
    if seen == NO_TRIANGLE {
        return Step::Blind;
    }
    if seen / TRIANGLES_PER_CELL != ray.cell {
        // A cell this ray already passed lies at or in front of its
        // position: wait for the rays behind (Figure 5). Beyond it, nothing
        // of another cell can be seen in a grid of non-overlapping cells.
        return if passes.depth(pixel) > ray.depth + view.depth_tolerance {
            Step::Tie
        } else {
            Step::WaitsFor(seen / TRIANGLES_PER_CELL)
        };
    }
    // It sees its own cell's exit face. Not in the paper: a repair may hold
    // it back, to move it itself (none with `RayRule::PAPER`).
    let depth = passes.depth(pixel);
    let exit = OwnExit {
        triangle: seen,
        depth,
    };
    for hold in input.rule.hold_backs() {
        if let Some(step) = hold(exit, ray, view, input) {
            return step;
        }
    }
    let (x, y) = view.grid_xy(pixel);
    let depth_distance = view.camera.depth_to_distance(x, y, depth as f64);
    // Depth quantisation can put an exit a hair before the entry of a thin
    // cell: the ray never moves backward.
    let exit_distance = depth_distance.max(ray.distance);
    let exit_value = view.value_at(passes, pixel);
    let exit_depth = depth.max(ray.depth);
    finish_segment(
        view,
        input,
        target,
        seen,
        exit_distance,
        exit_depth,
        exit_value,
    )
}

/// Row 17 once a ray's exit is known (from the GL readback or the CPU
/// step): integrate up to it (§3.4) and move on through the LUT or seam
/// table, take the re-entry, or finish.
#[allow(clippy::too_many_arguments)]
pub fn finish_segment(
    view: &FrameView<'_>,
    input: &PeelInputs<'_>,
    target: RayMut<'_>,
    seen: u32,
    exit_distance: f64,
    exit_depth: f32,
    exit_value: f32,
) -> Step {
    let settings = view.settings;
    let RayMut { state: ray, path } = target;
    ray.stalled = if exit_distance > ray.distance {
        0
    } else {
        ray.stalled + 1
    };
    if view.integrate {
        // §4.2: a segment is never shorter than the minimum length, so thin
        // cells still contribute.
        let end = match view.min_segment_length {
            Some(l) => exit_distance.max(ray.distance + l),
            None => exit_distance,
        };
        ray.integral.integrate_segment(
            ray.distance,
            ray.value as f64,
            end,
            exit_value as f64,
            input.tf,
            &settings,
        );
    }
    ray.visits += 1;
    ray.last_exit = seen;
    if let Some(path) = path {
        path.push(ray.cell);
    }
    // Not in the paper, a bound rather than a rule (it is what makes the
    // loop finite, with or without repairs): a ray with more segments than a
    // line can have in a valid grid is on a neighbour cycle (inverted,
    // overlapping cells: `stiff::folded`); it ends, as the reference's walk
    // ends at its step limit. Likewise a ray that crosses more cells than
    // the grid's Manhattan size W without moving forward (grazing a wall, it
    // goes round the cells of one edge at one distance): measured on LOX
    // Post seen down its axis, where one such ray otherwise ran to the
    // 6N+H cut, 638,000 iterations. Counted (`cycled_rays`).
    if ray.visits as usize > input.max_segments || ray.stalled > input.watchdog_waits {
        ray.status = RayStatus::Exited;
        ray.cycled = true;
        return Step::Advanced;
    }
    // Early ray termination (§3.2/§3.3): the RLE drops the ray.
    if ray.integral.is_opaque(&settings) {
        ray.status = RayStatus::Opaque;
        return Step::Advanced;
    }
    ray.waited = 0;
    match (input.mesh.neighbor_cell(seen), input.rule.hull_exit) {
        // Into the neighbour cell through the LUT (§3.1), or across a seam.
        (Some(next), _) => {
            ray.cell = next;
            ray.entered_through = input.mesh.neighbor_triangle(seen).unwrap_or(NO_TRIANGLE);
            ray.distance = exit_distance;
            ray.depth = exit_depth;
            ray.value = exit_value;
        }
        // Not in the paper: a repair that takes the hull exits decides
        // (every re-entry: the ray leaves the RLE, and the next hull-entry
        // peel looks for a front face beyond this exit).
        (None, Some(leave)) => leave(ray, exit_distance, exit_depth),
        // Out through the hull: the re-entry (§3.2), if one is left and lies
        // beyond this exit, else the ray is done. With the seams off a ray
        // leaving through a seam face re-enters through the face that
        // coincides with it, at the same distance (the depths of the two
        // faces agree up to rounding, so "beyond" cannot decide it).
        (None, None) => match ray.reentry.take() {
            Some(re)
                if re.distance > exit_distance
                    || input.mesh.open_seams.partner_cell(seen)
                        == Some(re.triangle / TRIANGLES_PER_CELL) =>
            {
                ray.cell = re.triangle / TRIANGLES_PER_CELL;
                ray.entered_through = re.triangle;
                ray.distance = re.distance;
                ray.depth = re.depth;
                ray.value = re.value;
            }
            _ => ray.status = RayStatus::Exited,
        },
    }
    Step::Advanced
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Cutting keeps every ray, in order, with its path, and no piece is
    /// longer than `RAYS_PER_PIECE`: a run of 150 rays from ray 10 becomes
    /// 64 + 64 + 22, a short run stays whole.
    #[test]
    fn pieces_are_cut_in_order() {
        let mut rays = Rays::default();
        rays.clear(true);
        for pixel in 0..200 {
            rays.push(RayState::entering(pixel, pixel, 0.0, 0.0, 0.0));
        }
        let runs = [
            crate::peel::rle::Run {
                pixel: 10,
                ray: 10,
                len: 150,
            },
            crate::peel::rle::Run {
                pixel: 170,
                ray: 170,
                len: 5,
            },
        ];
        let pieces = cut_pieces(rays.split_runs(&runs));
        let shape: Vec<(u32, usize, u32)> = pieces
            .iter()
            .map(|(first, states, paths)| {
                assert_eq!(paths.as_ref().map(|p| p.len()), Some(states.len()));
                (*first, states.len(), states[0].pixel)
            })
            .collect();
        assert_eq!(
            shape,
            vec![(10, 64, 10), (74, 64, 74), (138, 22, 138), (170, 5, 170)]
        );
    }
}
