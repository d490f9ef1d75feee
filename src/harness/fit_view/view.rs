//! A view of the fit's search space ([`ViewParams`]: azimuth, elevation,
//! zoom, projection; its camera and its angles to the axes and the body
//! diagonals) and what the paper says a view of Figure 10 looks like
//! ([`Plausibility`]).

use super::ViewCounts;
use crate::grid::Bounds;
use crate::scene::CameraSpec;
use glam::DVec3;
use serde::Serialize;

/// One view of the search space (see the module comment).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ViewParams {
    /// Degrees about +z, from +x toward +y.
    pub azimuth: f64,
    /// Degrees toward +z.
    pub elevation: f64,
    /// Divides the distance (perspective) or the parallel scale.
    pub zoom: f64,
    pub parallel: bool,
}

impl ViewParams {
    /// Unit vector from the focal point to the eye.
    pub fn eye_direction(&self) -> DVec3 {
        let (az, el) = (self.azimuth.to_radians(), self.elevation.to_radians());
        DVec3::new(az.cos() * el.cos(), az.sin() * el.cos(), el.sin())
    }

    /// The camera of this view for a grid with `bounds`, built as
    /// reference/views/README.md says: view up +z orthogonalised against the
    /// view direction, +y when looking straight down or up.
    pub fn camera(&self, bounds: &Bounds) -> CameraSpec {
        let centre = bounds.center();
        let radius = 0.5 * bounds.diagonal().max(f64::MIN_POSITIVE);
        let view_angle: f64 = 30.0;
        let distance = radius / (0.5 * view_angle.to_radians()).sin() / self.zoom;
        let eye = self.eye_direction();
        let z = DVec3::Z;
        let up = if eye.cross(z).length() < 1e-9 {
            DVec3::Y
        } else {
            (z - z.dot(eye) * eye).normalize()
        };
        CameraSpec {
            position: (centre + distance * eye).to_array(),
            focal_point: centre.to_array(),
            view_up: up.to_array(),
            view_angle,
            parallel_projection: self.parallel,
            parallel_scale: radius / self.zoom,
        }
    }

    /// Angle in degrees between the view direction and the nearest
    /// coordinate axis (0: a straight view, §4.1's fastest).
    pub fn axis_angle(&self) -> f64 {
        let d = self.eye_direction().abs();
        d.max_element().clamp(-1.0, 1.0).acos().to_degrees()
    }

    /// Angle in degrees between the view direction and the nearest body
    /// diagonal (±1, ±1, ±1) (0: Figure 10(d)'s "diagonal view").
    pub fn diagonal_angle(&self) -> f64 {
        let d = self.eye_direction().abs();
        ((d.x + d.y + d.z) / 3f64.sqrt())
            .clamp(-1.0, 1.0)
            .acos()
            .to_degrees()
    }

    /// "az 41°, el 33°, zoom 1.1, persp".
    pub fn label(&self) -> String {
        format!(
            "az {}°, el {}°, zoom {}, {}",
            self.azimuth,
            self.elevation,
            self.zoom,
            if self.parallel { "ortho" } else { "persp" }
        )
    }
}

/// What the paper says a view of Figure 10 looks like.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub enum Plausibility {
    /// Figure 10 shows each dataset whole and filling much of the image: no
    /// ray on the image border crosses the grid, and at least `min_coverage`
    /// of the pixels see it.
    WholeGrid { min_coverage: f64 },
    /// As `WholeGrid`, and §4.1's "almost diagonal view": the view direction
    /// within `max_degrees` of a body diagonal (Neghip, Figure 10(d)).
    AlmostDiagonal { min_coverage: f64, max_degrees: f64 },
}

impl Plausibility {
    /// The constraint of a Table 1 row: (a), (b) the whole grid; (d) also
    /// almost diagonal. 10 % coverage: a grid smaller than about 80 px
    /// across a 256² image is not how any panel of Figure 10 looks (the
    /// zoomed-out Neghip view of reference/neghip_184.md covers 7 %). 15°:
    /// "almost" diagonal, about a quarter of the 54.7° between a body
    /// diagonal and an axis; the old view (d) was 3.9° off, the fitted one is 2.2°.
    pub fn of_view(letter: &str) -> Plausibility {
        match letter {
            "d" => Plausibility::AlmostDiagonal {
                min_coverage: 0.10,
                max_degrees: 15.0,
            },
            _ => Plausibility::WholeGrid { min_coverage: 0.10 },
        }
    }

