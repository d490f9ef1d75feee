//! How pre-processing and frame time grow with the number of cells
//! (10⁴ to 2·10⁶, at 256²) and with the image size (128² to 1024², at
//! 10⁵ and at 2·10⁶ cells), on a synthetic curvilinear grid: `warped(n, n,
//! n, 0.2)`, unit cells under a smooth sine warp (every cell convex), the
//! scalar linear, the generic preset's view (the whole grid framed) and
//! transfer function. Prints a table and writes `scale.csv` and
//! `scale.png` (log-log) to `$CURVIPEEL_SCALE_OUT` (default `target/scale`);
//! README "Hardening" shows the plot.
//!
//! Columns: *pre-processing* is §3.1 (`mesh_for_rendering`: triangles, IDs,
//! LUT, outer cells, seams) plus the renderer's set-up (EGL context, shader
//! compilation, building and uploading the static vertex buffer, warm-up
//! draws); *frame* is the first frame of the renderer (shaders warmed);
//! *peak RSS* is VmHWM since the grid was built (reset per grid with
//! /proc/self/clear_refs), so it counts the grid, the mesh, the vertex
//! buffer (CPU build and llvmpipe's copy) and the frame's state.
//! `CURVIPEEL_SCALE_MAX_CELLS` caps the grids (a quick run). Asserts
//! nothing about speed. Run: `cargo bench --bench scale` (needs EGL + Mesa).

use curvipeel::frame::FrameConfig;
use curvipeel::grid::synthetic;
use curvipeel::harness::fuzz::memory;
use curvipeel::harness::plot::{Mark, Plot, Series};
use curvipeel::peel::{mesh_for_rendering, PeelingRenderer};
use curvipeel::scene::presets::{preset, PresetKind};
use std::fmt::Write as _;
use std::path::PathBuf;
use std::time::Instant;

fn fail(what: &str, e: impl std::fmt::Display) -> ! {
    eprintln!("{what}: {e}");
    std::process::exit(1)
}

struct Row {
    cells: usize,
    size: usize,
    preprocess_s: f64,
    setup_s: f64,
    frame_s: f64,
    iterations: usize,
    peak_mib: f64,
}

fn mib(bytes: Option<u64>) -> f64 {
    bytes.unwrap_or(0) as f64 / (1024.0 * 1024.0)
}

/// One grid of about `target` cells, rendered at each of `sizes`.
fn measure(target: usize, sizes: &[usize]) -> Vec<Row> {
    let n = (target as f64).cbrt().round() as usize;
    memory::reset_peak();
    let grid = synthetic::warped(n, n, n, 0.2);
    let started = Instant::now();
    let mesh = mesh_for_rendering(&grid);
    let preprocess_s = started.elapsed().as_secs_f64();
    let started = Instant::now();
    let mut renderer = PeelingRenderer::new(&grid, mesh).unwrap_or_else(|e| fail("renderer", e));
    let setup_s = started.elapsed().as_secs_f64();
    let p = preset(PresetKind::Generic, &grid);
    sizes
        .iter()
        .map(|&size| {
            let mut config = FrameConfig::new(size, size, p.camera);
            config.integration.sample_distance = p.sample_distance;
            let (_, stats) = renderer
                .render(&config, &p.transfer)
                .unwrap_or_else(|e| fail("frame", e));
            let row = Row {
                cells: grid.cell_count(),
                size,
                preprocess_s,
                setup_s,
                frame_s: stats.total_s,
                iterations: stats.peel.iterations,
                peak_mib: mib(memory::peak_rss_bytes()),
            };
            println!(
                "{:>9} {:>5} | {:>10.3} {:>9.3} | {:>9.3} {:>6} | {:>9.0}",
                row.cells,
                row.size,
                row.preprocess_s,
                row.setup_s,
                row.frame_s,
                row.iterations,
                row.peak_mib
            );
            row
        })
        .collect()
}

