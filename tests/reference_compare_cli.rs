//! `curvipeel compare`: one line per metric, a difference image, and clear
//! errors with a non-zero exit for bad input.

use curvipeel::frame::Image;
use std::path::PathBuf;
use std::process::Command;

fn dir() -> PathBuf {
    let d = std::env::temp_dir().join(format!("curvipeel-compare-cli-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn compare(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_curvipeel"))
        .arg("compare")
        .args(args)
        .output()
        .unwrap();
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn prints_metrics_and_writes_the_difference() {
    let d = dir();
    let (a, b, small) = (d.join("a.png"), d.join("b.png"), d.join("small.png"));
    let mut ia = Image::new(10, 10);
    let mut ib = Image::new(10, 10);
    for (i, (p, q)) in ia.rgba.iter_mut().zip(ib.rgba.iter_mut()).enumerate() {
        *p = [0.5, 0.5, 0.5, 1.0];
        // Ten pixels of a hundred differ by 10 levels in green.
        *q = if i % 10 == 3 {
            [0.5, 0.5 + 10.0 / 255.0, 0.5, 1.0]
        } else {
            *p
        };
    }
    ia.save_png(&a).unwrap();
    ib.save_png(&b).unwrap();
    Image::new(4, 5).save_png(&small).unwrap();
    let diff = d.join("diff.png");
    let (ok, out, err) = compare(&[
        a.to_str().unwrap(),
        b.to_str().unwrap(),
        "--diff",
        diff.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    let value = |name: &str| -> f64 {
        out.lines()
            .find_map(|l| l.strip_prefix(&format!("{name} ")))
            .unwrap_or_else(|| panic!("no line {name} in\n{out}"))
            .parse()
            .unwrap()
    };
    // RGB: 10 of 300 channel values differ by 10/255 → RMSE = (10/255)·√(1/30).
    assert!((value("rgb_rmse") - 10.0 / 255.0 * (1.0f64 / 30.0).sqrt()).abs() < 1e-6);
    assert!((value("rgb_max_abs") - 10.0 / 255.0).abs() < 1e-6);
    assert_eq!(value("rgb_share_above_1/255"), 0.1);
    assert_eq!(value("rgb_share_above_8/255"), 0.1);
    assert_eq!(value("alpha_rmse"), 0.0);
    let img = image::open(&diff).unwrap().to_luma8();
    // 10 levels × gain 16 = 160 levels where they differ, 0 elsewhere.
    assert_eq!(img.pixels().filter(|p| p.0[0] == 160).count(), 10);
    assert_eq!(img.pixels().filter(|p| p.0[0] == 0).count(), 90);

    let (ok, _, err) = compare(&[a.to_str().unwrap(), small.to_str().unwrap()]);
    assert!(
        !ok && err.contains("a.png")
            && err.contains("small.png")
            && err.contains("10x10")
            && err.contains("4x5"),
        "{err}"
    );
    let (ok, _, err) = compare(&[a.to_str().unwrap(), d.join("missing.png").to_str().unwrap()]);
    assert!(!ok && err.contains("missing.png"), "{err}");
    let (ok, _, err) = compare(&[a.to_str().unwrap(), b.to_str().unwrap(), "--threshold", "0"]);
    assert!(!ok && err.contains("--threshold"), "{err}");
}