    pub fn accepts(&self, view: &ViewParams, c: &ViewCounts) -> bool {
        match *self {
            Plausibility::WholeGrid { min_coverage } => !c.cropped && c.coverage >= min_coverage,
            Plausibility::AlmostDiagonal {
                min_coverage,
                max_degrees,
            } => !c.cropped && c.coverage >= min_coverage && view.diagonal_angle() <= max_degrees,
        }
    }

    pub fn describe(&self) -> String {
        match *self {
            Plausibility::WholeGrid { min_coverage } => format!(
                "the whole grid in the image (no border ray hits it), covering ≥ {:.0} % of it",
                100.0 * min_coverage
            ),
            Plausibility::AlmostDiagonal {
                min_coverage,
                max_degrees,
            } => format!(
                "the whole grid in the image, covering ≥ {:.0} %, and the view within {max_degrees}° \
                 of a body diagonal",
                100.0 * min_coverage
            ),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use std::path::Path;

    /// The reconstructed views are points of this space: the parameters
    /// that reference/views/README.md lists rebuild the committed cameras
    /// (within 1e-3: the files hold 4 decimals). A camera depends on the
    /// bounds only through their centre and radius, so each file is checked
    /// on a cube with the file's focal point as centre and its radius
    /// (parallel_scale × zoom).
    #[test]
    fn the_reconstructed_views_are_points_of_the_space() {
        for (file, azimuth, elevation, zoom, parallel) in [
            ("a_bluntfin.json", 0.0, 90.0, 1.0, false),
            ("b_post.json", -90.0, 55.0, 2.0, false),
            // The fitted view (d) (reference/views/README.md).
            ("d_neghip.json", 45.0, 37.5, 0.99, true),
        ] {
            let path = Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("reference/views")
                .join(file);
            let spec = CameraSpec::load(&path).unwrap();
            let centre = DVec3::from(spec.focal_point);
            let half = DVec3::splat(spec.parallel_scale * zoom / 3f64.sqrt());
            let bounds = Bounds {
                min: centre - half,
                max: centre + half,
            };
            let c = ViewParams {
                azimuth,
                elevation,
                zoom,
                parallel,
            }
            .camera(&bounds);
            for k in 0..3 {
                assert_relative_eq!(c.position[k], spec.position[k], epsilon = 1e-3);
                assert_relative_eq!(c.focal_point[k], spec.focal_point[k], epsilon = 1e-3);
                assert_relative_eq!(c.view_up[k], spec.view_up[k], epsilon = 1e-3);
            }
            assert_relative_eq!(c.parallel_scale, spec.parallel_scale, epsilon = 1e-3);
            assert_eq!(c.view_angle, spec.view_angle, "{file}");
            assert_eq!(c.parallel_projection, spec.parallel_projection, "{file}");
        }
        let cube = |lo: [f64; 3], hi: [f64; 3]| Bounds {
            min: DVec3::from(lo),
            max: DVec3::from(hi),
        };
        // Straight from above: view up is +y.
        let top = ViewParams {
            azimuth: 0.0,
            elevation: 90.0,
            zoom: 1.0,
            parallel: false,
        };
        let c = top.camera(&cube([0.0; 3], [2.0; 3]));
        assert_eq!(c.view_up, [0.0, 1.0, 0.0]);
        assert_relative_eq!(top.axis_angle(), 0.0, epsilon = 1e-9);
    }

    /// Closed forms of the two angles: the body diagonal is 0° from itself
    /// and 54.7356° (acos 1/√3) from an axis.
    #[test]
    fn axis_and_diagonal_angles() {
        let diagonal = ViewParams {
            azimuth: 45.0,
            elevation: 35.26438968,
            zoom: 1.0,
            parallel: true,
        };
        assert_relative_eq!(diagonal.diagonal_angle(), 0.0, epsilon = 1e-6);
        assert_relative_eq!(diagonal.axis_angle(), 54.735610317, epsilon = 1e-6);
        let side = ViewParams {
            elevation: 0.0,
            azimuth: 0.0,
            ..diagonal
        };
        assert_relative_eq!(side.axis_angle(), 0.0, epsilon = 1e-12);
        assert_relative_eq!(side.diagonal_angle(), 54.735610317, epsilon = 1e-6);
    }
}
