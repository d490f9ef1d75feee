//! The camera, in VTK's terms (position, focal point, view up, view angle,
//! parallel projection and scale), and the exact map from a pixel's window
//! depth back to a distance along its ray.
//!
//! All matrices are built in f64 *relative to the grid's re-centring origin*
//! (see `CurvilinearGrid::gl_positions`) and only then rounded to f32 for the
//! GL, so that a grid far from the origin loses no precision.

use crate::error::{Error, Result};
use crate::grid::Bounds;
use glam::{DMat4, DVec3, DVec4, Mat4};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// A camera as vtkCamera describes it; this is the JSON format of `--camera`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraSpec {
    pub position: [f64; 3],
    pub focal_point: [f64; 3],
    pub view_up: [f64; 3],
    /// Vertical field of view in degrees (vtkCamera::ViewAngle, default 30).
    #[serde(default = "default_view_angle")]
    pub view_angle: f64,
    #[serde(default)]
    pub parallel_projection: bool,
    /// Half the viewport height in world units (vtkCamera::ParallelScale).
    #[serde(default = "default_parallel_scale")]
    pub parallel_scale: f64,
}

fn default_view_angle() -> f64 {
    30.0
}
fn default_parallel_scale() -> f64 {
    1.0
}

impl CameraSpec {
    /// A view that frames `bounds` the way vtkRenderer::ResetCamera does:
    /// looking down −Z' from a direction given by azimuth/elevation 0 (here a
    /// three-quarter view, the paper's Figure 10 style), at a distance where
    /// the bounding sphere fills the view angle.
    pub fn framing(bounds: &Bounds) -> CameraSpec {
        let centre = bounds.center();
        let radius = 0.5 * bounds.diagonal().max(f64::MIN_POSITIVE);
        let view_angle = default_view_angle();
        let distance = radius / (0.5 * view_angle.to_radians()).sin();
        let direction = DVec3::new(0.0, 0.0, 1.0);
        let position = centre + distance * direction;
        CameraSpec {
            position: position.to_array(),
            focal_point: centre.to_array(),
            view_up: [0.0, 1.0, 0.0],
            view_angle,
            parallel_projection: false,
            parallel_scale: radius,
        }
    }

    pub fn load(path: &Path) -> Result<CameraSpec> {
        let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
        CameraSpec::from_bytes(&bytes, path)
    }

    /// The bytes of a file already in memory (`source` names it in
    /// errors): what [`CameraSpec::load`] does after reading, and what
    /// `harness::fuzz` mutates. Text that is not UTF-8 is refused.
    pub fn from_bytes(bytes: &[u8], source: &Path) -> Result<CameraSpec> {
        let text = std::str::from_utf8(bytes).map_err(|e| {
            Error::format(source, "a UTF-8 JSON text", format!("invalid UTF-8: {e}"))
        })?;
        CameraSpec::parse(text, source)
    }

    /// Parses the text of a camera file (`source` names it in errors): what
    /// [`CameraSpec::load`] does after reading, for files embedded with
    /// `include_str!` (scene::presets).
    pub fn parse(text: &str, source: &Path) -> Result<CameraSpec> {
        let path = source;
        let spec: CameraSpec = serde_json::from_str(text).map_err(|e| {
            Error::format(
                path,
                "a camera JSON object with position, focal_point, view_up \
                 [, view_angle, parallel_projection, parallel_scale]",
                e.to_string(),
            )
        })?;
        spec.validate(&path.display().to_string())?;
        Ok(spec)
    }

    /// Checks the camera is usable: finite, position ≠ focal point, view up
    /// not parallel to the view direction, angle in (0, 180), scale > 0.
    pub fn validate(&self, source: &str) -> Result<()> {
        let bad = |what: &str, found: String| Err(Error::setting(source, what, found));
        let all = [self.position, self.focal_point, self.view_up].concat();
        if all.iter().any(|v| !v.is_finite()) {
            return bad("finite camera vectors", format!("{all:?}"));
        }
        let dir = DVec3::from(self.focal_point) - DVec3::from(self.position);
        if dir.length() == 0.0 {
            return bad(
                "position different from focal_point",
                format!("{:?}", self.position),
            );
        }
        let up = DVec3::from(self.view_up);
        if up.length() == 0.0 || dir.normalize().cross(up.normalize()).length() < 1e-9 {
            return bad(
                "view_up not parallel to the view direction",
                format!("{:?}", self.view_up),
            );
        }
        if !(self.view_angle > 0.0 && self.view_angle < 180.0) {
            return bad(
                "view_angle in (0, 180) degrees",
                format!("{}", self.view_angle),
            );
        }
        if !(self.parallel_scale > 0.0 && self.parallel_scale.is_finite()) {
            return bad("parallel_scale > 0", format!("{}", self.parallel_scale));
        }
        Ok(())
    }

