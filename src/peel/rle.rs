//! §3.2 (end): run-length encoding of image space (Levoy 1990), so that the
//! peeling loop skips pixels without a ray, and updated as rays finish
//! ("the RLE is updated for every pixel that is completed during peeling").
//!
//! A run is a maximal stretch of consecutive pixels (in y·width + x order)
//! whose rays are still active. Rays are stored in pixel order, so a run of
//! pixels is also a run of consecutive ray indices: a run is `(first pixel,
//! first ray, length)`. Runs may continue across the end of a scanline;
//! nothing here depends on rows.

/// One run of active rays.
use crate::gl::Region;
use rayon::prelude::*;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Run {
    pub pixel: u32,
    pub ray: u32,
    pub len: u32,
}

/// `retain_in_parallel` keeps the rays on the calling thread below this
/// many active rays (a task costs a few microseconds) …
const PARALLEL_RETAIN_RAYS: usize = 16_384;

/// … and above it gives each task this many runs.
const RUNS_PER_TASK: usize = 256;

/// Into `out`: the rays of `runs` for which `keep` holds, as runs (split
/// where a ray is dropped); returns how many.
fn retain_runs(runs: &[Run], keep: &mut impl FnMut(u32) -> bool, out: &mut Vec<Run>) -> usize {
    let mut active = 0;
    for r in runs {
        let mut open: Option<Run> = None;
        for k in 0..r.len {
            if keep(r.ray + k) {
                active += 1;
                match &mut open {
                    Some(o) => o.len += 1,
                    None => {
                        open = Some(Run {
                            pixel: r.pixel + k,
                            ray: r.ray + k,
                            len: 1,
                        })
                    }
                }
            } else if let Some(o) = open.take() {
                out.push(o);
            }
        }
        if let Some(o) = open {
            out.push(o);
        }
    }
    active
}

/// The encoded set of active rays.
#[derive(Clone, Debug, Default)]
pub struct ImageRle {
    runs: Vec<Run>,
    scratch: Vec<Run>,
    active: usize,
}

impl ImageRle {
    /// Encodes rays given by their pixels, in increasing pixel order; ray i
    /// is the i-th pixel.
    pub fn rebuild(&mut self, pixels: impl IntoIterator<Item = u32>) {
        self.runs.clear();
        self.active = 0;
        for (ray, pixel) in pixels.into_iter().enumerate() {
            let ray = ray as u32;
            match self.runs.last_mut() {
                Some(r) if r.pixel + r.len == pixel && r.ray + r.len == ray => r.len += 1,
                _ => self.runs.push(Run { pixel, ray, len: 1 }),
            }
            self.active += 1;
        }
    }

    /// Encodes the rays for which `active` holds (rays re-activated by an
    /// entry peel come back into the runs).
    pub fn rebuild_where(&mut self, pixels: &[u32], mut active: impl FnMut(u32) -> bool) {
        self.runs.clear();
        self.active = 0;
        for (ray, &pixel) in pixels.iter().enumerate() {
            let ray = ray as u32;
            if !active(ray) {
                continue;
            }
            match self.runs.last_mut() {
                Some(r) if r.pixel + r.len == pixel && r.ray + r.len == ray => r.len += 1,
                _ => self.runs.push(Run { pixel, ray, len: 1 }),
            }
            self.active += 1;
        }
    }

    pub fn runs(&self) -> &[Run] {
        &self.runs
    }

    /// Number of active rays.
    pub fn active_rays(&self) -> usize {
        self.active
    }

    pub fn is_empty(&self) -> bool {
        self.active == 0
    }

