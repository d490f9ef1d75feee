//! The fast frame beside the paper-literal one and the GL floor, in one
//! process: Blunt Fin, LOX Post and Neghip (Table 1's views, or the VTK
//! benchmark's with `CURVIPEEL_BENCH_VIEWS=../shared/bench/vtk/views`) at
//! 256² and 512².
//!
//! * **literal**: the paper's drawing and integration: two passes per
//!   iteration (IDs, then values), every triangle of every active cell,
//!   the whole image cleared and read, sampled integration (§3.4).
//! * **fast**: the default: one draw into two attachments, CPU exit-face
//!   cull, scissor to the live rays, closed-form integration, rays in
//!   parallel.
//! * **floor**: the fast frame's own exit-pass triangle lists, each drawn
//!   once in its region with glFinish, no readback, no CPU work: what the
//!   GL costs for the same triangles with nothing else.
//!
//! Under each row, the median fast frame's CPU seconds per thread kind
//! (`thread_cpu`: the drawing thread's GL calls, llvmpipe's raster
//! threads, the ray stepping, and the cores it kept busy), and the same
//! frame drawn as one pass per iteration on one GL context (the fast
//! frame's default draws the iterations of 3,000 active cells or more in
//! 2 bands on 2 contexts, `peel::band_contexts`), with its time: the
//! overlap on and off.
//!
//! Last under each row: the frame's GL part and CPU part each alone, one
//! replay each of a recording of the one-pass frame (`peel::replay`,
//! `render --replay`), and the frames over the larger of the two.
//!
//! Under those, the frame's cost model (`cost_model`): each term's work
//! count, its unit cost measured alone and as realised in the frame, the
//! floor the isolated costs give over the cores, the dominant term. After
//! the datasets, synthetic warped grids of 10 k to 1 M cells (the fast
//! frame and its model only). `CURVIPEEL_BENCH_QUICK=1`: the fast frame
//! and its model only, everywhere.
//!
//! Each configuration: one warm-up frame, then the median of `FRAMES`.
//! A benchmark prints numbers; it asserts nothing about speed. Run:
//! `cargo bench --bench frame` (needs EGL + Mesa; the datasets are read as
//! `render --dataset` reads them, through the data lookup: $CURVIPEEL_DATA_DIR or the user cache).

use curvipeel::cost_model;
use curvipeel::frame::{FrameConfig, FrameStats};
use curvipeel::gl::Region;
use curvipeel::grid::datasets::{self, Dataset};
use curvipeel::grid::synthetic;
use curvipeel::integrate::IntegrationMethod;
use curvipeel::peel::geometry::TriangleList;
use curvipeel::peel::{mesh_for_rendering, PeelingRenderer, Pipeline};
use curvipeel::scene::presets::{preset, PresetKind};
use curvipeel::scene::{CameraSpec, TransferFunction};
use std::path::PathBuf;

const FRAMES: usize = 3;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn fail(what: &str, e: impl std::fmt::Display) -> ! {
    eprintln!("{what}: {e}");
    std::process::exit(1)
}

/// Median frame statistics of `FRAMES` frames after one warm-up frame.
fn frames(
    r: &mut PeelingRenderer,
    config: &FrameConfig,
    tf: &TransferFunction,
) -> (f64, f64, f64, FrameStats) {
    r.render(config, tf)
        .unwrap_or_else(|e| fail("warm-up frame", e));
    let stats: Vec<FrameStats> = (0..FRAMES)
        .map(|_| r.render(config, tf).unwrap_or_else(|e| fail("frame", e)).1)
        .collect();
    // The median frame's own statistics (its per-thread CPU seconds).
    let mut order: Vec<usize> = (0..stats.len()).collect();
    order.sort_by(|&a, &b| stats[a].total_s.total_cmp(&stats[b].total_s));
    (
        median(stats.iter().map(|s| s.total_s).collect()),
        median(stats.iter().map(|s| s.gl_s).collect()),
        median(stats.iter().map(|s| s.cpu_s).collect()),
        stats[order[order.len() / 2]].clone(),
    )
}

