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

use super::plot::{Mark, Plot, Series};
use super::report::Table;
use super::views::ViewSetup;
use crate::error::{Error, Result};
use crate::peel::PeelingRenderer;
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
    pub rays: usize,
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
    let angles = angles(step)?;
    let mesh = setup.mesh();
    let mut renderer = PeelingRenderer::new(&setup.grid, mesh)?;
    let mut frames = Vec::with_capacity(sizes.len() * angles.len());
    for &size in sizes {
        for &angle in &angles {
            let mut config = setup.config(size, size);
            config.camera = setup.camera.azimuth(angle);
            let (_, s) = renderer.render(&config, &setup.transfer)?;
            let f = SweepFrame {
                size,
                angle_deg: angle,
                time_s: s.total_s,
                gl_s: s.gl_s,
                cpu_s: s.cpu_s,
                rendered_cells: s.peel.rendered_cells,
                iterations: s.peel.iterations,
                rays: s.rays,
            };
            progress(&f);
            frames.push(f);
        }
    }
    Ok(frames)
}

/// The CSV columns of a sweep.
pub const COLUMNS: [&str; 9] = [
    "dataset",
    "size",
    "angle_deg",
    "time_s",
    "gl_s",
    "cpu_s",
    "rendered_cells",
    "iterations",
    "rays",
];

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
            f.rays.to_string(),
        ])?;
    }
    t.with_timing_columns(&["time_s", "gl_s", "cpu_s"])
}

/// Figure 12's two panels of a dataset: time per frame and rendered cells
/// per frame against the angle, one series per image size.
pub fn plots(label: &str, frames: &[SweepFrame]) -> (Plot, Plot) {
    let mut sizes: Vec<usize> = frames.iter().map(|f| f.size).collect();
    sizes.dedup();
    let series = |y: &dyn Fn(&SweepFrame) -> f64| -> Vec<Series> {
        sizes
            .iter()
            .map(|&s| {
                Series::new(
                    format!("{s}×{s}"),
                    frames
                        .iter()
                        .filter(|f| f.size == s)
                        .map(|f| (f.angle_deg, y(f)))
                        .collect(),
                    Mark::Line,
                )
            })
            .collect()
    };
    let mut time = Plot::new(
        format!("{label}: time per frame"),
        "rotation [degrees]",
        "time [s]",
    );
    for s in series(&|f| f.time_s) {
        time = time.with_series(s);
    }
    let mut cells = Plot::new(
        format!("{label}: rendered cells per frame"),
        "rotation [degrees]",
        "rendered cells",
    );
    for s in series(&|f| f.rendered_cells as f64) {
        cells = cells.with_series(s);
    }
    (time, cells)
}

/// Writes `sweep.csv`, `time.png`, `cells.png` into `dir`.
pub fn write(dir: &Path, label: &str, frames: &[SweepFrame]) -> Result<Table> {
    let t = table(label, frames)?;
    t.write_csv(&dir.join("sweep.csv"))?;
    let (time, cells) = plots(label, frames);
    time.save_png(&dir.join("time.png"))?;
    cells.save_png(&dir.join("cells.png"))?;
    Ok(t)
}

#[cfg(test)]
mod tests {
    use super::angles;

    #[test]
    fn angles_cover_one_turn_without_repeating_zero() {
        assert_eq!(angles(2.0).unwrap().len(), 180);
        assert_eq!(angles(90.0).unwrap(), vec![0.0, 90.0, 180.0, 270.0]);
        assert_eq!(angles(7.0).unwrap().len(), 52); // 0..=357
        assert!(angles(0.0).unwrap_err().to_string().contains("--step"));
    }
}
