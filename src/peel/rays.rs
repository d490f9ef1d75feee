//! Per-ray state: the cell a ray holds on to (§3.3 "a cell is considered
//! active if at least one ray holds on to it"), where along the ray it is
//! and with which data value, its integral so far, and its one potential
//! re-entry (§3.2).
//!
//! One ray per pixel whose first entry pass saw a triangle; rays are kept in
//! pixel order, so that a run of consecutive active pixels is a run of
//! consecutive rays (see `rle`).

use crate::frame::Image;
use crate::integrate::RayIntegral;

/// A re-entry found by the GL_GREATER pass (§3.2): where the ray comes back
/// into the grid after it left through the hull.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reentry {
    pub triangle: u32,
    /// Distance along the ray (from its near-plane origin).
    pub distance: f64,
    /// The window depth it was read at.
    pub depth: f32,
    pub value: f32,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RayStatus {
    /// Holds on to `cell`, waiting for its exit.
    Active,
    /// Left the grid through the hull with no re-entry left.
    Exited,
    /// Early ray termination: accumulated opacity reached the threshold.
    Opaque,
    /// Never finished: a repair found no exit for it, or the loop stopped
    /// with it still waiting (`LoopEnd`).
    Stuck,
}

#[derive(Clone, Copy, Debug)]
pub struct RayState {
    /// y·width + x (row 0 at the bottom).
    pub pixel: u32,
    /// The cell the ray currently holds on to.
    pub cell: u32,
    /// Distance along the ray of its current position (the last face crossed).
    pub distance: f64,
    /// Window depth of that position, as the GL read it (0: near plane).
    pub depth: f32,
    /// Data value at that position (interpolated by the GL on the face).
    pub value: f32,
    pub integral: RayIntegral,
    /// The re-entry not yet used, if the GREATER pass found one.
    pub reentry: Option<Reentry>,
    /// The triangle (of `cell`) the ray entered it through; NO_TRIANGLE
    /// for a ray that starts inside a cell (viewpoint inside the grid).
    pub entered_through: u32,
    /// Cells exited so far (segments integrated): the per-ray visit count.
    pub visits: u32,
    pub status: RayStatus,
    /// Iterations waited since the last advance (rule D's watchdog).
    pub waited: u32,
    /// Left through the hull; the next entry peel looks for a re-entry.
    pub seeking_entry: bool,
    /// Ended after more segments than any ray of a valid grid has
    /// (`PeelInputs::max_segments`): a neighbour cycle of a broken grid.
    pub cycled: bool,
    /// Consecutive segments without progress in distance (a ray along a
    /// shared edge or vertex passes a few cells at one point; many more is a
    /// zero-length neighbour cycle, see `rule::finish_segment`).
    pub stalled: u32,
    /// Ended by the CPU step: no cell around it lies on its line.
    pub ended_off_grid: bool,
    /// The triangle the ray last left a cell through (NO_TRIANGLE before
    /// its first segment): where an exited ray left the grid.
    pub last_exit: u32,
}

impl RayState {
    pub fn entering(pixel: u32, cell: u32, distance: f64, depth: f32, value: f32) -> RayState {
        RayState {
            pixel,
            cell,
            distance,
            depth,
            value,
            integral: RayIntegral::default(),
            reentry: None,
            entered_through: u32::MAX,
            visits: 0,
            status: RayStatus::Active,
            waited: 0,
            seeking_entry: false,
            cycled: false,
            stalled: 0,
            ended_off_grid: false,
            last_exit: u32::MAX,
        }
    }

    pub fn is_active(&self) -> bool {
        self.status == RayStatus::Active
    }
}

/// One ray's state and, when paths are recorded, its path: what the
/// per-ray steps (row 17) may change, and nothing else, so rays can be
/// stepped in parallel.
pub struct RayMut<'a> {
    pub state: &'a mut RayState,
    pub path: Option<&'a mut Vec<u32>>,
}

/// One run's rays for a parallel step: its first ray index, the rays'
/// states and, when recorded, their paths.
pub type RunPiece<'a> = (u32, &'a mut [RayState], Option<&'a mut [Vec<u32>]>);

/// All rays of a frame, in pixel order, plus optional path recording.
#[derive(Default, Debug)]
pub struct Rays {
    pub rays: Vec<RayState>,
    /// When recording: the cells each ray exited, in order (debug hook).
    pub paths: Option<Vec<Vec<u32>>>,
}

