//! The same inputs give the same image bits on any thread count: llvmpipe's
//! raster threads (`LP_NUM_THREADS` = 1, 2, 4, read when the context is
//! made, so each run is a process of its own) crossed with the threads that
//! step the rays (`RAYON_NUM_THREADS` = 1, 2). The frame statistics say how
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
    let png = dir.join(format!("{dataset}-lp{lp}-rayon{rayon}.png"));
    let json = dir.join(format!("{dataset}-lp{lp}-rayon{rayon}.json"));
    let out = Command::new(env!("CARGO_BIN_EXE_curvipeel"))
        .args(["render", "--dataset", dataset, "--size", size, "--out"])
        .arg(&png)
        .arg("--stats")
        .arg(&json)
        .env("LP_NUM_THREADS", lp.to_string())
        .env("RAYON_NUM_THREADS", rayon.to_string())
        .output()
        .expect("the curvipeel binary runs");
    assert!(
        out.status.success(),
        "render {dataset} LP_NUM_THREADS={lp} RAYON_NUM_THREADS={rayon}: {}",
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
