//! A rectilinear n×m×k grid of unit cells: viewed along an axis the
//! peeling takes exactly as many iterations as there are cells along that
//! axis (§4.1: "for a rectilinear grid, the number of iterations is equal
//! to the maximum Manhattan distance"), and every ray visits exactly the
//! cells it crosses, in order: checked against an exact 3D DDA
//! (Amanatides–Woo) in f64 through the same pixel-centre rays.
//!
//! Needs EGL + Mesa: fails loudly naming the Debian packages when missing.

use curvipeel::frame::FrameConfig;
use curvipeel::grid::synthetic;
use curvipeel::peel::PeelingRenderer;
use curvipeel::preprocess::{CellLattice, PeelingMesh};
use curvipeel::scene::{Camera, CameraSpec, TransferFunction};
use glam::DVec3;

const CELLS: [usize; 3] = [4, 3, 5];

fn renderer() -> PeelingRenderer {
    let grid = synthetic::rectilinear(CELLS[0], CELLS[1], CELLS[2]);
    let mut r =
        PeelingRenderer::new(&grid, PeelingMesh::new(&grid)).unwrap_or_else(|e| panic!("{e}"));
    r.set_record_paths(true);
    r
}

/// A faint medium, so no ray terminates early and every path is complete.
fn faint() -> TransferFunction {
    TransferFunction::constant([1.0; 3], 0.01)
}

/// Cells crossed by the ray o + t·d through the box [0, cells] of unit
/// cells, in order, or None when the ray passes within `margin(t)` of a
/// cell edge or corner at any face it crosses (then which cell it enters
/// depends on rounding).
fn dda(lattice: &CellLattice, o: DVec3, d: DVec3, margin: impl Fn(f64) -> f64) -> Option<Vec<u32>> {
    let hi = DVec3::new(CELLS[0] as f64, CELLS[1] as f64, CELLS[2] as f64);
    let (mut t0, mut t1) = (0.0f64, f64::INFINITY);
    let mut entry_axis = 0;
    for a in 0..3 {
        if d[a].abs() < 1e-15 {
            if o[a] <= 0.0 || o[a] >= hi[a] {
                return Some(Vec::new());
            }
            continue;
        }
        let (u, v) = (-o[a] / d[a], (hi[a] - o[a]) / d[a]);
        if u.min(v) > t0 {
            t0 = u.min(v);
            entry_axis = a;
        }
        t1 = t1.min(u.max(v));
    }
    if t1 <= t0 {
        return Some(Vec::new());
    }
    // A crossing of the plane normal to `axis` at distance t is ambiguous
    // when the crossing point lies within the margin of another cell plane.
    let grazes = |t: f64, axis: usize| {
        let p = o + t * d;
        (0..3).any(|a| a != axis && (p[a] - p[a].round()).abs() < margin(t))
    };
    if grazes(t0, entry_axis) {
        return None;
    }
    let mut path = Vec::new();
    let mut t = t0;
    loop {
        // The point just inside the current cell.
        let mid = o + (t + 1e-9) * d;
        let c = mid.floor().clamp(DVec3::ZERO, hi - 1.0);
        path.push(lattice.cell_id(c.x as usize, c.y as usize, c.z as usize));
        // Exit: the nearest of the three face planes ahead.
        let (t_exit, axis) = (0..3)
            .filter(|&a| d[a].abs() > 1e-15)
            .map(|a| {
                let plane = if d[a] > 0.0 { c[a] + 1.0 } else { c[a] };
                ((plane - o[a]) / d[a], a)
            })
            .min_by(|x, y| x.0.total_cmp(&y.0))
            .expect("a ray has a direction");
        if grazes(t_exit, axis) {
            return None;
        }
        if t_exit >= t1 - 1e-12 {
            return Some(path);
        }
        t = t_exit;
    }
}

fn world_ray(cam: &Camera, px: usize, py: usize) -> (DVec3, DVec3) {
    let (o, d) = cam.pixel_ray(px, py);
    (o + cam.origin, d)
}

/// World size of a pixel at distance t along the view direction.
fn pixel_size(cam: &Camera, t: f64) -> f64 {
    if cam.spec.parallel_projection {
        2.0 * cam.spec.parallel_scale / cam.height as f64
    } else {
        2.0 * (cam.near + t) * (0.5 * cam.spec.view_angle.to_radians()).tan() / cam.height as f64
    }
}

