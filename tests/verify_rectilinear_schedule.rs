//! The GL loop against the schedule oracle on rectilinear grids, exactly:
//! iterations, cells drawn in every iteration (hence rendered and distinct
//! cells), and every ray's cell sequence, at an axis view, oblique
//! orthographic views and perspective views (issue 4: "on well-conditioned
//! scenes the GL renderer's counts equal the oracle's exactly").
//!
//! Well-conditioned means that no ray passes a cell edge closer than the
//! GL's rasteriser can tell apart (`EDGE_CLEARANCE_PX`, two 1/256 px
//! snapping steps): there the exact ray and the GL may pick different
//! cells. The test does not assume it, it measures it: for every face
//! crossing of every exact ray, the distance from the crossing point to the
//! nearest cell edge in that face, in pixels. How the views ensure it:
//!
//! - the axis view is moved off the grid's symmetry planes by an irregular
//!   offset (a centred axis view puts pixel centres on cell boundaries);
//! - the oblique orthographic views are built on rational geometry: view
//!   direction and screen axes from Pythagorean triples (e.g. (1, 2, 2)/3,
//!   (2, 1, −2)/3) and a pixel of 3/8 cell, so every crossing point of every
//!   ray is rational with a small denominator; the focal point is then moved
//!   by multiples of 1/48 cell until no crossing is on an edge, after which
//!   every crossing is at least 1/48 cell (≈ 0.06 px) from one. At random
//!   oblique views this cannot be had: at 96² some ray passes within 1e-4 px
//!   of an edge in every view tried.
//!
//! Perspective rays have no such structure: some pass within rounding of an
//! edge at any view. There the schedule (iterations, cells drawn in each
//! iteration) must still equal the oracle's, and every ray that keeps the
//! clearance must cross the oracle's cells; the few that do not are counted,
//! and a cell drawn again by the GL's tie re-pass for them is allowed.
//!
//! Needs EGL + Mesa: fails loudly naming the Debian packages when missing.

mod verify_support;

use curvipeel::frame::FrameConfig;
use curvipeel::grid::{synthetic, CurvilinearGrid};
use curvipeel::reference::ReferenceFrame;
use curvipeel::scene::{CameraSpec, TransferFunction};
use glam::DVec3;
use verify_support::*;

/// The smallest distance from a face crossing to a cell edge that counts as
/// off the edge: two 1/256 px snapping steps of the GL's rasteriser (vertex
/// positions snap to 1/256 px, SUBPIXEL_BITS = 8). A pixel centre closer
/// than that may be decided either way by the GL. (Measured: every ray whose
/// GL path differs from the exact one passes within 0.003 px of an edge.)
const EDGE_CLEARANCE_PX: f64 = 2.0 / 256.0;

/// Per pixel: the smallest distance, in pixel footprints, from any face
/// crossing of its exact ray to a cell edge of the unit lattice (positions
/// = integer coordinates): on the face plane (the coordinate nearest an
/// integer) the distance of the other two coordinates to the nearest
/// integer. `None`: no ray.
fn ray_clearance_px(f: &ReferenceFrame) -> Vec<Option<f64>> {
    let cam = &f.camera;
    let mut out = vec![None; f.paths.len()];
    for (pixel, path) in f.paths.iter().enumerate() {
        let Some(path) = path else { continue };
        let mut min = f64::INFINITY;
        let (px, py) = (pixel % cam.width, pixel / cam.width);
        let (o, d) = cam.pixel_ray(px, py);
        let (o1, d1) = cam.pixel_ray(if px + 1 < cam.width { px + 1 } else { px - 1 }, py);
        let ts =
            std::iter::once(path.crossings[0].t_in).chain(path.crossings.iter().map(|c| c.t_out));
        for t in ts {
            let p = cam.origin + o + t * d;
            let footprint = ((o1 + t * d1) - (o + t * d)).length();
            let mut off = [0usize, 1, 2].map(|a| (p[a] - p[a].round()).abs());
            off.sort_by(f64::total_cmp);
            // off[0]: on the face plane; off[1]: to the nearest edge line.
            min = min.min(off[1] / footprint);
        }
        out[pixel] = Some(min);
    }
    out
}

