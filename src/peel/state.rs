//! The types the files of `peel/` share, so that none of them imports
//! another for a type: a frame's constants ([`FrameView`], [`PeelInputs`]),
//! what row 17 tells ([`Step`]) and the hooks the repairs give it
//! ([`RayRule`]), its clocks ([`FrameWork`]), the loop's reusable buffers
//! ([`LoopBuffers`]), its counts ([`PeelSummary`]) and how it ended
//! ([`LoopEnd`]). The logic here is what those types need and nothing of
//! Figure 6's: accessors, the clock and thread-pool helpers ([`timed`],
//! [`in_pool`]), the sorted cell set of a set of rays ([`CellSet`]) and the
//! most segments a ray may take ([`max_segments`]). The watchdog's bound
//! on iterations is the watchdog's (`repairs::watchdog`).

use super::geometry::{StaticGeometry, TriangleList};
use super::options::Pipeline;
use super::passes::Readback;
use super::rays::{RayState, Rays};
use super::rle::ImageRle;
use crate::frame::LoopPhases;
use crate::gl::Region;
use crate::grid::CurvilinearGrid;
use crate::integrate::IntegrationSettings;
use crate::preprocess::PeelingMesh;
use crate::scene::{Camera, TransferFunction};
use crate::thread_cpu::calling_thread_cpu;
use glam::Mat4;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

pub use crate::frame::{LoopEnd, PeelSummary};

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
    /// The loop's parts, in wall seconds (`FrameStats::loop_phases`).
    pub phases: LoopPhases,
}

/// Adds the wall time since `*lap` to `phase` and starts the next lap.
#[inline]
pub fn lap(phase: &mut f64, lap: &mut Instant) {
    let now = Instant::now();
    *phase += (now - *lap).as_secs_f64();
    *lap = now;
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
    /// The hooks the repairs give row 17 (`RayRule::PAPER`, none, with
    /// `RepairSet::NONE`: Figure 6 literally).
    pub rule: RayRule,
    /// Cells classified non-convex at the default tolerance (sorted): rule C
    /// applies in them.
    pub non_convex: &'a [u32],
    /// Rule D's W (`watchdog::watchdog_waits`); also the most segments a ray may take
    /// without moving forward (`rule::finish_segment`).
    pub watchdog_waits: u32,
    /// The hull (front faces: the entry peel draws it).
    pub hull: &'a TriangleList,
    /// n_max of `watchdog::iteration_bound`: no ray of a valid grid has more segments.
    pub max_segments: usize,
    /// The loop's stated bound on iterations (`watchdog::iteration_bound`; lowered by
    /// `PeelingRenderer::set_max_iterations`).
    pub iteration_bound: usize,
}

/// The cells of a set of rays, each once, sorted: the render list of rows
/// 07/18 and of the re-passes. One bit per cell: setting the rays' bits
/// both removes duplicates and sorts, and reading them back clears them,
/// O(rays + the span of their cells / 64).
#[derive(Default)]
pub struct CellSet {
    /// Bit c % 64 of word c / 64: cell c is in the set being collected
    /// (every bit clear between collections). Atomic so that the ray
    /// threads can set bits side by side ([`CellSet::mark`]).
    words: Vec<AtomicU64>,
}

impl CellSet {
    pub fn bytes(&self) -> usize {
        8 * self.words.capacity()
    }

    fn start_frame(&mut self, cells: usize) {
        let words = cells.div_ceil(64);
        if self.words.len() != words {
            self.words = (0..words).map(|_| AtomicU64::new(0)).collect();
        }
        self.forget_marks();
    }

    /// Puts `cell` in the set being marked (from any thread); the marks are
    /// read by [`CellSet::take_marked`].
    #[inline]
    pub fn mark(&self, cell: u32) {
        let (word, bit) = (&self.words[(cell / 64) as usize], 1u64 << (cell % 64));
        // Most cells are held by several rays: the locked write only once.
        if word.load(Ordering::Relaxed) & bit == 0 {
            word.fetch_or(bit, Ordering::Relaxed);
        }
    }

    /// Into `out`: the marked cells in increasing order; the marks are
    /// cleared.
    pub fn take_marked(&mut self, out: &mut Vec<u32>) {
        self.take_bits(0, self.words.len().saturating_sub(1), out);
    }

    /// Clears every mark (a frame's start, and rays given up after marking).
    pub fn forget_marks(&mut self) {
        for word in &mut self.words {
            *word.get_mut() = 0;
        }
    }

