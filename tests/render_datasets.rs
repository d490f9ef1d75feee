//! Blunt Fin, LOX Post and Neghip from the data directory at 256×256 with their
//! presets (the views of Figure 10 as this project reconstructs them: the
//! paper publishes no cameras): every ray finishes, the iteration counts lie
//! in the range of Table 1, the same frame twice gives the same bits, and
//! both the image and the schedule agree with the exact CPU reference
//! (`reference`: watertight f64 ray casting through the same cells, and its
//! oracle, which simulates the paper's loop on the exact per-ray paths).
//!
//! Needs EGL + Mesa and the data: fails loudly, naming the Debian packages
//! or saying where the data goes, when either is missing.

mod common;

use curvipeel::frame::{FrameConfig, FrameStats, Image};
use curvipeel::grid::datasets::{self, Dataset};
use curvipeel::peel::PeelingRenderer;
use curvipeel::preprocess::PeelingMesh;
use curvipeel::reference::{self, OracleOptions, Reentry, ReferenceMode, ReferenceOptions};
use curvipeel::scene::presets::{preset, PresetKind};

const SIZE: usize = 256;

/// Renders `dataset` twice with its preset; returns the image, the stats of
/// the first frame, and the longest ray path in cells.
fn render_twice(dataset: Dataset) -> (Image, FrameStats, usize) {
    let dir = common::data();
    let grid = datasets::load(dataset, &dir).unwrap_or_else(|e| panic!("{e}"));
    let p = preset(PresetKind::from_dataset_name(dataset.key()), &grid);
    let mesh = PeelingMesh::with_seams(&grid);
    let mut config = FrameConfig::new(SIZE, SIZE, p.camera);
    config.integration.sample_distance = p.sample_distance;
    // The paper's sampling (§3.4) on both sides: the global sample grid
    // makes the image insensitive to sub-sample shifts of a segment end, so
    // the bound below tests paths, not quantisation. (With the closed form
    // one grazing Neghip ray, which loses a sliver of path at a snapped
    // edge, differs by 1.6 levels; tests/render_pipeline.rs bounds the
    // closed form's RMSE against the exact reference instead.)
    config.integration.method = curvipeel::integrate::IntegrationMethod::Sampled;
    // The reference with the GL's one re-entry, sampled exactly as the GL
    // path samples: what remains between the two is the GL's quantisation.
    let options = ReferenceOptions::new(ReferenceMode::Sampled).with_reentry(Reentry::GlSingle);
    let exact = reference::render_with(&grid, &mesh, &p.transfer, &config, &options).unwrap();
    let schedule = reference::simulate(&exact.paths, &OracleOptions::as_rendered());
    let mut renderer = PeelingRenderer::new(&grid, mesh).unwrap_or_else(|e| panic!("{e}"));
    let (a, stats) = renderer.render(&config, &p.transfer).unwrap();
    let longest = renderer.ray_visits().into_iter().max().unwrap_or(0) as usize;
    let (b, again) = renderer.render(&config, &p.transfer).unwrap();
    let differ = a
        .rgba
        .iter()
        .zip(&b.rgba)
        .filter(|(p, q)| p.map(f32::to_bits) != q.map(f32::to_bits))
        .count();
    assert_eq!(
        differ, 0,
        "{dataset}: {differ} pixels differ between two runs"
    );
    assert_eq!(
        (stats.peel.iterations, stats.peel.rendered_cells),
        (again.peel.iterations, again.peel.rendered_cells)
    );
    // The tie, cycle and edge-on re-passes restore what an exact rasteriser
    // would show, so the loop must take exactly the oracle's iterations.
    assert_eq!(
        stats.peel.iterations, schedule.iterations,
        "{dataset}: GL vs oracle schedule"
    );
    // Cells drawn: the same up to the re-passes, which draw the tied rays'
    // cells a second time (counted); 1 % covers them.
    let (drawn, predicted) = (
        stats.peel.rendered_cells as f64,
        schedule.rendered_cells as f64,
    );
    assert!(
        (drawn - predicted).abs() <= 0.01 * predicted,
        "{dataset}: {drawn} vs {predicted} cells"
    );
    // Image: the same cells with segment ends from a 24-bit depth buffer
    // (distance errors ~1e-6 of the depth range, opacity errors ~1e-4 at
    // most) and f32 values. No channel may differ by one 8-bit level
    // (1/255); a wrong path, a missed, stuck or wrongly re-entered ray
    // changes a pixel by far more.
    let e = curvipeel::metrics::compare(&a, &exact.image).unwrap();
    assert!(e.rgba.max_abs < 1.0 / 255.0, "{dataset}: {:?}", e.rgba);
    eprintln!(
        "{dataset} against the reference: max {:.2e}, rmse {:.2e}; oracle {} iterations, {} cells",
        e.rgba.max_abs, e.rgba.rmse, schedule.iterations, schedule.rendered_cells
    );
    eprintln!(
        "{dataset}: {} iterations (longest path {longest} cells), {} rendered cells, {} rays, {} with re-entry, \
         {} ties, {} deadlocked, {} stuck; {:.2} s (GL {:.2} s, CPU {:.2} s)",
        stats.peel.iterations,
        stats.peel.rendered_cells,
        stats.rays,
        stats.rays_with_reentry,
        stats.peel.edge_tie_rays,
        stats.peel.deadlocked_rays,
        stats.peel.stuck_rays,
        stats.total_s,
        stats.gl_s,
        stats.cpu_s
    );
    (a, stats, longest)
}