/// The cost model of `stats` (the median fast frame), with the unit costs
/// measured alone at `config`'s size.
fn print_model(
    r: &mut PeelingRenderer,
    config: &FrameConfig,
    tf: &TransferFunction,
    stats: &FrameStats,
) {
    let units = r
        .measure_unit_costs(config, tf)
        .unwrap_or_else(|e| fail("unit costs", e));
    println!(
        "{:<16} | cost model: {}",
        "",
        cost_model::describe_units(&units)
    );
    print!(
        "{}",
        cost_model::of_frame(stats, &units).describe(&format!("{:<16} |   ", ""))
    );
}

/// The fast frame and its cost model on synthetic warped grids of 10 k to
/// 1 M cells at 256² (the generic preset: a framing view, a ramp).
fn synthetic_grids() {
    for n in [22usize, 37, 63, 100] {
        let grid = synthetic::warped(n, n, n, 0.2);
        let p = preset(PresetKind::Generic, &grid);
        let mut renderer = PeelingRenderer::new(&grid, mesh_for_rendering(&grid))
            .unwrap_or_else(|e| fail("renderer", e));
        let mut config = FrameConfig::new(256, 256, p.camera);
        config.integration.sample_distance = p.sample_distance;
        let (fast, _, _, stats) = frames(&mut renderer, &config, &p.transfer);
        println!(
            "warped {n}³ ({} cells) 256 | fast {:.1} ms, {} iterations; {}",
            grid.cell_count(),
            1e3 * fast,
            stats.peel.iterations,
            stats.thread_cpu.describe()
        );
        print_model(&mut renderer, &config, &p.transfer, &stats);
    }
}