impl Rays {
    pub fn clear(&mut self, record_paths: bool) {
        self.rays.clear();
        self.paths = if record_paths { Some(Vec::new()) } else { None };
    }

    pub fn push(&mut self, ray: RayState) {
        self.rays.push(ray);
        if let Some(p) = &mut self.paths {
            p.push(Vec::new());
        }
    }

    pub fn len(&self) -> usize {
        self.rays.len()
    }

    /// Ray `r` for a step.
    pub fn get_mut(&mut self, r: u32) -> RayMut<'_> {
        RayMut {
            state: &mut self.rays[r as usize],
            path: self.paths.as_mut().map(|p| &mut p[r as usize]),
        }
    }

    /// The rays of `runs` (disjoint, increasing ranges of ray indices) as
    /// separate mutable pieces, each with its first index, for stepping
    /// them in parallel.
    pub fn split_runs<'a>(&'a mut self, runs: &[super::rle::Run]) -> Vec<RunPiece<'a>> {
        let mut out = Vec::with_capacity(runs.len());
        let mut states: &mut [RayState] = &mut self.rays;
        let mut paths: Option<&mut [Vec<u32>]> = self.paths.as_deref_mut();
        let mut consumed = 0u32;
        for run in runs {
            let skip = (run.ray - consumed) as usize;
            let (_, rest) = std::mem::take(&mut states).split_at_mut(skip);
            let (piece, rest) = rest.split_at_mut(run.len as usize);
            states = rest;
            let path_piece = paths.take().map(|p| {
                let (_, rest) = p.split_at_mut(skip);
                let (piece, rest) = rest.split_at_mut(run.len as usize);
                paths = Some(rest);
                piece
            });
            out.push((run.ray, piece, path_piece));
            consumed = run.ray + run.len;
        }
        out
    }

    pub fn is_empty(&self) -> bool {
        self.rays.is_empty()
    }

    /// A hint to the CPU to bring ray `r`'s state (both cache lines it may
    /// span) into cache ahead of its use; changes nothing else. For the
    /// serial loops that visit the waiting rays, a few per cache line of
    /// 120-byte states, which the hardware's stride prefetcher misses.
    #[inline]
    pub fn prefetch(&self, r: u32) {
        #[cfg(target_arch = "x86_64")]
        if let Some(ray) = self.rays.get(r as usize) {
            use std::arch::x86_64::{_mm_prefetch, _MM_HINT_T0};
            let first = (ray as *const RayState).cast::<i8>();
            let last = first.wrapping_add(std::mem::size_of::<RayState>() - 1);
            // SAFETY: a prefetch is a hint, never a load: it cannot fault,
            // and both addresses lie inside `ray`.
            unsafe {
                _mm_prefetch::<_MM_HINT_T0>(first);
                _mm_prefetch::<_MM_HINT_T0>(last);
            }
        }
        #[cfg(not(target_arch = "x86_64"))]
        let _ = r;
    }

    /// Gives up on every active ray of `rle` (status Stuck, out of the
    /// RLE: the image keeps what each has); returns how many.
    pub fn give_up(&mut self, rle: &mut super::rle::ImageRle) -> usize {
        let stuck = rle.active_rays();
        for r in rle.rays() {
            self.rays[r as usize].status = RayStatus::Stuck;
        }
        rle.retain(|_| false);
        stuck
    }

    /// Bytes held (capacity), for `FrameStats::memory_mb`.
    pub fn bytes(&self) -> usize {
        self.rays.capacity() * std::mem::size_of::<RayState>()
    }

    /// The image so far: premultiplied colour and opacity of every ray, zero
    /// where no ray entered.
    pub fn image(&self, width: usize, height: usize) -> Image {
        let mut image = Image::new(width, height);
        for r in &self.rays {
            let i = &r.integral;
            image.rgba[r.pixel as usize] = [
                i.color[0] as f32,
                i.color[1] as f32,
                i.color[2] as f32,
                i.opacity() as f32,
            ];
        }
        image
    }

    /// Per-pixel visit counts (0 where no ray entered).
    pub fn visits(&self, pixel_count: usize) -> Vec<u32> {
        let mut v = vec![0; pixel_count];
        for r in &self.rays {
            v[r.pixel as usize] = r.visits;
        }
        v
    }
}
