//! §4, Table 1: which views are consistent with the published counts?
//!
//! The paper publishes two numbers per view that do not depend on its 2004
//! hardware, the iterations of the peeling loop and the rendered cells (the
//! active cells summed over iterations, §3.3: "a cell might have to be
//! rendered more than once due to blocking rays"), but no camera. So a
//! reproduction can only ask which views give both. This module searches the
//! view space with the schedule oracle (`reference::oracle`: the GL loop of
//! Figure 6 rows 10–19 replayed on the exact per-ray paths, with the same
//! early ray termination), which is exact and needs no GL: a coarse grid of
//! views, then finer grids around the closest ones.
//!
//! A view is parametrised the way reference/views/README.md built the
//! reconstructed views (so those files are points of this space, tested
//! below): the focal point is the bounds centre; the eye lies at azimuth
//! about +z measured from +x toward +y and elevation toward +z; its
//! distance is the bounding sphere's radius r over sin 15° (the sphere fills
//! the 30° view angle) divided by the zoom, and `parallel_scale` is r / zoom.
//!
//! A view *meets* a published pair when its iteration count is exactly the
//! paper's and its rendered cells lie within [`CELLS_TOLERANCE`] of the
//! paper's. Where none does, the closest views are reported with their
//! distance, the larger of the two relative errors.
//!
//! Whether a view is *plausible* (looks like what the paper says of
//! Figure 10 and §4.1) is a separate [`Plausibility`] test, so the report can
//! say both "this view meets the counts" and "but it is not the figure".

use crate::error::{Error, Result};
use crate::frame::FrameConfig;
use crate::grid::{Bounds, CurvilinearGrid};
use crate::preprocess::PeelingMesh;
use crate::reference::{self, oracle, Reentry, ReferenceMode, ReferenceOptions};
use crate::scene::{CameraSpec, TransferFunction};
use glam::DVec3;
use serde::Serialize;

/// Rendered cells within 5 % of the paper's count meet it (the issue's
/// threshold: the count depends on early ray termination and so on a
/// transfer function the paper does not publish; iterations must be exact).
pub const CELLS_TOLERANCE: f64 = 0.05;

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

/// What the oracle says of one view, with the alternative ways to count
/// "rendered cells" that the paper's number might mean.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct ViewCounts {
    pub iterations: usize,
    /// Active cells summed over iterations (this project's and, by §4.1's
    /// "rendered more than once", the paper's count).
    pub rendered_cells: usize,
    /// Cells drawn at least once.
    pub distinct_cells: usize,
    /// Active cells of the first iteration (the entry cells).
    pub first_iteration_cells: usize,
    /// Integrated ray–cell crossings summed over rays.
    pub crossings: usize,
    /// Cells of the longest ray (a lower bound of the iterations).
    pub longest_ray: usize,
    /// Rays that ended by early ray termination.
    pub terminated_rays: usize,
    /// Share of the image's pixels whose ray crossed a cell.
    pub coverage: f64,
    /// Some ray on the image border crossed a cell: the grid is cut off.
    pub cropped: bool,
    pub deadlocked_rays: usize,
    /// The grid's outer cells ([`outer_cells`]), for [`CellReading`].
    pub outer_cells: usize,
}

/// Two readings of Table 1's "# Rendered cells", scored side by side.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum CellReading {
    /// Active cells summed over the loop's iterations, Figure 6 rows 12–18
    /// (what `render` and `table1` report).
    Loop,
    /// The same plus the two render lists of the entry passes, the outer
    /// cells drawn in Figure 6 row 3 and again in row 9: every render list
    /// of the frame counted once.
    WithEntryPasses,
}

impl CellReading {
    pub const ALL: [CellReading; 2] = [CellReading::Loop, CellReading::WithEntryPasses];

    pub fn cells(self, c: &ViewCounts) -> usize {
        match self {
            CellReading::Loop => c.rendered_cells,
            CellReading::WithEntryPasses => c.rendered_cells + 2 * c.outer_cells,
        }
    }

