//! Tables and index of the harness: CSV round trip, Markdown structure,
//! timing columns, and an index that links only files that exist.

use curvipeel::harness::report::{Index, Table};
use serde::Serialize;
use std::path::PathBuf;

fn dir(name: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join("harness_report")
        .join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A row shaped like Table 1's (the real one is built by `table1`).
#[derive(Serialize)]
struct Row {
    view: &'static str,
    dataset: &'static str,
    time_s: f64,
    iterations: usize,
    rendered_cells: usize,
    error_rmse: Option<f64>,
}

fn rows(time: f64) -> Vec<Row> {
    vec![
        Row {
            view: "a",
            dataset: "Blunt Fin",
            time_s: time,
            iterations: 75,
            rendered_cells: 48275,
            error_rmse: Some(0.0012),
        },
        Row {
            view: "c",
            dataset: "Delta Wing (synthetic stand-in)",
            time_s: 2.0 * time,
            iterations: 204,
            rendered_cells: 140778,
            error_rmse: None,
        },
    ]
}

fn table(time: f64) -> Table {
    Table::from_records("Table 1", &rows(time))
        .unwrap()
        .with_timing_columns(&["time_s"])
        .unwrap()
        .with_note("View (c) is rendered on a synthetic stand-in, not the real Delta Wing.")
}

#[test]
fn records_become_columns_and_survive_a_csv_round_trip() {
    let t = table(1.1);
    assert_eq!(
        t.header,
        [
            "view",
            "dataset",
            "time_s",
            "iterations",
            "rendered_cells",
            "error_rmse"
        ]
    );
    assert_eq!(t.column("iterations").unwrap(), ["75", "204"]);
    // None is an empty cell, not "None" or "null".
    assert_eq!(t.column("error_rmse").unwrap(), ["0.0012", ""]);
    let d = dir("csv");
    let path = d.join("table1.csv");
    t.write_csv(&path).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    assert_eq!(text.lines().count(), 3, "{text}");
    assert!(
        text.starts_with("view,dataset,time_s,iterations,rendered_cells,error_rmse\n"),
        "{text}"
    );
    let back = Table::read_csv(&path, "Table 1").unwrap();
    assert_eq!(
        (back.header.clone(), back.rows.clone()),
        (t.header.clone(), t.rows.clone())
    );
}

#[test]
fn markdown_has_one_line_per_row_and_marks_timings() {
    let md = table(1.1).to_markdown();
    let lines: Vec<&str> = md.lines().filter(|l| l.starts_with('|')).collect();
    // Header, alignment row, two data rows; six columns → seven pipes each.
    assert_eq!(lines.len(), 4, "{md}");
    assert!(lines.iter().all(|l| l.matches('|').count() == 7), "{md}");
    assert!(
        lines[0].contains("time_s †") && !lines[0].contains("iterations †"),
        "{md}"
    );
    assert!(
        lines[1].contains("---:"),
        "numeric columns right-aligned: {md}"
    );
    assert!(md.contains("synthetic stand-in"), "{md}");
}

#[test]
fn runs_differ_only_in_timing_columns() {
    let (a, b) = (table(1.1), table(1.7));
    assert_ne!(a, b);
    assert_eq!(a.without_timings(), b.without_timings());
    // A changed deterministic column is still a difference.
    let mut c = table(1.1);
    c.rows[0][3] = "76".into();
    assert_ne!(a.without_timings(), c.without_timings());
}

#[test]
fn index_embeds_tables_and_links_images_relatively() {
    let d = dir("index");
    let t = table(1.1);
    t.write_csv(&d.join("table1.csv")).unwrap();
    std::fs::create_dir_all(d.join("figure10")).unwrap();
    image::RgbImage::new(4, 4)
        .save(d.join("figure10/a.png"))
        .unwrap();
    let mut index = Index::new("curvipeel results");
    index
        .heading(2, "Table 1")
        .table(&t, Some("table1.csv"))
        .heading(2, "Figure 10")
        .image("Figure 10 (a) Blunt Fin", "figure10/a.png");
    let path = index.write(&d).unwrap();
    assert_eq!(path, d.join("index.md"));
    let md = std::fs::read_to_string(&path).unwrap();
    assert!(md.starts_with("# curvipeel results\n"), "{md}");
    assert!(md.contains("([CSV](table1.csv))"), "{md}");
    assert!(
        md.contains("![Figure 10 (a) Blunt Fin](figure10/a.png)"),
        "{md}"
    );
    assert!(md.contains(&t.to_markdown()), "{md}");
    // Same content, same bytes (no date, host or absolute path inside).
    assert_eq!(index.render(), md);
    assert!(!md.contains(d.to_str().unwrap()));
}

#[test]
fn index_with_a_missing_image_is_an_error() {
    let d = dir("missing");
    let mut index = Index::new("r");
    index.image("Figure 4", "figure4/ids.png");
    let e = index.write(&d).unwrap_err().to_string();
    assert!(
        e.contains("figure4/ids.png") && e.contains("no such file"),
        "{e}"
    );
    assert!(!d.join("index.md").exists());
}