/// What every dataset frame must satisfy.
fn common_checks(dataset: Dataset, image: &Image, stats: &FrameStats, longest: usize) {
    // The grid fills a good part of the image (a quarter of the pixels at
    // least: view (a) looks straight down on Blunt Fin's 22 × 8.3 unit
    // plate, which covers 29 % of a square image when it spans its width).
    assert!(
        stats.rays * 4 >= SIZE * SIZE,
        "{dataset}: {} rays",
        stats.rays
    );
    // Each iteration moves a ray by one cell at most (ties and re-passes
    // included), so no frame takes fewer iterations than its longest path.
    assert!(
        stats.peel.iterations >= longest,
        "{dataset}: {} < {longest}",
        stats.peel.iterations
    );
    // Rays the loop gives up on (faces seen exactly edge-on; the stability
    // work resolves those) must stay below 1 in 10,000: each costs a pixel.
    assert!(
        stats.peel.stuck_rays * 10_000 <= stats.rays,
        "{dataset}: {} stuck rays",
        stats.peel.stuck_rays
    );
    // Something is drawn: at least a tenth of the rays accumulate 5 %.
    let visible = image.rgba.iter().filter(|p| p[3] > 0.05).count();
    assert!(
        visible * 10 >= stats.rays,
        "{dataset}: {visible} visible pixels"
    );
}

/// Table 1 (a): 75 iterations. The paper's camera is not published; the
/// preset (reference/views/a_bluntfin.json) is the straight view from
/// above, which takes exactly 75. Iterations depend on the view (§4.1:
/// straight views are fastest): accept Table 1 ± 40 %.
#[test]
fn blunt_fin_renders_within_table_1() {
    let (image, stats, longest) = render_twice(Dataset::BluntFin);
    common_checks(Dataset::BluntFin, &image, &stats, longest);
    assert!(
        (45..=105).contains(&stats.peel.iterations),
        "{}",
        stats.peel.iterations
    );
}

/// Table 1 (b): 115 iterations; the preset is an oblique view from above
/// onto the post, Table 1 ± 40 %. LOX Post is the paper's re-entry example
/// (Figure 3): rays leave the grid into the post's hollow and come back.
#[test]
fn lox_post_renders_within_table_1_with_reentries() {
    let (image, stats, longest) = render_twice(Dataset::Post);
    common_checks(Dataset::Post, &image, &stats, longest);
    assert!(
        (69..=161).contains(&stats.peel.iterations),
        "{}",
        stats.peel.iterations
    );
    assert!(stats.rays_with_reentry > 0, "{stats:?}");
}

/// Table 1 (d): 184 iterations for "an almost diagonal view" of the 63³
/// cells. For a rectilinear grid §4.1 says the iterations equal the maximum
/// Manhattan distance, at most 3·63 − 2 = 187 cells; the preset (the view
/// fit-view found, 2.2° from the diagonal, reference/views/README.md) takes
/// 184 through early ray termination. The range is unchanged: 90 % of 184
/// up to 187.
/// The hull is a box: the re-entry passes are left out.
#[test]
fn neghip_renders_within_table_1() {
    let (image, stats, longest) = render_twice(Dataset::Neghip);
    common_checks(Dataset::Neghip, &image, &stats, longest);
    assert!(
        (166..=187).contains(&stats.peel.iterations),
        "{}",
        stats.peel.iterations
    );
    assert!(
        stats.skipped.iter().any(|s| s.contains("hull is convex")),
        "{:?}",
        stats.skipped
    );
    assert_eq!(stats.rays_with_reentry, 0);
}