    pub fn describe(self) -> &'static str {
        match self {
            CellReading::Loop => "the loop's active cells (Figure 6 rows 12–18)",
            CellReading::WithEntryPasses => {
                "the loop's active cells + 2 × the outer cells of the entry passes (rows 3 and 9)"
            }
        }
    }
}

/// A dataset with everything a view needs besides its camera.
pub struct FitScene<'a> {
    pub grid: &'a CurvilinearGrid,
    pub mesh: &'a PeelingMesh,
    pub transfer: &'a TransferFunction,
    pub size: usize,
    pub sample_distance: f64,
}

impl FitScene<'_> {
    /// The frame of `view` exactly as `render` would draw it (closed-form
    /// integration, termination at 0.99, re-entry on).
    pub fn config(&self, view: &ViewParams) -> FrameConfig {
        let mut c = FrameConfig::new(self.size, self.size, view.camera(&self.grid.bounds()));
        c.integration.sample_distance = self.sample_distance;
        c
    }

    /// The oracle's schedule of `view`: the reference traced with the GL's
    /// one re-entry (`Reentry::GlSingle`) and the same integration, so rays
    /// terminate where the GL's do.
    pub fn evaluate(&self, view: &ViewParams) -> Result<ViewCounts> {
        let config = self.config(view);
        let options = ReferenceOptions::new(ReferenceMode::Sampled).with_reentry(Reentry::GlSingle);
        let frame = reference::render_with(self.grid, self.mesh, self.transfer, &config, &options)?;
        let s = oracle::simulate(&frame.paths, &oracle::OracleOptions::as_rendered());
        let n = self.size;
        let mut hit = 0;
        let mut cropped = false;
        let mut crossings = 0;
        let mut terminated = 0;
        for (index, path) in frame.paths.iter().enumerate() {
            let Some(p) = path else { continue };
            hit += 1;
            crossings += p.followed_cells().count();
            terminated += usize::from(p.terminated);
            let (x, y) = (index % n, index / n);
            cropped |= x == 0 || y == 0 || x + 1 == n || y + 1 == n;
        }
        Ok(ViewCounts {
            iterations: s.iterations,
            rendered_cells: s.rendered_cells,
            distinct_cells: s.distinct_cells,
            first_iteration_cells: s.active_per_iteration.first().copied().unwrap_or(0),
            crossings,
            longest_ray: s.longest_ray,
            terminated_rays: terminated,
            coverage: hit as f64 / (n * n) as f64,
            cropped,
            deadlocked_rays: s.deadlocked_rays,
            outer_cells: outer_cells(self.mesh),
        })
    }
}

/// Cells with a face on the index boundary: §3.1's *outer cells*, the
/// render list of the entry passes (Figure 6 row 2, drawn in row 3 and
/// again in row 9 for the re-entry).
pub fn outer_cells(mesh: &PeelingMesh) -> usize {
    (0..mesh.cell_count() as u32)
        .filter(|&c| mesh.lattice.is_outer_cell(c))
        .count()
}

/// The ways the paper's "# Rendered cells" could have been counted, each
/// from the same oracle run: (what it counts, the number).
pub fn count_readings(c: &ViewCounts) -> [(&'static str, usize); 5] {
    [
        (
            "active cells summed over the loop's iterations (this project's count)",
            c.rendered_cells,
        ),
        (
            "the same plus the entry passes' render lists (outer cells, Figure 6 rows 3 and 9)",
            CellReading::WithEntryPasses.cells(c),
        ),
        (
            "the loop without its first iteration (the entry cells)",
            c.rendered_cells - c.first_iteration_cells,
        ),
        ("distinct cells drawn", c.distinct_cells),
        ("ray–cell crossings integrated", c.crossings),
    ]
}

/// The published pair of one Table 1 row.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Target {
    pub iterations: usize,
    pub rendered_cells: usize,
}

