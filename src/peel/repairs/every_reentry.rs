//! Repair: every re-entry, the hull's front faces peeled in depth order.
//! Not in the paper's method (§3.2 finds one re-entry and leaves more to "a
//! software path").
//!
//! **Failure.** §3.2's GL_GREATER pass finds at most one re-entry per ray
//! (the farthest entry face): a ray with three or more entries skips the
//! intervals between. Measured (reference/stability.md phase 2 §3):
//! `stiff::serpentine(5)` (5 entries per ray) against `Reentry::All`,
//! max|d| 8.1e-2 with the single re-entry, 6.1e-5 with this repair.
//!
//! **Repair.** Every entry is found on the GL, lazily: in an iteration in
//! which some rays left the grid through the hull, the hull is drawn once
//! more as the entry pass (back-face culling, GL_LESS), with a per-pixel
//! depth floor at each such ray's exit (`filtered`, "any cell" mode).
//! Fragments not beyond the exit are discarded, so each pixel shows the
//! nearest entry face behind its exit: the next entry interval (a depth
//! peel, Everitt 2001). A ray that sees one re-enters there, with the GL's
//! depth and value; one that sees nothing is done. The GREATER passes are
//! skipped then (`FrameStats::skipped`). Cost: two hull passes per
//! iteration in which a ray left the hull. Off by default: it changes the
//! paper's schedule. Only with re-entry on (`FrameConfig::reentry`): row
//! 17 is given this repair's way out through the hull
//! ([`seek_next_entry`]) instead of §3.2's stored re-entry. Counted:
//! `FrameStats::reentries`.

use super::filtered::{PixelFilter, ANY_CELL};
use super::repair::{Iteration, Repair, Shared};
use crate::error::Result;
use crate::gl::NO_TRIANGLE;
use super::RepairKind;
use crate::peel::pass_state::PassState;
use crate::peel::pass_backend::PassBackend;
use crate::peel::rays::{RayState, RayStatus, Rays};
use crate::peel::state::{timed, FrameWork, PeelInputs, RayRule, Step};
use crate::preprocess::TRIANGLES_PER_CELL;

/// The repair (see the module comment), and its scratch.
#[derive(Default)]
pub struct EveryReentry {
    /// Re-entry is on in this frame: the repair runs.
    on: bool,
    /// The rays that left the hull this iteration.
    seekers: Vec<u32>,
    /// Every ray's pixel (for rebuilding the RLE after re-entries).
    pixels: Vec<u32>,
}

impl Repair for EveryReentry {
    fn kind(&self) -> RepairKind {
        RepairKind::EveryReentry
    }

    /// It takes no ray in stage 1.
    fn takes(&self, _step: Step) -> bool {
        false
    }

    fn hook_rule(&mut self, reentry: bool, rule: &mut RayRule) {
        self.on = reentry;
        if reentry {
            rule.hull_exit = Some(seek_next_entry);
        }
    }

    /// The next entries of the rays that left the hull this iteration; the
    /// RLE rebuilt when some re-entered.
    fn after_repass(&mut self, it: &mut Iteration, sh: &mut Shared) -> Result<()> {
        if !self.on {
            return Ok(());
        }
        let rays = &*it.rays;
        sh.log.snapshot(
            rays,
            (0..rays.len() as u32).filter(|&r| rays.rays[r as usize].seeking_entry),
        );
        let found = peel_next_entries(
            it.passes,
            it.input,
            it.work,
            it.rays,
            &mut self.seekers,
            &mut sh.scratch.filter,
        )?;
        sh.log.log_moved(it.rays, |_| RepairKind::EveryReentry);
        if found.reentered > 0 {
            sh.repaired += found.reentered;
            it.summary.reentries += found.reentered;
            it.summary.entry_peels += 1;
            let (rays, rle, pixels) = (&*it.rays, &mut *it.rle, &mut self.pixels);
            timed(&mut it.work.cpu_time, || {
                pixels.clear();
                pixels.extend(rays.rays.iter().map(|r| r.pixel));
                rle.rebuild_where(pixels, |r| rays.rays[r as usize].is_active());
            });
        } else if found.peeled > 0 {
            it.summary.entry_peels += 1;
        }
        Ok(())
    }

    fn bytes(&self) -> usize {
        4 * (self.seekers.capacity() + self.pixels.capacity())
    }
}

/// Row 17's way out through the hull with this repair: the ray leaves the
/// RLE at its exit, and the next entry peel looks for a front face beyond
/// it.
pub fn seek_next_entry(ray: &mut RayState, exit_distance: f64, exit_depth: f32) {
    ray.distance = exit_distance;
    ray.depth = exit_depth;
    ray.status = RayStatus::Exited;
    ray.seeking_entry = true;
}

/// What one entry peel did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct EntryPeel {
    /// Rays that had left the hull and were looked at.
    pub peeled: usize,
    /// Of them, rays that found a next entry and are active again.
    pub reentered: usize,
}

/// Finds the next entry of every ray with `seeking_entry` set (`seekers`
/// and `filter` are scratch).
pub fn peel_next_entries(
    passes: &mut dyn PassBackend,
    input: &PeelInputs<'_>,
    work: &mut FrameWork<'_>,
    rays: &mut Rays,
    seekers: &mut Vec<u32>,
    filter: &mut PixelFilter,
) -> Result<EntryPeel> {
    let mut outcome = EntryPeel::default();
    timed(&mut work.cpu_time, || {
        seekers.clear();
        for (r, ray) in rays.rays.iter_mut().enumerate() {
            if ray.seeking_entry {
                ray.seeking_entry = false;
                if ray.status == RayStatus::Exited {
                    seekers.push(r as u32);
                }
            }
        }
    });
    if seekers.is_empty() {
        return Ok(outcome);
    }
    outcome.peeled = seekers.len();
    timed(&mut work.cpu_time, || {
        filter.fill(
            (work.view.camera.width, work.view.camera.height),
            work.view.depth_tolerance,
            seekers.iter().map(|&r| &rays.rays[r as usize]),
            |_| ANY_CELL,
        );
    });
    // Rows 01–06 again, beyond each ray's exit.
    filter.draw(passes, work, input.hull, PassState::ENTRY)?;
    timed(&mut work.cpu_time, || {
        let readback = passes.readback();
        for &r in seekers.iter() {
            let ray = &mut rays.rays[r as usize];
            let pixel = ray.pixel as usize;
            let id = readback.id(pixel);
            if id == NO_TRIANGLE {
                continue;
            }
            let (x, y) = work.view.grid_xy(pixel);
            let depth = readback.depth(pixel);
            let distance = work.view.camera.depth_to_distance(x, y, depth as f64);
            ray.cell = id / TRIANGLES_PER_CELL;
            ray.entered_through = id;
            ray.distance = distance.max(ray.distance);
            ray.depth = depth.max(ray.depth);
            ray.value = work.view.value_at(&readback, pixel);
            ray.status = RayStatus::Active;
            ray.waited = 0;
            outcome.reentered += 1;
        }
    });
    Ok(outcome)
}
