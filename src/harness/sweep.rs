//! Figure 12: a full rotation around a dataset, frame by frame: time per
//! frame and rendered cells per frame (and iterations), at several image
//! sizes. "In each case we performed a full 360 degree rotation in
//! increments of 2 degrees and measured the time of each frame and the
//! number of cells rendered. [...] Early Ray termination is enabled." (§4)
//!
//! The rotation is `CameraSpec::azimuth` (about the view's up vector,
//! through the focal point) applied to the Table 1 view of the dataset.
//! One `PeelingRenderer` serves every frame of a dataset, as an interactive
//! viewer would keep its uploaded grid.
//!
//! Beside each frame's iterations the schedule oracle's count of the same
//! view (`reference::oracle::predict`, what `render --reference` reports):
//! the paper's loop on the exact paths, so that a spike of the GL's curve
//! that the method does not have shows as a gap between the two curves.

use super::plot::{Mark, Plot, Series};
use super::report::Table;
use super::views::ViewSetup;
use crate::error::{Error, Result};
use crate::frame::PeelSummary;
use crate::peel::PeelingRenderer;
use crate::reference::oracle;
use crate::render::reentry_rule;
use std::path::Path;

/// One frame of a sweep.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepFrame {
    pub size: usize,
    pub angle_deg: f64,
    pub time_s: f64,
    pub gl_s: f64,
    pub cpu_s: f64,
    pub rendered_cells: usize,
    pub iterations: usize,
    /// The schedule oracle's iterations for the same view.
    pub oracle_iterations: usize,
    /// Where the GL's count is more than `ORACLE_TOLERANCE` from the
    /// oracle's: the oracle's least and greatest count with the rays moved
    /// by the rasteriser's snapping (`oracle::snapping_spread`).
    pub oracle_snapped: Option<(usize, usize)>,
    pub rays: usize,
    /// The loop's counts, the repairs' among them (what to look at when
    /// the GL and the oracle part).
    pub peel: PeelSummary,
}

/// The angles of a rotation in `step` degree increments: 0, step, … < 360.
pub fn angles(step: f64) -> Result<Vec<f64>> {
    if !(step > 0.0 && step <= 360.0 && step.is_finite()) {
        return Err(Error::argument(
            "--step",
            "a rotation step in degrees in (0, 360]",
            format!("{step}"),
        ));
    }
    let n = (360.0 / step - 1e-9).ceil() as usize;
    Ok((0..n).map(|i| i as f64 * step).collect())
}

/// Renders the rotation of `setup` at every size; `progress` is called
/// after each frame (for a progress bar).
pub fn sweep(
    setup: &ViewSetup,
    sizes: &[usize],
    step: f64,
    progress: &mut dyn FnMut(&SweepFrame),
) -> Result<Vec<SweepFrame>> {
    frames_at(setup, sizes, &angles(step)?, progress)
}

/// Renders `setup` turned by each of `angles` (degrees of azimuth) at every
/// size, each frame beside the oracle's count of the same view.
pub fn frames_at(
    setup: &ViewSetup,
    sizes: &[usize],
    angles: &[f64],
    progress: &mut dyn FnMut(&SweepFrame),
) -> Result<Vec<SweepFrame>> {
    let mut renderer = PeelingRenderer::new(&setup.grid, setup.mesh())?;
    let mut frames = Vec::with_capacity(sizes.len() * angles.len());
    for &size in sizes {
        for &angle in angles {
            let mut config = setup.config(size, size);
            config.camera = setup.camera.azimuth(angle);
            let (_, s) = renderer.render(&config, &setup.transfer)?;
            // The oracle on the reference's paths with the GL run's re-entry
            // rule; its spread under snapping only where the two part.
            let reentry = reentry_rule(&config, renderer.repairs());
            let (grid, mesh, tf) = (&setup.grid, renderer.mesh(), &setup.transfer);
            let predicted = oracle::predict(grid, mesh, tf, &config, reentry)?;
            let far = s.peel.iterations.abs_diff(predicted.iterations) > ORACLE_TOLERANCE;
            let oracle_snapped = if far {
                Some(oracle::snapping_spread(grid, mesh, tf, &config, reentry)?)
            } else {
                None
            };
            let f = SweepFrame {
                size,
                angle_deg: angle,
                time_s: s.total_s,
                gl_s: s.gl_s,
                cpu_s: s.cpu_s,
                rendered_cells: s.peel.rendered_cells,
                iterations: s.peel.iterations,
                oracle_iterations: predicted.iterations,
                oracle_snapped,
                rays: s.rays,
                peel: s.peel,
            };
            progress(&f);
            frames.push(f);
        }
    }
    Ok(frames)
}

