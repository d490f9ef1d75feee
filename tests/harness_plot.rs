//! The harness's plots: a PNG of the requested size, with axes, text and
//! every series drawn, the same bytes twice, and clear errors for data that
//! cannot be drawn. Needs the font of Debian package fonts-dejavu-core:
//! without it these tests fail and say so.

use curvipeel::harness::plot::{Mark, Plot, Series};
use std::path::PathBuf;

fn out(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join("harness_plot")
        .join(name)
}

fn figure12_like() -> Plot {
    // Two sizes of one dataset, time per frame against the rotation angle.
    let angles: Vec<f64> = (0..180).map(|k| 2.0 * k as f64).collect();
    let curve = |scale: f64| {
        angles
            .iter()
            .map(|&a| (a, scale * (1.0 + 0.3 * (2.0 * a.to_radians()).sin().abs())))
            .collect::<Vec<_>>()
    };
    Plot::new(
        "Blunt Fin: time per frame",
        "rotation angle [deg]",
        "time per frame [s]",
    )
    .with_series(Series::new("256×256", curve(1.0), Mark::Line))
    .with_series(Series::new("512×512", curve(2.5), Mark::Line))
}

/// The legend's sample line of a series is 20×3 pixels: counts above this
/// bound can only come from the series itself.
const LEGEND_PIXELS: usize = 70;

/// Pixels that differ from the white background, and how many are `color`.
fn inspect(path: &std::path::Path, color: [u8; 3]) -> (u32, u32, usize, usize) {
    let img = image::open(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .to_rgb8();
    let ink = img.pixels().filter(|p| p.0 != [255, 255, 255]).count();
    let has = img.pixels().filter(|p| p.0 == color).count();
    (img.width(), img.height(), ink, has)
}

#[test]
fn line_plot_is_written_with_its_size_and_both_series() {
    let path = out("figure12_time.png");
    let plot = figure12_like().with_size(640, 400);
    plot.save_png(&path)
        .expect("plot (needs fonts-dejavu-core)");
    let (w, h, ink, _) = inspect(&path, [0, 0, 0]);
    assert_eq!((w, h), (640, 400));
    // Axes, ticks, labels and two curves cover far more than 1% of the
    // image; a blank (all-white) or text-free image would not.
    assert!(ink > 640 * 400 / 100, "only {ink} non-background pixels");
    for n in 0..2 {
        let c = Plot::color(n);
        let (.., count) = inspect(&path, [c.0, c.1, c.2]);
        // A curve across ~550 px of plot width, 2 px wide.
        assert!(
            count > 4 * LEGEND_PIXELS,
            "series {n} ({c:?}): {count} pixels"
        );
    }
    // A series colour that is not in the plot must not be found either
    // (the check above can fail).
    let c = Plot::color(4);
    assert_eq!(inspect(&path, [c.0, c.1, c.2]).3, 0);
}

#[test]
fn log_log_scatter_of_error_against_time() {
    let path = out("error_vs_time.png");
    let points = vec![(0.12, 3e-2), (0.25, 8e-3), (0.6, 2e-3), (1.4, 4e-4)];
    Plot::new("error against run time", "run time [s]", "RMSE")
        .log_log()
        .with_series(Series::new(
            "Depth24, R32F",
            points.clone(),
            Mark::LinePoints,
        ))
        .with_series(Series::new(
            "Depth32F, R32F",
            points.iter().map(|&(t, e)| (t * 1.1, e * 0.5)).collect(),
            Mark::Points,
        ))
        .save_png(&path)
        .expect("plot (needs fonts-dejavu-core)");
    let (w, h, ink, count) = inspect(&path, {
        let c = Plot::color(1);
        [c.0, c.1, c.2]
    });
    assert_eq!((w, h), (800, 500));
    assert!(ink > 800 * 500 / 100, "only {ink} non-background pixels");
    // Four filled circles of radius 4 (≈50 px each) beside the legend line.
    assert!(
        count > LEGEND_PIXELS + 100,
        "the point series: {count} pixels"
    );
}

#[test]
fn same_plot_gives_the_same_bytes() {
    let (a, b) = (out("same_a.png"), out("same_b.png"));
    figure12_like().save_png(&a).unwrap();
    figure12_like().save_png(&b).unwrap();
    assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
}

#[test]
fn data_that_cannot_be_drawn_is_an_error_naming_the_plot() {
    let path = out("bad.png");
    let zero = Plot::new("errors", "t", "e")
        .log_log()
        .with_series(Series::new("s", vec![(1.0, 0.0)], Mark::Points));
    let e = zero.save_png(&path).unwrap_err().to_string();
    assert!(
        e.contains("plot \"errors\"") && e.contains("logarithmic"),
        "{e}"
    );
    let nan =
        Plot::new("nan", "t", "e").with_series(Series::new("s", vec![(f64::NAN, 1.0)], Mark::Line));
    assert!(nan
        .save_png(&path)
        .unwrap_err()
        .to_string()
        .contains("finite"));
    let empty = Plot::new("empty", "t", "e").with_series(Series::new("s", vec![], Mark::Line));
    assert!(empty
        .save_png(&path)
        .unwrap_err()
        .to_string()
        .contains("is empty"));
    assert!(Plot::new("none", "t", "e").save_png(&path).is_err());
    assert!(!path.exists(), "a failed plot must not leave a file");
}

#[test]
fn time_bars_labels_and_a_fixed_colour_are_drawn_and_checked() {
    let path = out("bars.png");
    let pts = vec![(0.2, 1e-2), (0.5, 1e-3)];
    let plot = |bars: Vec<(f64, f64)>| {
        Plot::new("bars", "t", "e")
            .log_log()
            .with_series(
                Series::new("s", pts.clone(), Mark::Points)
                    .with_x_bars(bars)
                    .with_point_labels(vec!["×4 D24".into(), "CF".into()]),
            )
            .with_series(
                Series::new("front", pts.clone(), Mark::Line)
                    .with_color(plotters::style::RGBColor(200, 0, 200)),
            )
    };
    plot(vec![(0.1, 0.3), (0.4, 0.9)]).save_png(&path).unwrap();
    // The fixed colour of the front is drawn (it is not in the palette),
    // beyond its legend line.
    assert!(inspect(&path, [200, 0, 200]).3 > LEGEND_PIXELS);
    // One bar per point, or the plot is refused and says so.
    let e = plot(vec![(0.1, 0.3)])
        .save_png(&out("bars_bad.png"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("one bar and one label per point"), "{e}");
    let e = plot(vec![(0.3, 0.1), (0.4, 0.9)])
        .save_png(&out("bars_bad.png"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("lo ≤ hi"), "{e}");
}
