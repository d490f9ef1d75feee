//! The filtered re-pass that three repairs draw (edge ties, no progress,
//! every re-entry): a per-pixel *held cell* and *depth floor*
//! (`passes::CellFilter`, glsl/cell_filter.glsl) keep at a filtered pixel
//! only the fragments of the held cell (or of any cell, [`ANY_CELL`])
//! beyond the floor; unfiltered pixels see the list as drawn.

use crate::error::Result;
use crate::gl::{Region, NO_TRIANGLE};
use crate::peel::geometry::TriangleList;
use crate::peel::pass_backend::PassBackend;
use crate::peel::pass_state::PassState;
use crate::peel::passes::CellFilter;
use crate::peel::rays::RayState;
use crate::peel::state::{timed, FrameWork};

/// The held-cell value that keeps fragments of any cell beyond the floor
/// (see glsl/cell_filter.glsl).
pub const ANY_CELL: u32 = 0xFFFF_FFFE;

/// Per pixel (y·width + x): the cell whose fragments are kept
/// (`NO_TRIANGLE`: unfiltered) and the window depth they must lie beyond.
#[derive(Default)]
pub struct PixelFilter {
    held: Vec<u32>,
    floors: Vec<f32>,
    /// The bounding box of the filtered pixels: the only pixels read after
    /// the pass, so the only ones it clears, draws, reads and uploads
    /// (`None`: none filtered, the whole target).
    region: Option<Region>,
}

impl PixelFilter {
    pub fn bytes(&self) -> usize {
        4 * (self.held.capacity() + self.floors.capacity())
    }

    /// Filters the pixel of every ray of `rays`: it keeps the fragments of
    /// `held(ray)` beyond the ray's depth (plus the depth tolerance: its own
    /// face is not seen again); every other pixel of the `pixels`-pixel
    /// image is unfiltered.
    pub fn fill<'r>(
        &mut self,
        (width, height): (usize, usize),
        depth_tolerance: f32,
        rays: impl Iterator<Item = &'r RayState>,
        held: impl Fn(&RayState) -> u32,
    ) {
        let pixels = width * height;
        self.held.clear();
        self.held.resize(pixels, NO_TRIANGLE);
        self.floors.clear();
        self.floors.resize(pixels, -1.0);
        let (mut lo, mut hi) = ([usize::MAX; 2], [0usize; 2]);
        for ray in rays {
            let pixel = ray.pixel as usize;
            self.held[pixel] = held(ray);
            self.floors[pixel] = ray.depth + depth_tolerance;
            let xy = [pixel % width, pixel / width];
            for k in 0..2 {
                lo[k] = lo[k].min(xy[k]);
                hi[k] = hi[k].max(xy[k]);
            }
        }
        self.region = (lo[0] <= hi[0]).then(|| Region {
            x: lo[0],
            y: lo[1],
            width: hi[0] - lo[0] + 1,
            height: hi[1] - lo[1] + 1,
        });
    }

    /// Uploads `list` and draws it with `state` (the ID pass, and the value
    /// pass when values are needed) under this filter, then turns the
    /// filter off.
    pub fn draw(
        &self,
        passes: &mut dyn PassBackend,
        work: &mut FrameWork<'_>,
        list: &TriangleList,
        state: PassState,
    ) -> Result<()> {
        let filter = CellFilter {
            cells: &self.held,
            floors: &self.floors,
        };
        // Only the filtered pixels are read after the pass, and each
        // pixel's result depends on its own fragments only: their box is
        // drawn as the whole target would draw it.
        passes.set_region(self.region);
        let drawn = timed(&mut work.gl_time, || -> Result<()> {
            passes.upload(list)?;
            passes.set_cell_filter(Some(filter))?;
            passes.pass(&work.view.view_projection, state, work.view.need_values)?;
            passes.set_cell_filter(None)
        });
        passes.set_region(None);
        drawn
    }
}