impl Target {
    /// Iterations exact, rendered cells (read as `r`) within [`CELLS_TOLERANCE`].
    pub fn is_met_by(&self, c: &ViewCounts, r: CellReading) -> bool {
        c.iterations == self.iterations && self.cells_error(c, r).abs() <= CELLS_TOLERANCE
    }
    /// (measured − published) / published iterations.
    pub fn iterations_error(&self, c: &ViewCounts) -> f64 {
        (c.iterations as f64 - self.iterations as f64) / self.iterations as f64
    }
    /// (measured − published) / published rendered cells, read as `r`.
    pub fn cells_error(&self, c: &ViewCounts, r: CellReading) -> f64 {
        (r.cells(c) as f64 - self.rendered_cells as f64) / self.rendered_cells as f64
    }
    /// The larger relative error of the two counts (0 only for an exact
    /// pair): how far a view is from the published row.
    pub fn distance(&self, c: &ViewCounts, r: CellReading) -> f64 {
        self.iterations_error(c)
            .abs()
            .max(self.cells_error(c, r).abs())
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

/// A closed range of angles sampled every `step` (both ends included).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Steps {
    pub lo: f64,
    pub hi: f64,
    pub step: f64,
}

impl Steps {
    /// Parses "LO:HI:STEP" (degrees) for `flag`.
    pub fn parse(text: &str, flag: &str) -> Result<Steps> {
        let bad = || Error::argument(flag, "LO:HI:STEP with LO ≤ HI and STEP > 0", text);
        let parts: Vec<f64> = text
            .split(':')
            .map(|p| p.trim().parse::<f64>())
            .collect::<std::result::Result<_, _>>()
            .map_err(|_| bad())?;
        match parts[..] {
            [lo, hi, step] if lo <= hi && step > 0.0 && lo.is_finite() && hi.is_finite() => {
                Ok(Steps { lo, hi, step })
            }
            _ => Err(bad()),
        }
    }

    pub fn values(&self) -> Vec<f64> {
        let n = ((self.hi - self.lo) / self.step + 1e-9).floor() as usize;
        (0..=n)
            .map(|i| round6(self.lo + i as f64 * self.step))
            .collect()
    }
}

/// Angles and zooms printed and stored without float noise.
fn round6(x: f64) -> f64 {
    (x * 1e6).round() / 1e6
}

/// The coarse grid of views.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SearchSpace {
    pub azimuth: Steps,
    pub elevation: Steps,
    pub zooms: Vec<f64>,
    /// `false` perspective, `true` parallel.
    pub projections: Vec<bool>,
}

impl SearchSpace {
    pub fn views(&self) -> Vec<ViewParams> {
        let mut out = Vec::new();
        for &parallel in &self.projections {
            for &zoom in &self.zooms {
                for azimuth in self.azimuth.values() {
                    for elevation in self.elevation.values() {
                        out.push(ViewParams {
                            azimuth,
                            elevation,
                            zoom,
                            parallel,
                        });
                    }
                }
            }
        }
        out
    }
}

/// One view tried, with its counts and how far they are from the target.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Tried {
    pub view: ViewParams,
    pub counts: ViewCounts,
    /// Per [`CellReading`] (index `reading as usize`).
    pub distances: [f64; 2],
    pub meets: [bool; 2],
    pub plausible: bool,
}

impl Tried {
    pub fn distance(&self, r: CellReading) -> f64 {
        self.distances[r as usize]
    }
    pub fn meets(&self, r: CellReading) -> bool {
        self.meets[r as usize]
    }
}

/// The outcome of a fit.
#[derive(Clone, Debug, Serialize)]
pub struct FitReport {
    pub target: Target,
    pub space: SearchSpace,
    pub plausibility: Plausibility,
    /// Every view tried (coarse grid and refinements), in order.
    pub tried: Vec<Tried>,
    pub seconds: f64,
}

impl FitReport {
    /// Views that meet the pair read as `r`, closest first.
    pub fn matches(&self, r: CellReading) -> Vec<Tried> {
        sorted(
            self.tried.iter().filter(|t| t.meets(r)).copied().collect(),
            r,
        )
    }
    /// The `k` closest views under reading `r`, among the plausible ones if
    /// `plausible_only`.
    pub fn closest(&self, k: usize, plausible_only: bool, r: CellReading) -> Vec<Tried> {
        let mut v = sorted(
            self.tried
                .iter()
                .filter(|t| t.plausible || !plausible_only)
                .copied()
                .collect(),
            r,
        );
        v.truncate(k);
        v
    }
}

