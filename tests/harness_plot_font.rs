//! A missing plot font is a clear error that names the file and the Debian
//! package to install. (Its own test binary: the font is registered once
//! per process, so the missing one must be the first this process sees.)

use curvipeel::harness::plot::{self, Mark, Plot, Series, FONT_ENV, FONT_PACKAGE};

#[test]
fn missing_font_names_the_package() {
    let missing = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("no-such-font.ttf");
    std::env::set_var(FONT_ENV, &missing);
    let e = plot::ensure_font().unwrap_err().to_string();
    assert!(
        e.contains(&missing.display().to_string()) && e.contains(FONT_PACKAGE),
        "{e}"
    );
    // Drawing fails the same way, without writing a file.
    let out = missing.with_extension("png");
    let p = Plot::new("t", "x", "y").with_series(Series::new(
        "s",
        vec![(0.0, 1.0), (1.0, 2.0)],
        Mark::Line,
    ));
    assert!(p
        .save_png(&out)
        .unwrap_err()
        .to_string()
        .contains(FONT_PACKAGE));
    assert!(!out.exists());
}
