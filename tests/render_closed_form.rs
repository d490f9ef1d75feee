//! One cell (the unit cube), a constant field and a constant opacity: every
//! pixel must equal the closed form 1 − exp(−κ·L), L the exact chord of its
//! ray through the cube, within the error that the GL's depth quantisation
//! and vertex snapping imply (derived per pixel below), for rays at several
//! angles, orthographic and perspective.
//!
//! Needs EGL + Mesa: fails loudly naming the Debian packages when missing.

use curvipeel::frame::{DepthFormat, FrameConfig};
use curvipeel::grid::synthetic;
use curvipeel::peel::PeelingRenderer;
use curvipeel::preprocess::PeelingMesh;
use curvipeel::scene::{Camera, CameraSpec, TransferFunction};
use glam::{DVec2, DVec3};

const SIZE: usize = 64;

/// Entry and exit distance of a ray through the box [0, 1]³ (slab method),
/// or None when it misses.
fn slab(origin: DVec3, dir: DVec3) -> Option<(f64, f64)> {
    slab_box(origin, dir, 1.0)
}

/// The same for the box [0, side]³; the entry distance is clamped to 0 when
/// the origin is inside.
fn slab_box(origin: DVec3, dir: DVec3, side: f64) -> Option<(f64, f64)> {
    let (mut t0, mut t1) = (f64::NEG_INFINITY, f64::INFINITY);
    for a in 0..3 {
        if dir[a].abs() < 1e-15 {
            if origin[a] < 0.0 || origin[a] > side {
                return None;
            }
            continue;
        }
        let (u, v) = ((0.0 - origin[a]) / dir[a], (side - origin[a]) / dir[a]);
        t0 = t0.max(u.min(v));
        t1 = t1.min(u.max(v));
    }
    if t0 < 0.0 && t1 > 0.0 {
        return Some((0.0, t1));
    }
    (t1 > t0 && t0 >= 0.0).then_some((t0, t1))
}

/// The ray of pixel position (x, y) in pixels (not only pixel centres), in
/// world coordinates.
fn ray_at(cam: &Camera, x: f64, y: f64) -> (DVec3, DVec3) {
    let a = cam.unproject(x, y, 0.0);
    let b = cam.unproject(x, y, 1.0);
    (a + cam.origin, (b - a).normalize())
}

/// The cube's silhouette in window coordinates: the convex hull of its
/// projected corners (all in front of the eye in these views).
fn silhouette(cam: &Camera) -> Vec<DVec2> {
    let vp = cam.view_projection();
    let mut pts: Vec<DVec2> = (0..8)
        .map(|n| {
            let p = DVec3::new((n & 1) as f64, ((n >> 1) & 1) as f64, ((n >> 2) & 1) as f64)
                - cam.origin;
            let c = vp * p.extend(1.0);
            let ndc = c.truncate() / c.w;
            DVec2::new(
                (ndc.x + 1.0) * 0.5 * cam.width as f64,
                (ndc.y + 1.0) * 0.5 * cam.height as f64,
            )
        })
        .collect();
    pts.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
    let cross = |o: DVec2, a: DVec2, b: DVec2| (a - o).perp_dot(b - o);
    let mut hull: Vec<DVec2> = Vec::new();
    for pass in 0..2 {
        let start = hull.len();
        let iter: Box<dyn Iterator<Item = &DVec2>> = if pass == 0 {
            Box::new(pts.iter())
        } else {
            Box::new(pts.iter().rev())
        };
        for &p in iter {
            while hull.len() >= start + 2
                && cross(hull[hull.len() - 2], hull[hull.len() - 1], p) <= 0.0
            {
                hull.pop();
            }
            hull.push(p);
        }
        hull.pop();
    }
    hull
}

fn distance_to_polygon_boundary(p: DVec2, poly: &[DVec2]) -> f64 {
    (0..poly.len())
        .map(|i| {
            let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
            let t = ((p - a).dot(b - a) / (b - a).length_squared()).clamp(0.0, 1.0);
            (a + t * (b - a) - p).length()
        })
        .fold(f64::INFINITY, f64::min)
}

