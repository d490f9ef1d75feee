//! Blunt Fin, LOX Post and Neghip from the data directory at 256×256 with their
//! presets, against the CPU reference (`curvipeel::reference`):
//!
//! - the image error against the *exact* reference (no sampling error, every
//!   re-entry integrated): the whole error a user sees, quantisation and
//!   sampling together. Target RMSE ≤ 1/255 with the default 24-bit depth.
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

/// One 8-bit level: the error target of issue 4 for every real dataset.
const ONE_LEVEL: f64 = 1.0 / 255.0;

fn check(dataset: Dataset) {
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
        e.rgba.rmse <= ONE_LEVEL,
        "{dataset}: rmse {:.3e} exceeds 1/255 by {:.3e}",
        e.rgba.rmse,
        e.rgba.rmse - ONE_LEVEL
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
    // the 0.99 threshold: fewer than 1 ray in 1,000.
    assert!(
        c.terminated_sooner * 1000 <= c.reference_rays,
        "{dataset}: {c:?}"
    );

    // The harmless differences: pixel centres within rounding of an edge,
    // where the GL's snapped rasteriser and the exact test disagree about a
    // sliver of a cell. Measured 0.3 to 0.7 per 1,000 rays on the three
    // datasets; 2 per 1,000 leaves room for other views without hiding a
    // real crack, which is counted above however small its share.
    let slivers = c.short_by_a_sliver + c.skipped_corners + c.missed_slivers;
    assert!(slivers * 500 <= c.reference_rays, "{dataset}: {c:?}");
    // A skipped corner is a chord through cells that the ray passes within
    // rounding of their common edge or vertex: far shorter than a pixel
    // (measured at most 0.12 px); the GL integrates that stretch anyway,
    // in the segment that follows.
    assert!(c.longest_skip_px < 0.5, "{dataset}: {c:?}");
}

#[test]
fn blunt_fin_is_within_one_level_of_the_exact_reference_and_has_no_cracks() {
    check(Dataset::BluntFin);
}

#[test]
fn lox_post_is_within_one_level_of_the_exact_reference_and_has_no_cracks() {
    check(Dataset::Post);
}

#[test]
fn neghip_is_within_one_level_of_the_exact_reference_and_has_no_cracks() {
    check(Dataset::Neghip);
}
