//! What an observer of the frame sees (`render_observed`, the trace):
//! after every iteration the cells, rays, steps and repairs of it and the
//! image so far ([`IterationView`]), handed to an [`Observer`].

use super::geometry::TriangleList;
use super::rays::RayState;
use super::repairs::RepairKind;
use super::state::{LoopEnd, Step};
use crate::frame::Image;
use crate::gl::Region;

/// What the observer of `render_observed` sees after every peeling
/// iteration (Figure 9: remaining cells and the image accumulated so far),
/// and `render_traced`'s also after the entry (iteration 0).
pub struct IterationView<'a> {
    /// 1 for the first iteration of rows 10–19; 0 for the entry (rows
    /// 01–09, `render_traced` only).
    pub iteration: usize,
    /// The cells rendered in this iteration (sorted IDs); at the entry, the
    /// cells the rays entered (the render list of row 07).
    pub active_cells: &'a [u32],
    /// Rays still active after this iteration.
    pub active_rays: usize,
    pub image: &'a Image,
    /// The exit pass's triangle list (after the CPU cull) and the region it
    /// was drawn in (`None`: the whole image).
    pub render_list: &'a TriangleList,
    pub region: Option<Region>,
    /// Every ray after this iteration, in pixel order.
    pub rays: &'a [RayState],
    /// Row 17's outcome for the rays it did not advance (ray index, how it
    /// waits), in ray order; empty at the entry.
    pub steps: &'a [(u32, Step)],
    /// (ray, repair) for the rays a repair moved on this iteration
    /// (`render_traced` only; empty otherwise).
    pub repaired: &'a [(u32, RepairKind)],
    /// How the loop stands: `LoopEnd::NoProgress` from the iteration at
    /// which the waits deadlocked.
    pub end: LoopEnd,
}

/// Who watches a frame: called after every iteration, and after the entry
/// too when `entry` is set (`PeelingRenderer::render_traced`).
pub struct Observer<'o> {
    pub on_iteration: &'o mut dyn FnMut(&IterationView<'_>),
    pub entry: bool,
}
