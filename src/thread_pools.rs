//! The two thread pools of a frame, sized together: llvmpipe's raster
//! threads (`LP_NUM_THREADS`, read by Mesa when the EGL display is
//! initialised, so it must be in the environment before the first
//! `GlContext`) and the threads that step the rays (a rayon pool of the
//! renderer's own, threads named `thread_cpu::RAY_THREAD_PREFIX`N).
//!
//! `render --threads N` sizes both from N ([`PoolSizes::for_threads`]);
//! without it `LP_NUM_THREADS` and `RAYON_NUM_THREADS` are honoured where
//! set, and the machine's cores size the rest ([`PoolSizes::for_machine`]:
//! one raster thread more than cores; the command line applies it as its
//! first step). The image never depends on either size
//! (tests/determinism_threads.rs).

use crate::error::{Error, Result};
use crate::thread_cpu::RAY_THREAD_PREFIX;

/// How many threads of each kind a frame runs on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PoolSizes {
    /// llvmpipe's raster threads (`LP_NUM_THREADS`; 0: the drawing thread
    /// rasterises itself).
    pub raster: usize,
    /// The threads that step the rays and run the CPU cull.
    pub rays: usize,
}

/// The machine's cores (`available_parallelism`, 1 where unknown).
pub fn cores() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

fn env_count(name: &str) -> Option<usize> {
    std::env::var(name).ok()?.trim().parse().ok()
}

impl PoolSizes {
    /// The pools for `threads` cores (`--threads N`). Both pools are
    /// oversubscribed on purpose: the drawing thread, the raster threads
    /// and the ray threads take turns within an iteration (docs/performance.md),
    /// so a pool sized to the cores leaves them idle while another part runs.
    pub fn for_threads(threads: usize) -> PoolSizes {
        let n = threads.max(1);
        PoolSizes { raster: n, rays: n }
    }

    /// The pools where neither `--threads` nor the environment sizes them:
    /// a ray thread per core and one raster thread more. llvmpipe cuts a
    /// pass into 64×64 tiles of uneven work and the drawing thread waits
    /// for the last of them; a spare raster thread keeps both cores busy
    /// while one tile lags. Measured on the 2-core VM, alternately, the
    /// kit's views at 256² (docs/performance.md): 3 raster threads against
    /// 2 shortened the frame in 10 of 11 paired rounds of Blunt Fin, 9 of
    /// 11 of LOX Post and 6 of 8 of Neghip, by 1–22 % in the runs'
    /// medians; at 512² the two were within the noise; 4 were no better
    /// than 2.
    pub fn for_machine() -> PoolSizes {
        let n = cores();
        PoolSizes {
            raster: n + 1,
            rays: n,
        }
    }

    /// `LP_NUM_THREADS` and `RAYON_NUM_THREADS` where set (as Mesa and
    /// rayon read them), else [`PoolSizes::for_machine`]'s.
    pub fn from_environment() -> PoolSizes {
        let default = PoolSizes::for_machine();
        PoolSizes {
            raster: env_count("LP_NUM_THREADS").unwrap_or(default.raster),
            rays: env_count("RAYON_NUM_THREADS")
                .filter(|&n| n > 0)
                .unwrap_or(default.rays),
        }
    }

    /// Puts the raster pool's size into the environment as
    /// `LP_NUM_THREADS` and the ray pool's as `RAYON_NUM_THREADS`, so the
    /// next renderer (and every later one in this process) uses them. Fails
    /// once the EGL display is open: Mesa has read `LP_NUM_THREADS` then.
    /// Call it before any other thread runs (the CLI's first step).
    pub fn apply(&self) -> Result<()> {
        if crate::gl::context::display_is_open() {
            return Err(Error::setting(
                "threads",
                "thread counts set before the first GL context (Mesa reads LP_NUM_THREADS once)",
                "a GL context already exists in this process",
            ));
        }
        std::env::set_var("LP_NUM_THREADS", self.raster.to_string());
        std::env::set_var("RAYON_NUM_THREADS", self.rays.to_string());
        Ok(())
    }
}

/// The ray pool: `threads` rayon threads named `peel-rays-N`.
pub fn ray_pool(threads: usize) -> Result<rayon::ThreadPool> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads.max(1))
        .thread_name(|i| format!("{RAY_THREAD_PREFIX}{i}"))
        .build()
        .map_err(|e| Error::Other(format!("a pool of {threads} ray threads: {e}")))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn threads_size_both_pools_and_never_zero() {
        let one = PoolSizes::for_threads(0);
        assert!(one.raster >= 1 && one.rays >= 1, "{one:?}");
        let two = PoolSizes::for_threads(2);
        assert!(two.rays >= 2 && two.raster >= 2, "{two:?}");
        let machine = PoolSizes::for_machine();
        assert_eq!(machine.rays, cores());
        assert_eq!(machine.raster, cores() + 1);
    }

    #[test]
    fn the_ray_pool_names_its_threads() {
        let pool = ray_pool(2).unwrap();
        let names: Vec<String> = pool.broadcast(|_| {
            std::thread::current()
                .name()
                .unwrap_or_default()
                .to_string()
        });
        assert_eq!(names.len(), 2);
        assert!(
            names.iter().all(|n| n.starts_with(RAY_THREAD_PREFIX)),
            "{names:?}"
        );
    }
}
