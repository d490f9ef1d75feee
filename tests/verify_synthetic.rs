//! The GL path against the CPU reference on synthetic curvilinear grids at
//! 256×256: a warped grid, the same grid mirrored (every cell left-handed,
//! so culling must follow the per-cell orientation) and the embedded default
//! scene (a curved shell whose hull is not convex: re-entries). For each:
//!
//! - the error against the exact reference (no sampling error) is within one
//!   8-bit level RMSE (the target of issue 4), and against the reference
//!   sampled as the GL samples below one 8-bit level at every pixel and
//!   channel (what is left is the GL's depth and value quantisation);
//! - the loop takes the oracle's iterations;
//! - no ray is missed or ends early (crack count, with the transfer function
//!   and with a transparent medium through which every ray runs to the end).
//!
//! Needs EGL + Mesa: fails loudly naming the Debian packages when missing.

mod verify_support;

use curvipeel::frame::FrameConfig;
use curvipeel::grid::{synthetic, CurvilinearGrid};
use curvipeel::reference::Reentry;
use curvipeel::scene::presets::{preset, PresetKind};
use curvipeel::scene::TransferFunction;
use verify_support::*;

const SIZE: usize = 256;
const ONE_LEVEL: f64 = 1.0 / 255.0;

fn check(grid: &CurvilinearGrid, kind: PresetKind) {
    let name = grid.name().to_string();
    let p = preset(kind, grid);
    let mut config = FrameConfig::new(SIZE, SIZE, p.camera);
    config.integration.sample_distance = p.sample_distance;
    let mut gl = gl_renderer(grid);
    let frame = render_gl(&mut gl, &config, &p.transfer);
    let truth = reference_exact(grid, &p.transfer, &config, Reentry::All);
    let (sampled, schedule) = reference_as_gl(grid, &p.transfer, &config);
    let e = error(&frame.image, &truth.image);
    let q = error(&frame.image, &sampled.image);
    let c = count_cracks(&sampled, &frame);
    eprintln!(
        "{name}: vs exact rmse {:.3e} max {:.3e}; vs sampled rmse {:.3e} max {:.3e}; \
         GL {} iterations, oracle {}; {} rays, {} with re-entry; cracks {c:?}",
        e.rgba.rmse,
        e.rgba.max_abs,
        q.rgba.rmse,
        q.rgba.max_abs,
        frame.stats.peel.iterations,
        schedule.iterations,
        frame.stats.rays,
        frame.stats.rays_with_reentry
    );
    assert!(
        e.rgba.rmse <= ONE_LEVEL,
        "{name}: rmse {:.3e} exceeds 1/255 by {:.3e}",
        e.rgba.rmse,
        e.rgba.rmse - ONE_LEVEL
    );
    // Same cells, same samples: segment ends from the 24-bit depth buffer
    // move by ~1e-6 of the depth range, far below one level.
    assert!(q.rgba.max_abs < ONE_LEVEL, "{name}: {:?}", q.rgba);
    assert_eq!(frame.stats.peel.iterations, schedule.iterations, "{name}");
    assert_eq!((c.cracks(), c.reference_lost), (0, 0), "{name}: {c:?}");

    let clear = TransferFunction::constant([1.0; 3], 0.0);
    let frame = render_gl(&mut gl, &config, &clear);
    let (sampled, schedule) = reference_as_gl(grid, &clear, &config);
    let c = count_cracks(&sampled, &frame);
    eprintln!(
        "{name}, transparent: GL {} iterations, oracle {}; cracks {c:?}",
        frame.stats.peel.iterations, schedule.iterations
    );
    assert_eq!(frame.stats.peel.iterations, schedule.iterations, "{name}");
    assert_eq!((c.cracks(), c.reference_lost), (0, 0), "{name}: {c:?}");
}

#[test]
fn warped_grid_agrees_with_the_reference() {
    check(&synthetic::warped(12, 10, 8, 0.2), PresetKind::Generic);
}

#[test]
fn mirrored_warped_grid_agrees_with_the_reference() {
    check(
        &synthetic::mirrored_x(&synthetic::warped(12, 10, 8, 0.2)),
        PresetKind::Generic,
    );
}

#[test]
fn default_scene_agrees_with_the_reference() {
    check(&synthetic::default_scene(), PresetKind::DefaultScene);
}
