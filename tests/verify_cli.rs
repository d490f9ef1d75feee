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

/// `render --literal`: Figure 6's rules and nothing else. On Blunt Fin (the
/// default dataset and view, 256²) the paper's waits deadlock: the run ends
/// with exit status 0 and says at which iteration the loop stopped, why,
/// and how many rays never finished, and no repair ran. The default run of
/// the same view finishes every ray.
#[test]
fn literal_render_reports_its_deadlock_with_numbers() {
    let dir = common::scratch_dir("verify_cli_literal");
    let (png, stats) = (dir.join("lit.png"), dir.join("lit.json"));
    let (png, stats) = (png.to_str().unwrap(), stats.to_str().unwrap());
    let (ok, out, err) = curvipeel(&["render", "--literal", "--out", png, "--stats", stats]);
    assert!(ok, "--literal exits with status 0: {err}");
    let s = json(std::path::Path::new(stats));
    let (iterations, rays) = (
        s["iterations"].as_u64().unwrap(),
        s["rays"].as_u64().unwrap(),
    );
    let unfinished = s["unfinished_rays"].as_u64().unwrap();
    assert_eq!(s["loop_end"]["reason"], "no_progress", "{s}");
    assert_eq!(s["loop_end"]["iteration"].as_u64(), Some(iterations), "{s}");
    assert_eq!(s["loop_end"]["unfinished_rays"].as_u64(), Some(unfinished));
    // Measured: 4,176 of 19,077 rays (22 %) never finish, the loop stops
    // at iteration 72 (the default run takes 75). A tenth is far below
    // that and far above what any repair leaves (0).
    assert!(unfinished * 10 > rays, "{s}");
    assert!(
        out.contains(&format!("stopped at iteration {iterations}")),
        "{out}"
    );
    assert!(
        out.contains(&format!("{unfinished} rays never finished")),
        "{out}"
    );
    // Nothing but the paper's rules ran.
    assert!(s["repairs"].as_str().unwrap().starts_with("none"), "{s}");
    for counter in [
        "edge_tie_passes",
        "deadlocked_rays",
        "cpu_steps",
        "watchdog_steps",
        "stuck_rays",
        "stuck_resolutions",
        "off_grid_rays",
        "reentries",
    ] {
        assert_eq!(s[counter].as_u64(), Some(0), "{counter}: {s}");
    }
    // The same view with the default repairs: every ray finishes.
    let (ok, out, err) = curvipeel(&["render", "--out", png, "--stats", stats]);
    assert!(ok, "{err}");
    let s = json(std::path::Path::new(stats));
    assert_eq!(s["loop_end"]["reason"], "finished", "{s}");
    assert_eq!(s["unfinished_rays"].as_u64(), Some(0), "{s}");
    assert!(s["edge_tie_passes"].as_u64().unwrap() > 0, "{s}");
    assert!(
        out.contains("repairs          edge-ties, wait-cycles, cpu-step, watchdog, no-progress"),
        "{out}"
    );
}

/// `--repairs` takes a list; a bad name, or both --literal and --repairs,
/// is a clear error naming the flag; the statistics name what ran.
#[test]
fn repairs_are_chosen_by_name() {
    let dir = common::scratch_dir("verify_cli_repairs");
    let (png, stats) = (dir.join("r.png"), dir.join("r.json"));
    let (png, stats) = (png.to_str().unwrap(), stats.to_str().unwrap());
    let size = ["--dataset", "shell", "--size", "64x48"];
    let (ok, _, err) = curvipeel(&[
        "render",
        "--repairs",
        "edge-ties,magic",
        "--out",
        png,
        size[0],
        size[1],
        size[2],
        size[3],
    ]);
    assert!(!ok);
    assert!(
        err.contains("--repairs") && err.contains("magic") && err.contains("wait-cycles"),
        "{err}"
    );
    let (ok, _, err) = curvipeel(&["render", "--literal", "--repairs", "all", "--out", png]);
    assert!(!ok);
    assert!(
        err.contains("--literal") && err.contains("--repairs"),
        "{err}"
    );
    let (ok, _, err) = curvipeel(&[
        "render",
        "--repairs",
        "edge-ties, wait-cycles",
        "--out",
        png,
        "--stats",
        stats,
        size[0],
        size[1],
        size[2],
        size[3],
    ]);
    assert!(ok, "{err}");
    let s = json(std::path::Path::new(stats));
    assert_eq!(s["repairs"], "edge-ties, wait-cycles", "{s}");
    assert_eq!(s["cpu_steps"].as_u64(), Some(0), "{s}");
}

/// `--reference` says whose each count is and which re-entry rule it took:
/// the GL run's (§3.2's first and farthest entry by default, every entry
/// with the every-reentry repair).
#[test]
fn the_reference_says_whose_counts_it_prints() {
    let dir = common::scratch_dir("verify_cli_whose");
    let (png, stats) = (dir.join("w.png"), dir.join("w.json"));
    let (png, stats) = (png.to_str().unwrap(), stats.to_str().unwrap());
    let size = ["--dataset", "shell", "--size", "64x48"];
    for (extra, rule) in [
        (None, "the first and the farthest entry"),
        (Some("all"), "every entry"),
    ] {
        let mut args = vec!["render", "--reference", "--out", png, "--stats", stats];
        args.extend(size);
        if let Some(r) = extra {
            args.extend(["--repairs", r]);
        }
        let (ok, out, err) = curvipeel(&args);
        assert!(ok, "{err}");
        assert!(
            out.contains("iterations")
                && out.contains("(oracle: the GL loop predicted on the reference's paths)"),
            "{out}"
        );
        assert!(out.contains("with re-entry; reference)"), "{out}");
        let s = json(std::path::Path::new(stats));
        assert!(s["pipeline"].as_str().unwrap().contains(rule), "{s}");
    }
}

/// `render --replay`: the frame's GL and CPU parts, each alone, printed
/// and in the stats JSON; zero rounds and the CPU reference (which has no
/// GL part) are refused naming the flag, with a non-zero exit.
#[test]
fn render_with_the_replays() {
    let dir = common::scratch_dir("verify_cli_replay");
    let (png, stats) = (dir.join("r.png"), dir.join("r.json"));
    let (png, stats) = (png.to_str().unwrap(), stats.to_str().unwrap());
    let shell = ["--dataset", "shell", "--size", "32"];
    let (ok, out, err) = curvipeel(&[
        "render", "--replay", "--out", png, "--stats", stats, shell[0], shell[1], shell[2],
        shell[3],
    ]);
    assert!(ok, "{err}");
    assert!(
        out.contains("GL alone") && out.contains("CPU alone"),
        "{out}"
    );
    let s = json(std::path::Path::new(stats));
    assert_eq!(s["replay"]["rounds"], 1, "{s}");
    assert!(s["replay"]["gl_alone_s"].as_f64().unwrap() > 0.0, "{s}");
    assert!(s["replay"]["cpu_alone_s"].as_f64().unwrap() > 0.0, "{s}");
    for extra in [&["--replay", "0"][..], &["--replay", "--reference"][..]] {
        let mut args = vec!["render", "--out", png];
        args.extend_from_slice(extra);
        args.extend_from_slice(&shell);
        let (ok, _, err) = curvipeel(&args);
        assert!(!ok, "{extra:?} was accepted");
        assert!(err.contains("--replay"), "{extra:?}: {err}");
    }
}