/// The CSV columns of a sweep.
pub const COLUMNS: [&str; 12] = [
    "dataset",
    "size",
    "angle_deg",
    "time_s",
    "gl_s",
    "cpu_s",
    "rendered_cells",
    "iterations",
    "oracle_iterations",
    "oracle_snapped_min",
    "oracle_snapped_max",
    "rays",
];

/// How many iterations apart the GL loop's count and the oracle's may be on
/// a view: one tie at a shared edge decided the other way on a ray of the
/// last wave (a cell corner clipped or not, a sideways step at an entry)
/// moves a count by one, and such a ray may meet two. Beyond it a view is
/// either one whose exact schedule itself moves under the rasteriser's
/// snapping (`oracle::snapping_spread`) or a difference docs/results.md
/// ("The GL loop against the oracle") traces.
pub const ORACLE_TOLERANCE: usize = 2;

/// How the GL loop's counts of one image size stand against the oracle's.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct OracleGaps {
    pub size: usize,
    pub views: usize,
    /// Views whose GL count differs from the oracle's at all.
    pub differ: usize,
    /// Views whose GL count is more than `ORACLE_TOLERANCE` away.
    pub beyond: usize,
    /// Of those, the views whose GL count lies within the oracle's own
    /// spread under the rasteriser's snapping, widened by the tolerance.
    pub within_snapping: usize,
}

/// Whether `f`'s GL count is within `ORACLE_TOLERANCE` of the oracle's, or
/// of the oracle's counts with the rays moved by the rasteriser's snapping.
pub fn follows_the_oracle(f: &SweepFrame) -> bool {
    let t = ORACLE_TOLERANCE;
    f.iterations.abs_diff(f.oracle_iterations) <= t
        || f.oracle_snapped
            .is_some_and(|(lo, hi)| f.iterations + t >= lo && f.iterations <= hi + t)
}

/// Per image size, in the order of the frames: how far the GL's counts are
/// from the oracle's ([`OracleGaps`]).
pub fn oracle_gaps(frames: &[SweepFrame]) -> Vec<OracleGaps> {
    let mut sizes: Vec<usize> = frames.iter().map(|f| f.size).collect();
    sizes.dedup();
    sizes
        .into_iter()
        .map(|size| {
            let mut g = OracleGaps {
                size,
                ..OracleGaps::default()
            };
            for f in frames.iter().filter(|f| f.size == size) {
                let gap = f.iterations.abs_diff(f.oracle_iterations);
                g.views += 1;
                g.differ += usize::from(gap > 0);
                if gap > ORACLE_TOLERANCE {
                    g.beyond += 1;
                    g.within_snapping += usize::from(follows_the_oracle(f));
                }
            }
            g
        })
        .collect()
}

/// The frames as a table (timing columns marked).
pub fn table(label: &str, frames: &[SweepFrame]) -> Result<Table> {
    let mut t = Table::new(format!("Figure 12: rotation of {label}"), COLUMNS);
    for f in frames {
        t.push_row([
            label.to_string(),
            f.size.to_string(),
            f.angle_deg.to_string(),
            format!("{:.4}", f.time_s),
            format!("{:.4}", f.gl_s),
            format!("{:.4}", f.cpu_s),
            f.rendered_cells.to_string(),
            f.iterations.to_string(),
            f.oracle_iterations.to_string(),
            f.oracle_snapped.map_or(String::new(), |r| r.0.to_string()),
            f.oracle_snapped.map_or(String::new(), |r| r.1.to_string()),
            f.rays.to_string(),
        ])?;
    }
    t.with_timing_columns(&["time_s", "gl_s", "cpu_s"])
}

/// Figure 12's panels of a dataset against the angle, one series per image
/// size: time per frame, rendered cells per frame, and iterations per
/// frame, the GL loop's beside the schedule oracle's.
pub struct Panels {
    pub time: Plot,
    pub cells: Plot,
    pub iterations: Plot,
}

