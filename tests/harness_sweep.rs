//! Figure 12 and error-against-time from the harness: the CSV structure,
//! that a sweep is deterministic apart from its timing columns (the same
//! small rotation rendered twice gives the same cells, iterations, oracle
//! counts and rays per frame), and the oracle's column and curve beside the
//! GL's. Blunt Fin at small sizes to stay fast.
//!
//! Needs EGL + Mesa and the datasets (through the data lookup, tests/common): fails
//! loudly when either is missing.

mod common;

use curvipeel::harness::error_vs_time;
use curvipeel::harness::report::Table;
use curvipeel::harness::sweep;
use curvipeel::harness::views::ViewSetup;
use curvipeel::published::View;

fn blunt_fin() -> ViewSetup {
    ViewSetup::load(View::A, &common::data()).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn sweep_is_deterministic_apart_from_timings() {
    let setup = blunt_fin();
    // 3 angles × 2 sizes: enough to see the view and the size change.
    let sizes = [48, 64];
    let run = || sweep::sweep(&setup, &sizes, 120.0, &mut |_| {}).unwrap_or_else(|e| panic!("{e}"));
    let (a, b) = (run(), run());
    let dir = common::scratch_dir("sweep_determinism");
    let ta = sweep::write(&dir, "bf", &a).unwrap();
    let tb = sweep::table("bf", &b).unwrap();
    assert_eq!(ta.without_timings(), tb.without_timings());

    let csv = Table::read_csv(&dir.join("sweep.csv"), "csv").unwrap();
    assert_eq!(csv.header, sweep::COLUMNS.to_vec());
    assert_eq!(csv.rows.len(), 6);
    assert_eq!(csv.column("angle_deg").unwrap()[..3], ["0", "120", "240"]);
    assert!(dir.join("time.png").is_file() && dir.join("cells.png").is_file());
    // Figure 12's iteration curve beside the oracle's: a column and a plot.
    assert!(dir.join("iterations.png").is_file());
    let oracle: Vec<usize> = csv
        .column("oracle_iterations")
        .unwrap()
        .iter()
        .map(|c| c.parse().unwrap_or_else(|e| panic!("{c:?}: {e}")))
        .collect();
    // The oracle is the paper's loop on the exact paths: every frame of
    // Blunt Fin takes some iterations (the grid is 39 × 31 × 31 cells, so at
    // least a few dozen for a view straight through it).
    assert!(oracle.iter().all(|&n| n >= 20), "{oracle:?}");
    for f in &a {
        assert!(sweep::follows_the_oracle(f), "{f:?}");
    }
    let gaps = sweep::oracle_gaps(&a);
    assert_eq!(
        gaps.iter().map(|g| (g.size, g.views)).collect::<Vec<_>>(),
        [(48, 3), (64, 3)]
    );
    // Rotating changes the view: not every frame draws the same cells.
    let cells = csv.column("rendered_cells").unwrap();
    assert!(cells[..3].iter().any(|c| *c != cells[0]), "{cells:?}");
}

#[test]
fn error_vs_time_has_one_row_per_configuration_and_finite_errors() {
    let setup = blunt_fin();
    let study = error_vs_time::Study {
        sizes: vec![32],
        factors: vec![2.0, 0.5],
        frames: 2,
    };
    let points = error_vs_time::sweep(&setup, &study, None, &mut |_| {})
        .unwrap_or_else(|e| panic!("{e}"))
        .points;
    let dir = common::scratch_dir("error_vs_time");
    error_vs_time::write(&dir, "bf", &points).unwrap();
    let csv = Table::read_csv(&dir.join("error_vs_time.csv"), "csv").unwrap();
    assert_eq!(csv.header, error_vs_time::COLUMNS.to_vec());
    // 1 size: 2 sample distances × 3 formats sampled, 3 closed form, 2 of
    // the paper's pipeline, 3 time-only knobs, 3 previews (at 32 px the two
    // at ⅛ of the pixels per side, 4 × 4, are left out).
    assert_eq!(csv.rows.len(), 2 * 3 + 3 + 2 + 3 + 3);
    assert!(dir.join("error_vs_time_32.png").is_file());
    for p in &points {
        // Errors against the exact reference are finite and below 0.1 RMSE
        // (an empty frame against the Blunt Fin's shock is far above).
        assert!(p.rmse.is_finite() && p.rmse < 0.1, "{p:?}");
        assert!(p.time_min_s <= p.time_median_s && p.time_median_s <= p.time_max_s);
    }
    // The time-only knobs give the default frame's image: their errors are
    // the closed form's to the bit (else the sweep relabels them "error").
    let closed = points
        .iter()
        .find(|p| p.curve == "closed form" && p.label == "CF D24 R32F")
        .unwrap();
    let time_only: Vec<_> = points
        .iter()
        .filter(|p| p.curve.starts_with("time only"))
        .collect();
    assert_eq!(time_only.len(), 3);
    for p in time_only {
        assert_eq!(p.changes, error_vs_time::Changes::TimeOnly, "{p:?}");
        assert_eq!(p.rmse, closed.rmse);
    }
    // Sampling changes the error: Δs × 2 is further from the truth than
    // the closed form (the point of the study).
    let coarse = points
        .iter()
        .find(|p| p.curve == "sampled" && p.label == "×2 D24 R32F")
        .unwrap();
    assert!(coarse.rmse > closed.rmse, "{coarse:?} vs {closed:?}");
    // So does a preview: a quarter of the pixels per side, upsampled, is
    // further from the truth than the full frame.
    let quarter = points
        .iter()
        .find(|p| p.curve == "preview" && p.label == "CF D24 R32F 1/4 px")
        .unwrap();
    assert!(quarter.rmse > closed.rmse, "{quarter:?} vs {closed:?}");
    // One sentence per size names what is dominated.
    let f = error_vs_time::findings("bf", &points);
    assert_eq!(f.len(), 1);
    assert!(f[0].contains("configurations are dominated"), "{}", f[0]);
}

/// `error-vs-time` takes any input `render` takes: a `.vts` grid (one of
/// the VTK-written samples), seen through a zoomed preset camera with a
/// transfer function file of its own, at one small size. Its table has
/// every configuration, previews included, and is labelled with the grid.
#[test]
fn error_vs_time_takes_any_render_input() {
    let dir = common::scratch_dir("error_vs_time_vts");
    let tf = dir.join("tf.json");
    std::fs::write(
        &tf,
        r#"{"RGBPoints": [0, 0.2, 0.3, 0.8, 1, 0.9, 0.2, 0.1], "Points": [0, 0, 0.5, 0, 1, 0.6, 0.5, 0]}"#,
    )
    .unwrap();
    let vts = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/vts/b64_none_u32_le.vts"
    );
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_curvipeel"))
        .args(["error-vs-time", "--vts", vts, "--zoom", "1.2", "--tf"])
        .arg(&tf)
        .args(["--sizes", "16", "--factors", "2", "--frames", "2", "--out"])
        .arg(dir.join("out"))
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    let csv = Table::read_csv(&dir.join("out/error_vs_time.csv"), "csv").unwrap();
    // At 16 px two previews keep 8 pixels per side (½, and termination).
    assert_eq!(csv.rows.len(), 3 + 3 + 1 + 3 + 2, "{:?}", csv.rows);
    assert!(stderr.contains("preview"), "{stderr}");
    // A list of datasets goes only with Table 1's views.
    let bad = std::process::Command::new(env!("CARGO_BIN_EXE_curvipeel"))
        .args(["error-vs-time", "--dataset", "bluntfin,post", "--zoom", "2"])
        .output()
        .unwrap();
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("--dataset"));
}