    /// Into `out`: the cells held by `rays` (indices), each once, in
    /// increasing ID order (a fixed draw order keeps equal-depth ties
    /// deterministic).
    pub fn collect(&mut self, all: &Rays, rays: impl Iterator<Item = u32>, out: &mut Vec<u32>) {
        let (mut first, mut last) = (usize::MAX, 0);
        for r in rays {
            let cell = all.rays[r as usize].cell as usize;
            let word = cell / 64;
            *self.words[word].get_mut() |= 1 << (cell % 64);
            first = first.min(word);
            last = last.max(word);
        }
        self.take_bits(first, last, out);
    }

    /// Into `out`, in increasing order: the cells of words `first..=last`,
    /// whose bits are cleared (none where `first > last`).
    fn take_bits(&mut self, first: usize, last: usize, out: &mut Vec<u32>) {
        out.clear();
        if first > last {
            return;
        }
        for (word, bits) in self.words[first..=last].iter_mut().enumerate() {
            let mut bits = std::mem::take(bits.get_mut());
            while bits != 0 {
                out.push(((first + word) * 64) as u32 + bits.trailing_zeros());
                bits &= bits - 1;
            }
        }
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

    /// Row 07: the cells held by the active rays (once a frame; every
    /// later render list comes from the RLE update's marks).
    pub fn collect_active_cells(&mut self, rays: &Rays, rle: &ImageRle) {
        self.cells.collect(rays, rle.rays(), &mut self.active_cells);
    }

    /// §3.2's RLE update and the first half of row 18 in one pass over the
    /// rays: the rays no longer active leave the RLE, and the cells of the
    /// others are marked for the next render list
    /// ([`LoopBuffers::take_marked_cells`]); on the calling thread's rayon
    /// pool where the rays are many. The marks are the cells that
    /// [`LoopBuffers::collect_active_cells`] would collect from the RLE
    /// left behind, read while each ray's state is at hand.
    pub fn retain_active_marking_cells(&mut self, rays: &Rays, rle: &mut ImageRle) {
        let cells = &self.cells;
        rle.retain_in_parallel(|r| {
            let ray = &rays.rays[r as usize];
            let active = ray.is_active();
            if active {
                cells.mark(ray.cell);
            }
            active
        });
    }

    /// Row 18's second half: the marked cells, in increasing order, are the
    /// next render list.
    pub fn take_marked_cells(&mut self) {
        self.cells.take_marked(&mut self.active_cells);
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
    /// non-convex cell (rule C): held back by the CPU-step repair's hook
    /// (`repairs::cpu_step::behind`); never without it.
    Behind,
    /// Saw its own cell's exit face leading straight back into the cell it
    /// came from, without depth progress: a face seen edge-on, degenerate
    /// after vertex snapping and drawn from both of its cells. Held back by
    /// the edge-tie repair's hook (`repairs::edge_ties::backward`); never
    /// without it.
    Backward,
}

/// What a ray sees when row 17 would advance it: triangle `triangle` of
/// its own cell, at window depth `depth` (before the clamp to its own
/// position).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OwnExit {
    pub triangle: u32,
    pub depth: f32,
}

/// A repair's hold on row 17: given a ray that sees its own exit, `Some`
/// keeps it waiting with that step instead of advancing (the repair then
/// moves it), `None` lets the paper's rule go on.
pub type HoldBack = fn(OwnExit, &RayState, &FrameView<'_>, &PeelInputs<'_>) -> Option<Step>;

/// A repair's way out through the hull, instead of §3.2's single stored
/// re-entry: what a ray leaving the grid at (distance, window depth) does.
pub type HullExit = fn(&mut RayState, f64, f32);

/// The most repairs that may hold back row 17 (two do: edge ties and the
/// CPU step).
const MAX_HOLD_BACKS: usize = 4;

/// What row 17 is told besides what a ray sees: the hooks of the repairs
/// that are on, in their order. [`RayRule::PAPER`] has none: the rule of
/// the paper. A value (no allocation, no borrow), read by every ray.
#[derive(Clone, Copy)]
pub struct RayRule {
    hold_backs: [HoldBack; MAX_HOLD_BACKS],
    count: usize,
    /// How a ray leaves through the hull (`None`: §3.2's stored re-entry).
    pub hull_exit: Option<HullExit>,
}

/// Fills the unused slots of `RayRule::hold_backs`.
fn holds_nothing(_: OwnExit, _: &RayState, _: &FrameView<'_>, _: &PeelInputs<'_>) -> Option<Step> {
    None
}

impl RayRule {
    /// No hooks: the paper's rule.
    pub const PAPER: RayRule = RayRule {
        hold_backs: [holds_nothing; MAX_HOLD_BACKS],
        count: 0,
        hull_exit: None,
    };

