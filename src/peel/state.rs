//! The types the files of `peel/` share, and no logic beyond accessors: a
//! frame's constants ([`FrameView`], [`PeelInputs`]), its clocks
//! ([`FrameWork`]), the loop's reusable buffers ([`LoopBuffers`]), its
//! counts ([`PeelSummary`]) and how it ended ([`LoopEnd`]), and the stated
//! bounds of reference/stability.md §5.

use super::geometry::{StaticGeometry, TriangleList};
use super::options::{Pipeline, RepairSet};
use super::passes::Readback;
use super::rays::{RayState, Rays};
use super::rle::ImageRle;
use crate::frame::Image;
use crate::gl::Region;
use crate::grid::CurvilinearGrid;
use crate::integrate::IntegrationSettings;
use crate::preprocess::PeelingMesh;
use crate::scene::{Camera, TransferFunction};
use crate::thread_cpu::calling_thread_cpu;
use glam::Mat4;
use std::time::{Duration, Instant};

pub use crate::frame::{LoopEnd, PeelSummary};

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
    pub repaired: &'a [(u32, super::repairs::RepairKind)],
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

/// Per-frame constants the steps share.
pub struct FrameView<'a> {
    pub camera: Camera,
    pub view_projection: Mat4,
    pub settings: IntegrationSettings,
    pub min_segment_length: Option<f64>,
    pub tf: &'a TransferFunction,
    pub need_values: bool,
    pub need_reentry: bool,
    pub integrate: bool,
    /// Two window depths closer than this are the same surface: the two
    /// rasterisations of one face from its two cells differ by up to
    /// 1.9e-7 (the notes' interpolation error), a D24 step is 6e-8 and an
    /// f32 ulp below 1 is 6e-8; 8 ulp of 1.0 (9.5e-7) covers them all.
    pub depth_tolerance: f32,
}

impl FrameView<'_> {
    /// (x, y) of a pixel index y·width + x.
    #[inline]
    pub fn grid_xy(&self, pixel: usize) -> (usize, usize) {
        (pixel % self.camera.width, pixel / self.camera.width)
    }

    /// The data value read at `pixel` in the last value pass (0 when the
    /// value passes are skipped: a constant transfer function ignores it).
    #[inline]
    pub fn value_at(&self, readback: &Readback<'_>, pixel: usize) -> f32 {
        if self.need_values {
            readback.value(pixel)
        } else {
            0.0
        }
    }
}

/// A frame in progress: its constants and its two clocks.
pub struct FrameWork<'a> {
    pub view: FrameView<'a>,
    /// Draw, upload and readback time (each pass ends with glFinish).
    pub gl_time: Clock,
    /// Integration, list building and RLE time.
    pub cpu_time: Clock,
}

/// The wall time of a part of the frame, and the calling thread's CPU time
/// in it (the GL part's is the drawing thread's vertex work and binning,
/// `thread_cpu`).
#[derive(Clone, Copy, Debug, Default)]
pub struct Clock {
    pub wall: Duration,
    pub thread_cpu: Duration,
}

/// Runs `f` and adds its wall time and the calling thread's CPU time to
/// `clock`.
#[inline]
pub fn timed<T>(clock: &mut Clock, f: impl FnOnce() -> T) -> T {
    let start = Instant::now();
    let cpu = calling_thread_cpu();
    let out = f();
    clock.thread_cpu += calling_thread_cpu().saturating_sub(cpu);
    clock.wall += start.elapsed();
    out
}

/// Runs `f` on `pool`'s threads, or on rayon's global pool.
pub fn in_pool<T: Send>(pool: Option<&rayon::ThreadPool>, f: impl FnOnce() -> T + Send) -> T {
    match pool {
        Some(p) => p.install(f),
        None => f(),
    }
}

/// The grid-level inputs of the peeling loop (the same for every iteration).
pub struct PeelInputs<'a> {
    pub grid: &'a CurvilinearGrid,
    pub mesh: &'a PeelingMesh,
    pub geometry: &'a StaticGeometry,
    pub pipeline: Pipeline,
    /// The threads the per-ray steps and the cull run on (`None`: rayon's
    /// global pool).
    pub pool: Option<&'a rayon::ThreadPool>,
    pub tf: &'a TransferFunction,
    /// Which repairs run on top of the paper's rules (`RepairSet::NONE`:
    /// Figure 6 literally).
    pub repairs: RepairSet,
    /// Cells classified non-convex at the default tolerance (sorted): rule C
    /// applies in them.
    pub non_convex: &'a [u32],
    /// Rule D's W (`watchdog_waits`); also the most segments a ray may take
    /// without moving forward (`rule::finish_segment`).
    pub watchdog_waits: u32,
    /// A ray leaving through the hull looks for its next entry (the
    /// every-re-entry repair, with re-entry on) instead of taking §3.2's
    /// single GL_GREATER one.
    pub all_reentries: bool,
    /// The hull (front faces: the entry peel draws it).
    pub hull: &'a TriangleList,
    /// n_max of `iteration_bound`: no ray of a valid grid has more segments.
    pub max_segments: usize,
    /// The loop's stated bound on iterations (`iteration_bound`).
    pub iteration_bound: usize,
}

