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

pub mod parse;
pub mod report;
pub mod scene;
pub mod view;

pub use parse::{csv_path, parse_list};
pub use report::count_readings;
pub use scene::{gl_counts, scale_opacity, CellReading, FitScene, ViewCounts};
pub use view::{Plausibility, ViewParams};

use crate::error::{Error, Result};
use serde::Serialize;

/// Rendered cells within 5 % of the paper's count meet it (the
/// threshold: the count depends on early ray termination and so on a
/// transfer function the paper does not publish; iterations must be exact).
pub const CELLS_TOLERANCE: f64 = 0.05;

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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::synthetic;
    use crate::grid::CurvilinearGrid;
    use crate::preprocess::PeelingMesh;
    use crate::scene::TransferFunction;

    /// The box of [`fit_finds_the_straight_view_of_a_box`]: 4×4×6 cells,
    /// a transparent transfer function.
    pub(super) fn transparent_box() -> (CurvilinearGrid, PeelingMesh, TransferFunction) {
        let grid = synthetic::rectilinear(4, 4, 6);
        let mesh = PeelingMesh::new(&grid);
        let tf = TransferFunction::constant([1.0; 3], 0.0);
        (grid, mesh, tf)
    }

    pub(super) fn box_scene<'a>(
        grid: &'a CurvilinearGrid,
        mesh: &'a PeelingMesh,
        tf: &'a TransferFunction,
    ) -> FitScene<'a> {
        FitScene {
            grid,
            mesh,
            transfer: tf,
            size: 48,
            sample_distance: 0.1,
        }
    }

    /// The box's fit: parallel views from azimuth 0° at elevations 50°, 70°
    /// and 90° (straight down +z), against the straight view's (6, 96).
    pub(super) fn fit_box(scene: &FitScene) -> FitReport {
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
        fit(
            scene,
            &space,
            target,
            Plausibility::WholeGrid { min_coverage: 0.1 },
            Refinement { rounds: 0, best: 1 },
            &|_| {},
        )
        .unwrap()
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
        let (grid, mesh, tf) = transparent_box();
        let report = fit_box(&box_scene(&grid, &mesh, &tf));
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
}
