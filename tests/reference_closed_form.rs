//! The CPU reference against closed forms: chord lengths of boxes (constant
//! medium) and analytic integrals of a linear field (exact mode).
//!
//! The truth here is computed independently of the reference: chord lengths
//! by the slab method on the axis-aligned box, the field along a ray from its
//! formula, the integrals in closed form.

use curvipeel::frame::FrameConfig;
use curvipeel::grid::{synthetic, CurvilinearGrid, GridKind};
use curvipeel::preprocess::PeelingMesh;
use curvipeel::reference::{self, ReferenceMode};
use curvipeel::scene::{CameraSpec, TransferFunction};
use glam::DVec3;

/// Chord length of the ray o + t·d (t ≥ 0) through the box [lo, hi].
fn chord(o: DVec3, d: DVec3, lo: DVec3, hi: DVec3) -> (f64, f64) {
    let (mut t0, mut t1) = (0.0f64, f64::INFINITY);
    for a in 0..3 {
        if d[a] == 0.0 {
            if o[a] < lo[a] || o[a] > hi[a] {
                return (0.0, 0.0);
            }
        } else {
            let (p, q) = ((lo[a] - o[a]) / d[a], (hi[a] - o[a]) / d[a]);
            t0 = t0.max(p.min(q));
            t1 = t1.min(p.max(q));
        }
    }
    if t1 > t0 {
        (t0, t1)
    } else {
        (0.0, 0.0)
    }
}

/// Views at several angles, perspective and orthographic.
fn views(grid: &CurvilinearGrid) -> Vec<CameraSpec> {
    let mut out = Vec::new();
    for (az, el) in [
        (0.0, 0.0),
        (31.0, 17.0),
        (-58.0, 41.0),
        (123.0, -29.0),
        (200.0, 73.0),
    ] {
        let s = CameraSpec::framing(&grid.bounds())
            .azimuth(az)
            .elevation(el);
        out.push(s);
        out.push(CameraSpec {
            parallel_projection: true,
            ..s
        });
    }
    out
}

/// One unit cube (and a 3×2×2 box of unit cells, and that box mirrored so
/// that every cell is left-handed), constant field, constant opacity a per
/// unit length: every pixel's opacity is 1 − (1 − a)^L = 1 − exp(−κL), L the
/// chord. With opacity correction the sampled integral is this closed form
/// up to f64 rounding, whatever the sample distance and however the cells cut
/// the chord; exact mode computes the same product. What is left is the f32
/// of the image: 1e-6 is 16 f32 ulps at 1, far above that and far below any
/// error of the model (a lost or doubled cell changes a pixel by ≥ 1e-2).
#[test]
fn constant_medium_equals_one_minus_exp_minus_kappa_l() {
    let a = 0.4;
    let rgb = [1.0, 0.5, 0.25];
    let tf = TransferFunction::constant(rgb, a);
    let grids = [
        synthetic::rectilinear(1, 1, 1),
        synthetic::rectilinear(3, 2, 2),
        synthetic::mirrored_x(&synthetic::rectilinear(3, 2, 2)),
    ];
    for grid in &grids {
        let mesh = PeelingMesh::new(grid);
        let b = grid.bounds();
        for spec in views(grid) {
            let mut config = FrameConfig::new(48, 40, spec);
            config.integration.sample_distance = 0.37; // divides no cell
            for mode in [ReferenceMode::Sampled, ReferenceMode::Exact] {
                let f = reference::render(grid, &mesh, &tf, &config, mode).unwrap();
                let origin = f.camera.origin;
                let mut crossed = 0;
                for py in 0..40 {
                    for px in 0..48 {
                        let (o, d) = f.camera.pixel_ray(px, py);
                        let (t0, t1) = chord(o, d, b.min - origin, b.max - origin);
                        let l = t1 - t0;
                        let expected = 1.0 - (1.0 - a).powf(l);
                        let p = f.image.rgba[py * 48 + px];
                        let what =
                            format!("{} {mode:?} {spec:?} pixel ({px},{py}) L={l}", grid.name());
                        assert!(
                            (p[3] as f64 - expected).abs() < 1e-6,
                            "{what}: α={} expected {expected}",
                            p[3]
                        );
                        for k in 0..3 {
                            assert!(
                                (p[k] as f64 - rgb[k] * expected).abs() < 1e-6,
                                "{what}: colour"
                            );
                        }
                        if l > 1e-6 {
                            crossed += 1;
                            // The path covers the chord exactly: no gap, no overlap.
                            let path = f.paths[py * 48 + px]
                                .as_ref()
                                .expect("a crossing ray has a path");
                            let len: f64 = path.crossings.iter().map(|c| c.t_out - c.t_in).sum();
                            assert!(
                                (len - l).abs() < 1e-12 * (1.0 + t1),
                                "{what}: path length {len}"
                            );
                        }
                    }
                }
                assert!(
                    crossed > 100,
                    "{}: the view must show the grid ({crossed} rays)",
                    grid.name()
                );
                assert_eq!(f.summary.lost_rays, 0);
            }
        }
    }
}

