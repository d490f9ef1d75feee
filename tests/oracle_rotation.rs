//! The GL loop's iteration count against the schedule oracle's off Table
//! 1's views: Blunt Fin, LOX Post and the Delta Wing stand-in turned about
//! their view-up vector (Figure 12's rotation), every 20° at 64², and the
//! views that spiked at 256² (Blunt Fin 190° and 350°, LOX Post 70°, the
//! stand-in 160° and 350°: one ray sent round a pair of cells by the CPU
//! step's neighbour search and the edge ties until its stall count ended
//! it, 28 to 142 iterations after the oracle's frame had finished).
//!
//! The oracle (`reference::oracle::predict`) runs the paper's loop on the
//! exact reference's paths; it shares nothing with the GL loop but the
//! model. A view passes when the two counts are within
//! `sweep::ORACLE_TOLERANCE` (2) or, where they are not, when the GL's
//! count lies within the oracle's own counts for the view with every ray
//! moved by the rasteriser's snapping (1/256 px, `snapping_spread`) widened
//! by the same 2: there the schedule hangs on a cell corner a ray crosses
//! for less than a snapping's width, and the GL decided it the other way.
//! No ray may end on a neighbour cycle (`cycled_rays`): on these views
//! every such end was a repair sending a ray back and forth.
//! Measured before the fix (c6cc5e2), 64² every 10°: 6 of the 108 views
//! ended a ray on a cycle, 68 to 119 iterations past the oracle, 5 of them
//! on the 20° steps below (Blunt Fin 180°, LOX Post 80°, 140°, 300°, the
//! stand-in 340°), and this file failed on each; after: none. (20° rather
//! than 10° halves the rotations' cost: the whole file takes 64 CPU
//! seconds, measured at 6a6925a on the shared 2-core VM, load 11.)
//!
//! Needs EGL + Mesa and the datasets (through the data lookup, tests/common):
//! fails loudly when either is missing.

mod common;

use curvipeel::harness::sweep::{self, SweepFrame};
use curvipeel::harness::views::ViewSetup;
use curvipeel::metrics;
use curvipeel::peel::PeelingRenderer;
use curvipeel::published::View;
use curvipeel::reference::{self, Reentry, ReferenceMode, ReferenceOptions};

/// What a failing view says: the view, both counts, the oracle's spread
/// under snapping, and the repairs' counters.
fn describe(label: &str, f: &SweepFrame) -> String {
    let p = &f.peel;
    format!(
        "{label} {}² turned {}°: GL {} iterations, oracle {} (with the rays moved by the \
         snapping: {:?}); edge ties {} in {} re-passes, wait cycles {}, CPU steps {}, watchdog \
         {}, given up {}, off grid {}, ended on a neighbour cycle {}",
        f.size,
        f.angle_deg,
        f.iterations,
        f.oracle_iterations,
        f.oracle_snapped,
        p.edge_tie_rays,
        p.edge_tie_passes,
        p.deadlocked_rays,
        p.cpu_steps,
        p.watchdog_steps,
        p.stuck_rays,
        p.off_grid_rays,
        p.cycled_rays
    )
}

/// Renders `view` turned by each of `angles` at `size` beside the oracle;
/// panics listing every view where the two part.
fn follows_the_oracle(view: View, size: usize, angles: &[f64]) {
    let setup = ViewSetup::load(view, &common::data()).unwrap_or_else(|e| panic!("{e}"));
    let label = setup.label();
    let frames = sweep::frames_at(&setup, &[size], angles, &mut |_| {})
        .unwrap_or_else(|e| panic!("{label}: {e}"));
    let parted: Vec<String> = frames
        .iter()
        .filter(|f| !sweep::follows_the_oracle(f) || f.peel.cycled_rays > 0)
        .map(|f| describe(&label, f))
        .collect();
    let exact = frames
        .iter()
        .filter(|f| f.iterations == f.oracle_iterations)
        .count();
    eprintln!(
        "{label} {size}²: {exact} of {} views at the oracle's count exactly",
        frames.len()
    );
    assert!(parted.is_empty(), "{}", parted.join("\n"));
}

fn every_20_degrees() -> Vec<f64> {
    sweep::angles(20.0).unwrap()
}

#[test]
fn blunt_fin_follows_the_oracle_all_round() {
    follows_the_oracle(View::A, 64, &every_20_degrees());
}

#[test]
fn lox_post_follows_the_oracle_all_round() {
    follows_the_oracle(View::B, 64, &every_20_degrees());
}

#[test]
fn delta_wing_stand_in_follows_the_oracle_all_round() {
    follows_the_oracle(View::C, 64, &every_20_degrees());
}

/// The views of the issue at 256², where one ray held the loop open.
#[test]
fn the_views_that_spiked_follow_the_oracle() {
    follows_the_oracle(View::A, 256, &[190.0, 350.0]);
    follows_the_oracle(View::B, 256, &[70.0]);
    follows_the_oracle(View::C, 256, &[160.0, 350.0]);
}

/// The same views' images against the exact reference (the GL run's
/// single re-entry, adaptive quadrature): the closed-form frame's RGBA RMSE
/// within 0.01/255 (tests/render_pipeline.rs's bound for the datasets'
/// default views: what is left is the depth buffer's quantisation of the
/// segment ends) and no channel of any pixel off by one 8-bit level
/// (tests/render_datasets.rs's). A ray that a cycle ends short of its exit
/// loses the rest of its path: before the fix Blunt Fin at 190° had an
/// RMSE of 1.2e-4 and a pixel 11 levels off, the stand-in at 350° 5.8e-5
/// and 5.3 levels; after, 1.6e-6 / 0.08 levels and 8.9e-7 / 0.1 levels.
#[test]
fn the_views_that_spiked_match_the_exact_reference() {
    for (view, angles) in [
        (View::A, &[190.0, 350.0][..]),
        (View::B, &[70.0][..]),
        (View::C, &[160.0, 350.0][..]),
    ] {
        let setup = ViewSetup::load(view, &common::data()).unwrap_or_else(|e| panic!("{e}"));
        let mut renderer =
            PeelingRenderer::new(&setup.grid, setup.mesh()).unwrap_or_else(|e| panic!("{e}"));
        for &angle in angles {
            let mut config = setup.config(256, 256);
            config.camera = setup.camera.azimuth(angle);
            let (image, stats) = renderer.render(&config, &setup.transfer).unwrap();
            let options = ReferenceOptions {
                keep_paths: false,
                ..ReferenceOptions::new(ReferenceMode::Exact).with_reentry(Reentry::GlSingle)
            };
            let truth = reference::render_with(
                &setup.grid,
                renderer.mesh(),
                &setup.transfer,
                &config,
                &options,
            )
            .unwrap();
            let e = metrics::compare(&image, &truth.image).unwrap().rgba;
            let label = format!("{} 256² turned {angle}°", setup.label());
            assert!(
                e.rmse <= 0.01 / 255.0 && e.max_abs < 1.0 / 255.0,
                "{label}: RMSE {:e}, max {:e} against the exact reference; {} iterations, {} rays \
                 ended on a neighbour cycle",
                e.rmse,
                e.max_abs,
                stats.peel.iterations,
                stats.peel.cycled_rays
            );
        }
    }
}
