//! The schedule oracle: the GL peeling loop (§3.3, Figure 6 rows 10–19)
//! simulated exactly on the reference's per-ray cell sequences, predicting
//! how many iterations the GL path takes and how many cells it draws.
//!
//! The GL loop, as the oracle models it:
//!
//! - After the entry passes (rows 1–9) every ray holds its entry cell.
//! - One *iteration* (rows 12–18): the active cells — every cell some ray
//!   holds — are drawn with front-face culling and GL_LESS, so each pixel
//!   shows the nearest back face among the active cells along its ray. A ray
//!   advances iff that face is its own cell's, i.e. iff no cell earlier on
//!   its line is active. (Earlier cells are exactly the crossings before the
//!   held one in the ray's path: for convex cells a ray meets the back face
//!   of a cell iff it crosses the cell, and exit distances grow along the
//!   path. Crossings of runs that the GL skips still count: those cells are
//!   on the line and block just the same.) An advancing ray moves to the
//!   next integrated crossing — the neighbour cell, or its re-entry cell in
//!   the same iteration — or leaves: it left the hull with no re-entry, or
//!   reached the termination opacity. A ray that does not advance waits.
//! - The loop runs while any cell is active. The first iteration therefore
//!   draws the entry cells; `iterations` is the number of times rows 12–18
//!   run. `rendered_cells` sums the active cells over iterations (Table 1's
//!   "# Rendered cells"); `distinct_cells` counts cells drawn at least once.
//!
//! For an exact prediction with early termination, render the paths with the
//! same re-entry rule as the GL (`Reentry::GlSingle`): where a ray stops
//! depends on what it integrated. `OracleOptions::runs` can re-select runs
//! from paths rendered with another rule; the termination points then stay
//! those of the rendering.

use super::traverse::{Reentry, INSIDE_START};
use super::{RayPath, ReferenceMode, ReferenceOptions};
use crate::error::Result;
use crate::frame::FrameConfig;
use crate::grid::CurvilinearGrid;
use crate::preprocess::PeelingMesh;
use crate::scene::TransferFunction;
use serde::Serialize;

/// How the oracle reads the paths.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct OracleOptions {
    /// `None`: integrate the crossings the rendering followed. `Some(rule)`:
    /// re-select runs — `All` every entry, `GlSingle` the first and the last
    /// (the GL's GL_LESS / GL_GREATER pair), `FirstOnly` the first.
    pub runs: Option<Reentry>,
}

impl OracleOptions {
    /// Follow the paths as rendered.
    pub fn as_rendered() -> Self {
        OracleOptions { runs: None }
    }
    /// The GL loop's single re-entry.
    pub fn gl() -> Self {
        OracleOptions {
            runs: Some(Reentry::GlSingle),
        }
    }
    /// Every re-entry (what a software entry list would do).
    pub fn all_entries() -> Self {
        OracleOptions {
            runs: Some(Reentry::All),
        }
    }
}

/// The predicted schedule of one frame.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Schedule {
    pub iterations: usize,
    pub rendered_cells: usize,
    pub distinct_cells: usize,
    /// |active cells| in each iteration (its sum is `rendered_cells`).
    pub active_per_iteration: Vec<usize>,
    /// Rays that advanced in each iteration.
    pub advanced_per_iteration: Vec<usize>,
    /// Rays that held a cell at the start.
    pub rays: usize,
    /// Sum over iterations of rays that waited.
    pub waits: u64,
    /// The most cells one ray integrated: a lower bound of `iterations`.
    pub longest_ray: usize,
    /// Rays still holding a cell when an iteration advanced none (a cycle in
    /// the visibility order: the GL loop would never end). 0 normally.
    pub deadlocked_rays: usize,
}

/// The oracle's schedule of one frame, as `render --reference` counts it:
/// the reference traced with the GL run's re-entry rule (`reentry`:
/// `Reentry::GlSingle` for the default GL loop), sampled as the GL
/// samples, so that its rays terminate where the GL's do, and its paths
/// simulated as rendered.
pub fn predict(
    grid: &CurvilinearGrid,
    mesh: &PeelingMesh,
    tf: &TransferFunction,
    config: &FrameConfig,
    reentry: Reentry,
) -> Result<Schedule> {
    let options = ReferenceOptions::new(ReferenceMode::Sampled).with_reentry(reentry);
    let frame = super::render_with(grid, mesh, tf, config, &options)?;
    Ok(simulate(&frame.paths, &OracleOptions::as_rendered()))
}

