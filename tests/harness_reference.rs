//! The per-view files of reference/: every camera and transfer function
//! loads with the same loaders `render --camera/--tf` uses, every camera
//! looks at its dataset from outside, every transfer function shows some
//! of its dataset's values. Dataset bounds and scalar ranges are those
//! reference/data/PROVENANCE.md records for the committed files (Delta Wing: the
//! stand-in built in code), so this test needs no data file.

use curvipeel::grid::{deltawing, Bounds};
use curvipeel::published::{reference_dir, View};
use curvipeel::scene::{Camera, CameraSpec, TransferFunction};
use glam::DVec3;

/// (bounds, scalar range) of each view's dataset.
fn dataset(view: View) -> (Bounds, (f64, f64)) {
    let b = |min: [f64; 3], max: [f64; 3]| Bounds {
        min: DVec3::from(min),
        max: DVec3::from(max),
    };
    match view {
        // PROVENANCE.md: x −7.8157…14.362, y 0…8.3276, z 0…5.7243; ρ 0.1926…4.9775.
        View::A => (
            b([-7.8157, 0.0, 0.0], [14.362, 8.3276, 5.7243]),
            (0.1926, 4.9775),
        ),
        // x, y −15…15, z 0…4.82; velocity magnitude 0…1.39.
        View::B => (b([-15.0, -15.0, 0.0], [15.0, 15.0, 4.8205]), (0.0, 1.3914)),
        View::C => {
            let g = deltawing::stand_in();
            let (lo, hi) = g.scalar_range();
            (g.bounds(), (lo as f64, hi as f64))
        }
        // 64³ nodes with unit spacing, u8 values 0…255.
        View::D => (b([0.0; 3], [63.0; 3]), (0.0, 255.0)),
    }
}

#[test]
fn every_view_has_a_camera_that_sees_its_dataset_from_outside() {
    let dir = reference_dir();
    for view in View::ALL {
        let path = dir.join(view.camera_file());
        let spec = CameraSpec::load(&path).unwrap_or_else(|e| panic!("{e}"));
        let (bounds, _) = dataset(view);
        let eye = DVec3::from(spec.position);
        let focal = DVec3::from(spec.focal_point);
        assert!(
            !bounds.contains(eye),
            "{}: the eye is inside the grid",
            path.display()
        );
        assert!(
            bounds.contains(focal),
            "{}: the focal point is outside the grid",
            path.display()
        );
        // The grid's bounding box covers a good part of a 256² image: its
        // projected extent is at least 40% of the width or height (Figure
        // 10's datasets fill their frames) and its centre is in view.
        let cam = Camera::new(spec, 256, 256, &bounds, DVec3::ZERO);
        let ndc = |p: DVec3| {
            let c = cam.view_projection() * p.extend(1.0);
            (c.x / c.w, c.y / c.w)
        };
        let (cx, cy) = ndc(bounds.center());
        assert!(
            cx.abs() < 1.0 && cy.abs() < 1.0,
            "{}: centre off screen",
            path.display()
        );
        let corners = bounds.corners().map(ndc);
        let span = |f: fn(&(f64, f64)) -> f64| {
            let v: Vec<f64> = corners.iter().map(f).collect();
            v.iter().cloned().fold(f64::MIN, f64::max) - v.iter().cloned().fold(f64::MAX, f64::min)
        };
        let (sx, sy) = (span(|c| c.0), span(|c| c.1));
        assert!(
            sx.max(sy) > 0.8,
            "{}: grid covers only {sx:.2}×{sy:.2} of NDC [−1,1]²",
            path.display()
        );
    }
}

#[test]
fn every_view_has_a_transfer_function_that_shows_part_of_its_range() {
    let dir = reference_dir();
    for view in View::ALL {
        let path = dir.join(view.transfer_function_file());
        let tf = TransferFunction::load(&path).unwrap_or_else(|e| panic!("{e}"));
        let (_, (lo, hi)) = dataset(view);
        // Opacity somewhere inside the data range, and not everywhere: a
        // transfer function opaque for every value would hide all features.
        let samples: Vec<f64> = (0..=100)
            .map(|k| tf.opacity(lo + (hi - lo) * k as f64 / 100.0))
            .collect();
        assert!(
            samples.iter().any(|&a| a > 0.0),
            "{}: transparent over the data",
            path.display()
        );
        assert!(
            samples.contains(&0.0),
            "{}: opaque everywhere",
            path.display()
        );
        // Its table spans the data's range to within 5% (no colours wasted
        // on values the data never takes, none clamped away).
        let (t0, t1) = (tf.rgb_points[0].0, tf.rgb_points[tf.rgb_points.len() - 1].0);
        let tol = 0.05 * (hi - lo);
        assert!(
            (t0 - lo).abs() <= tol && (t1 - hi).abs() <= tol,
            "{}: table {t0}…{t1}, data {lo}…{hi}",
            path.display()
        );
    }
}