/// The GL frame and the oracle at one view; `exact`: the view is
/// well-conditioned and everything must agree.
fn check_view(
    grid: &CurvilinearGrid,
    config: &FrameConfig,
    what: &str,
    exact: bool,
) -> (usize, usize) {
    let clear = TransferFunction::constant([1.0; 3], 0.0);
    let (reference, schedule) = reference_as_gl(grid, &clear, config);
    let clearance = ray_clearance_px(&reference);
    let smallest = clearance
        .iter()
        .flatten()
        .fold(f64::INFINITY, |m, &c| m.min(c));
    let near_edge = clearance
        .iter()
        .flatten()
        .filter(|&&c| c < EDGE_CLEARANCE_PX)
        .count();
    if exact {
        assert_eq!(
            near_edge, 0,
            "{what}: a face crossing {smallest:.2e} px from an edge: not well-conditioned"
        );
    }
    let mut gl = gl_renderer(grid);
    gl.set_record_paths(true);
    let mut active = Vec::new();
    let (_, stats) = gl
        .render_observed(config, &clear, &mut |v| active.push(v.active_cells.len()))
        .unwrap();
    eprintln!(
        "{what}: GL {} iterations, {} rendered cells, {} distinct; oracle {} / {} / {}; \
         smallest edge distance {smallest:.4} px, {near_edge} rays nearer than {EDGE_CLEARANCE_PX:.4} px; \
         GL tie rays {}",
        stats.peel.iterations,
        stats.peel.rendered_cells,
        stats.peel.distinct_cells,
        schedule.iterations,
        schedule.rendered_cells,
        schedule.distinct_cells,
        stats.peel.edge_tie_rays
    );
    assert!(schedule.iterations > 1, "{what}: a view that tests nothing");
    assert_eq!(stats.peel.iterations, schedule.iterations, "{what}");
    assert_eq!(
        active, schedule.active_per_iteration,
        "{what}: cells drawn per iteration"
    );
    assert_eq!(stats.peel.distinct_cells, schedule.distinct_cells, "{what}");
    assert_eq!(stats.peel.stuck_rays, 0, "{what}");
    if exact {
        assert_eq!(stats.peel.rendered_cells, schedule.rendered_cells, "{what}");
        assert_eq!(stats.peel.edge_tie_rays, 0, "{what}");
    } else {
        // The tie re-pass draws a tied ray's own cell once more (counted in
        // rendered_cells, not in the per-iteration active cells).
        assert!(
            (schedule.rendered_cells..=schedule.rendered_cells + stats.peel.edge_tie_rays)
                .contains(&stats.peel.rendered_cells),
            "{what}"
        );
        assert!(
            stats.peel.edge_tie_rays <= near_edge,
            "{what}: ties away from edges"
        );
    }
    // Every ray that keeps the clearance: the same cells in the same order.
    let mut paths = vec![None; config.width * config.height];
    for (pixel, path) in gl.ray_paths() {
        paths[pixel as usize] = Some(path);
    }
    for (pixel, path) in reference.paths.iter().enumerate() {
        if clearance[pixel].is_some_and(|c| c < EDGE_CLEARANCE_PX) {
            continue;
        }
        let expected: Option<Vec<u32>> = path.as_ref().map(|p| p.followed_cells().collect());
        assert_eq!(paths[pixel], expected, "{what}: pixel {pixel}");
    }
    (near_edge, reference.summary.rays_hit)
}

