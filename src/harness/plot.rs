//! Plots of the results harness (PNG, with plotters): Figure 12's time and
//! rendered cells per frame against the rotation angle, and the error
//! against run time of `error-vs-time`.
//!
//! A plot is plain data ([`Plot`]: title, axis labels and scales, series);
//! [`Plot::save_png`] draws it. Everything drawn is a function of that data
//! alone, so the same plot gives the same PNG bytes.
//!
//! **Font.** plotters is built without a system font library (no
//! fontconfig/freetype): its `ab_glyph` backend draws text from font bytes
//! registered at run time. [`ensure_font`] loads DejaVu Sans from the
//! Debian package `fonts-dejavu-core` once per process (another TrueType
//! file can be named by `$CURVIPEEL_PLOT_FONT`), and says which package to
//! install when the file is missing.

use crate::error::{Error, Result};
use plotters::coord::ranged1d::{AsRangedCoord, ValueFormatter};
use plotters::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// The font every plot uses.
pub const FONT_PATH: &str = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";
/// The Debian package that installs [`FONT_PATH`].
pub const FONT_PACKAGE: &str = "fonts-dejavu-core";
/// Environment variable naming another TrueType font file.
pub const FONT_ENV: &str = "CURVIPEEL_PLOT_FONT";
/// The family name plotters asks for (`FontFamily::SansSerif`).
const FAMILY: &str = "sans-serif";

/// The font file in use: `$CURVIPEEL_PLOT_FONT` if set, else [`FONT_PATH`].
pub fn font_path() -> PathBuf {
    std::env::var_os(FONT_ENV)
        .filter(|v| !v.is_empty())
        .map_or_else(|| PathBuf::from(FONT_PATH), PathBuf::from)
}

/// Registers the plot font with plotters, once per process. The bytes are
/// leaked on purpose: plotters keeps `&'static` font data for the whole run.
pub fn ensure_font() -> Result<()> {
    static REGISTERED: OnceLock<std::result::Result<(), (PathBuf, String)>> = OnceLock::new();
    let outcome = REGISTERED.get_or_init(|| {
        let path = font_path();
        let bytes = std::fs::read(&path).map_err(|e| (path.clone(), e.to_string()))?;
        let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
        plotters::style::register_font(FAMILY, FontStyle::Normal, bytes).map_err(|_| {
            (
                path.clone(),
                "bytes that are not a TrueType font".to_string(),
            )
        })
    });
    outcome.clone().map_err(|(path, found)| {
        Error::format(
            path,
            format!(
                "the DejaVu Sans TrueType font for plots (Debian: apt-get install \
                 {FONT_PACKAGE}; or name another .ttf in ${FONT_ENV})"
            ),
            found,
        )
    })
}

/// Linear or logarithmic (base 10) axis.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Scale {
    Linear,
    Log,
}

/// How a series is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mark {
    /// A polyline through the points in the given order.
    Line,
    /// A filled circle at each point.
    Points,
    /// Both (error against time: points joined in sweep order).
    LinePoints,
}

/// One labelled series of (x, y) points.
#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    pub label: String,
    pub points: Vec<(f64, f64)>,
    pub mark: Mark,
    /// Horizontal bars (x from, x to), one per point, or none (empty): the
    /// min–max of repeated timings.
    pub x_bars: Vec<(f64, f64)>,
    /// A text beside each point, or none (empty).
    pub point_labels: Vec<String>,
    /// A fixed colour instead of the palette's (the Pareto front's black).
    pub color: Option<RGBColor>,
}

impl Series {
    pub fn new(label: impl Into<String>, points: Vec<(f64, f64)>, mark: Mark) -> Series {
        Series {
            label: label.into(),
            points,
            mark,
            x_bars: Vec::new(),
            point_labels: Vec::new(),
            color: None,
        }
    }