/// The cells of a set of rays, each once, sorted: the render list of rows
/// 07/18 and of the re-passes. The per-cell stamps make it O(rays).
#[derive(Default)]
pub struct CellSet {
    /// Per cell: the `epoch` of the collection that last listed it.
    stamp: Vec<u32>,
    epoch: u32,
}

impl CellSet {
    pub fn bytes(&self) -> usize {
        4 * self.stamp.capacity()
    }

    fn start_frame(&mut self, cells: usize) {
        if self.stamp.len() != cells {
            self.stamp = vec![0; cells];
            self.epoch = 0;
        }
    }

    /// Into `out`: the cells held by `rays` (indices), each once, in
    /// increasing ID order (a fixed draw order keeps equal-depth ties
    /// deterministic).
    pub fn collect(&mut self, all: &Rays, rays: impl Iterator<Item = u32>, out: &mut Vec<u32>) {
        if self.epoch == u32::MAX {
            self.stamp.iter_mut().for_each(|s| *s = 0);
            self.epoch = 0;
        }
        self.epoch += 1;
        out.clear();
        for r in rays {
            let cell = all.rays[r as usize].cell as usize;
            if self.stamp[cell] != self.epoch {
                self.stamp[cell] = self.epoch;
                out.push(cell as u32);
            }
        }
        out.sort_unstable();
    }
}

/// Buffers the loop reuses from frame to frame (no allocation in the hot
/// loop once they have grown).
#[derive(Default)]
pub struct LoopBuffers {
    /// The render list of the coming iteration (rows 07 and 18), sorted.
    pub active_cells: Vec<u32>,
    pub cells: CellSet,
    /// Per cell: drawn at least once this frame (distinct_cells).
    pub drawn: Vec<bool>,
    /// The exit pass's triangles (rows 12–16).
    pub list: TriangleList,
    /// (ray, what it did) of this iteration's rays that did not simply
    /// advance, in ray order (row 17).
    pub steps: Vec<(u32, Step)>,
    /// The exit pass's bands of rows and each band's triangles (empty or
    /// one band: the pass is not split; `peel::bands`).
    pub bands: Vec<Region>,
    pub band_lists: Vec<TriangleList>,
}

impl LoopBuffers {
    pub fn bytes(&self) -> usize {
        4 * self.active_cells.capacity()
            + self.cells.bytes()
            + self.drawn.capacity()
            + self.list.bytes()
            + std::mem::size_of::<(u32, Step)>() * self.steps.capacity()
            + self.band_lists.iter().map(|l| l.bytes()).sum::<usize>()
    }

    pub fn start_frame(&mut self, cells: usize) {
        self.cells.start_frame(cells);
        self.drawn.clear();
        self.drawn.resize(cells, false);
    }

    /// Rows 07/18: the cells held by the active rays.
    pub fn collect_active_cells(&mut self, rays: &Rays, rle: &ImageRle) {
        self.cells.collect(rays, rle.rays(), &mut self.active_cells);
    }
}

/// What one ray did with the last readback (row 17, `rule::step_ray`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Step {
    /// Integrated through its cell and moved on (or finished).
    Advanced,
    /// Saw this other cell's face at or in front of its position: waits for
    /// the rays behind (Figure 5's green rays).
    WaitsFor(u32),
    /// Saw another cell's face *beyond* its own position: an edge tie (see
    /// `repairs::edge_ties`); waits.
    Tie,
    /// Saw nothing, not even its own cell (which was drawn): its cell does
    /// not cover its pixel (see `repairs::edge_ties`); waits.
    Blind,
    /// Saw its own cell's exit face in front of its position in a
    /// non-convex cell (rule C, only with the CPU-step repair on).
    Behind,
    /// Saw its own cell's exit face leading straight back into the cell it
    /// came from, without depth progress: a face seen edge-on, degenerate
    /// after vertex snapping and drawn from both of its cells (only with the
    /// edge-tie repair on).
    Backward,
}

/// The stated bound on iterations (stability.md §5): every iteration
/// advances at least one ray by one segment (rule A, or B/C by the CPU
/// step), and with the watchdog every active ray advances at least once in
/// W + 1 iterations, so iterations ≤ (W + 1) · max_r n_r. A line crosses a
/// cell bounded by 12 planar triangles at most 6 times (two triangles per
/// pass), so n_r ≤ 6 · N · (1 + number of its entries ≤ hull triangles);
/// we state it with n_r ≤ 6·N + hull: the cells crossed plus one entry step
/// per hull face.
pub fn iteration_bound(cells: usize, hull_triangles: usize, watchdog_waits: u32) -> usize {
    (watchdog_waits as usize + 1).saturating_mul(max_segments(cells, hull_triangles))
}

/// n_max: the most segments a ray can have in a valid grid (each cell
/// crossed at most 6 times, plus one entry per hull face); a ray past it is
/// ended (a neighbour cycle), which is what makes `iteration_bound` hold.
pub fn max_segments(cells: usize, hull_triangles: usize) -> usize {
    6 * cells + hull_triangles
}

/// Rule D's W: the cells along the three index axes (the paper's §4.1
/// bound on iterations for rectilinear grids, the largest Manhattan
/// distance), so no wait of a well-conditioned scene reaches it.
pub fn watchdog_waits(cell_dims: [usize; 3]) -> u32 {
    (cell_dims[0] + cell_dims[1] + cell_dims[2]) as u32
}