#[test]
fn axis_views_take_one_iteration_per_cell_along_the_axis() {
    let mut r = renderer();
    let lattice = r.mesh().lattice;
    let centre = [2.0, 1.5, 2.5];
    // Orthographic views straight down each axis; the scale makes a cell
    // 8 px wide (48 px tall image ↔ 6 world units), so cell boundaries lie
    // on pixel edges and no pixel centre sits on one.
    for (axis, sign) in [(2usize, 1.0), (2, -1.0), (0, 1.0), (1, -1.0)] {
        let mut position = centre;
        position[axis] += sign * 20.0;
        let up = if axis == 1 {
            [0.0, 0.0, 1.0]
        } else {
            [0.0, 1.0, 0.0]
        };
        let spec = CameraSpec {
            position,
            focal_point: centre,
            view_up: up,
            view_angle: 30.0,
            parallel_projection: true,
            parallel_scale: 3.0,
        };
        let config = FrameConfig::new(64, 48, spec);
        let (_, stats) = r.render(&config, &faint()).unwrap();
        let label = format!("axis {axis} sign {sign}");
        assert_eq!(stats.peel.iterations, CELLS[axis], "{label}");
        assert_eq!(stats.peel.stuck_rays, 0, "{label}");
        // Every iteration renders one layer of cells across the axis, each once.
        let layer = CELLS.iter().product::<usize>() / CELLS[axis];
        assert_eq!(stats.peel.rendered_cells, layer * CELLS[axis], "{label}");
        assert_eq!(stats.peel.distinct_cells, layer * CELLS[axis], "{label}");
        // 8 px per cell: the grid covers (8·cells)² pixels exactly.
        assert_eq!(stats.rays, 64 * layer, "{label}");
        let cam = r.camera(&config);
        for (pixel, path) in r.ray_paths() {
            let (px, py) = (pixel as usize % 64, pixel as usize / 64);
            let (o, d) = world_ray(&cam, px, py);
            let expected = dda(&lattice, o, d, |_| 0.0).expect("axis rays never graze an edge");
            assert_eq!(path, expected, "{label}: pixel ({px},{py})");
        }
        let visits = r.ray_visits();
        assert!(
            visits.iter().all(|&v| v == 0 || v as usize == CELLS[axis]),
            "{label}"
        );
    }
}

#[test]
fn oblique_rays_visit_exactly_the_cells_they_cross() {
    let mut r = renderer();
    let lattice = r.mesh().lattice;
    let grid = synthetic::rectilinear(CELLS[0], CELLS[1], CELLS[2]);
    let base = CameraSpec::framing(&grid.bounds());
    for (parallel, azimuth, elevation) in [
        (false, 35.0, 25.0),
        (true, -20.0, 40.0),
        (false, 140.0, -30.0),
    ] {
        let mut spec = base.azimuth(azimuth).elevation(elevation);
        spec.parallel_projection = parallel;
        let label = format!("parallel {parallel} az {azimuth} el {elevation}");
        let config = FrameConfig::new(96, 96, spec);
        let (_, stats) = r.render(&config, &faint()).unwrap();
        let cam = r.camera(&config);
        // A ray passing within 0.01 px of a cell edge may be assigned to
        // either neighbour by the rasteriser (vertices snap to 1/256 px):
        // those rays are left out of the exact comparison.
        let margin = |t: f64| 0.01 * pixel_size(&cam, t);
        let (mut matched, mut ambiguous) = (0, 0);
        let mut longest = 0;
        for (pixel, path) in r.ray_paths() {
            let (px, py) = (pixel as usize % 96, pixel as usize / 96);
            let (o, d) = world_ray(&cam, px, py);
            match dda(&lattice, o, d, margin) {
                None => ambiguous += 1,
                Some(expected) => {
                    assert_eq!(path, expected, "{label}: pixel ({px},{py})");
                    longest = longest.max(path.len());
                    matched += 1;
                }
            }
        }
        assert_eq!(stats.peel.stuck_rays, 0, "{label}");
        eprintln!("{label}: {matched} rays matched, {ambiguous} ambiguous, longest path {longest}, {} iterations", stats.peel.iterations);
        // Most rays are comparable: at 0.01 px the grazing band is narrow.
        assert!(
            matched > 20 * ambiguous.max(1),
            "{label}: {matched} matched, {ambiguous} ambiguous"
        );
        // An iteration advances a ray by at most one cell.
        assert!(stats.peel.iterations >= longest, "{label}");
        // No ray waits forever on a rectilinear grid: iterations stay within
        // the Manhattan bound cx + cy + cz (§4.1).
        assert!(
            stats.peel.iterations <= CELLS.iter().sum::<usize>(),
            "{label}: {}",
            stats.peel.iterations
        );
    }
}
