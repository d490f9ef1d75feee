//! Table 1 from the harness: the table's structure (columns, one row per
//! view, the stand-in labelled), and that the iteration and rendered-cell
//! columns of `curvipeel table1` equal what `curvipeel render --stats`
//! reports for the same configuration — both with the dataset's defaults
//! (`render --dataset bluntfin`, no other flag: the presets ARE the Table 1
//! files) and with the reference files named explicitly.
//!
//! Needs EGL + Mesa and the datasets (through the data lookup, tests/common): fails
//! loudly when either is missing.

mod common;

use curvipeel::frame::{FrameStats, Image, PeelSummary};
use curvipeel::harness::report::Table;
use curvipeel::harness::table1::{self, Table1Measurement, COLUMNS};
use curvipeel::preprocess::seams::SeamMode;
use curvipeel::published::View;
use std::path::Path;
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_curvipeel");
/// Smaller than Table 1's 256² to keep the test fast; the comparison is
/// between two commands at the same size, so any size checks the wiring.
const SIZE: &str = "128";

fn run(args: &[&str]) -> String {
    let out = Command::new(BIN)
        .args(args)
        .env("CURVIPEEL_DATA_DIR", common::data_dir())
        .output()
        .expect("run curvipeel");
    assert!(
        out.status.success(),
        "curvipeel {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

fn stats_of(path: &Path) -> (u64, u64) {
    let text = std::fs::read_to_string(path).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    (
        v["iterations"].as_u64().unwrap(),
        v["rendered_cells"].as_u64().unwrap(),
    )
}

#[test]
fn table1_row_a_equals_render_stats_at_the_same_size() {
    let dir = common::scratch_dir("table1_row_a");
    let out = dir.join("t1");
    let md = run(&[
        "table1",
        "--views",
        "a",
        "--size",
        SIZE,
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(md.contains("| a | (a) Blunt Fin |"), "{md}");
    let t = Table::read_csv(&out.join("table1.csv"), "t1").unwrap();
    assert_eq!(t.header, COLUMNS.to_vec());
    assert_eq!(t.rows.len(), 1);
    assert!(out.join("index.md").is_file() && out.join("a_bluntfin.png").is_file());
    let iterations: u64 = t.column("iterations").unwrap()[0].parse().unwrap();
    let cells: u64 = t.column("rendered_cells").unwrap()[0].parse().unwrap();
    // The published columns are the paper's, verbatim.
    assert_eq!(t.column("paper_iterations").unwrap(), vec!["75"]);
    // The error against the exact reference is a small finite number: the
    // frame is the same model sampled every 0.5 units (an empty or wrong
    // frame has an RMSE of order 0.1).
    let rmse: f64 = t.column("error_rmse").unwrap()[0].parse().unwrap();
    assert!(rmse.is_finite() && rmse < 1e-2, "{rmse}");

    let defaults = dir.join("defaults.json");
    run(&[
        "render",
        "--dataset",
        "bluntfin",
        "--size",
        SIZE,
        "--out",
        dir.join("d.png").to_str().unwrap(),
        "--stats",
        defaults.to_str().unwrap(),
    ]);
    assert_eq!(stats_of(&defaults), (iterations, cells), "render defaults");

    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("reference");
    let explicit = dir.join("explicit.json");
    run(&[
        "render",
        "--dataset",
        "bluntfin",
        "--camera",
        root.join("views/a_bluntfin.json").to_str().unwrap(),
        "--tf",
        root.join("tf/bluntfin.json").to_str().unwrap(),
        "--sample-distance",
        "0.5",
        "--size",
        SIZE,
        "--out",
        dir.join("e.png").to_str().unwrap(),
        "--stats",
        explicit.to_str().unwrap(),
    ]);
    assert_eq!(
        stats_of(&explicit),
        (iterations, cells),
        "render with the files"
    );
}

/// The table built from four (fake) measurements: every column, one row per
/// view in order, the stand-in labelled in its row and in a note, the
/// timing columns marked. No rendering: this checks the table only.
#[test]
fn table1_has_every_column_and_labels_the_stand_in() {
    let rows: Vec<Table1Measurement> = View::ALL
        .iter()
        .map(|&v| Table1Measurement {
            view: v,
            label: format!("({}) {}", v.letter(), v.dataset_name()),
            stats: FrameStats {
                peel: PeelSummary {
                    iterations: 10,
                    rendered_cells: 100,
                    ..Default::default()
                },
                ..Default::default()
            },
            image: Image::new(1, 1),
            error_rmse: 0.0,
            error_max: 0.0,
            reference_s: 0.0,
            seams: SeamMode::On,
            seam_rays: None,
            gl: None,
        })
        .collect();
    let t = table1::table(&rows).unwrap();
    assert_eq!(t.header, COLUMNS.to_vec());
    assert_eq!(t.column("view").unwrap(), vec!["a", "b", "c", "d"]);
    let names = t.column("dataset").unwrap();
    assert!(names[2].contains("stand-in"), "{names:?}");
    assert_eq!(names.iter().filter(|n| n.contains("stand-in")).count(), 1);
    assert!(t.notes.iter().any(|n| n.contains("STAND-IN")));
    let md = t.to_markdown();
    assert!(
        md.contains("time_s †") && md.contains("gl_percent †"),
        "{md}"
    );
    // Deterministic columns survive `without_timings`; timings do not.
    let d = t.without_timings();
    assert_eq!(d.column("iterations").unwrap(), vec!["10"; 4]);
    assert_eq!(d.column("time_s").unwrap(), vec!["—"; 4]);
}

/// The regression mode on row (a) at Table 1's 256²: `--check` prints each
/// count beside its recorded bound and the paper's value and exits 0;
/// `--json` writes every count of the row, the published row and the
/// check. The check refuses a size the counts were not recorded at.
#[test]
fn table1_check_and_json_for_row_a() {
    let dir = common::scratch_dir("table1_check");
    let json = dir.join("t1.json");
    let out = run(&[
        "table1",
        "--views",
        "a",
        "--check",
        "--json",
        json.to_str().unwrap(),
    ]);
    let r = curvipeel::harness::check::table1_recorded().unwrap();
    let a = r.rows.iter().find(|row| row.name == "a").unwrap();
    let line = format!(
        "check (a) iterations 75 within [{}, {}] around 75 recorded (paper 75)",
        a.iterations.low, a.iterations.high
    );
    assert!(out.contains(&line), "{out}");
    assert!(
        out.contains("check (a) rendered cells 35623 within"),
        "{out}"
    );
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let row = &v["rows"][0];
    for count in curvipeel::render::record::COUNTS {
        assert!(row["stats"].get(count).is_some(), "{count} missing");
    }
    assert_eq!(row["stats"]["iterations"], 75);
    assert_eq!(row["paper"]["iterations"], 75);
    assert_eq!(row["check"][0]["within"], true);
    assert_eq!(v["within_bounds"], true);
    assert!(v["gl"]["renderer"].as_str().is_some());

    let refused = Command::new(BIN)
        .args(["table1", "--views", "a", "--check", "--size", "128"])
        .env("CURVIPEEL_DATA_DIR", common::data_dir())
        .output()
        .unwrap();
    assert!(!refused.status.success());
    let err = String::from_utf8_lossy(&refused.stderr);
    assert!(
        err.contains("--check") && err.contains("--size 256"),
        "{err}"
    );
}