fn main() {
    let max_cells: usize = std::env::var("CURVIPEEL_SCALE_MAX_CELLS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(2_000_000);
    let out = std::env::var_os("CURVIPEEL_SCALE_OUT")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("target/scale"));
    println!("synthetic warped n³ grid, generic view; times in s; peak RSS in MiB (VmHWM since the grid was built)");
    println!(
        "{:>9} {:>5} | {:>10} {:>9} | {:>9} {:>6} | {:>9}",
        "cells", "size", "§3.1 mesh", "GL setup", "frame", "iter", "peak RSS"
    );
    let mut rows = Vec::new();
    // Growth with cells at 256², and with image size at 10⁵ cells.
    for target in [10_000usize, 100_000, 500_000, 1_000_000, 2_000_000] {
        if target > max_cells {
            continue;
        }
        let sizes: &[usize] = match target {
            100_000 => &[128, 256, 512, 1024],
            2_000_000 => &[256, 1024],
            _ => &[256],
        };
        rows.extend(measure(target, sizes));
    }
    let mut csv = String::from("cells,size,preprocess_s,setup_s,frame_s,iterations,peak_rss_mib\n");
    for r in &rows {
        let _ = writeln!(
            csv,
            "{},{},{:.4},{:.4},{:.4},{},{:.1}",
            r.cells, r.size, r.preprocess_s, r.setup_s, r.frame_s, r.iterations, r.peak_mib
        );
    }
    std::fs::create_dir_all(&out).unwrap_or_else(|e| fail(&out.display().to_string(), e));
    std::fs::write(out.join("scale.csv"), csv).unwrap_or_else(|e| fail("scale.csv", e));
    // One log-log plot: time against cells (256²) and against pixels (10⁵ cells).
    let at = |size: usize| rows.iter().filter(move |r| r.size == size);
    let by_cells_frame: Vec<(f64, f64)> = at(256).map(|r| (r.cells as f64, r.frame_s)).collect();
    let by_cells_pre: Vec<(f64, f64)> = at(256)
        .map(|r| (r.cells as f64, r.preprocess_s + r.setup_s))
        .collect();
    let small = rows.iter().map(|r| r.cells).min().unwrap_or(0);
    let fixed = rows
        .iter()
        .filter(|r| r.cells > small)
        .map(|r| r.cells)
        .min()
        .unwrap_or(small);
    let by_pixels: Vec<(f64, f64)> = rows
        .iter()
        .filter(|r| r.cells == fixed)
        .map(|r| ((r.size * r.size) as f64, r.frame_s))
        .collect();
    let largest = rows.iter().map(|r| r.cells).max().unwrap_or(0);
    let by_pixels_largest: Vec<(f64, f64)> = rows
        .iter()
        .filter(|r| r.cells == largest && largest != fixed)
        .map(|r| ((r.size * r.size) as f64, r.frame_s))
        .collect();
    let times: Vec<f64> = by_cells_frame
        .iter()
        .chain(&by_cells_pre)
        .chain(&by_pixels)
        .chain(&by_pixels_largest)
        .map(|p| p.1)
        .collect();
    let lo = times.iter().copied().fold(f64::INFINITY, f64::min) / 2.0;
    let hi = times.iter().copied().fold(0.0, f64::max) * 20.0; // room for the legend
    let mut plot = Plot::new(
        "curvipeel: growth with cells and pixels (2-core VM, llvmpipe)",
        "cells (at 256²)  /  pixels (at ~10⁵ and ~2·10⁶ cells)",
        "seconds",
    )
    .log_log()
    .with_y_range(lo, hi)
    .with_series(Series::new(
        "frame vs cells (256²)",
        by_cells_frame,
        Mark::LinePoints,
    ))
    .with_series(Series::new(
        "pre-processing + GL setup vs cells",
        by_cells_pre,
        Mark::LinePoints,
    ))
    .with_series(Series::new(
        format!("frame vs pixels ({fixed} cells)"),
        by_pixels,
        Mark::LinePoints,
    ));
    if !by_pixels_largest.is_empty() {
        plot = plot.with_series(Series::new(
            format!("frame vs pixels ({largest} cells)"),
            by_pixels_largest,
            Mark::LinePoints,
        ));
    }
    plot.save_png(&out.join("scale.png"))
        .unwrap_or_else(|e| fail("scale.png", e));
    println!(
        "wrote {} and {}",
        out.join("scale.csv").display(),
        out.join("scale.png").display()
    );
}