fn check_view(renderer: &mut PeelingRenderer, spec: CameraSpec, label: &str) {
    let opacity = 0.5; // per unit length
    let kappa = -(1.0f64 - opacity).ln();
    let colour = [1.0, 0.5, 0.25];
    let tf = TransferFunction::constant(colour, opacity);
    let mut config = FrameConfig::new(SIZE, SIZE, spec);
    config.depth_format = DepthFormat::Depth24;
    let (image, stats) = renderer
        .render(&config, &tf)
        .unwrap_or_else(|e| panic!("{label}: {e}"));
    assert_eq!(stats.peel.stuck_rays, 0, "{label}");
    let cam = renderer.camera(&config);
    let hull = silhouette(&cam);

    // Window-depth error of one face at one pixel: DEPTH_COMPONENT24 stores
    // round(d·(2²⁴−1)), half a step of rounding (tests/gl_context.rs checks
    // the model bit for bit), plus the f32 vertex transform and depth
    // interpolation, which the notes measured at ≤ 1.9e-7 against an f64
    // plane on sloped triangles: 2 ulp(1.0) = 2.4e-7 covers it.
    let depth_error = 0.5 / ((1u64 << 24) - 1) as f64 + 2.4e-7;
    // Vertices snap to 1/256 px (SUBPIXEL_BITS 8): a face moves by at most
    // 1/512 px per axis; shifting the ray by 1/256 px (twice that) bounds
    // the distance change this causes.
    let snap = 1.0 / 256.0;
    let distance_error = |x: f64, y: f64, face: usize, t: f64| -> f64 {
        let (o, d) = ray_at(&cam, x, y);
        let depth = cam.window_depth(o + t * d - cam.origin);
        let h = 1e-4;
        let (px, py) = (x.floor() as usize, y.floor() as usize);
        let slope = (cam.depth_to_distance(px, py, depth + h)
            - cam.depth_to_distance(px, py, depth - h))
            / (2.0 * h);
        let mut shift: f64 = 0.0;
        for (dx, dy) in [(snap, 0.0), (-snap, 0.0), (0.0, snap), (0.0, -snap)] {
            let (o2, d2) = ray_at(&cam, x + dx, y + dy);
            if let Some(hit) = slab(o2, d2) {
                let t2 = if face == 0 { hit.0 } else { hit.1 };
                shift = shift.max((t2 - t).abs());
            }
        }
        slope.abs() * depth_error + shift
    };

    let (mut compared, mut near_silhouette, mut worst, mut loosest) = (0, 0, 0.0f64, 0.0f64);
    for py in 0..SIZE {
        for px in 0..SIZE {
            let (x, y) = (px as f64 + 0.5, py as f64 + 0.5);
            let got = image.rgba[py * SIZE + px];
            if distance_to_polygon_boundary(DVec2::new(x, y), &hull) < 2.0 * snap {
                // Coverage of a pixel centre this close to the silhouette
                // depends on snapping: not compared.
                near_silhouette += 1;
                continue;
            }
            let (o, d) = ray_at(&cam, x, y);
            match slab(o, d) {
                None => assert_eq!(got, [0.0; 4], "{label}: pixel ({px},{py}) outside the cube"),
                Some((t0, t1)) => {
                    let expected = 1.0 - (-kappa * (t1 - t0)).exp();
                    // d(1 − e^(−κL))/dL = κ e^(−κL) ≤ κ; plus f32 storage of
                    // the image (relative 6e-8 of values ≤ 1).
                    let bound =
                        kappa * (distance_error(x, y, 0, t0) + distance_error(x, y, 1, t1)) + 1e-6;
                    let err = (got[3] as f64 - expected).abs();
                    assert!(
                        err <= bound,
                        "{label}: pixel ({px},{py}) opacity {} vs closed form {expected} (L = {}), error {err:e} > bound {bound:e}",
                        got[3],
                        t1 - t0
                    );
                    for c in 0..3 {
                        let e = (got[c] as f64 - colour[c] * expected).abs();
                        assert!(e <= bound, "{label}: pixel ({px},{py}) colour {c}");
                    }
                    worst = worst.max(err);
                    loosest = loosest.max(bound);
                    compared += 1;
                }
            }
        }
    }
    // The cube covers a good part of the image; a handful of pixel centres
    // lie within 1/128 px of the silhouette at most.
    assert!(compared >= 500, "{label}: only {compared} pixels compared");
    assert!(
        near_silhouette <= 40,
        "{label}: {near_silhouette} pixels near the silhouette"
    );
    eprintln!("{label}: {compared} pixels, worst error {worst:.2e}, largest bound {loosest:.2e}");
}

