//! The same inputs give the same image bits on any thread count: llvmpipe's
//! raster threads (`LP_NUM_THREADS` = 1, 2, 4, read when the context is
//! made, so each run is a process of its own) crossed with the threads that
//! step the rays (`RAYON_NUM_THREADS` = 1, 2), and the command line's own
//! pools where neither is set. The frame statistics say how
//! many threads of each kind really ran, so a variable the renderer ignored
//! would fail here rather than pass unnoticed.

mod common;

use std::path::Path;
use std::process::Command;

struct Run {
    pixels: Vec<u8>,
    stats: serde_json::Value,
}

fn render(dataset: &str, size: &str, lp: usize, rayon: usize, dir: &Path) -> Run {
    render_with(dataset, size, Some((lp, rayon)), dir)
}

/// `pools`: (LP_NUM_THREADS, RAYON_NUM_THREADS), or neither set (the
/// command line's default pools).
fn render_with(dataset: &str, size: &str, pools: Option<(usize, usize)>, dir: &Path) -> Run {
    let name = match pools {
        Some((lp, rayon)) => format!("{dataset}-lp{lp}-rayon{rayon}"),
        None => format!("{dataset}-default-pools"),
    };
    let png = dir.join(format!("{name}.png"));
    let json = dir.join(format!("{name}.json"));
    let mut command = Command::new(env!("CARGO_BIN_EXE_curvipeel"));
    command
        .args(["render", "--dataset", dataset, "--size", size, "--out"])
        .arg(&png)
        .arg("--stats")
        .arg(&json);
    match pools {
        Some((lp, rayon)) => command
            .env("LP_NUM_THREADS", lp.to_string())
            .env("RAYON_NUM_THREADS", rayon.to_string()),
        None => command
            .env_remove("LP_NUM_THREADS")
            .env_remove("RAYON_NUM_THREADS"),
    };
    let out = command.output().expect("the curvipeel binary runs");
    assert!(
        out.status.success(),
        "render {name}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let pixels = image::open(&png)
        .expect("the PNG it wrote")
        .into_rgba8()
        .into_raw();
    let stats = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    Run { pixels, stats }
}

fn check(dataset: &str, size: &str, runs: &[(usize, usize)]) {
    let dir = common::scratch_dir(&format!("determinism_{dataset}"));
    let first = render(dataset, size, runs[0].0, runs[0].1, &dir);
    // The image is not empty: an all-black frame would match itself trivially.
    // Blunt Fin and LOX Post at these sizes cover well over 10 % of the image.
    let lit = first
        .pixels
        .chunks(4)
        .filter(|p| p[..3] != [0, 0, 0])
        .count();
    assert!(
        lit * 10 > first.pixels.len() / 4,
        "{dataset}: only {lit} lit pixels"
    );
    for &(lp, rayon) in runs {
        let run = if (lp, rayon) == runs[0] {
            Run {
                pixels: first.pixels.clone(),
                stats: first.stats.clone(),
            }
        } else {
            render(dataset, size, lp, rayon, &dir)
        };
        assert_eq!(
            run.stats["cpu_threads"], rayon,
            "{dataset}: RAYON_NUM_THREADS={rayon} not honoured"
        );
        assert_eq!(
            run.stats["gl_threads"], lp,
            "{dataset}: LP_NUM_THREADS={lp} not honoured"
        );
        let differing = run
            .pixels
            .iter()
            .zip(&first.pixels)
            .filter(|(a, b)| a != b)
            .count();
        assert_eq!(
            differing,
            0,
            "{dataset}: LP_NUM_THREADS={lp} RAYON_NUM_THREADS={rayon} differs from \
             LP_NUM_THREADS={} RAYON_NUM_THREADS={} in {differing} bytes (images in {})",
            runs[0].0,
            runs[0].1,
            dir.display()
        );
        for count in ["iterations", "rendered_cells", "rays", "cpu_steps"] {
            assert_eq!(run.stats[count], first.stats[count], "{dataset}: {count}");
        }
    }
}

#[test]
fn blunt_fin_has_the_same_bits_on_1_2_4_raster_threads_and_1_2_ray_threads() {
    let mut runs = Vec::new();
    for lp in [1, 2, 4] {
        for rayon in [1, 2] {
            runs.push((lp, rayon));
        }
    }
    check("bluntfin", "96", &runs);
}

#[test]
fn lox_post_with_reentry_has_the_same_bits_at_the_extremes() {
    check("post", "64", &[(1, 1), (4, 2), (2, 1)]);
}

/// Without `LP_NUM_THREADS` and `RAYON_NUM_THREADS` the command line sizes
/// the pools itself: a ray thread per core and one raster thread more
/// (`PoolSizes::for_machine`, measured in docs/performance.md), and the
/// image is the same bits as on one thread of each.
#[test]
fn the_default_pools_are_a_ray_thread_per_core_and_one_raster_thread_more() {
    let dir = common::scratch_dir("determinism_default_pools");
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let single = render("bluntfin", "96", 1, 1, &dir);
    let default = render_with("bluntfin", "96", None, &dir);
    assert_eq!(default.stats["cpu_threads"], cores, "ray threads");
    assert_eq!(default.stats["gl_threads"], cores + 1, "raster threads");
    assert!(
        default.pixels == single.pixels,
        "the default pools' image differs from one thread's (images in {})",
        dir.display()
    );
}