    fn direction(&self) -> DVec3 {
        (DVec3::from(self.focal_point) - DVec3::from(self.position)).normalize()
    }

    /// vtkCamera::Azimuth: rotate the position about the view-up vector
    /// centred at the focal point.
    pub fn azimuth(mut self, degrees: f64) -> CameraSpec {
        let f = DVec3::from(self.focal_point);
        let axis = DVec3::from(self.view_up).normalize();
        let rot = glam::DQuat::from_axis_angle(axis, degrees.to_radians());
        self.position = (f + rot * (DVec3::from(self.position) - f)).to_array();
        self
    }

    /// vtkCamera::Elevation: rotate the position about the cross product of
    /// the view direction and view up, centred at the focal point (view up
    /// is re-orthogonalised afterwards, like OrthogonalizeViewUp).
    pub fn elevation(mut self, degrees: f64) -> CameraSpec {
        let f = DVec3::from(self.focal_point);
        let up = DVec3::from(self.view_up);
        let axis = self.direction().cross(up).normalize();
        let rot = glam::DQuat::from_axis_angle(axis, -degrees.to_radians());
        self.position = (f + rot * (DVec3::from(self.position) - f)).to_array();
        let dir = self.direction();
        let right = dir.cross(up).normalize();
        self.view_up = right.cross(dir).normalize().to_array();
        self
    }

    /// The camera moved across its view, position and focal point alike, by
    /// (`dx`, `dy`) pixels of an image `height` pixels tall, measured at the
    /// focal distance (vtkCamera's pan): for a fraction of a pixel, every
    /// ray shifted by about that much, the view otherwise the same.
    pub fn pan_pixels(mut self, dx: f64, dy: f64, height: usize) -> CameraSpec {
        let (position, focal) = (DVec3::from(self.position), DVec3::from(self.focal_point));
        let dir = self.direction();
        let right = dir.cross(DVec3::from(self.view_up)).normalize();
        let up = right.cross(dir);
        let view_height = if self.parallel_projection {
            2.0 * self.parallel_scale
        } else {
            2.0 * (focal - position).length() * (self.view_angle.to_radians() / 2.0).tan()
        };
        let shift = (right * dx + up * dy) * (view_height / height as f64);
        self.position = (position + shift).to_array();
        self.focal_point = (focal + shift).to_array();
        self
    }

    /// vtkCamera::Zoom: divide the view angle (or parallel scale) by `factor`.
    pub fn zoom(mut self, factor: f64) -> CameraSpec {
        if self.parallel_projection {
            self.parallel_scale /= factor;
        } else {
            self.view_angle /= factor;
        }
        self
    }
}

/// A camera fixed for one frame: image size, clipping range and matrices.
#[derive(Clone, Debug)]
pub struct Camera {
    pub spec: CameraSpec,
    pub width: usize,
    pub height: usize,
    /// World-space point that the GL vertex positions are relative to.
    pub origin: DVec3,
    pub near: f64,
    pub far: f64,
    view: DMat4,
    projection: DMat4,
    inverse_view_projection: DMat4,
}

/// far / near for a perspective viewpoint inside the grid's bounds.
pub const INSIDE_NEAR_FRACTION: f64 = 1024.0;

