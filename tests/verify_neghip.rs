//! The paper's §4.1 on the real Neghip data (datasets::load, 63³ cells):
//! "It takes 184 iterations to render the neghip … for an almost diagonal
//! view". The view recorded in reference/neghip_184.camera.json is the one
//! for which the schedule oracle predicts 184 on Neghip's geometry
//! (tests/oracle_neghip.rs, on `synthetic::rectilinear(63, 63, 63)`); here
//! the GL renderer itself runs it on the real grid, and its count is held
//! against the oracle's and against the paper's.
//!
//! Needs EGL + Mesa and the data: fails loudly when either is missing.

mod common;
mod verify_support;

use curvipeel::frame::FrameConfig;
use curvipeel::grid::datasets::{self, Dataset};
use curvipeel::scene::presets::{preset, PresetKind};
use curvipeel::scene::{CameraSpec, TransferFunction};
use std::path::Path;
use verify_support::*;

/// Table 1 (d) and §4.1.
const PAPER_ITERATIONS: usize = 184;

#[test]
fn the_recorded_view_takes_the_papers_184_iterations_on_the_gl() {
    let grid = datasets::load(Dataset::Neghip, &common::data()).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(grid.cell_dims(), [63, 63, 63]);
    let camera = CameraSpec::load(Path::new("reference/neghip_184.camera.json")).unwrap();
    let config = FrameConfig::new(256, 256, camera);
    let mut gl = gl_renderer(&grid);

    // Geometry alone (a transparent medium: no ray stops early). On a
    // rectilinear grid, with no pixel centre near an edge for most rays, the
    // GL loop is the oracle's loop: the same count, and it is the paper's.
    let clear = TransferFunction::constant([1.0; 3], 0.0);
    let frame = render_gl(&mut gl, &config, &clear);
    let (reference, schedule) = reference_as_gl(&grid, &clear, &config);
    let c = count_cracks(&reference, &frame);
    eprintln!(
        "Neghip, recorded view, transparent: GL {} iterations, {} rendered cells, {} distinct; \
         oracle {} iterations, {} rendered cells; paper {PAPER_ITERATIONS}; \
         GL ties {}, stuck {}; cracks {c:?}",
        frame.stats.peel.iterations,
        frame.stats.peel.rendered_cells,
        frame.stats.peel.distinct_cells,
        schedule.iterations,
        schedule.rendered_cells,
        frame.stats.peel.edge_tie_rays,
        frame.stats.peel.stuck_rays
    );
    assert_eq!(
        frame.stats.peel.iterations, schedule.iterations,
        "GL vs oracle"
    );
    assert_eq!(
        frame.stats.peel.iterations, PAPER_ITERATIONS,
        "GL vs the paper"
    );
    assert_eq!(frame.stats.peel.distinct_cells, 63 * 63 * 63);
    // Cells drawn: the oracle's, plus the tie re-passes' second draws of
    // the tied rays' cells; within 0.1 % (each tie redraws one cell or two
    // of 860k).
    let (drawn, predicted) = (
        frame.stats.peel.rendered_cells as f64,
        schedule.rendered_cells as f64,
    );
    assert!(
        (drawn - predicted).abs() <= 1e-3 * predicted,
        "{drawn} vs {predicted}"
    );
    // The crack test with every ray running through the whole grid.
    assert_eq!(c.cracks(), 0, "{c:?}");
    assert_eq!(c.reference_lost, 0);

    // The real data with Neghip's transfer function: rays that turn opaque
    // in the lobes leave the loop early, which may shorten the schedule
    // (reference/neghip_184.md). The GL count must still be the oracle's on
    // the exact paths of this data; against the paper it is reported, and
    // bounded by the geometric count above (termination only removes rays).
    let p = preset(PresetKind::Neghip, &grid);
    let mut config = config;
    config.integration.sample_distance = p.sample_distance;
    let frame_tf = render_gl(&mut gl, &config, &p.transfer);
    let (_, schedule_tf) = reference_as_gl(&grid, &p.transfer, &config);
    eprintln!(
        "Neghip, recorded view, preset transfer function: GL {} iterations, oracle {}, paper {PAPER_ITERATIONS} \
         (difference GL − paper: {}); {} rendered cells (oracle {}), {} rays, stuck {}",
        frame_tf.stats.peel.iterations,
        schedule_tf.iterations,
        frame_tf.stats.peel.iterations as i64 - PAPER_ITERATIONS as i64,
        frame_tf.stats.peel.rendered_cells,
        schedule_tf.rendered_cells,
        frame_tf.stats.rays,
        frame_tf.stats.peel.stuck_rays
    );
    assert_eq!(
        frame_tf.stats.peel.iterations, schedule_tf.iterations,
        "GL vs oracle, real data"
    );
    assert!(frame_tf.stats.peel.iterations <= frame.stats.peel.iterations);
}
