//! The exit passes drawn in bands of rows, each band's rays stepped while
//! the next band is drawn (`peel::bands`), give the very same image bits
//! and counts as the one pass over the region: on Blunt Fin, LOX Post and
//! Neghip with and without re-entry, and on every stress case (which
//! between them run every repair), on 1 and 2 ray threads, drawn by two or
//! three GL contexts (`peel::band_contexts`: one band per context, each
//! but the first on a thread of its own). Each banded frame must really
//! have drawn in bands (`band_passes`), so a pipeline that ignored the
//! setting would fail here.
//!
//! Needs EGL + Mesa and the datasets: fails loudly when either is missing.

mod common;

use common::assert_same_frame;
use curvipeel::frame::FrameConfig;
use curvipeel::grid::datasets::{self, Dataset};
use curvipeel::peel::{mesh_for_rendering, PeelingRenderer, Pipeline};
use curvipeel::scene::presets::{preset, PresetKind};

/// 96² keeps a frame of each dataset well under a second in the test
/// profile and still gives the three bands of 32 rows below thousands of rays.
const SIZE: usize = 96;

/// One pass per iteration on one GL context and 1 ray thread, then bands
/// on 2 GL contexts with 1 and 2 ray threads and on 3 with 2: every frame
/// equal to the first, bit for bit.
fn check_bands(
    name: &str,
    renderer: &mut PeelingRenderer,
    config: &FrameConfig,
    tf: &curvipeel::scene::TransferFunction,
) -> usize {
    renderer.set_threads(Some(1)).unwrap();
    renderer.set_pipeline(Pipeline {
        gl_contexts: 1,
        ..Pipeline::default()
    });
    let (plain, plain_stats) = renderer
        .render(config, tf)
        .unwrap_or_else(|e| panic!("{name}: {e}"));
    assert_eq!(
        plain_stats.peel.band_passes, 0,
        "{name}: one pass drew bands"
    );
    let mut banded_passes = 0;
    for (threads, gl_contexts) in [(1, 2), (2, 2), (2, 3)] {
        renderer.set_threads(Some(threads)).unwrap();
        renderer.set_pipeline(Pipeline {
            gl_contexts,
            // Every iteration in bands, however few its active cells.
            band_cells: 0,
            ..Pipeline::default()
        });
        let (image, stats) = renderer
            .render(config, tf)
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        let what = format!("{name}, bands on {gl_contexts} GL contexts, {threads} ray threads");
        assert_same_frame(&what, (&plain, &plain_stats), (&image, &stats));
        banded_passes += stats.peel.band_passes;
    }
    banded_passes
}

#[test]
fn bands_give_the_bits_of_one_pass_on_the_datasets() {
    common::each_dataset_frame(SIZE, |name, renderer, config, tf| {
        let passes = check_bands(name, renderer, config, tf);
        // Every dataset's live rays span more than 2 bands of 16 rows
        // in most iterations at 96², so the banded frames drew bands.
        assert!(passes > 0, "{name}: no iteration was drawn in bands");
    });
}

#[test]
fn bands_give_the_bits_of_one_pass_on_the_stress_cases() {
    let (banded, cases) = common::count_stress_cases(64, |renderer, case| {
        check_bands(&case.name, renderer, &case.config, &case.tf) > 0
    });
    // Most cases fill more than 32 of the 64 rows; a handful (the single
    // cell, the long thin grid) may not, and draw one pass.
    assert!(
        banded * 2 > cases,
        "only {banded} of {cases} stress cases were drawn in bands"
    );
}

/// The default fast frame draws in 2 bands on 2 GL contexts exactly the
/// iterations whose render list holds `Pipeline::band_cells` active cells
/// or more, and gives the one pass's bits. At 160² Neghip's middle
/// iterations hold more than 3,000 active cells and its first and last
/// fewer, so both branches are taken in one frame.
#[test]
fn the_default_bands_only_the_large_iterations() {
    let grid = datasets::load(Dataset::Neghip, &common::data()).unwrap_or_else(|e| panic!("{e}"));
    let p = preset(PresetKind::from_dataset_name(Dataset::Neghip.key()), &grid);
    let mut renderer =
        PeelingRenderer::new(&grid, mesh_for_rendering(&grid)).unwrap_or_else(|e| panic!("{e}"));
    let mut config = FrameConfig::new(160, 160, p.camera);
    config.integration.sample_distance = p.sample_distance;
    renderer.set_pipeline(Pipeline {
        gl_contexts: 1,
        ..Pipeline::default()
    });
    let (plain, plain_stats) = renderer.render(&config, &p.transfer).unwrap();
    let default = Pipeline::default();
    assert!(default.banded() && default.gl_contexts == 2 && default.band_cells > 0);
    renderer.set_pipeline(default);
    let mut large = 0;
    let mut small = 0;
    let (image, stats) = renderer
        .render_observed(&config, &p.transfer, &mut |it| {
            if it.active_cells.len() >= default.band_cells {
                large += 1;
            } else {
                small += 1;
            }
        })
        .unwrap();
    assert_same_frame("default bands", (&plain, &plain_stats), (&image, &stats));
    assert!(
        large > 0 && small > 0,
        "{large} large, {small} small iterations: pick another size"
    );
    // A banded iteration draws one pass per GL context, fewer only where
    // its live rays span too few rows for two bands (not at 160²).
    assert_eq!(
        stats.peel.band_passes,
        2 * large,
        "{large} large iterations"
    );
}

/// A grid with fewer cells than an iteration must draw to be banded never
/// starts the second context, and the statistics say so.
#[test]
fn a_small_grid_skips_the_second_context_and_says_so() {
    let case = curvipeel::harness::stress::cases(32)
        .into_iter()
        .find(|c| c.grid.cell_count() < Pipeline::default().band_cells)
        .expect("a stress case with fewer than 3,000 cells");
    let mut renderer = PeelingRenderer::new(&case.grid, mesh_for_rendering(&case.grid))
        .unwrap_or_else(|e| panic!("{}: {e}", case.name));
    let (_, stats) = renderer.render(&case.config, &case.tf).unwrap();
    assert_eq!(stats.peel.band_passes, 0, "{}", case.name);
    assert!(
        stats
            .skipped
            .iter()
            .any(|s| s.contains("exit passes in bands on 2 GL contexts")),
        "{}: {:?}",
        case.name,
        stats.skipped
    );
}
