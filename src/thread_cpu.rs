//! Where a frame's CPU time goes, per thread of this process (Linux): the
//! calling thread's GL work (vertex processing, triangle setup and binning
//! run in the thread that calls the draw on llvmpipe), llvmpipe's raster
//! threads (`llvmpipe-N` in /proc/self/task/*/comm), the threads that step
//! the rays (named [`RAY_THREAD_PREFIX`]N), the threads of the other GL
//! contexts of a banded pass ([`GL_CONTEXT_THREAD_PREFIX`]N, counted as GL
//! calls), and any other thread.
//!
//! Each thread's CPU clock is read with `clock_gettime` on its per-thread
//! CPU clock (the clock id `pthread_getcpuclockid` makes from a thread ID):
//! nanoseconds, not the 10 ms ticks of /proc/.../stat. Where the clocks
//! cannot be read (not Linux) every reading is zero.

use serde::Serialize;
use std::time::Duration;

/// The name prefix of the threads that step the rays (`PeelingRenderer`'s
/// pool), which is how a snapshot tells them from other threads.
pub const RAY_THREAD_PREFIX: &str = "peel-rays-";

/// The name prefix of the threads that draw with GL contexts of their own
/// (`peel::band_contexts`): their CPU time is GL calls.
pub const GL_CONTEXT_THREAD_PREFIX: &str = "peel-gl-";

/// CPU time of the calling thread so far.
pub fn calling_thread_cpu() -> Duration {
    clock_cpu(libc::CLOCK_THREAD_CPUTIME_ID)
}

