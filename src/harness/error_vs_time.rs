//! Error against run time: how the image error of the GL renderer against
//! the EXACT reference (`ReferenceMode::Exact`, no sampling error) trades
//! against frame time, over the knobs of precision — the sample distance
//! (§3.4), the depth buffer (24-bit fixed point as on the paper's card, or
//! 32-bit float), the data-value target (R32F, or 8 bits as a 2004 card's
//! RGBA8 framebuffer) — and the image size.
//!
//! Every point is compared with the exact reference of the same size. The
//! exact reference integrates the opacity-corrected model exactly, so it
//! does not depend on the sample distance, and is rendered once per size.

use super::plot::{Mark, Plot, Series};
use super::report::Table;
use super::views::ViewSetup;
use crate::error::Result;
use crate::frame::{DepthFormat, ValueFormat};
use crate::metrics;
use crate::peel::PeelingRenderer;
use crate::reference::{self, ReferenceMode};
use std::path::Path;

/// One measured point.
#[derive(Clone, Debug, PartialEq)]
pub struct ErrorPoint {
    pub size: usize,
    pub sample_distance: f64,
    pub depth: DepthFormat,
    pub values: ValueFormat,
    pub time_s: f64,
    pub iterations: usize,
    pub rendered_cells: usize,
    /// Rays the GL loop gave up on: each leaves one wrong pixel, which
    /// bounds the error from below however fine the sampling.
    pub stuck_rays: usize,
    pub rmse: f64,
    pub max_abs: f64,
}

/// The formats swept: the paper's (D24 + R32F here), D32F, and 8-bit values.
pub const FORMATS: [(DepthFormat, ValueFormat); 3] = [
    (DepthFormat::Depth24, ValueFormat::R32F),
    (DepthFormat::Depth32F, ValueFormat::R32F),
    (DepthFormat::Depth24, ValueFormat::Unorm8),
];

pub fn format_name(depth: DepthFormat, values: ValueFormat) -> &'static str {
    match (depth, values) {
        (DepthFormat::Depth24, ValueFormat::R32F) => "D24 + R32F",
        (DepthFormat::Depth32F, ValueFormat::R32F) => "D32F + R32F",
        (DepthFormat::Depth24, ValueFormat::Unorm8) => "D24 + 8-bit values",
        (DepthFormat::Depth32F, ValueFormat::Unorm8) => "D32F + 8-bit values",
    }
}

/// Sweeps sizes × sample distances (factors of the view's own) × formats.
pub fn sweep(
    setup: &ViewSetup,
    sizes: &[usize],
    distance_factors: &[f64],
    progress: &mut dyn FnMut(&ErrorPoint),
) -> Result<Vec<ErrorPoint>> {
    let mut renderer = PeelingRenderer::new(&setup.grid, setup.mesh())?;
    let mesh = setup.mesh();
    let mut out = Vec::new();
    for &size in sizes {
        let base = setup.config(size, size);
        let exact = reference::render(
            &setup.grid,
            &mesh,
            &setup.transfer,
            &base,
            ReferenceMode::Exact,
        )?;
        for &factor in distance_factors {
            for (depth, values) in FORMATS {
                let mut config = base.clone();
                config.integration.sample_distance = setup.sample_distance * factor;
                config.depth_format = depth;
                config.value_format = values;
                let (image, s) = renderer.render(&config, &setup.transfer)?;
                let e = metrics::compare(&image, &exact.image)?;
                let p = ErrorPoint {
                    size,
                    sample_distance: config.integration.sample_distance,
                    depth,
                    values,
                    time_s: s.total_s,
                    iterations: s.iterations,
                    rendered_cells: s.rendered_cells,
                    stuck_rays: s.stuck_rays,
                    rmse: e.rgba.rmse,
                    max_abs: e.rgba.max_abs,
                };
                progress(&p);
                out.push(p);
            }
        }
    }
    Ok(out)
}

pub const COLUMNS: [&str; 10] = [
    "size",
    "sample_distance",
    "depth",
    "values",
    "time_s",
    "iterations",
    "rendered_cells",
    "stuck_rays",
    "error_rmse",
    "error_max",
];

pub fn table(label: &str, points: &[ErrorPoint]) -> Result<Table> {
    let mut t = Table::new(
        format!("Error against run time: {label} (error: RGBA against the exact reference)"),
        COLUMNS,
    );
    for p in points {
        t.push_row([
            p.size.to_string(),
            p.sample_distance.to_string(),
            format!("{:?}", p.depth),
            format!("{:?}", p.values),
            format!("{:.4}", p.time_s),
            p.iterations.to_string(),
            p.rendered_cells.to_string(),
            p.stuck_rays.to_string(),
            format!("{:.4e}", p.rmse),
            format!("{:.4e}", p.max_abs),
        ])?;
    }
    let t = t.with_timing_columns(&["time_s"])?;
    Ok(if points.iter().any(|p| p.stuck_rays > 0) {
        t.with_note(
            "Where stuck_rays > 0 the GL loop gave up on some rays (peel::repairs): each leaves a \
             wrong pixel (error_max), and the RMSE stops falling with the sample distance.",
        )
    } else {
        t
    })
}

/// Log-log plot of RMSE against time, one series per (size, formats), the
/// points of a series in sample-distance order.
pub fn plot(label: &str, points: &[ErrorPoint]) -> Plot {
    let mut keys: Vec<(usize, DepthFormat, ValueFormat)> = Vec::new();
    for p in points {
        let k = (p.size, p.depth, p.values);
        if !keys.contains(&k) {
            keys.push(k);
        }
    }
    let mut plot = Plot::new(
        format!("{label}: error against run time"),
        "time per frame [s]",
        "RMSE against the exact reference",
    )
    .log_log()
    .with_size(1000, 650);
    // Room for the legend (up to 9 lines) above the data: the y axis runs
    // to 30 times the largest error.
    let (lo, hi) = points.iter().fold((f64::MAX, 0.0f64), |(lo, hi), p| {
        (lo.min(p.rmse.max(1e-9)), hi.max(p.rmse.max(1e-9)))
    });
    if hi > 0.0 && lo < f64::MAX {
        plot = plot.with_y_range(lo / 1.5, hi * 30.0);
    }
    for (size, depth, values) in keys {
        let pts: Vec<(f64, f64)> = points
            .iter()
            .filter(|p| (p.size, p.depth, p.values) == (size, depth, values))
            // A zero error cannot sit on a log axis: floor at 1e-9.
            .map(|p| (p.time_s.max(1e-6), p.rmse.max(1e-9)))
            .collect();
        plot = plot.with_series(Series::new(
            format!("{size}² {}", format_name(depth, values)),
            pts,
            Mark::LinePoints,
        ));
    }
    plot
}

pub fn write(dir: &Path, label: &str, points: &[ErrorPoint]) -> Result<Table> {
    let t = table(label, points)?;
    t.write_csv(&dir.join("error_vs_time.csv"))?;
    plot(label, points).save_png(&dir.join("error_vs_time.png"))?;
    Ok(t)
}