    /// Horizontal bars, one per point.
    pub fn with_x_bars(mut self, bars: Vec<(f64, f64)>) -> Series {
        self.x_bars = bars;
        self
    }

    /// A label beside each point.
    pub fn with_point_labels(mut self, labels: Vec<String>) -> Series {
        self.point_labels = labels;
        self
    }

    pub fn with_color(mut self, color: RGBColor) -> Series {
        self.color = Some(color);
        self
    }
}

/// A chart: what [`Plot::save_png`] draws.
#[derive(Clone, Debug, PartialEq)]
pub struct Plot {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub x_scale: Scale,
    pub y_scale: Scale,
    pub series: Vec<Series>,
    /// Image size in pixels.
    pub width: u32,
    pub height: u32,
    /// The y axis range; `None`: the data's, with a margin. Set it to leave
    /// room for the legend above the data.
    pub y_range: Option<(f64, f64)>,
}

/// Series colours, in order: distinguishable and readable on white
/// (matplotlib's "tab10").
pub const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

impl Plot {
    /// A linear-axes plot, 800×500 pixels (Figure 12's panels).
    pub fn new(
        title: impl Into<String>,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
    ) -> Plot {
        Plot {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            x_scale: Scale::Linear,
            y_scale: Scale::Linear,
            series: Vec::new(),
            width: 800,
            height: 500,
            y_range: None,
        }
    }

    /// A fixed y axis range (lo < hi; > 0 on a log axis).
    pub fn with_y_range(mut self, lo: f64, hi: f64) -> Plot {
        self.y_range = Some((lo, hi));
        self
    }

    /// Both axes logarithmic (error against run time).
    pub fn log_log(mut self) -> Plot {
        self.x_scale = Scale::Log;
        self.y_scale = Scale::Log;
        self
    }

    pub fn with_series(mut self, series: Series) -> Plot {
        self.series.push(series);
        self
    }

    pub fn with_size(mut self, width: u32, height: u32) -> Plot {
        self.width = width;
        self.height = height;
        self
    }

    /// The colour of series `n` (cycled when there are more than ten).
    pub fn color(n: usize) -> RGBColor {
        PALETTE[n % PALETTE.len()]
    }

    /// Rejects what cannot be drawn honestly: no series or an empty one,
    /// non-finite values, non-positive values on a log axis, a tiny image.
    fn validate(&self) -> Result<()> {
        let what = |expected: &str, found: String| {
            Err(Error::argument(
                format!("plot \"{}\"", self.title),
                expected,
                found,
            ))
        };
        if self.width < 200 || self.height < 150 {
            return what(
                "an image of at least 200×150 pixels",
                format!("{}×{}", self.width, self.height),
            );
        }
        if self.series.is_empty() {
            return what("at least one series", "none".into());
        }
        if let Some((lo, hi)) = self.y_range {
            let log_bad = self.y_scale == Scale::Log && lo <= 0.0;
            if !(lo < hi && lo.is_finite() && hi.is_finite()) || log_bad {
                return what(
                    "a y range lo < hi (> 0 on a log axis)",
                    format!("{lo}…{hi}"),
                );
            }
        }
        for s in &self.series {
            let bars_ok = s.x_bars.is_empty() || s.x_bars.len() == s.points.len();
            let labels_ok = s.point_labels.is_empty() || s.point_labels.len() == s.points.len();
            if !bars_ok || !labels_ok {
                return what(
                    "one bar and one label per point (or none)",
                    format!(
                        "series \"{}\": {} points, {} bars, {} labels",
                        s.label,
                        s.points.len(),
                        s.x_bars.len(),
                        s.point_labels.len()
                    ),
                );
            }
            let bar_bad = s.x_bars.iter().any(|&(a, b)| {
                !(a.is_finite() && b.is_finite() && a <= b)
                    || (self.x_scale == Scale::Log && a <= 0.0)
            });
            if bar_bad {
                return what(
                    "finite bars lo ≤ hi (> 0 on a log axis)",
                    format!("series \"{}\": {:?}", s.label, s.x_bars),
                );
            }
            if s.points.is_empty() {
                return what(
                    "points in every series",
                    format!("series \"{}\" is empty", s.label),
                );
            }
            for &(x, y) in &s.points {
                if !x.is_finite() || !y.is_finite() {
                    return what(
                        "finite values",
                        format!("({x}, {y}) in series \"{}\"", s.label),
                    );
                }
                if (self.x_scale == Scale::Log && x <= 0.0)
                    || (self.y_scale == Scale::Log && y <= 0.0)
                {
                    return what(
                        "values > 0 on a logarithmic axis",
                        format!("({x}, {y}) in series \"{}\"", s.label),
                    );
                }
            }
        }
        Ok(())
    }

