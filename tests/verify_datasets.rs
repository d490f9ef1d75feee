//! Blunt Fin, LOX Post and Neghip from the data directory at 256×256 with their
//! presets, against the CPU reference (`curvipeel::reference`):
//!
//! - the image error against the *exact* reference (no sampling error, every
//!   re-entry integrated): the whole error a user sees, quantisation and
//!   sampling together, bounded near what is measured (`rmse_bound`): far
//!   below one 8-bit level in any single pixel.
//!   (tests/render_datasets.rs already bounds the error against the
//!   *sampled* reference, i.e. the GL's quantisation alone.)
//! - cracks: no ray that the reference finds crossing the grid is missed by
//!   the GL path or ends there after fewer cells, not counting rays that
//!   reach the termination opacity (the transparent case is
//!   tests/verify_neghip.rs and tests/verify_synthetic.rs). Differences at a sliver of a
//!   cell, where a pixel centre lies within rounding of an edge, are counted
//!   apart (see `verify_support::SLIVER_PX`).
//!
//! Needs EGL + Mesa and the data: fails loudly when either is missing.

mod common;
mod verify_support;

use curvipeel::frame::FrameConfig;
use curvipeel::grid::datasets::{self, Dataset};
use curvipeel::reference::Reentry;
use curvipeel::scene::presets::{preset, PresetKind};
use verify_support::*;

const SIZE: usize = 256;

/// One 8-bit level.
const ONE_LEVEL: f64 = 1.0 / 255.0;

/// The RMSE one channel of one pixel off by one 8-bit level gives over the
/// 256² RGBA image: (1/255) / √(4·256²) = 7.7e-6. An RMSE bound below it
/// fails when any single value is wrong by a level.
const ONE_VALUE_ONE_LEVEL: f64 = ONE_LEVEL / 512.0;

/// A dataset's RMSE bound over RGBA, near what was measured at 58c1a73
/// (llvmpipe, 24-bit depth, the preset view at 256²: the GL's error against
/// the exact integral is the depth buffer's quantisation of the segment
/// ends and f32 accumulation, ~1e-6), and below [`ONE_VALUE_ONE_LEVEL`].
fn rmse_bound(dataset: Dataset) -> f64 {
    match dataset {
        // Measured 1.15e-6 (max 3.1e-4): 2.6× room.
        Dataset::BluntFin => 3e-6,
        // Measured 9.8e-7 (max 2.1e-4): 3× room.
        Dataset::Post => 3e-6,
        // Measured 2.2e-7 (max 4.9e-5): 4.5× room.
        Dataset::Neghip => 1e-6,
    }
}

/// No pixel's channel off by a quarter of an 8-bit level: measured at most
/// 3.1e-4 (Blunt Fin), 3.2× below it.
const MAX_ABS: f64 = ONE_LEVEL / 4.0;

fn check(dataset: Dataset) {
    let rmse = rmse_bound(dataset);
    assert!(rmse < ONE_VALUE_ONE_LEVEL);
    let grid = datasets::load(dataset, &common::data()).unwrap_or_else(|e| panic!("{e}"));
    let p = preset(PresetKind::from_dataset_name(dataset.key()), &grid);
    let mut config = FrameConfig::new(SIZE, SIZE, p.camera);
    config.integration.sample_distance = p.sample_distance;
    let mut gl = gl_renderer(&grid);
    let frame = render_gl(&mut gl, &config, &p.transfer);

    // Error against the truth: the exact integral, every re-entry. (The GL
    // follows only its first and its farthest entry, §3.2; no ray of these
    // views enters more than twice, `max_entries`, so that costs nothing.)
    let truth = reference_exact(&grid, &p.transfer, &config, Reentry::All);
    let e = error(&frame.image, &truth.image);
    eprintln!(
        "{dataset}: GL (24-bit depth) vs exact reference: rmse {:.3e} max {:.3e} \
         (rgb rmse {:.3e}, alpha rmse {:.3e}); {} rays, {} with a re-entry, at most {} entries; \
         GL {:.2} s, reference {:.2} s",
        e.rgba.rmse,
        e.rgba.max_abs,
        e.rgb.rmse,
        e.alpha.rmse,
        truth.summary.rays_hit,
        truth.summary.rays_reentered,
        truth.summary.max_entries,
        frame.stats.total_s,
        truth.stats.total_s
    );
    assert!(
        e.rgba.rmse <= rmse,
        "{dataset}: rmse {:.3e} exceeds its bound {rmse:.1e}",
        e.rgba.rmse
    );
    assert!(
        e.rgba.max_abs <= MAX_ABS,
        "{dataset}: a channel off by {:.3e}, over a quarter level",
        e.rgba.max_abs
    );

    // Cracks, with the dataset's transfer function. The reference with the
    // GL's re-entry rule, sampled as the GL samples: then both integrate the
    // same cells and stop (opacity ≥ 0.99) at the same cell up to the GL's
    // quantisation, which `terminated_sooner` counts apart.
    let (reference, _) = reference_as_gl(&grid, &p.transfer, &config);
    let c = count_cracks(&reference, &frame);
    eprintln!(
        "{dataset}: cracks with the preset transfer function ({} of {} reference rays terminate early): {c:?}",
        reference.summary.terminated_rays, reference.summary.rays_hit
    );
    assert_eq!(c.reference_lost, 0, "{dataset}: the reference lost rays");
    assert_eq!(
        c.cracks(),
        0,
        "{dataset}: {} rays missed, {} ended early (pixel, reference cells, GL cells, missing px): {:?}",
        c.missed,
        c.ended_early,
        c.examples
    );
    // Early termination one cell sooner on the GL is a rounding accident at
    // the 0.99 threshold: measured 0, 0 and 2 of 36,956 rays (Neghip, 0.54
    // in 10,000); at most 1 in 10,000.
    assert!(
        c.terminated_sooner * 10_000 <= c.reference_rays,
        "{dataset}: {c:?}"
    );

    // The harmless differences: pixel centres within rounding of an edge,
    // where the GL's snapped rasteriser and the exact test disagree about a
    // sliver of a cell. Measured at 58c1a73: 0.10 (Blunt Fin), 0.31 (LOX
    // Post) and 0.70 (Neghip) per 1,000 rays; at most 1 per 1,000 (a real
    // crack is counted above however small its share).
    let slivers = c.short_by_a_sliver + c.skipped_corners + c.missed_slivers;
    assert!(slivers * 1000 <= c.reference_rays, "{dataset}: {c:?}");
    // A skipped corner is a chord through cells that the ray passes within
    // rounding of their common edge or vertex: far shorter than a pixel
    // (measured at most 0.020 px, LOX Post); the GL integrates that stretch
    // anyway, in the segment that follows. At most 0.1 px (5×); a crack
    // would skip a whole cell, a pixel or more at these views.
    assert!(c.longest_skip_px < 0.1, "{dataset}: {c:?}");
}

#[test]
fn blunt_fin_is_near_the_exact_reference_and_has_no_cracks() {
    check(Dataset::BluntFin);
}

#[test]
fn lox_post_is_near_the_exact_reference_and_has_no_cracks() {
    check(Dataset::Post);
}

#[test]
fn neghip_is_near_the_exact_reference_and_has_no_cracks() {
    check(Dataset::Neghip);
}