fn main() {
    let quick = std::env::var_os("CURVIPEEL_BENCH_QUICK").is_some();
    let views = std::env::var_os("CURVIPEEL_BENCH_VIEWS").map(PathBuf::from);
    let dir = datasets::DataLookup::from_flag(None);
    println!(
        "views: {}; {FRAMES} frames per configuration after one warm-up; times in ms",
        views
            .as_ref()
            .map_or("Table 1's (reference/views)".into(), |v| v
                .display()
                .to_string())
    );
    println!(
        "{:<10} {:>5} | {:>9} {:>9} {:>7} | {:>8} {:>8} {:>8} {:>6} | {:>8} {:>8} {:>8} | iterations",
        "dataset", "size", "literal", "fast", "lit/fast", "fast GL", "fast CPU", "CPU %", "", "floor", "GL/floor", "frame/fl"
    );
    for (dataset, kind, key) in [
        (Dataset::BluntFin, PresetKind::BluntFin, "bluntfin"),
        (Dataset::Post, PresetKind::LoxPost, "post"),
        (Dataset::Neghip, PresetKind::Neghip, "neghip"),
    ] {
        let grid = datasets::load(dataset, &dir).unwrap_or_else(|e| fail(dataset.name(), e));
        let p = preset(kind, &grid);
        let (camera, tf, sample_distance, termination) = match &views {
            None => (p.camera, p.transfer.clone(), p.sample_distance, 0.99),
            Some(v) => (
                CameraSpec::load(&v.join(format!("{key}.camera.json")))
                    .unwrap_or_else(|e| fail("camera", e)),
                TransferFunction::load(&v.join(format!("{key}.tf.json")))
                    .unwrap_or_else(|e| fail("transfer function", e)),
                0.1,
                1.0,
            ),
        };
        let mut renderer = PeelingRenderer::new(&grid, mesh_for_rendering(&grid))
            .unwrap_or_else(|e| fail("renderer", e));
        for size in [256usize, 512] {
            let mut config = FrameConfig::new(size, size, camera);
            config.integration.sample_distance = sample_distance;
            config.integration.termination_opacity = termination;
            let mut literal_config = config.clone();
            literal_config.integration.method = IntegrationMethod::Sampled;
            if quick {
                renderer.set_pipeline(Pipeline::default());
                let (fast, _, _, stats) = frames(&mut renderer, &config, &tf);
                println!(
                    "{:<10} {:>5} | fast {:.1} ms, {} iterations; {}",
                    key,
                    size,
                    1e3 * fast,
                    stats.peel.iterations,
                    stats.thread_cpu.describe()
                );
                print_model(&mut renderer, &config, &tf, &stats);
                continue;
            }

            renderer.set_pipeline(Pipeline::LITERAL);
            let (literal, _, _, _) = frames(&mut renderer, &literal_config, &tf);
            renderer.set_pipeline(Pipeline {
                gl_contexts: 1,
                ..Pipeline::default()
            });
            let (one_pass, _, _, one_pass_stats) = frames(&mut renderer, &config, &tf);
            renderer.set_pipeline(Pipeline::default());
            let (fast, fast_gl, fast_cpu, stats) = frames(&mut renderer, &config, &tf);

            // The floor: the fast frame's exit-pass lists, replayed.
            let mut lists: Vec<(TriangleList, Option<Region>)> = Vec::new();
            renderer
                .render_observed(&config, &tf, &mut |it| {
                    lists.push((it.render_list.clone(), it.region))
                })
                .unwrap_or_else(|e| fail("recording frame", e));
            renderer
                .gl_floor(&config, &lists)
                .unwrap_or_else(|e| fail("floor", e));
            let floor = median(
                (0..FRAMES)
                    .map(|_| {
                        renderer
                            .gl_floor(&config, &lists)
                            .unwrap_or_else(|e| fail("floor", e))
                    })
                    .collect(),
            );
            println!(
                "{:<10} {:>5} | {:>9.1} {:>9.1} {:>7.2} | {:>8.1} {:>8.1} {:>8.1} {:>6} | {:>8.1} {:>8.2} {:>8.2} | {}",
                key,
                size,
                1e3 * literal,
                1e3 * fast,
                literal / fast,
                1e3 * fast_gl,
                1e3 * fast_cpu,
                100.0 * fast_cpu / fast,
                "",
                1e3 * floor,
                fast_gl / floor,
                fast / floor,
                stats.peel.iterations
            );
            println!(
                "{:<16} | fast:          {}",
                "",
                stats.thread_cpu.describe()
            );
            println!(
                "{:<16} | fast, one pass on one context: {:.1} ms; {}",
                "",
                1e3 * one_pass,
                one_pass_stats.thread_cpu.describe()
            );
            // GL alone and CPU alone (`peel::replay`): the one-pass frame
            // recorded, its GL calls made again with no ray work, its ray
            // work answered from the recording with no GL.
            let (_, _, recording) = renderer
                .record_frame(&config, &tf)
                .unwrap_or_else(|e| fail("recording frame", e));
            let gl_alone = renderer
                .replay_gl(&config, &recording, false)
                .unwrap_or_else(|e| fail("GL replay", e));
            let (_, cpu_alone) = renderer
                .render_from_recording(&config, &tf, recording)
                .unwrap_or_else(|e| fail("CPU replay", e));
            let bound = gl_alone.seconds.max(cpu_alone.total_s);
            println!(
                "{:<16} | GL alone {:.1} ms ({:.2} cores), CPU alone {:.1} ms ({:.2} cores): \
                 fast / max {:.2}, one pass / max {:.2}",
                "",
                1e3 * gl_alone.seconds,
                gl_alone.thread_cpu.cores_used,
                1e3 * cpu_alone.total_s,
                cpu_alone.cores_used,
                fast / bound,
                one_pass / bound
            );
            print_model(&mut renderer, &config, &tf, &stats);
        }
    }
    synthetic_grids();
}