    /// Axis range of the data along `axis` (0 = x, 1 = y), with a margin:
    /// 5% of the span on a linear axis, a factor 1.25 on a log axis; a
    /// span of zero is widened so that the data sit in the middle.
    fn range(&self, axis: usize, scale: Scale) -> (f64, f64) {
        let values = self.series.iter().flat_map(|s| {
            let bars = s
                .x_bars
                .iter()
                .filter(move |_| axis == 0)
                .flat_map(|b| [b.0, b.1]);
            s.points
                .iter()
                .map(move |p| if axis == 0 { p.0 } else { p.1 })
                .chain(bars)
        });
        let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
        match scale {
            Scale::Linear => {
                let span = hi - lo;
                let pad = if span > 0.0 {
                    0.05 * span
                } else {
                    0.5 * lo.abs().max(1.0)
                };
                (lo - pad, hi + pad)
            }
            Scale::Log => {
                let pad = if hi > lo { 1.25 } else { 2.0 };
                (lo / pad, hi * pad)
            }
        }
    }

    /// Tick labels to ask plotters for: 8 on a linear axis; 10 on a log
    /// axis, which then labels 1-2-5 steps within a decade (fewer gives
    /// decades only, more labels every digit and overlaps).
    fn label_count(&self, scale: Scale) -> usize {
        match scale {
            Scale::Linear => 8,
            Scale::Log => 10,
        }
    }