/// How far the GL's rasteriser may move a ray against a cell edge, in
/// pixels: llvmpipe snaps vertices to 1/256 px (SUBPIXEL_BITS = 8; the
/// headless-GL notes), so near an edge the GL may decide as if the pixel
/// centre lay that much to either side.
pub const SNAP_PX: f64 = 1.0 / 256.0;

/// The least and the greatest of the oracle's counts (`predict`) for
/// `config` with every ray moved by `SNAP_PX` in eight directions (the
/// camera panned: ±x, ±y and the diagonals) and unmoved. Where the paper's
/// schedule is well conditioned they are all one number; where a ray
/// crosses a cell corner for less than a snapping's width and its waits
/// decide the frame's last iterations, they spread, and a GL count within
/// that spread is the same schedule decided the other way at an edge.
pub fn snapping_spread(
    grid: &CurvilinearGrid,
    mesh: &PeelingMesh,
    tf: &TransferFunction,
    config: &FrameConfig,
    reentry: Reentry,
) -> Result<(usize, usize)> {
    let d = std::f64::consts::FRAC_1_SQRT_2;
    let directions = [
        (0.0, 0.0),
        (1.0, 0.0),
        (-1.0, 0.0),
        (0.0, 1.0),
        (0.0, -1.0),
        (d, d),
        (-d, d),
        (d, -d),
        (-d, -d),
    ];
    let mut range = (usize::MAX, 0);
    for (dx, dy) in directions {
        let mut moved = config.clone();
        moved.camera = config
            .camera
            .pan_pixels(dx * SNAP_PX, dy * SNAP_PX, config.height);
        let n = predict(grid, mesh, tf, &moved, reentry)?.iterations;
        range = (range.0.min(n), range.1.max(n));
    }
    Ok(range)
}