/// The panels of `frames` (see [`Panels`]).
pub fn plots(label: &str, frames: &[SweepFrame]) -> Panels {
    let mut sizes: Vec<usize> = frames.iter().map(|f| f.size).collect();
    sizes.dedup();
    let points = |size: usize, y: &dyn Fn(&SweepFrame) -> f64| -> Vec<(f64, f64)> {
        frames
            .iter()
            .filter(|f| f.size == size)
            .map(|f| (f.angle_deg, y(f)))
            .collect()
    };
    let panel = |title: &str, y_label: &str, y: &dyn Fn(&SweepFrame) -> f64| -> Plot {
        sizes.iter().fold(
            Plot::new(format!("{label}: {title}"), "rotation [degrees]", y_label),
            |plot, &s| plot.with_series(Series::new(format!("{s}×{s}"), points(s, y), Mark::Line)),
        )
    };
    // Per size one colour: the GL loop's line and the oracle's points.
    let iterations = sizes.iter().enumerate().fold(
        Plot::new(
            format!("{label}: iterations per frame"),
            "rotation [degrees]",
            "iterations",
        ),
        |plot, (k, &s)| {
            let color = Plot::color(k);
            plot.with_series(
                Series::new(
                    format!("{s}×{s} GL loop"),
                    points(s, &|f| f.iterations as f64),
                    Mark::Line,
                )
                .with_color(color),
            )
            .with_series(
                Series::new(
                    format!("{s}×{s} oracle"),
                    points(s, &|f| f.oracle_iterations as f64),
                    Mark::Points,
                )
                .with_color(color),
            )
        },
    );
    Panels {
        time: panel("time per frame", "time [s]", &|f| f.time_s),
        cells: panel("rendered cells per frame", "rendered cells", &|f| {
            f.rendered_cells as f64
        }),
        iterations,
    }
}

/// Writes `sweep.csv`, `time.png`, `cells.png` and `iterations.png` into
/// `dir`.
pub fn write(dir: &Path, label: &str, frames: &[SweepFrame]) -> Result<Table> {
    let t = table(label, frames)?;
    t.write_csv(&dir.join("sweep.csv"))?;
    let panels = plots(label, frames);
    panels.time.save_png(&dir.join("time.png"))?;
    panels.cells.save_png(&dir.join("cells.png"))?;
    panels.iterations.save_png(&dir.join("iterations.png"))?;
    Ok(t)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame(size: usize, gl: usize, oracle: usize, snapped: Option<(usize, usize)>) -> SweepFrame {
        SweepFrame {
            size,
            angle_deg: 0.0,
            time_s: 0.0,
            gl_s: 0.0,
            cpu_s: 0.0,
            rendered_cells: 0,
            iterations: gl,
            oracle_iterations: oracle,
            oracle_snapped: snapped,
            rays: 0,
            peel: PeelSummary::default(),
        }
    }

    /// Within the tolerance of the oracle, or beyond it but within the
    /// oracle's spread under snapping widened by the tolerance; the gaps
    /// counted per size in the frames' order.
    #[test]
    fn gaps_to_the_oracle_are_counted_per_size() {
        assert!(follows_the_oracle(&frame(64, 12, 10, None)));
        assert!(!follows_the_oracle(&frame(64, 13, 10, None)));
        assert!(!follows_the_oracle(&frame(64, 7, 10, None)));
        // 13 is 3 above the oracle but 1 above its greatest snapped count.
        assert!(follows_the_oracle(&frame(64, 13, 10, Some((9, 12)))));
        assert!(follows_the_oracle(&frame(64, 7, 10, Some((9, 12)))));
        assert!(!follows_the_oracle(&frame(64, 15, 10, Some((9, 12)))));
        assert!(!follows_the_oracle(&frame(64, 6, 10, Some((9, 12)))));
        let frames = [
            frame(64, 10, 10, None),
            frame(64, 11, 10, None),
            frame(64, 13, 10, Some((9, 12))),
            frame(64, 20, 10, Some((10, 10))),
            frame(32, 5, 5, None),
        ];
        let gaps = oracle_gaps(&frames);
        let g = |size, views, differ, beyond, within_snapping| OracleGaps {
            size,
            views,
            differ,
            beyond,
            within_snapping,
        };
        assert_eq!(gaps, vec![g(64, 4, 3, 2, 1), g(32, 1, 0, 0, 0)]);
    }

    #[test]
    fn angles_cover_one_turn_without_repeating_zero() {
        assert_eq!(angles(2.0).unwrap().len(), 180);
        assert_eq!(angles(90.0).unwrap(), vec![0.0, 90.0, 180.0, 270.0]);
        assert_eq!(angles(7.0).unwrap().len(), 52); // 0..=357
        assert!(angles(0.0).unwrap_err().to_string().contains("--step"));
    }
}