    /// Draws the plot into a PNG file (RGB, white background).
    pub fn save_png(&self, path: &Path) -> Result<()> {
        self.validate()?;
        ensure_font()?;
        let (w, h) = (self.width, self.height);
        let mut buffer = vec![0u8; w as usize * h as usize * 3];
        let (x0, x1) = self.range(0, self.x_scale);
        let (y0, y1) = self.y_range.unwrap_or_else(|| self.range(1, self.y_scale));
        let drawn = {
            let root = BitMapBackend::with_buffer(&mut buffer, (w, h)).into_drawing_area();
            match (self.x_scale, self.y_scale) {
                (Scale::Linear, Scale::Linear) => self.draw(root, x0..x1, y0..y1),
                (Scale::Linear, Scale::Log) => self.draw(root, x0..x1, (y0..y1).log_scale()),
                (Scale::Log, Scale::Linear) => self.draw(root, (x0..x1).log_scale(), y0..y1),
                (Scale::Log, Scale::Log) => {
                    self.draw(root, (x0..x1).log_scale(), (y0..y1).log_scale())
                }
            }
        };
        drawn
            .map_err(|e| Error::Other(format!("plot \"{}\": plotters failed: {e}", self.title)))?;
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
        }
        image::RgbImage::from_raw(w, h, buffer)
            .expect("the buffer holds w·h RGB pixels")
            .save(path)
            .map_err(|e| Error::Other(format!("{}: cannot write PNG: {e}", path.display())))
    }

    fn draw<DB, X, Y>(
        &self,
        root: DrawingArea<DB, plotters::coord::Shift>,
        x: X,
        y: Y,
    ) -> std::result::Result<(), String>
    where
        DB: DrawingBackend,
        X: AsRangedCoord<Value = f64>,
        Y: AsRangedCoord<Value = f64>,
        X::CoordDescType: ValueFormatter<f64>,
        Y::CoordDescType: ValueFormatter<f64>,
    {
        let err = |e: &dyn std::fmt::Display| e.to_string();
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let mut chart = ChartBuilder::on(&root)
            .caption(&self.title, (FAMILY, 22))
            .margin(12)
            .x_label_area_size(45)
            .y_label_area_size(70)
            .build_cartesian_2d(x, y)
            .map_err(|e| err(&e))?;
        chart
            .configure_mesh()
            .x_desc(&self.x_label)
            .y_desc(&self.y_label)
            .label_style((FAMILY, 14))
            .axis_desc_style((FAMILY, 16))
            .x_labels(self.label_count(self.x_scale))
            .y_labels(self.label_count(self.y_scale))
            .x_label_formatter(&|v| tick_label(*v))
            .y_label_formatter(&|v| tick_label(*v))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(|e| err(&e))?;
        for (n, s) in self.series.iter().enumerate() {
            let color = s.color.unwrap_or_else(|| Plot::color(n));
            let style = ShapeStyle::from(&color).stroke_width(2);
            for (&(_, y), &(lo, hi)) in s.points.iter().zip(&s.x_bars) {
                chart
                    .draw_series(std::iter::once(PathElement::new(
                        vec![(lo, y), (hi, y)],
                        color.stroke_width(1),
                    )))
                    .map_err(|e| err(&e))?;
            }
            for (&p, text) in s.points.iter().zip(&s.point_labels) {
                chart
                    // Beside the point, up and to the right (pixels).
                    .draw_series(std::iter::once(
                        EmptyElement::at(p)
                            + Text::new(
                                text.clone(),
                                (5, -13),
                                (FAMILY, 11).into_font().color(&color),
                            ),
                    ))
                    .map_err(|e| err(&e))?;
            }
            if s.mark == Mark::LinePoints {
                // Points first, without a legend entry: the line below carries it.
                chart
                    .draw_series(s.points.iter().map(|&p| Circle::new(p, 4, color.filled())))
                    .map_err(|e| err(&e))?;
            }
            let anno = if matches!(s.mark, Mark::Line | Mark::LinePoints) {
                chart
                    .draw_series(LineSeries::new(s.points.iter().copied(), style))
                    .map_err(|e| err(&e))?
            } else {
                chart
                    .draw_series(s.points.iter().map(|&p| Circle::new(p, 4, color.filled())))
                    .map_err(|e| err(&e))?
            };
            anno.label(s.label.as_str()).legend(move |(lx, ly)| {
                PathElement::new(vec![(lx, ly), (lx + 20, ly)], color.stroke_width(3))
            });
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font((FAMILY, 14))
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(|e| err(&e))?;
        root.present().map_err(|e| err(&e))
    }
}

/// A tick label with at most 3 significant digits and no float noise
/// (0.30000000000000004 → "0.3", 250.0 → "250", 2.5e-5 → "0.000025").
pub fn tick_label(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{}", if v == 0.0 { 0.0 } else { v });
    }
    let rounded: f64 = format!("{v:.2e}").parse().unwrap_or(v);
    if rounded.abs() >= 1e6 || rounded.abs() < 1e-4 {
        format!("{rounded:e}")
    } else {
        format!("{rounded}")
    }
}

#[cfg(test)]
mod tests {
    use super::tick_label;

    #[test]
    fn tick_labels_are_short() {
        assert_eq!(tick_label(0.30000000000000004), "0.3");
        assert_eq!(tick_label(250.0), "250");
        assert_eq!(tick_label(0.0012345), "0.00123");
        assert_eq!(tick_label(2.5e-7), "2.5e-7");
        assert_eq!(tick_label(0.0), "0");
    }
}
