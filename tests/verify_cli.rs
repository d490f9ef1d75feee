//! `curvipeel render --reference`, `--reference-exact`, `--error` and
//! `--diff`: the CPU reference as a renderer, and the error against the
//! exact reference beside the run time, in the printout and the stats JSON.
//!
//! Needs EGL + Mesa for `--error`: fails loudly when missing.

mod common;

use std::process::Command;

fn curvipeel(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_curvipeel"))
        .args(args)
        .output()
        .expect("runs the binary");
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn json(path: &std::path::Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

#[test]
fn render_with_the_reference_and_with_the_error() {
    let dir = common::scratch_dir("verify_cli");
    let path = |f: &str| dir.join(f).to_str().unwrap().to_string();
    // The synthetic shell (the default scene before Blunt Fin): small and
    // with re-entries, so every reference path is exercised in seconds.
    let size = ["--dataset", "shell", "--size", "64x48"];

    // --reference and --reference-exact: the reference's statistics, the
    // oracle's schedule.
    for (flag, file) in [("--reference", "ref"), ("--reference-exact", "exact")] {
        let (png, stats) = (path(&format!("{file}.png")), path(&format!("{file}.json")));
        let (ok, out, err) = curvipeel(&[
            "render", flag, "--out", &png, "--stats", &stats, size[0], size[1], size[2], size[3],
        ]);
        assert!(ok, "{flag}: {err}");
        assert!(out.contains("cpu-reference"), "{out}");
        let s = json(std::path::Path::new(&stats));
        assert_eq!(s["renderer"], "cpu-reference");
        assert!(s["iterations"].as_u64().unwrap() > 1, "{s}");
        assert!(s["rays"].as_u64().unwrap() > 0, "{s}");
        assert_eq!(
            (s["width"].as_u64(), s["height"].as_u64()),
            (Some(64), Some(48))
        );
        assert!(image::open(&png).is_ok());
    }

    // --error: GL frame, plus the error against the exact reference and its time.
    let (png, stats, diff) = (path("gl.png"), path("gl.json"), path("diff.png"));
    let (ok, out, err) = curvipeel(&[
        "render", "--error", "--diff", &diff, "--out", &png, "--stats", &stats, size[0], size[1],
        size[2], size[3],
    ]);
    assert!(ok, "{err}");
    assert!(
        out.contains("error rmse") && out.contains("reference"),
        "{out}"
    );
    let s = json(std::path::Path::new(&stats));
    assert_eq!(s["renderer"], "peel (GL)");
    let (rmse, max, t) = (
        s["error_rmse"].as_f64().unwrap(),
        s["error_max"].as_f64().unwrap(),
        s["reference_s"].as_f64().unwrap(),
    );
    // The synthetic shell at 64×48: within one 8-bit level RMSE of the exact
    // reference (tests/verify_synthetic.rs measures 7e-6 at 256²), not
    // identical (the GL samples, the exact reference does not), max ≥ rmse.
    assert!(rmse > 0.0 && rmse <= 1.0 / 255.0 && max >= rmse, "{s}");
    assert!(t > 0.0, "{s}");
    let d = image::open(&diff).unwrap();
    assert_eq!((d.width(), d.height()), (64, 48));
    // Without --error no error keys.
    let (ok, _, err) = curvipeel(&[
        "render", "--out", &png, "--stats", &stats, size[0], size[1], size[2], size[3],
    ]);
    assert!(ok, "{err}");
    assert!(json(std::path::Path::new(&stats))
        .get("error_rmse")
        .is_none());
}

#[test]
fn conflicting_reference_flags_are_clear_errors() {
    for args in [
        &["render", "--diff", "d.png"][..],
        &["render", "--reference", "--error"],
        &["render", "--reference-exact", "--error"],
        &["render", "--reference", "--reference-exact"],
    ] {
        let (ok, _, err) = curvipeel(args);
        assert!(!ok, "{args:?} succeeded");
        assert!(
            err.contains("--error") || err.contains("--reference"),
            "{args:?}: {err}"
        );
    }
}
