//! Re-entries against a closed form: a C-shaped prism (a 324° annulus sector
//! extruded along y) seen from the side, where a ray can enter up to three
//! times (through the hole and across the 36° gap). Its cross-section is a polygon, so the chord intervals of a ray are
//! exact line–polygon crossings, computed here independently of the mesh.

use curvipeel::frame::FrameConfig;
use curvipeel::grid::{synthetic, CurvilinearGrid, GridKind};
use curvipeel::preprocess::PeelingMesh;
use curvipeel::reference::{self, Reentry, ReferenceMode, ReferenceOptions};
use curvipeel::scene::{CameraSpec, TransferFunction};
use glam::{DVec2, DVec3};

const AROUND: usize = 30;
const SWEEP: f64 = 1.8 * std::f64::consts::PI;
const HEIGHT: f64 = 1.0;

fn angle(i: usize) -> f64 {
    SWEEP * i as f64 / AROUND as f64
}

/// Cells: 30 around, 1 high, 2 radial (radii 1, 1.5, 2). Every face is planar.
fn c_prism() -> CurvilinearGrid {
    synthetic::from_fn(
        "C prism",
        GridKind::Curvilinear,
        [AROUND, 1, 2],
        |i, j, k| {
            let r = 1.0 + 0.5 * k as f64;
            DVec3::new(r * angle(i).cos(), HEIGHT * j as f64, r * angle(i).sin())
        },
        |_| 1.0,
        "one",
    )
}

/// The cross-section polygon in (x, z): outer arc out, inner arc back.
fn section() -> Vec<DVec2> {
    let mut p: Vec<DVec2> = (0..=AROUND)
        .map(|i| 2.0 * DVec2::new(angle(i).cos(), angle(i).sin()))
        .collect();
    p.extend(
        (0..=AROUND)
            .rev()
            .map(|i| DVec2::new(angle(i).cos(), angle(i).sin())),
    );
    p
}

/// Intervals [t0, t1] (t ≥ 0) of the 2D line o + t·d inside the polygon:
/// sorted edge crossings, paired in order (the line meets no vertex here).
fn intervals(o: DVec2, d: DVec2, poly: &[DVec2]) -> Vec<(f64, f64)> {
    let mut ts = Vec::new();
    for k in 0..poly.len() {
        let (a, b) = (poly[k], poly[(k + 1) % poly.len()]);
        let e = b - a;
        let den = d.perp_dot(e);
        if den == 0.0 {
            continue;
        }
        let t = (a - o).perp_dot(e) / den;
        let s = (a - o).perp_dot(d) / den;
        if (0.0..1.0).contains(&s) {
            ts.push(t);
        }
    }
    ts.sort_by(f64::total_cmp);
    assert!(
        ts.len() % 2 == 0,
        "a line crosses a closed polygon an even number of times"
    );
    ts.chunks(2)
        .map(|c| (c[0], c[1]))
        .filter(|c| c.1 > 0.0)
        .collect()
}

/// Constant medium a per unit length. For every ray through the prism's
/// side: opacity 1 − (1 − a)^L with L the summed length of the intervals
/// integrated — all of them (Reentry::All), the first and the last (the GL's
/// GL_LESS/GL_GREATER pair, Reentry::GlSingle), or the first only. The rays
/// are horizontal (orthographic, view up = y), so the 2D intervals are the 3D
/// ones. As in reference_closed_form, only the image's f32 (1e-6 ≫ its
/// rounding, ≪ a missing interval's ≥ 1e-2) separates the two. The counts of
/// rays with re-entries and of entries per ray match the closed form too.
#[test]
fn every_entry_is_found_and_each_policy_integrates_its_runs() {
    let grid = c_prism();
    let mesh = PeelingMesh::new(&grid);
    let poly = section();
    let a = 0.35;
    let tf = TransferFunction::constant([1.0; 3], a);
    let mut three_entries = 0;
    // At 63°, 153°, 243° and 333° some rays graze the hole with the gap
    // inside one of their two pieces: three entries (found by a 3° scan).
    for az in [0.0, 37.0, 63.0, 111.0, 153.0, 200.0, 243.0, 290.0, 333.0] {
        let spec = CameraSpec {
            parallel_projection: true,
            ..CameraSpec::framing(&grid.bounds())
        }
        .azimuth(az);
        let config = FrameConfig::new(64, 48, spec);
        let render = |reentry| {
            let opts = ReferenceOptions::new(ReferenceMode::Sampled).with_reentry(reentry);
            reference::render_with(&grid, &mesh, &tf, &config, &opts).unwrap()
        };
        let (all, single, first) = (
            render(Reentry::All),
            render(Reentry::GlSingle),
            render(Reentry::FirstOnly),
        );
        let origin = all.camera.origin;
        let (mut with_reentry, mut max_entries) = (0, 0);
        for py in 0..48 {
            for px in 0..64 {
                let (o, d) = all.camera.pixel_ray(px, py);
                let (o, d) = (o + origin, d);
                assert!(d.y.abs() < 1e-12, "rays must be horizontal");
                if o.y <= 1e-9 || o.y >= HEIGHT - 1e-9 {
                    continue; // on the top or bottom face: not the 2D case
                }
                let iv = intervals(
                    DVec2::new(o.x, o.z),
                    DVec2::new(d.x, d.z) / DVec2::new(d.x, d.z).length(),
                    &poly,
                );
                let scale = 1.0 / DVec2::new(d.x, d.z).length(); // 2D t → 3D t (= 1 here)
                let len =
                    |runs: &[(f64, f64)]| runs.iter().map(|r| (r.1 - r.0) * scale).sum::<f64>();
                let alpha = |l: f64| 1.0 - (1.0 - a).powf(l);
                let i = py * 64 + px;
                let what = format!("az {az} pixel ({px},{py}) intervals {iv:?}");
                let expect_all = alpha(len(&iv));
                let expect_single = match iv.len() {
                    0 => 0.0,
                    1 => alpha(len(&iv)),
                    n => alpha(len(&[iv[0], iv[n - 1]])),
                };
                let expect_first = alpha(len(&iv[..iv.len().min(1)]));
                assert!(
                    (all.image.rgba[i][3] as f64 - expect_all).abs() < 1e-6,
                    "All {what}: {}",
                    all.image.rgba[i][3]
                );
                assert!(
                    (single.image.rgba[i][3] as f64 - expect_single).abs() < 1e-6,
                    "GlSingle {what}"
                );
                assert!(
                    (first.image.rgba[i][3] as f64 - expect_first).abs() < 1e-6,
                    "FirstOnly {what}"
                );
                let entries = all.paths[i].as_ref().map_or(0, |p| p.entries);
                assert_eq!(entries as usize, iv.len(), "{what}");
                with_reentry += usize::from(iv.len() >= 2);
                max_entries = max_entries.max(iv.len());
                three_entries += usize::from(iv.len() == 3);
            }
        }
        assert_eq!(all.summary.rays_with_reentry, with_reentry, "az {az}");
        assert_eq!(all.summary.max_entries as usize, max_entries, "az {az}");
        assert_eq!(all.summary.lost_rays, 0);
    }
    // The views must exercise the case that separates GlSingle from All.
    assert!(
        three_entries > 20,
        "only {three_entries} rays with three entries"
    );
}