fn sorted(mut v: Vec<Tried>, r: CellReading) -> Vec<Tried> {
    v.sort_by(|a, b| a.distance(r).total_cmp(&b.distance(r)));
    v
}

/// How the search proceeds: `refine_rounds` rounds, each trying a 5×5
/// azimuth × elevation grid at half the previous step (±one previous
/// step) and the zooms ×0.9, ×1, ×1.1 around the `refine_best` closest
/// views so far (plausible ones, and all ones, under each [`CellReading`]).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Refinement {
    pub rounds: usize,
    pub best: usize,
}

/// Searches `space`, then refines; `progress` is called once per view tried
/// with the number of views planned so far.
pub fn fit(
    scene: &FitScene,
    space: &SearchSpace,
    target: Target,
    plausibility: Plausibility,
    refinement: Refinement,
    progress: &(dyn Fn(usize) + Sync),
) -> Result<FitReport> {
    let start = std::time::Instant::now();
    let mut report = FitReport {
        target,
        space: space.clone(),
        plausibility,
        tried: Vec::new(),
        seconds: 0.0,
    };
    let try_views = |views: Vec<ViewParams>, report: &mut FitReport| -> Result<()> {
        for view in views {
            if report.tried.iter().any(|t| t.view == view) {
                continue;
            }
            let counts = scene.evaluate(&view)?;
            report.tried.push(Tried {
                view,
                counts,
                distances: CellReading::ALL.map(|r| target.distance(&counts, r)),
                meets: CellReading::ALL.map(|r| target.is_met_by(&counts, r)),
                plausible: plausibility.accepts(&view, &counts),
            });
            progress(report.tried.len());
        }
        Ok(())
    };
    try_views(space.views(), &mut report)?;
    let (mut az_step, mut el_step) = (space.azimuth.step, space.elevation.step);
    for _ in 0..refinement.rounds {
        let mut centres: Vec<ViewParams> = Vec::new();
        for r in CellReading::ALL {
            for plausible_only in [true, false] {
                for t in report.closest(refinement.best, plausible_only, r) {
                    if !centres.contains(&t.view) {
                        centres.push(t.view);
                    }
                }
            }
        }
        let (half_az, half_el) = (az_step / 2.0, el_step / 2.0);
        let mut views = Vec::new();
        for c in centres {
            for i in -2..=2 {
                for j in -2..=2 {
                    for zoom in [c.zoom * 0.9, c.zoom, c.zoom * 1.1] {
                        let elevation = round6(c.elevation + j as f64 * half_el);
                        if !(-90.0..=90.0).contains(&elevation) {
                            continue;
                        }
                        views.push(ViewParams {
                            azimuth: round6(c.azimuth + i as f64 * half_az),
                            elevation,
                            zoom: round6(zoom),
                            parallel: c.parallel,
                        });
                    }
                }
            }
        }
        try_views(views, &mut report)?;
        az_step = half_az;
        el_step = half_el;
    }
    report.seconds = start.elapsed().as_secs_f64();
    Ok(report)
}

/// The transfer function with its opacity scaled by `factor` (extinction
/// per world length × factor, done through the unit length so that opacity
/// stays in [0, 1]); `factor` 0 gives a transparent function (geometry
/// only: no ray terminates early).
pub fn scale_opacity(tf: &TransferFunction, factor: f64) -> TransferFunction {
    if factor <= 0.0 {
        return TransferFunction {
            opacity_points: tf.opacity_points.iter().map(|&(x, _)| (x, 0.0)).collect(),
            ..tf.clone()
        };
    }
    TransferFunction {
        unit_length: tf.unit_length / factor,
        ..tf.clone()
    }
}