#[test]
fn unit_cube_matches_closed_form_at_several_angles() {
    let grid = synthetic::rectilinear(1, 1, 1);
    let mut renderer =
        PeelingRenderer::new(&grid, PeelingMesh::new(&grid)).unwrap_or_else(|e| panic!("{e}"));
    let base = CameraSpec::framing(&grid.bounds());
    for parallel in [false, true] {
        for (azimuth, elevation) in [
            (0.0, 0.0),
            (30.0, 20.0),
            (-50.0, 35.0),
            (125.0, -40.0),
            (200.0, 70.0),
        ] {
            let mut spec = base.azimuth(azimuth).elevation(elevation);
            spec.parallel_projection = parallel;
            let label = format!(
                "{} az {azimuth} el {elevation}",
                if parallel { "ortho" } else { "perspective" }
            );
            check_view(&mut renderer, spec, &label);
        }
    }
}

/// Footnote 2: an eye inside a 3×3×3 box of unit cells. Every ray starts
/// inside a cell at its near-plane origin (distance 0) and crosses cells to
/// the box's wall: opacity 1 − exp(−κ·L), L from the origin to the wall.
/// Only the exit carries depth error here (bound as above); the start is
/// exact.
#[test]
fn eye_inside_the_grid_starts_rays_in_their_cell() {
    let grid = synthetic::rectilinear(3, 3, 3);
    let mut renderer =
        PeelingRenderer::new(&grid, PeelingMesh::new(&grid)).unwrap_or_else(|e| panic!("{e}"));
    let opacity = 0.3;
    let kappa = -(1.0f64 - opacity).ln();
    let tf = TransferFunction::constant([1.0; 3], opacity);
    for (eye, look) in [
        ([1.5, 1.4, 1.6], [2.9, 2.0, 0.2]),
        ([0.7, 2.2, 1.1], [0.2, -1.0, 2.5]),
    ] {
        let spec = CameraSpec {
            position: eye,
            focal_point: look,
            view_up: [0.0, 0.0, 1.0],
            view_angle: 60.0,
            parallel_projection: false,
            parallel_scale: 1.0,
        };
        let config = FrameConfig::new(SIZE, SIZE, spec);
        let (image, stats) = renderer.render(&config, &tf).unwrap();
        assert_eq!(stats.rays, SIZE * SIZE, "every pixel's ray starts inside");
        assert_eq!(stats.peel.stuck_rays, 0);
        assert!(
            !stats.skipped.iter().any(|s| s.contains("footnote 2")),
            "{:?}",
            stats.skipped
        );
        let cam = renderer.camera(&config);
        let depth_error = 0.5 / ((1u64 << 24) - 1) as f64 + 2.4e-7;
        let snap = 1.0 / 256.0;
        let mut worst = 0.0f64;
        for py in 0..SIZE {
            for px in 0..SIZE {
                let (x, y) = (px as f64 + 0.5, py as f64 + 0.5);
                let (o, d) = ray_at(&cam, x, y);
                let (_, t1) = slab_box(o, d, 3.0).expect("the origin is inside the box");
                let expected = 1.0 - (-kappa * t1).exp();
                // Exit depth error: the depth step times the slope of the
                // distance in depth (very steep toward the far plane), and
                // the snapping shift of the wall, as in check_view.
                let depth = cam.window_depth(o + t1 * d - cam.origin);
                let h = 1e-5;
                let slope = (cam.depth_to_distance(px, py, (depth + h).min(1.0))
                    - cam.depth_to_distance(px, py, depth - h))
                    / ((depth + h).min(1.0) - (depth - h));
                let mut shift: f64 = 0.0;
                for (dx, dy) in [(snap, 0.0), (-snap, 0.0), (0.0, snap), (0.0, -snap)] {
                    let (o2, d2) = ray_at(&cam, x + dx, y + dy);
                    if let Some((_, t2)) = slab_box(o2, d2, 3.0) {
                        shift = shift.max((t2 - t1).abs());
                    }
                }
                let bound = kappa * (slope.abs() * depth_error + shift) + 1e-6;
                let got = image.rgba[py * SIZE + px][3] as f64;
                assert!(
                    (got - expected).abs() <= bound,
                    "eye {eye:?}: pixel ({px},{py}) {got} vs {expected} (bound {bound:e})"
                );
                worst = worst.max((got - expected).abs());
            }
        }
        eprintln!(
            "eye {eye:?}: worst error {worst:.2e}, {} iterations",
            stats.peel.iterations
        );
    }
}