    /// Active ray indices, in pixel order.
    pub fn rays(&self) -> impl Iterator<Item = u32> + '_ {
        self.runs.iter().flat_map(|r| r.ray..r.ray + r.len)
    }

    /// Drops the rays for which `keep` is false, splitting runs where they
    /// were; no allocation once the scratch buffer has grown.
    pub fn retain(&mut self, mut keep: impl FnMut(u32) -> bool) {
        self.scratch.clear();
        self.active = retain_runs(&self.runs, &mut keep, &mut self.scratch);
        std::mem::swap(&mut self.runs, &mut self.scratch);
    }

    /// As [`ImageRle::retain`], on the pool's threads where the rays are
    /// many: each chunk of runs keeps its rays into runs of its own, joined
    /// in order, so the runs are the same on any number of threads (a run
    /// never spans two chunks).
    pub fn retain_in_parallel(&mut self, keep: impl Fn(u32) -> bool + Sync) {
        if self.active < PARALLEL_RETAIN_RAYS {
            return self.retain(keep);
        }
        let kept: Vec<(Vec<Run>, usize)> = self
            .runs
            .par_chunks(RUNS_PER_TASK)
            .map(|chunk| {
                let mut out = Vec::with_capacity(chunk.len());
                let active = retain_runs(chunk, &mut &keep, &mut out);
                (out, active)
            })
            .collect();
        self.scratch.clear();
        self.active = 0;
        for (runs, active) in kept {
            self.scratch.extend(runs);
            self.active += active;
        }
        std::mem::swap(&mut self.runs, &mut self.scratch);
    }

    /// Bytes held (capacity), for `FrameStats::memory_mb`.
    /// The bounding box of the active pixels of a `width`-wide image
    /// (`None` when none is active), from the runs alone: a run is
    /// consecutive pixel indices and may wrap to later rows.
    pub fn bounding_region(&self, width: usize) -> Option<Region> {
        let (mut x0, mut y0, mut x1, mut y1) = (usize::MAX, usize::MAX, 0, 0);
        for run in &self.runs {
            if run.len == 0 {
                continue;
            }
            let (first, last) = (run.pixel as usize, (run.pixel + run.len - 1) as usize);
            let (x, y) = (first % width, first / width);
            let (xl, yl) = (last % width, last / width);
            let (from, to) = if yl == y { (x, xl) } else { (0, width - 1) };
            x0 = x0.min(from);
            x1 = x1.max(to);
            y0 = y0.min(y);
            y1 = y1.max(yl);
        }
        (x0 != usize::MAX).then(|| Region {
            x: x0,
            y: y0,
            width: x1 + 1 - x0,
            height: y1 + 1 - y0,
        })
    }

    pub fn bytes(&self) -> usize {
        (self.runs.capacity() + self.scratch.capacity()) * std::mem::size_of::<Run>()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Rays 0..6 at pixels 0,1,2, 5,6, 9; rays 1 and 3 inactive: runs
    /// (pixel 0, ray 0, 1), (2, 2, 1), (6, 4, 1), (9, 5, 1).
    #[test]
    fn rebuild_where_keeps_only_active_rays_in_pixel_runs() {
        let pixels = [0u32, 1, 2, 5, 6, 9];
        let mut rle = ImageRle::default();
        rle.rebuild_where(&pixels, |r| r != 1 && r != 3);
        let runs: Vec<_> = rle.runs().iter().map(|r| (r.pixel, r.ray, r.len)).collect();
        assert_eq!(runs, vec![(0, 0, 1), (2, 2, 1), (6, 4, 1), (9, 5, 1)]);
        assert_eq!(rle.active_rays(), 4);
        rle.rebuild_where(&pixels, |_| true);
        let runs: Vec<_> = rle.runs().iter().map(|r| (r.pixel, r.ray, r.len)).collect();
        assert_eq!(runs, vec![(0, 0, 3), (5, 3, 2), (9, 5, 1)]);
    }

    #[test]
    fn encodes_runs_and_splits_them_as_rays_finish() {
        let mut rle = ImageRle::default();
        // Pixels 3,4,5, 9,10 and 20: three runs.
        rle.rebuild([3, 4, 5, 9, 10, 20]);
        assert_eq!(
            rle.runs(),
            &[
                Run {
                    pixel: 3,
                    ray: 0,
                    len: 3
                },
                Run {
                    pixel: 9,
                    ray: 3,
                    len: 2
                },
                Run {
                    pixel: 20,
                    ray: 5,
                    len: 1
                },
            ]
        );
        assert_eq!(rle.active_rays(), 6);
        // Ray 1 (pixel 4) and ray 5 (pixel 20) finish.
        rle.retain(|r| r != 1 && r != 5);
        assert_eq!(
            rle.runs(),
            &[
                Run {
                    pixel: 3,
                    ray: 0,
                    len: 1
                },
                Run {
                    pixel: 5,
                    ray: 2,
                    len: 1
                },
                Run {
                    pixel: 9,
                    ray: 3,
                    len: 2
                },
            ]
        );
        assert_eq!(rle.rays().collect::<Vec<_>>(), vec![0, 2, 3, 4]);
        rle.retain(|_| false);
        assert!(rle.is_empty() && rle.runs().is_empty());
    }

    /// The runs' bounding box, with a run that wraps from one row to the
    /// next covering whole rows.
    #[test]
    fn bounding_region_of_runs() {
        let mut rle = ImageRle::default();
        // 10 px wide: pixels 12, 13 (row 1) and 28, 29, 30, 31 (row 2, x 8–9, row 3, x 0–1).
        rle.rebuild([12u32, 13, 28, 29, 30, 31]);
        assert_eq!(
            rle.bounding_region(10),
            Some(Region {
                x: 0,
                y: 1,
                width: 10,
                height: 3
            })
        );
        rle.rebuild([12u32, 13, 24]);
        assert_eq!(
            rle.bounding_region(10),
            Some(Region {
                x: 2,
                y: 1,
                width: 3,
                height: 2
            })
        );
        rle.rebuild(std::iter::empty());
        assert_eq!(rle.bounding_region(10), None);
    }

    /// On the pool's threads the runs are the serial ones: 40,000 rays in
    /// runs of 1 to 12 pixels (far more than one task's runs), with every
    /// third and every seventh ray dropped, then all but a few.
    #[test]
    fn retain_in_parallel_equals_retain() {
        let mut pixels = Vec::new();
        let mut pixel = 0u32;
        while pixels.len() < 40_000 {
            let len = 1 + (pixel % 12);
            pixels.extend(pixel..pixel + len);
            pixel += len + 1 + pixel % 3;
        }
        let (mut serial, mut parallel) = (ImageRle::default(), ImageRle::default());
        serial.rebuild(pixels.iter().copied());
        parallel.rebuild(pixels.iter().copied());
        assert!(parallel.active_rays() >= PARALLEL_RETAIN_RAYS);
        assert!(parallel.runs().len() > 4 * RUNS_PER_TASK);
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(3)
            .build()
            .unwrap();
        for keep in [
            |r: u32| !r.is_multiple_of(3) && !r.is_multiple_of(7),
            |r: u32| r % 5000 == 1,
        ] {
            serial.retain(keep);
            pool.install(|| parallel.retain_in_parallel(keep));
            assert_eq!(parallel.runs(), serial.runs());
            assert_eq!(parallel.active_rays(), serial.active_rays());
        }
    }
}