impl Camera {
    /// Fixes the camera for a frame. The clipping range brackets `bounds`
    /// tightly (vtkRenderer::ResetCameraClippingRange), since depth-buffer
    /// resolution is spread over [near, far]; a viewpoint inside the bounds
    /// gets near = far/2¹⁰ (footnote 2's inside case; see below).
    pub fn new(
        spec: CameraSpec,
        width: usize,
        height: usize,
        bounds: &Bounds,
        origin: DVec3,
    ) -> Camera {
        let eye = DVec3::from(spec.position);
        let dir = spec.direction();
        let (mut near, mut far) = (f64::INFINITY, f64::NEG_INFINITY);
        for c in bounds.corners() {
            let d = (c - eye).dot(dir);
            near = near.min(d);
            far = far.max(d);
        }
        // A 1% margin (of the depth span) on both sides keeps hull faces that
        // touch the bounding box off the clipping planes.
        let margin = 0.01 * (far - near).max(1e-12 * bounds.diagonal().max(1.0));
        far += margin;
        near -= margin;
        // A viewpoint inside the bounds (near ≤ 0 here) needs a near plane in
        // front of the eye. A 24-bit depth step at distance d is about
        // d² / (near · 2²⁴): near = far/10⁴ made it 6e-4·far at the far
        // plane, coarser than the cells of any grid with more than ~40
        // cells across (reference/stability.md §7). near = far/2¹⁰ gives 6e-5·far there
        // (≈ 1 step per 1.6e-5 of far at mid-depth) and clips only the
        // first 0.1 % of the depth range, where both renderers start their
        // rays (the GL and the reference share this camera).
        if !spec.parallel_projection {
            near = near.max(far / INSIDE_NEAR_FRACTION);
        }
        let local_eye = eye - origin;
        let view = DMat4::look_at_rh(
            local_eye,
            DVec3::from(spec.focal_point) - origin,
            DVec3::from(spec.view_up),
        );
        let aspect = width as f64 / height as f64;
        let projection = if spec.parallel_projection {
            let h = spec.parallel_scale;
            DMat4::orthographic_rh_gl(-h * aspect, h * aspect, -h, h, near, far)
        } else {
            DMat4::perspective_rh_gl(spec.view_angle.to_radians(), aspect, near, far)
        };
        let inverse_view_projection = (projection * view).inverse();
        Camera {
            spec,
            width,
            height,
            origin,
            near,
            far,
            view,
            projection,
            inverse_view_projection,
        }
    }

    /// Checks that the clipping range and matrices are usable: finite, and
    /// far beyond near by more than f64 can lose. A camera so far from the
    /// bounds that every corner lies at the same depth (e.g. 10¹⁹ away from a
    /// grid of size 1) has no depth resolution left; `source` names the
    /// camera (a file or flag) in the error.
    pub fn check(&self, source: &str) -> Result<()> {
        let matrices = [self.view, self.projection, self.inverse_view_projection];
        let finite = matrices
            .iter()
            .all(|m| m.to_cols_array().iter().all(|v| v.is_finite()));
        // 1e-9 of the depths: a 24-bit depth buffer resolves 6e-8 of the
        // range, so a range below 1e-9·|far| is unusable long before f64
        // fails. A grid behind the eye (both depths negative) passes here:
        // the renderer then reports that no ray enters it.
        let span = (self.far - self.near).abs();
        let scale = self.far.abs().max(self.near.abs());
        if !(finite && self.near.is_finite() && self.far.is_finite() && span > 1e-9 * scale) {
            return Err(Error::setting(
                source,
                "a camera whose clipping range around the grid has depth resolution \
                 (far and near apart, finite matrices)",
                format!(
                    "near {} far {} for the eye at {:?}",
                    self.near, self.far, self.spec.position
                ),
            ));
        }
        Ok(())
    }

    /// View-projection matrix for the GL (positions relative to `origin`).
    pub fn gl_view_projection(&self) -> Mat4 {
        (self.projection * self.view).as_mat4()
    }

    pub fn view_projection(&self) -> DMat4 {
        self.projection * self.view
    }

    /// Unprojects window coordinates (x, y in pixels, depth in `[0, 1]`) to a
    /// point relative to `origin`.
    pub fn unproject(&self, x: f64, y: f64, depth: f64) -> DVec3 {
        let ndc = DVec4::new(
            2.0 * x / self.width as f64 - 1.0,
            2.0 * y / self.height as f64 - 1.0,
            2.0 * depth - 1.0,
            1.0,
        );
        let p = self.inverse_view_projection * ndc;
        p.truncate() / p.w
    }

    /// The ray through the centre of pixel (px, py) (row 0 at the bottom, as
    /// glReadPixels returns it): origin on the near plane and unit direction,
    /// both relative to `origin`. Distances along the ray are measured from
    /// this ray origin for both projections.
    pub fn pixel_ray(&self, px: usize, py: usize) -> (DVec3, DVec3) {
        let (x, y) = (px as f64 + 0.5, py as f64 + 0.5);
        let a = self.unproject(x, y, 0.0);
        let b = self.unproject(x, y, 1.0);
        (a, (b - a).normalize())
    }