/// An orthographic view along `dir` (a Pythagorean direction, ×3) with
/// screen up `up` (×3, ⟂ dir), pixels of 3/8 cell, its focal point moved by
/// multiples of 1/48 cell until no crossing of any ray is on a cell edge.
fn rational_ortho(grid: &CurvilinearGrid, dir: [f64; 3], up: [f64; 3], size: usize) -> FrameConfig {
    let b = grid.bounds();
    let d = DVec3::from(dir) / 3.0;
    let pixel = 3.0 / 8.0;
    for k in 0..48 * 48 {
        let offset = DVec3::new(0.0, (k % 48) as f64, (k / 48) as f64) / 48.0;
        let focal = b.center().floor() + offset;
        let spec = CameraSpec {
            position: (focal - 4.0 * b.diagonal() * d).to_array(),
            focal_point: focal.to_array(),
            view_up: (DVec3::from(up) / 3.0).to_array(),
            view_angle: 30.0,
            parallel_projection: true,
            parallel_scale: 0.5 * size as f64 * pixel,
        };
        let config = FrameConfig::new(size, size, spec);
        let clear = TransferFunction::constant([1.0; 3], 0.0);
        let (r, _) = reference_as_gl(grid, &clear, &config);
        let smallest = ray_clearance_px(&r)
            .into_iter()
            .flatten()
            .fold(f64::INFINITY, f64::min);
        if smallest >= EDGE_CLEARANCE_PX {
            return config;
        }
    }
    panic!("no well-conditioned offset for direction {dir:?}");
}

#[test]
fn gl_iterations_and_cells_equal_the_oracle_on_well_conditioned_views() {
    for dims in [[8usize, 6, 5], [12, 12, 12]] {
        let grid = synthetic::rectilinear(dims[0], dims[1], dims[2]);
        let b = grid.bounds();
        // The axis view, off the symmetry planes by an irregular shift.
        let shift = DVec3::new(0.0123, -0.0171, 0.0093);
        let axis = CameraSpec {
            position: (b.center() + shift + DVec3::new(0.0, 0.0, 4.0 * b.diagonal())).to_array(),
            focal_point: (b.center() + shift).to_array(),
            view_up: [0.0, 1.0, 0.0],
            view_angle: 30.0,
            parallel_projection: true,
            parallel_scale: 0.55 * b.diagonal(),
        };
        check_view(
            &grid,
            &FrameConfig::new(96, 96, axis),
            &format!("{dims:?} axis +z"),
            true,
        );
        // Oblique orthographic views on rational geometry; the image holds
        // the grid (diagonal / (3/8 cell) pixels).
        let size = ((b.diagonal() / 0.375).ceil() as usize + 8) & !1;
        for (dir, up) in [
            ([1.0, 2.0, 2.0], [2.0, 1.0, -2.0]),
            ([-2.0, 2.0, 1.0], [1.0, 2.0, -2.0]),
            ([2.0, 2.0, -1.0], [-1.0, 2.0, 2.0]),
        ] {
            let config = rational_ortho(&grid, dir, up, size);
            check_view(
                &grid,
                &config,
                &format!("{dims:?} ortho along {dir:?}/3"),
                true,
            );
        }
    }
}

#[test]
fn gl_schedule_equals_the_oracle_in_perspective() {
    let mut near_edge = 0;
    let mut rays = 0;
    for dims in [[8usize, 6, 5], [12, 12, 12]] {
        let grid = synthetic::rectilinear(dims[0], dims[1], dims[2]);
        let framing = CameraSpec::framing(&grid.bounds());
        for (az, el) in [(45.0, 35.26), (160.0, -50.0), (-30.0, 15.0)] {
            let spec = CameraSpec {
                parallel_projection: false,
                ..framing.azimuth(az).elevation(el)
            };
            let what = format!("{dims:?} perspective {az}/{el}");
            let (near, hit) = check_view(&grid, &FrameConfig::new(96, 96, spec), &what, false);
            near_edge += near;
            rays += hit;
        }
    }
    // Rays within two snapping steps of an edge: about 4·(2/256 px)/(cell
    // size, 8 to 12 px here) per face crossing, ~0.3 %, times 10 to 30
    // crossings: a few per cent of the rays, never most of them (which
    // would leave the path comparison above with little to compare).
    eprintln!("perspective: {near_edge} of {rays} rays near an edge");
    assert!(near_edge * 10 <= rays, "{near_edge} of {rays}");
}