/// Simulates the GL peeling loop on the paths (index = pixel, `None` = a ray
/// that crossed no cell).
pub fn simulate(paths: &[Option<RayPath>], options: &OracleOptions) -> Schedule {
    // Flatten: every crossing's cell, whether it is integrated, and the
    // range of each ray.
    let mut cells: Vec<u32> = Vec::new();
    let mut followed: Vec<bool> = Vec::new();
    let mut rays: Vec<(usize, usize)> = Vec::new();
    for path in paths.iter().flatten() {
        let begin = cells.len();
        let first_entry = path.crossings.first().map(|c| c.entry);
        let last_entry = path.entries.checked_sub(1).map(|e| e as u16);
        for c in &path.crossings {
            let first = Some(c.entry) == first_entry;
            let f = match options.runs {
                None => c.followed,
                Some(Reentry::All) => true,
                Some(Reentry::FirstOnly) => first,
                Some(Reentry::GlSingle) => {
                    first || (c.entry != INSIDE_START && Some(c.entry) == last_entry)
                }
            };
            cells.push(c.cell);
            followed.push(f);
        }
        rays.push((begin, cells.len()));
    }
    let cell_count = cells.iter().map(|&c| c as usize + 1).max().unwrap_or(0);

    // pending[c]: integrated crossings of c not yet completed. A cell with
    // none left is never active again and can be skipped for good.
    let mut pending = vec![0u32; cell_count];
    for (c, &f) in cells.iter().zip(&followed) {
        if f {
            pending[*c as usize] += 1;
        }
    }
    let next_followed = |from: usize, end: usize| (from..end).find(|&i| followed[i]);

    // Ray state: the held crossing, and the start of the not-yet-cleared
    // prefix of its line.
    struct Ray {
        held: usize,
        end: usize,
        scan: usize,
    }
    let mut held = vec![0u32; cell_count];
    let mut active: Vec<Ray> = Vec::new();
    let mut schedule = Schedule::default();
    for &(begin, end) in &rays {
        let n = followed[begin..end].iter().filter(|&&f| f).count();
        schedule.longest_ray = schedule.longest_ray.max(n);
        if let Some(h) = next_followed(begin, end) {
            held[cells[h] as usize] += 1;
            active.push(Ray {
                held: h,
                end,
                scan: begin,
            });
        }
    }
    schedule.rays = active.len();

    let mut stamp = vec![0usize; cell_count];
    let mut ever = vec![false; cell_count];
    let mut advance = Vec::new();
    while !active.is_empty() {
        // Rows 12–16: draw the active cells.
        let iteration = schedule.iterations + 1;
        let mut drawn = 0;
        for r in &active {
            let c = cells[r.held] as usize;
            if stamp[c] != iteration {
                stamp[c] = iteration;
                drawn += 1;
                ever[c] = true;
            }
        }
        schedule.iterations = iteration;
        schedule.rendered_cells += drawn;
        schedule.active_per_iteration.push(drawn);

        // Row 17: which rays see their own cell's exit (nearest active back
        // face on their line).
        advance.clear();
        for r in active.iter_mut() {
            while r.scan < r.held && pending[cells[r.scan] as usize] == 0 {
                r.scan += 1;
            }
            let nearest = (r.scan..=r.held)
                .find(|&i| held[cells[i] as usize] > 0)
                .expect("the held cell itself is active");
            advance.push(cells[nearest] == cells[r.held]);
        }
        // Row 18: advance, leave, or wait.
        let mut moved = 0;
        let mut k = 0;
        active.retain_mut(|r| {
            let go = advance[k];
            k += 1;
            if !go {
                return true;
            }
            moved += 1;
            let c = cells[r.held] as usize;
            held[c] -= 1;
            pending[c] -= 1;
            match next_followed(r.held + 1, r.end) {
                Some(n) => {
                    r.held = n;
                    held[cells[n] as usize] += 1;
                    true
                }
                None => false,
            }
        });
        schedule.advanced_per_iteration.push(moved);
        schedule.waits += (advance.len() - moved) as u64;
        if moved == 0 {
            schedule.deadlocked_rays = active.len();
            break;
        }
    }
    schedule.distinct_cells = ever.iter().filter(|&&e| e).count();
    schedule
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reference::Crossing;

    fn path(cells: &[u32]) -> Option<RayPath> {
        Some(RayPath {
            crossings: cells
                .iter()
                .enumerate()
                .map(|(i, &c)| Crossing {
                    cell: c,
                    entry: 0,
                    followed: true,
                    t_in: i as f64,
                    t_out: i as f64 + 1.0,
                    exit_triangle: 12 * c,
                })
                .collect(),
            entries: 1,
            ..Default::default()
        })
    }

    /// Figure 5 in miniature: ray A crosses cells 0,1,2, ray B (entering one
    /// cell later) 1,2. Iteration 1 draws {0,1}: both advance. Iteration 2
    /// draws {1,2}: A advances into 2, but B waits — cell 1, which B already
    /// passed, is held by A and its back face is nearer on B's line (the
    /// green rays of Figure 5(d)). Iteration 3 draws {2}: both leave.
    #[test]
    fn rays_in_lockstep_and_waiting() {
        let s = simulate(
            &[path(&[0, 1, 2]), path(&[1, 2]), None],
            &OracleOptions::as_rendered(),
        );
        assert_eq!(s.iterations, 3);
        assert_eq!(s.active_per_iteration, vec![2, 2, 1]);
        assert_eq!(s.advanced_per_iteration, vec![2, 1, 2]);
        assert_eq!(s.rendered_cells, 5);
        assert_eq!(s.distinct_cells, 3);
        assert_eq!(s.waits, 1);
        assert_eq!(s.rays, 2);
        assert_eq!(s.longest_ray, 3);
    }

    /// A ray whose entry cell lies behind another ray's held cell waits:
    /// ray B holds cell 5, whose line also passes cell 4 first, which ray A
    /// holds for two iterations (A: 3 → 4 is its second cell).
    #[test]
    fn blocked_ray_waits_for_the_cell_in_front() {
        let a = path(&[3, 4]);
        // B's line crosses 4 before 5, but B entered at 5? Not possible for a
        // real ray; here B's crossings are [4 (skipped run), 5].
        let mut b = path(&[4, 5]).unwrap();
        b.crossings[0].followed = false;
        let s = simulate(&[a, Some(b)], &OracleOptions::as_rendered());
        // it1: {3,5}: A advances to 4; B sees 5 (4 not held) → leaves.
        // it2: {4}: A leaves.
        assert_eq!(s.iterations, 2);
        assert_eq!(s.active_per_iteration, vec![2, 1]);

        // Now A holds 4 first: it1 {4,5}: B sees 4 (held by A) → waits.
        let a = path(&[4]);
        let mut b = path(&[4, 5]).unwrap();
        b.crossings[0].followed = false;
        let s = simulate(&[a, Some(b)], &OracleOptions::as_rendered());
        assert_eq!(s.iterations, 2);
        assert_eq!(s.waits, 1);
        assert_eq!(s.active_per_iteration, vec![2, 1]);
    }

    /// Two rays blocking each other (a cycle in the visibility order) are
    /// reported, not looped over forever.
    #[test]
    fn deadlock_is_reported() {
        let mut a = path(&[1, 2]).unwrap();
        a.crossings[0].followed = false;
        let mut b = path(&[2, 1]).unwrap();
        b.crossings[0].followed = false;
        let s = simulate(&[Some(a), Some(b)], &OracleOptions::as_rendered());
        assert_eq!(s.deadlocked_rays, 2);
        assert_eq!(s.iterations, 1);
    }
}