fn clock_cpu(clock: libc::clockid_t) -> Duration {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: clock_gettime writes one timespec; an invalid clock (a thread
    // that ended) returns -1 and leaves it zero.
    if unsafe { libc::clock_gettime(clock, &mut ts) } != 0 {
        return Duration::ZERO;
    }
    Duration::new(ts.tv_sec as u64, ts.tv_nsec as u32)
}

/// The per-thread CPU clock of thread `tid` of this process (Linux's
/// `MAKE_THREAD_CPUCLOCK(tid, CPUCLOCK_SCHED)`, what glibc's
/// `pthread_getcpuclockid` returns).
fn thread_clock(tid: i32) -> libc::clockid_t {
    ((!tid) << 3) | 4 | 2
}

fn calling_tid() -> i32 {
    // SAFETY: gettid has no preconditions.
    unsafe { libc::syscall(libc::SYS_gettid) as i32 }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Class {
    Caller,
    Raster,
    Rays,
    Other,
    /// A thread of its own that draws with another GL context
    /// (`peel::band_contexts`): all of its time is GL calls.
    GlContext,
}

/// Every thread's CPU clock at one moment, classified.
#[derive(Clone, Debug, Default)]
pub struct Snapshot {
    threads: Vec<(i32, Class, Duration)>,
}

impl Snapshot {
    /// Reads every thread of this process; the calling thread is the one
    /// whose GL work `ThreadCpu::gl_calls_s` splits off.
    pub fn now() -> Snapshot {
        let caller = calling_tid();
        let Ok(tasks) = std::fs::read_dir("/proc/self/task") else {
            return Snapshot::default();
        };
        let threads = tasks
            .filter_map(|t| {
                let t = t.ok()?;
                let tid: i32 = t.file_name().to_str()?.parse().ok()?;
                let comm = std::fs::read_to_string(t.path().join("comm")).ok()?;
                let class = if tid == caller {
                    Class::Caller
                } else if comm.starts_with("llvmpipe-") {
                    Class::Raster
                } else if comm.starts_with(GL_CONTEXT_THREAD_PREFIX) {
                    Class::GlContext
                } else if comm.starts_with(RAY_THREAD_PREFIX) {
                    Class::Rays
                } else {
                    Class::Other
                };
                Some((tid, class, clock_cpu(thread_clock(tid))))
            })
            .collect();
        Snapshot { threads }
    }

    /// CPU seconds per class between `earlier` and this snapshot (a thread
    /// started in between counts from zero); `gl_calls` is the calling
    /// thread's CPU time inside GL calls, `wall` the interval.
    pub fn since(&self, earlier: &Snapshot, gl_calls: Duration, wall: Duration) -> ThreadCpu {
        let mut per = [Duration::ZERO; 5];
        for &(tid, class, now) in &self.threads {
            let before = earlier
                .threads
                .iter()
                .find(|t| t.0 == tid)
                .map_or(Duration::ZERO, |t| t.2);
            per[class as usize] += now.saturating_sub(before);
        }
        let [caller, raster, rays, other, gl_contexts] = per.map(|d| d.as_secs_f64());
        let gl_calls_s = gl_calls.as_secs_f64().min(caller);
        ThreadCpu::new(
            gl_calls_s + gl_contexts,
            raster,
            rays + caller - gl_calls_s,
            other,
            wall.as_secs_f64(),
        )
    }
}

/// A frame's CPU seconds per part, and how many cores it kept busy.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct ThreadCpu {
    /// The calling thread inside GL calls: vertex processing, triangle
    /// setup and binning (llvmpipe runs them in the drawing thread), uploads
    /// and the readbacks' copies; plus all of the other GL contexts'
    /// threads (`Pipeline::gl_contexts`).
    pub gl_calls_s: f64,
    /// llvmpipe's raster threads (fragment shading, depth test, stores).
    pub raster_s: f64,
    /// The ray threads and the calling thread outside GL calls: row 17's
    /// steps, the render list, the CPU cull, the RLE, the repairs' CPU work.
    pub rays_s: f64,
    /// Any other thread of the process (Mesa's shader-cache thread, ...).
    pub other_s: f64,
    /// The sum of the four.
    pub total_s: f64,
    /// The wall-clock seconds they were measured over.
    pub wall_s: f64,
    /// total_s / wall_s.
    pub cores_used: f64,
    /// The machine's cores (`available_parallelism`).
    pub cores: usize,
    /// The share of the cores' time nobody in this process used:
    /// 1 − cores_used / cores.
    pub idle_share: f64,
}

impl ThreadCpu {
    pub fn new(gl_calls_s: f64, raster_s: f64, rays_s: f64, other_s: f64, wall_s: f64) -> Self {
        let total_s = gl_calls_s + raster_s + rays_s + other_s;
        let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
        let cores_used = if wall_s > 0.0 { total_s / wall_s } else { 0.0 };
        ThreadCpu {
            gl_calls_s,
            raster_s,
            rays_s,
            other_s,
            total_s,
            wall_s,
            cores_used,
            cores,
            idle_share: (1.0 - cores_used / cores as f64).max(0.0),
        }
    }

    /// Sums (frames of a series): cores_used of the sum.
    pub fn add(&self, other: &ThreadCpu) -> ThreadCpu {
        ThreadCpu::new(
            self.gl_calls_s + other.gl_calls_s,
            self.raster_s + other.raster_s,
            self.rays_s + other.rays_s,
            self.other_s + other.other_s,
            self.wall_s + other.wall_s,
        )
    }

    /// One line: the parts in seconds, the cores used and the idle share.
    pub fn describe(&self) -> String {
        format!(
            "GL calls {:.3} s, raster threads {:.3} s, ray stepping {:.3} s, other {:.3} s = \
             {:.3} CPU s over {:.3} s: {:.2} cores used of {}, {:.0} % idle",
            self.gl_calls_s,
            self.raster_s,
            self.rays_s,
            self.other_s,
            self.total_s,
            self.wall_s,
            self.cores_used,
            self.cores,
            100.0 * self.idle_share
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::Mutex;
    use std::time::Instant;

    /// Held by `spin_a_thread_named`.
    static SPINNING: Mutex<()> = Mutex::new(());

    /// The CPU seconds per class over 250 ms in which a thread named `name`
    /// spins for 150 ms (one spinner at a time: each snapshot sees every
    /// thread of the process, and two spinners would share the cores).
    fn spin_a_thread_named(name: String) -> ThreadCpu {
        let _one_at_a_time = SPINNING.lock().unwrap_or_else(|e| e.into_inner());
        let before = Snapshot::now();
        let started = Instant::now();
        std::thread::Builder::new()
            .name(name)
            .spawn(|| {
                let t = Instant::now();
                let mut x = 0u64;
                while t.elapsed() < Duration::from_millis(150) {
                    x = std::hint::black_box(x.wrapping_mul(31).wrapping_add(7));
                }
                // Keep the thread alive until the snapshot below sees it.
                std::thread::sleep(Duration::from_millis(200));
                x
            })
            .unwrap();
        std::thread::sleep(Duration::from_millis(250));
        Snapshot::now().since(&before, Duration::ZERO, started.elapsed())
    }

    /// A thread of another GL context (`peel::band_contexts`) that spins
    /// counts as GL calls, not as ray work or other.
    #[test]
    fn a_spinning_gl_context_thread_is_counted_as_gl_calls() {
        let cpu = spin_a_thread_named(format!("{GL_CONTEXT_THREAD_PREFIX}1"));
        // As the ray thread's test: a third of the 150 ms, at most its wall.
        assert!(
            cpu.gl_calls_s > 0.05 && cpu.gl_calls_s < 0.3,
            "GL context thread CPU {cpu:?}"
        );
        assert!(cpu.other_s < 0.05, "counted as other: {cpu:?}");
    }

    /// A thread that spins counts its CPU time in its own class, and the
    /// calling thread's clock advances while it works: the clocks are real.
    #[test]
    fn a_spinning_ray_thread_is_counted_as_ray_work() {
        let cpu = spin_a_thread_named(format!("{RAY_THREAD_PREFIX}0"));
        // 150 ms of spinning; a loaded machine may deschedule it, so ask for
        // a third of it, and no more than its wall time.
        assert!(
            cpu.rays_s > 0.05 && cpu.rays_s < 0.3,
            "ray thread CPU {cpu:?}"
        );
        assert_eq!(cpu.raster_s, 0.0, "no llvmpipe thread here: {cpu:?}");
        assert!((cpu.cores_used - cpu.total_s / cpu.wall_s).abs() < 1e-12);
    }

    #[test]
    fn the_calling_threads_clock_moves_with_work_not_with_sleep() {
        let a = calling_thread_cpu();
        std::thread::sleep(Duration::from_millis(50));
        let b = calling_thread_cpu();
        let t = Instant::now();
        let mut x = 0u64;
        while t.elapsed() < Duration::from_millis(50) {
            x = std::hint::black_box(x.wrapping_add(1));
        }
        let c = calling_thread_cpu();
        // Sleeping costs well under 10 ms of CPU; spinning 50 ms costs at
        // least 5 ms of it even on a machine shared tenfold.
        assert!(b - a < Duration::from_millis(10), "slept: {:?}", b - a);
        assert!(c - b > Duration::from_millis(5), "spun: {:?}", c - b);
    }
}