    /// Adds a hold after those already there (they are asked in order).
    pub fn hold_back(&mut self, hold: HoldBack) {
        assert!(
            self.count < MAX_HOLD_BACKS,
            "more than {MAX_HOLD_BACKS} hold-backs"
        );
        self.hold_backs[self.count] = hold;
        self.count += 1;
    }

    /// The holds, in the order they are asked.
    #[inline]
    pub fn hold_backs(&self) -> &[HoldBack] {
        &self.hold_backs[..self.count]
    }
}

impl Default for RayRule {
    fn default() -> Self {
        RayRule::PAPER
    }
}

/// n_max: the most segments a ray can have in a valid grid (each cell
/// crossed at most 6 times, plus one entry per hull face); a ray past it is
/// ended (a neighbour cycle), which is what makes `watchdog::iteration_bound`
/// hold.
pub fn max_segments(cells: usize, hull_triangles: usize) -> usize {
    6 * cells + hull_triangles
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::peel::rays::RayStatus;

    /// The RLE update's marks are the cells that row 07's collection finds
    /// in the RLE it leaves, and that RLE is the serial update's, on 1–3
    /// threads, with enough rays (3 · 16,384) that the pool splits the work.
    #[test]
    fn marks_of_the_rle_update_are_the_cells_of_the_rays_left() {
        let cells = 50_000u32;
        let count = 3 * 16_384u32;
        let mut rays = Rays::default();
        rays.clear(false);
        let mut state = 777u32;
        for ray in 0..count {
            state = state.wrapping_mul(1_103_515_245).wrapping_add(12345);
            // Neighbouring rays hold nearby cells, as on a real image; one
            // in five has finished; every 97th pixel has no ray.
            let cell = (ray / 3 + (state >> 20) % 40) % cells;
            let mut r = RayState::entering(ray + ray / 97, cell, 0.0, 0.0, 0.0);
            if (state >> 8).is_multiple_of(5) {
                r.status = RayStatus::Exited;
            }
            rays.push(r);
        }
        let pixels: Vec<u32> = rays.rays.iter().map(|r| r.pixel).collect();
        let mut serial_rle = ImageRle::default();
        serial_rle.rebuild(pixels.iter().copied());
        serial_rle.retain(|r| rays.rays[r as usize].is_active());
        let mut expected = Vec::new();
        let mut set = CellSet::default();
        set.start_frame(cells as usize);
        set.collect(&rays, serial_rle.rays(), &mut expected);
        assert!(expected.len() > 1000, "the test needs many distinct cells");
        for threads in 1..=3 {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let mut buffers = LoopBuffers::default();
            buffers.start_frame(cells as usize);
            let mut rle = ImageRle::default();
            rle.rebuild(pixels.iter().copied());
            pool.install(|| buffers.retain_active_marking_cells(&rays, &mut rle));
            assert_eq!(rle.runs(), serial_rle.runs(), "{threads} threads");
            buffers.take_marked_cells();
            assert_eq!(buffers.active_cells, expected, "{threads} threads");
            assert!(
                buffers.cells.words.iter_mut().all(|w| *w.get_mut() == 0),
                "marks left behind"
            );
        }
    }

    /// The bit set gives what sorting and de-duplicating the rays' cells
    /// gives, for any subset of the rays, and leaves nothing behind for the
    /// next collection (cells at both ends of the grid, repeats, a ray
    /// subset in any order).
    #[test]
    fn cell_set_is_the_sorted_distinct_cells() {
        let cells = 1000;
        let mut rays = Rays::default();
        rays.clear(false);
        let mut state = 12345u32;
        for pixel in 0..600 {
            state = state.wrapping_mul(1_103_515_245).wrapping_add(12345);
            let cell = match pixel {
                0 => 0,
                1 => cells - 1,
                _ => (state >> 8) % cells,
            };
            rays.push(RayState::entering(pixel, cell, 0.0, 0.0, 0.0));
        }
        let mut set = CellSet::default();
        set.start_frame(cells as usize);
        let mut out = Vec::new();
        for subset in [
            (0..600).collect::<Vec<u32>>(),
            (0..600).rev().step_by(7).collect(),
            vec![],
            vec![5, 5, 5],
        ] {
            set.collect(&rays, subset.iter().copied(), &mut out);
            let mut expected: Vec<u32> =
                subset.iter().map(|&r| rays.rays[r as usize].cell).collect();
            expected.sort_unstable();
            expected.dedup();
            assert_eq!(out, expected);
            assert!(
                set.words.iter_mut().all(|w| *w.get_mut() == 0),
                "bits left behind"
            );
        }
    }
}
