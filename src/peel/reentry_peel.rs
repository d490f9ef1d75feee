//! Every re-entry (issue 6.3): the hull's front faces peeled in depth order.
//!
//! §3.2 finds at most one re-entry per ray (the GL_GREATER pass, the
//! farthest entry face) and leaves more to "a software path". Here every
//! entry is found on the GL instead, lazily: in an iteration in which some
//! rays left the grid through the hull, the hull is drawn once more as the
//! entry pass (back-face culling, GL_LESS), with a per-pixel depth floor at
//! each such ray's exit (the re-pass filter of `stuck`, in its "any cell"
//! mode). Fragments not beyond the exit are discarded, so each pixel shows
//! the nearest entry face behind its exit: the next entry interval (a depth
//! peel, Everitt 2001). A ray that sees one re-enters there, with the GL's
//! depth and value; one that sees nothing is done.
//!
//! Cost: two hull passes (ID and value) per iteration in which a ray left
//! the hull, so k − 1 peels for a ray with k entries when all its exits
//! fall in different iterations, none for a ray that never leaves early.
//! With `all_reentries` off (the default, the paper's schedule) nothing
//! here runs.

use super::pass_state::PassState;
use super::passes::CellFilter;
use super::peeling::{LoopBuffers, PeelInputs};
use super::rays::{RayStatus, Rays};
use super::{timed, FrameWork, GridPasses};
use crate::error::Result;
use crate::gl::NO_TRIANGLE;
use crate::preprocess::TRIANGLES_PER_CELL;

/// The held-cell value that keeps fragments of any cell beyond the floor
/// (see glsl/triangle_id.frag).
pub const ANY_CELL: u32 = 0xFFFF_FFFE;

/// What one entry peel did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct EntryPeel {
    /// Rays that had left the hull and were looked at.
    pub peeled: usize,
    /// Of them, rays that found a next entry and are active again.
    pub reentered: usize,
}

/// Finds the next entry of every ray with `seeking_entry` set.
pub fn peel_next_entries(
    passes: &mut GridPasses,
    input: &PeelInputs<'_>,
    work: &mut FrameWork<'_>,
    rays: &mut Rays,
    buffers: &mut LoopBuffers,
) -> Result<EntryPeel> {
    let mut outcome = EntryPeel::default();
    timed(&mut work.cpu_time, || {
        buffers.ties.clear();
        for (r, ray) in rays.rays.iter_mut().enumerate() {
            if ray.seeking_entry {
                ray.seeking_entry = false;
                if ray.status == RayStatus::Exited {
                    buffers.ties.push(r as u32);
                }
            }
        }
    });
    if buffers.ties.is_empty() {
        return Ok(outcome);
    }
    outcome.peeled = buffers.ties.len();
    timed(&mut work.cpu_time, || {
        buffers.held.clear();
        buffers.held.resize(passes.ids.len(), NO_TRIANGLE);
        buffers.floors.clear();
        buffers.floors.resize(passes.ids.len(), -1.0);
        for &r in &buffers.ties {
            let ray = &rays.rays[r as usize];
            buffers.held[ray.pixel as usize] = ANY_CELL;
            buffers.floors[ray.pixel as usize] = ray.depth + work.view.depth_tolerance;
        }
    });
    let filter = CellFilter {
        cells: &buffers.held,
        floors: &buffers.floors,
    };
    // Rows 01–06 again, beyond each ray's exit.
    timed(&mut work.gl_time, || -> Result<()> {
        passes.upload(input.hull)?;
        passes.set_cell_filter(Some(filter))?;
        passes.pass(
            &work.view.view_projection,
            PassState::ENTRY,
            work.view.need_values,
        )?;
        passes.set_cell_filter(None)
    })?;
    timed(&mut work.cpu_time, || {
        for &r in &buffers.ties {
            let ray = &mut rays.rays[r as usize];
            let pixel = ray.pixel as usize;
            let id = passes.ids[pixel];
            if id == NO_TRIANGLE {
                continue;
            }
            let (x, y) = work.view.grid_xy(pixel);
            let depth = passes.depth[pixel];
            let distance = work.view.camera.depth_to_distance(x, y, depth as f64);
            ray.cell = id / TRIANGLES_PER_CELL;
            ray.entered_through = id;
            ray.distance = distance.max(ray.distance);
            ray.depth = depth.max(ray.depth);
            ray.value = work.view.value_at(&passes.readback(), pixel);
            ray.status = RayStatus::Active;
            ray.waited = 0;
            outcome.reentered += 1;
        }
    });
    Ok(outcome)
}