/// A linear field v = x + 2y + 3z on a 3×3×3 grid of unit cells, in exact
/// mode, against the analytic integrals along each ray (unit length 1):
///
/// (A) constant opacity a, colour linear in v (c = c0 + c1·s along the ray):
///     I = c0(1 − e^{−κL}) + c1[(1 − e^{−κL})/κ − L e^{−κL}],  κ = −ln(1 − a);
/// (B) white, opacity linear in v (u = 1 − a = u0 + β s along the ray):
///     α = 1 − exp(∫₀ᴸ ln u) with ∫ ln u = [(u ln u − u)/β] from u0 to u_L.
///
/// The linear field is reproduced exactly by the barycentric face values
/// (its node values are integers, exact in f32), so only the exact mode's
/// tolerance (1e-9 per piece, at most a few dozen pieces) and the image's f32
/// separate the two: 1e-6 bounds both with a wide margin, while a value
/// error of one cell would show as ≥ 1e-3.
#[test]
fn linear_field_matches_the_analytic_integral_in_exact_mode() {
    let field = |p: DVec3| p.x + 2.0 * p.y + 3.0 * p.z;
    let grid = synthetic::from_fn(
        "linear 3x3x3",
        GridKind::Rectilinear,
        [3, 3, 3],
        |i, j, k| DVec3::new(i as f64, j as f64, k as f64),
        field,
        "x+2y+3z",
    );
    let mesh = PeelingMesh::new(&grid);
    let b = grid.bounds();
    let vmax = 18.0;
    let colour = [1.0, 0.5, 0.25];
    let a_const = 0.3;
    let tf_a = TransferFunction {
        rgb_points: vec![(0.0, [0.0; 3]), (vmax, colour)],
        opacity_points: vec![(0.0, a_const)],
        unit_length: 1.0,
    };
    let (a_lo, a_hi) = (0.05, 0.8);
    let tf_b = TransferFunction {
        rgb_points: vec![(0.0, [1.0; 3])],
        opacity_points: vec![(0.0, a_lo), (vmax, a_hi)],
        unit_length: 1.0,
    };
    for spec in views(&grid) {
        let config = FrameConfig::new(40, 40, spec);
        let fa = reference::render(&grid, &mesh, &tf_a, &config, ReferenceMode::Exact).unwrap();
        let fb = reference::render(&grid, &mesh, &tf_b, &config, ReferenceMode::Exact).unwrap();
        let origin = fa.camera.origin;
        for py in 0..40 {
            for px in 0..40 {
                let (o, d) = fa.camera.pixel_ray(px, py);
                let (t0, t1) = chord(o, d, b.min - origin, b.max - origin);
                let l = t1 - t0;
                let v0 = field(o + t0 * d + origin);
                let dv = field(d + origin) - field(origin); // dv/ds along the ray
                                                            // (A)
                let kappa = -(1.0f64 - a_const).ln();
                let e = (-kappa * l).exp();
                let pa = fa.image.rgba[py * 40 + px];
                for k in 0..3 {
                    let c0 = colour[k] * v0 / vmax;
                    let c1 = colour[k] * dv / vmax;
                    let expected = c0 * (1.0 - e) + c1 * ((1.0 - e) / kappa - l * e);
                    assert!(
                        (pa[k] as f64 - expected).abs() < 1e-6,
                        "(A) {spec:?} ({px},{py}) ch {k}: {} vs {expected}",
                        pa[k]
                    );
                }
                // (B)
                let u = |v: f64| 1.0 - (a_lo + (a_hi - a_lo) * v / vmax);
                let (u0, u1) = (u(v0), u(v0 + dv * l));
                let g = |u: f64| u * u.ln() - u;
                let log_t = if l == 0.0 {
                    0.0
                } else if (u1 - u0).abs() < 1e-12 {
                    l * u0.ln()
                } else {
                    (g(u1) - g(u0)) * l / (u1 - u0)
                };
                let expected = 1.0 - log_t.exp();
                let pb = fb.image.rgba[py * 40 + px];
                assert!(
                    (pb[3] as f64 - expected).abs() < 1e-6,
                    "(B) {spec:?} ({px},{py}): {} vs {expected}",
                    pb[3]
                );
            }
        }
    }
}

/// Footnote 2: a viewpoint inside the grid. Every ray starts in the cell
/// that holds its origin (on the near plane, a hair in front of the eye)
/// and integrates from there to the hull: 1 − (1 − a)^L with L the distance
/// from the ray origin to the box's exit (same 1e-6 as above).
#[test]
fn viewpoint_inside_the_grid_starts_in_the_containing_cell() {
    let grid = synthetic::rectilinear(4, 4, 4);
    let mesh = PeelingMesh::new(&grid);
    let b = grid.bounds();
    let a = 0.2;
    let tf = TransferFunction::constant([1.0; 3], a);
    let spec = CameraSpec {
        position: [1.3, 2.2, 1.7],
        focal_point: [3.1, 2.9, 3.3],
        view_up: [0.0, 1.0, 0.0],
        view_angle: 60.0,
        parallel_projection: false,
        parallel_scale: 1.0,
    };
    let config = FrameConfig::new(32, 24, spec);
    for mode in [ReferenceMode::Sampled, ReferenceMode::Exact] {
        let f = reference::render(&grid, &mesh, &tf, &config, mode).unwrap();
        assert!(f.camera.eye_inside(&b));
        assert_eq!(
            f.summary.rays_started_inside,
            32 * 24,
            "every ray starts inside"
        );
        let origin = f.camera.origin;
        for py in 0..24 {
            for px in 0..32 {
                let (o, d) = f.camera.pixel_ray(px, py);
                let (t0, t1) = chord(o, d, b.min - origin, b.max - origin);
                assert_eq!(t0, 0.0, "the ray origin is inside the box");
                let expected = 1.0 - (1.0 - a).powf(t1);
                let got = f.image.rgba[py * 32 + px][3] as f64;
                assert!(
                    (got - expected).abs() < 1e-6,
                    "{mode:?} ({px},{py}): {got} vs {expected}"
                );
            }
        }
    }
}