    /// Distance along pixel (px, py)'s ray of the point at window depth
    /// `depth`: exact inversion of the GL's depth mapping in f64, for
    /// perspective and orthographic cameras alike.
    pub fn depth_to_distance(&self, px: usize, py: usize, depth: f64) -> f64 {
        let (x, y) = (px as f64 + 0.5, py as f64 + 0.5);
        let a = self.unproject(x, y, 0.0);
        let p = self.unproject(x, y, depth);
        (p - a).length()
    }

    /// Window depth of a point (relative to `origin`), the inverse of
    /// `unproject`'s depth; used by the CPU reference to place depths.
    pub fn window_depth(&self, p: DVec3) -> f64 {
        let clip = self.view_projection() * p.extend(1.0);
        0.5 * (clip.z / clip.w) + 0.5
    }

    /// Whether the eye lies inside `bounds`: then the entry pass must render
    /// every cell, not only the hull (footnote 2).
    pub fn eye_inside(&self, bounds: &Bounds) -> bool {
        !self.spec.parallel_projection && bounds.contains(DVec3::from(self.spec.position))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn bounds() -> Bounds {
        Bounds {
            min: DVec3::ZERO,
            max: DVec3::ONE,
        }
    }

    /// Panning by (dx, dy) pixels puts the new focal point where the old
    /// camera sees the pixel (dx, dy) from the image centre, at the focal
    /// depth, perspective and parallel alike.
    #[test]
    fn panning_moves_the_view_by_pixels() {
        for parallel in [false, true] {
            let mut spec = CameraSpec::framing(&bounds()).azimuth(20.0);
            spec.parallel_projection = parallel;
            let (w, h) = (64, 48);
            let cam = Camera::new(spec, w, h, &bounds(), DVec3::ZERO);
            let (dx, dy) = (0.75, -0.5);
            let moved = spec.pan_pixels(dx, dy, h);
            let focal = DVec3::from(spec.focal_point);
            let depth = cam.window_depth(focal);
            let seen = cam.unproject(w as f64 / 2.0 + dx, h as f64 / 2.0 + dy, depth);
            let target = DVec3::from(moved.focal_point);
            assert!(
                (seen - target).length() < 1e-9 * (1.0 + focal.length()),
                "parallel={parallel}: {seen} vs {target}"
            );
            let shift = DVec3::from(moved.position) - DVec3::from(spec.position);
            assert_relative_eq!((target - focal - shift).length(), 0.0, epsilon = 1e-12);
        }
    }

    #[test]
    fn depth_round_trips_to_distance() {
        for parallel in [false, true] {
            let mut spec = CameraSpec::framing(&bounds());
            spec.parallel_projection = parallel;
            let cam = Camera::new(spec, 64, 48, &bounds(), DVec3::ZERO);
            let (o, d) = cam.pixel_ray(10, 30);
            for t in [0.05, 0.5, 0.95] {
                let p = o + t * d;
                let depth = cam.window_depth(p);
                assert!(
                    (0.0..=1.0).contains(&depth),
                    "parallel={parallel} t={t} depth={depth} near={} far={}",
                    cam.near,
                    cam.far
                );
                assert_relative_eq!(cam.depth_to_distance(10, 30, depth), t, max_relative = 1e-9);
            }
        }
    }

    #[test]
    fn azimuth_keeps_distance_and_elevation_keeps_up_orthogonal() {
        let s = CameraSpec::framing(&bounds()).azimuth(37.0).elevation(20.0);
        let d = DVec3::from(s.position) - DVec3::from(s.focal_point);
        let d0 = CameraSpec::framing(&bounds());
        let l0 = (DVec3::from(d0.position) - DVec3::from(d0.focal_point)).length();
        assert_relative_eq!(d.length(), l0, max_relative = 1e-12);
        assert!(d.normalize().dot(DVec3::from(s.view_up)).abs() < 1e-12);
    }

    #[test]
    fn rejects_degenerate_camera() {
        let mut s = CameraSpec::framing(&bounds());
        s.view_up = [0.0, 0.0, 1.0];
        assert!(s.validate("camera").is_err());
        s = CameraSpec::framing(&bounds());
        s.view_angle = 0.0;
        assert!(s.validate("camera").is_err());
    }
}
