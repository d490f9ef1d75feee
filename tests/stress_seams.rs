//! Issue 6.2 and 6.7 on LOX Post (the data lookup) at 256²: the periodic
//! seam j = 0 / 75 connected (`peel::mesh_for_rendering`) against the same
//! frame without it, each measured against the exact reference (with the
//! seam); and Post seen straight down its axis (every side wall grazing).
//! Needs EGL + Mesa and the data; fails loudly when either is missing.

mod common;

use curvipeel::frame::FrameConfig;
use curvipeel::gl::NO_TRIANGLE;
use curvipeel::grid::datasets::{self, Dataset};
use curvipeel::metrics;
use curvipeel::peel::{mesh_for_rendering, PeelingRenderer, RayStatus};
use curvipeel::preprocess::PeelingMesh;
use curvipeel::reference::{self, Reentry, ReferenceMode, ReferenceOptions};
use curvipeel::scene::presets::{preset, PresetKind};
use glam::DVec3;

const SIZE: usize = 256;

#[test]
fn post_rays_cross_the_seam_and_straight_down_the_axis_none_is_given_up() {
    let grid = datasets::load(Dataset::Post, &common::data()).unwrap_or_else(|e| panic!("{e}"));
    let p = preset(PresetKind::from_dataset_name(Dataset::Post.key()), &grid);
    let mut config = FrameConfig::new(SIZE, SIZE, p.camera);
    config.integration.sample_distance = p.sample_distance;
    let seamed = mesh_for_rendering(&grid);
    assert_eq!(
        seamed.seams.report().triangle_pairs(),
        2738,
        "phase 1 found 1369 face pairs"
    );
    let options = ReferenceOptions::new(ReferenceMode::Sampled).with_reentry(Reentry::GlSingle);
    let truth = reference::render_with(&grid, &seamed, &p.transfer, &config, &options).unwrap();

    // Rays that left the grid through a seam triangle (an interior face).
    let at_seam = |r: &PeelingRenderer| {
        r.rays()
            .iter()
            .filter(|ray| {
                ray.status == RayStatus::Exited
                    && ray.last_exit != NO_TRIANGLE
                    && seamed.seams.partner(ray.last_exit).is_some()
            })
            .count()
    };
    let mut rows = Vec::new();
    for (label, mesh) in [
        ("without seams", PeelingMesh::new(&grid)),
        ("with seams", mesh_for_rendering(&grid)),
    ] {
        let mut r = PeelingRenderer::new(&grid, mesh).unwrap_or_else(|e| panic!("{e}"));
        let (image, stats) = r.render(&config, &p.transfer).unwrap();
        let e = metrics::compare(&image, &truth.image).unwrap();
        let ended = at_seam(&r);
        println!(
            "LOX Post {label}: {ended} rays end at the seam, max |d| {:.3e}, rmse {:.3e}, \
             {} iterations, {:.2} s",
            e.rgba.max_abs, e.rgba.rmse, stats.peel.iterations, stats.total_s
        );
        rows.push((ended, e.rgba.max_abs, stats.peel.stuck_rays));
    }
    // Without the seam some rays stop there (the test can fail); with it none.
    assert!(rows[0].0 > 0, "the preset view crosses the seam: {rows:?}");
    assert_eq!(rows[1].0, 0, "{rows:?}");
    assert_eq!(rows[1].2, 0, "{rows:?}");
    // The existing dataset bound (tests/render_datasets.rs): no channel off
    // by one 8-bit level against the reference.
    assert!(rows[1].1 < 1.0 / 255.0, "{rows:?}");

    // Straight down the post's axis (z): every side wall is seen edge-on.
    let b = grid.bounds();
    let c = b.center();
    let mut spec = p.camera;
    spec.focal_point = c.into();
    spec.position = (c + DVec3::Z * 3.0 * b.diagonal()).into();
    spec.view_up = [0.0, 1.0, 0.0];
    let mut top = config.clone();
    top.camera = spec;
    let truth = reference::render_with(&grid, &seamed, &p.transfer, &top, &options).unwrap();
    let mut r = PeelingRenderer::new(&grid, mesh_for_rendering(&grid)).unwrap();
    let (image, stats) = r.render(&top, &p.transfer).unwrap();
    let e = metrics::compare(&image, &truth.image).unwrap();
    let s = r.last_summary();
    println!(
        "LOX Post from above: {} rays, {} given up, {} CPU steps ({} off grid), max |d| {:.3e}, \
         rmse {:.3e}, {} iterations",
        stats.rays,
        stats.peel.stuck_rays,
        s.cpu_steps,
        s.off_grid_rays,
        e.rgba.max_abs,
        e.rgba.rmse,
        stats.peel.iterations
    );
    assert_eq!(stats.peel.stuck_rays, 0);
    // Grazing walls: a ray along a wall of the post (the hull, seen
    // edge-on) is inside or outside the grid by rounding alone, and either
    // answer is within the model; such rays are a few per frame (measured:
    // 8 of 65,536 pixels above one 8-bit level). Bound: at most 1 pixel in
    // 1000 above one level, and RMS error below 1e-3 (the default-view
    // error above is 7e-7: one wrongly ended ray per 1000 keeps it far
    // below 1e-3, a systematic fault like the missing seam gives 9e-2).
    let above_one_level = e.rgba.share_above[0].1;
    assert!(above_one_level <= 1e-3, "{:?}", e.rgba);
    assert!(e.rgba.rmse < 1e-3, "{:?}", e.rgba);
}