/// The GL loop's own counts on `views` (one renderer, the mesh built
/// with seams as `render` builds it), to set beside the oracle's.
pub fn gl_counts(scene: &FitScene, views: &[ViewParams]) -> Result<Vec<crate::frame::FrameStats>> {
    let mesh = PeelingMesh::with_seams(scene.grid);
    let mut renderer = crate::peel::PeelingRenderer::new(scene.grid, mesh)?;
    views
        .iter()
        .map(|v| Ok(renderer.render(&scene.config(v), scene.transfer)?.1))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::synthetic;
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
            // The fitted view (d) of issue 13 (reference/views/README.md).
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

    #[test]
    fn steps_parse_and_reject() {
        let s = Steps::parse("0:10:2.5", "--azimuth").unwrap();
        assert_eq!(s.values(), vec![0.0, 2.5, 5.0, 7.5, 10.0]);
        assert_eq!(Steps::parse("5:5:1", "--x").unwrap().values(), vec![5.0]);
        for bad in ["0:10", "10:0:1", "0:10:0", "a:b:c", "0:10:-1"] {
            let e = Steps::parse(bad, "--azimuth").unwrap_err().to_string();
            assert!(e.contains("--azimuth") && e.contains(bad), "{e}");
        }
    }

    /// A known answer on a small rectilinear grid: with a transparent
    /// transfer function and an orthographic view straight down +z, every
    /// ray crosses the 6 layers in lockstep, so the loop takes 6 iterations
    /// and draws each of the 4·4·6 = 96 cells once (a closed form of §4.1:
    /// iterations = the maximum Manhattan distance + 1 along one axis).
    /// The fit must find that view meeting (6, 96) and reject views whose
    /// rays cross the layers obliquely (more iterations).
    #[test]
    fn fit_finds_the_straight_view_of_a_box() {
        let grid = synthetic::rectilinear(4, 4, 6);
        let mesh = PeelingMesh::new(&grid);
        let tf = TransferFunction::constant([1.0; 3], 0.0);
        let scene = FitScene {
            grid: &grid,
            mesh: &mesh,
            transfer: &tf,
            size: 48,
            sample_distance: 0.1,
        };
        let space = SearchSpace {
            azimuth: Steps::parse("0:0:1", "--azimuth").unwrap(),
            elevation: Steps::parse("50:90:20", "--elevation").unwrap(),
            zooms: vec![1.0],
            projections: vec![true],
        };
        let target = Target {
            iterations: 6,
            rendered_cells: 96,
        };
        let report = fit(
            &scene,
            &space,
            target,
            Plausibility::WholeGrid { min_coverage: 0.1 },
            Refinement { rounds: 0, best: 1 },
            &|_| {},
        )
        .unwrap();
        assert_eq!(report.tried.len(), 3);
        let matches = report.matches(CellReading::Loop);
        assert_eq!(matches.len(), 1, "{:#?}", report.tried);
        assert_eq!(matches[0].view.elevation, 90.0);
        assert_eq!(
            (
                matches[0].counts.iterations,
                matches[0].counts.rendered_cells
            ),
            (6, 96)
        );
        assert_eq!(matches[0].counts.distinct_cells, 96);
        assert!(matches[0].plausible, "{:?}", matches[0].counts);
        // Outer cells: all but the 2·2·4 inner ones; read with the entry
        // passes the same view counts 96 + 2·80 cells and no longer meets.
        assert_eq!(matches[0].counts.outer_cells, 96 - 16);
        assert_eq!(CellReading::WithEntryPasses.cells(&matches[0].counts), 256);
        assert!(report.matches(CellReading::WithEntryPasses).is_empty());
        // The oblique views cross more layers per ray column: more
        // iterations, and a distance of at least one iteration in six.
        for t in report.tried.iter().filter(|t| t.view.elevation < 90.0) {
            assert!(
                t.counts.iterations > 6 && t.distance(CellReading::Loop) >= 1.0 / 6.0,
                "{t:?}"
            );
        }
    }

    /// Scaling opacity: 0 is transparent; a factor κ multiplies the
    /// extinction (the unit length is divided by it).
    #[test]
    fn opacity_scaling() {
        let tf = TransferFunction::default_for_range(0.0, 1.0, 2.0, 0.5);
        assert!(scale_opacity(&tf, 0.0).is_transparent());
        assert_eq!(scale_opacity(&tf, 4.0).unit_length, 0.5);
        assert_eq!(scale_opacity(&tf, 4.0).opacity_points, tf.opacity_points);
    }
}
