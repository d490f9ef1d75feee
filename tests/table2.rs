//! Table 2 of the paper from the data files: the computed cell counts equal
//! the published ones, the published values equal the paper's text, Delta
//! Wing is "not available", and `curvipeel table2` prints it all.

mod common;

use curvipeel::harness::table2::{self, format_table2, thousands};
use std::path::Path;
use std::process::Command;

#[test]
fn computed_cells_equal_the_published_ones() {
    let rows = table2::table2(&common::data()).unwrap();
    let by_name = |n: &str| {
        rows.iter()
            .find(|r| r.name == n)
            .unwrap_or_else(|| panic!("row {n}"))
    };
    for (name, kind, cells) in [
        ("Blunt Fin", "curvilinear", 37_479),
        ("Liquid Oxygen Post", "curvilinear", 102_675),
        ("Neghip", "rectilinear", 250_047),
    ] {
        let r = by_name(name);
        assert_eq!(r.cells, Some(cells), "{name} cells from the file");
        assert_eq!(r.published_cells, cells, "{name} published cells");
        assert_eq!(
            (r.grid_type.as_str(), r.published_grid_type.as_str()),
            (kind, kind)
        );
        assert!(r.note.contains("matches the paper"), "{name}: {}", r.note);
    }
    let delta = by_name("Delta Wing");
    assert_eq!(
        delta.cells, None,
        "Delta Wing has no data: never a made-up number"
    );
    assert_eq!(delta.published_cells, 201_135);
    assert!(delta.note.starts_with("not available"), "{}", delta.note);

    let md = format_table2(&rows);
    assert!(
        md.contains("| Delta Wing | curvilinear | not available | 201,135 |"),
        "{md}"
    );
    assert!(
        md.contains("| Neghip | rectilinear | 250,047 | 250,047 |"),
        "{md}"
    );
}

/// reference/table2.json must say what the paper says: its Table 2 lines
/// ("Name<TAB>grid type<TAB>number of cells"), quoted verbatim from the
/// paper's text in reference/paper_table2.txt so that a fresh clone checks
/// them with nothing beside it. Where the paper's full text sits beside the
/// crate (../shared/paper, the project's copy), the quote is also checked
/// to be in it, verbatim.
#[test]
fn published_values_are_the_papers_table() {
    let quote = Path::new(env!("CARGO_MANIFEST_DIR")).join("reference/paper_table2.txt");
    let text =
        std::fs::read_to_string(&quote).unwrap_or_else(|e| panic!("{}: {e}", quote.display()));
    let paper = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../shared/paper/parallel-peeling-of-curvilinear-grids.txt");
    match std::fs::read_to_string(&paper) {
        Ok(full) => assert!(
            full.contains(&text),
            "{} is not verbatim in {}",
            quote.display(),
            paper.display()
        ),
        Err(e) => eprintln!(
            "note: {}: {e}; the quote was not compared with the paper's full text",
            paper.display()
        ),
    }
    let start = text
        .find("Name\tgrid type\tnumber of cells")
        .expect("Table 2 header in the paper");
    let table: Vec<&str> = text[start..]
        .lines()
        .skip(1)
        .take_while(|l| !l.trim().is_empty())
        .collect();
    let published = table2::published().unwrap();
    assert_eq!(table.len(), published.len(), "rows in the paper: {table:?}");
    for (line, p) in table.iter().zip(&published) {
        assert_eq!(
            *line,
            format!("{}\t{}\t{}", p.name, p.grid_type, thousands(p.cells)),
            "reference/table2.json row against the paper"
        );
    }
}

#[test]
fn cli_prints_the_table_and_fails_cleanly_without_data() {
    let exe = env!("CARGO_BIN_EXE_curvipeel");
    let out = Command::new(exe)
        .args(["table2", "--data-dir"])
        .arg(common::data_dir())
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "stderr: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    for row in [
        "| Blunt Fin | curvilinear | 37,479 | 37,479 |",
        "| Liquid Oxygen Post | curvilinear | 102,675 | 102,675 |",
        "| Delta Wing | curvilinear | not available | 201,135 |",
        "| Neghip | rectilinear | 250,047 | 250,047 |",
    ] {
        assert!(stdout.contains(row), "missing {row:?} in:\n{stdout}");
    }

    let out = Command::new(exe)
        .args(["table2", "--data-dir", "/no/such/data"])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "stderr: {stderr}");
    assert!(
        stderr.contains("/no/such/data/bluntfin/bluntfinxyz.bin")
            && stderr.contains("no such file"),
        "{stderr}"
    );
    assert!(!stderr.contains("panicked"), "{stderr}");
}
