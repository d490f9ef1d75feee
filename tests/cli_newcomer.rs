//! What a new user meets first: `render` with no argument renders Table 1's
//! row (a), Blunt Fin, downloaded into an empty cache on first use, and prints
//! its statistics beside the published ones; a wrong `--dataset` names every
//! accepted name once; every `--data-dir` help says the same, true lookup
//! order. Needs EGL + Mesa: fails loudly when missing.

mod common;

use curvipeel::published::{self, View};
use std::path::Path;
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_curvipeel");

/// Runs the binary in `cwd` as on a fresh clone: no `$CURVIPEEL_DATA_DIR`,
/// an empty user cache in `cwd`, the data downloaded on first use from a
/// loopback server (the network stays out of the tests): (success, stdout,
/// stderr).
fn curvipeel(cwd: &Path, args: &[&str]) -> (bool, String, String) {
    let out = Command::new(BIN)
        .args(args)
        .current_dir(cwd)
        .env_remove("CURVIPEEL_DATA_DIR")
        .env("XDG_CACHE_HOME", cwd.join("xdg-cache"))
        .env("CURVIPEEL_DATA_URL", common::data_server().url())
        .output()
        .expect("runs the binary");
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// The two numbers of a "name   this-run   paper" line of the printout's
/// comparison table (the lines after its "Table 1" heading).
fn compared(stdout: &str, name: &str) -> (String, String) {
    let line = stdout
        .lines()
        .skip_while(|l| !l.starts_with("Table 1"))
        .find(|l| l.starts_with(name))
        .unwrap_or_else(|| panic!("no {name:?} line in:\n{stdout}"));
    let w: Vec<&str> = line.split_whitespace().collect();
    (w[w.len() - 2].to_string(), w[w.len() - 1].to_string())
}

#[test]
fn render_without_arguments_is_blunt_fin_beside_table_1() {
    let dir = common::scratch_dir("newcomer_default");
    let (ok, out, err) = curvipeel(&dir, &["render", "--stats", "stats.json"]);
    assert!(ok, "{err}");
    assert!(out.contains("grid             Blunt Fin"), "{out}");
    assert!(out.contains("Table 1 (a) Blunt Fin"), "{out}");
    assert!(dir.join("curvipeel.png").is_file(), "the default --out");
    let stats: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("stats.json")).unwrap()).unwrap();
    let row = published::table1().unwrap().row(View::A).unwrap().clone();
    // This run's column is the frame's own statistics; the paper's column is
    // the published row, verbatim.
    let (ours, paper) = compared(&out, "iterations");
    assert_eq!(ours, stats["iterations"].to_string());
    assert_eq!(paper, row.iterations.to_string());
    let (ours, paper) = compared(&out, "rendered cells");
    assert_eq!(ours, stats["rendered_cells"].to_string());
    assert_eq!(paper, row.rendered_cells.to_string());
    // The second reading adds the entry passes' render lists (Figure 6 rows
    // 3 and 9), each the outer cells: Blunt Fin's 40×32×32 nodes have
    // 39×31×31 cells, of which 37×29×29 touch no boundary (closed form).
    let outer = 39 * 31 * 31 - 37 * 29 * 29;
    let (with_entry, paper) = compared(&out, "  + entry passes' cells");
    assert_eq!(
        with_entry,
        (stats["rendered_cells"].as_u64().unwrap() + 2 * outer).to_string()
    );
    assert_eq!(paper, row.rendered_cells.to_string());
    assert_eq!(
        compared(&out, "sample distance").1,
        row.sample_distance.to_string()
    );
    // Table 1's 75 iterations: the README's measured 75 (this project's
    // reconstruction of view (a) is made to reach it; see reference/views/).
    assert_eq!(stats["iterations"], 75, "{out}");
}

#[test]
fn a_changed_setup_is_not_compared_and_says_why() {
    let dir = common::scratch_dir("newcomer_changed");
    let (ok, out, err) = curvipeel(&dir, &["render", "--size", "32", "--zoom", "2"]);
    assert!(ok, "{err}");
    assert!(
        out.contains("Table 1 (a) Blunt Fin: not compared, --zoom, --size changed"),
        "{out}"
    );
    // The synthetic shell is no Table 1 row: nothing published printed.
    let (ok, out, err) = curvipeel(&dir, &["render", "--dataset", "shell", "--size", "32"]);
    assert!(ok, "{err}");
    assert!(
        out.contains("synthetic curved shell") && !out.contains("Table 1"),
        "{out}"
    );
}

#[test]
fn an_unknown_dataset_lists_every_name_once() {
    let dir = common::scratch_dir("newcomer_nope");
    let (ok, _, err) = curvipeel(&dir, &["render", "--dataset", "nope"]);
    assert!(!ok);
    assert_eq!(err.matches("expected").count(), 1, "{err}");
    assert_eq!(err.matches("found").count(), 1, "{err}");
    assert_eq!(err.matches("found \"nope\"").count(), 1, "{err}");
    // Each name as a name (followed by a space or a comma), once.
    for name in ["bluntfin", "post", "neghip", "deltawing", "shell"] {
        let as_name = err
            .match_indices(name)
            .filter(|(at, _)| matches!(err.as_bytes().get(at + name.len()), Some(b' ' | b',')));
        assert_eq!(as_name.count(), 1, "{name:?} in: {err}");
    }
}

#[test]
fn function_on_a_synthetic_scene_is_refused() {
    let dir = common::scratch_dir("newcomer_function");
    let (ok, _, err) = curvipeel(&dir, &["render", "--dataset", "shell", "--function", "100"]);
    assert!(!ok);
    assert!(
        err.contains("--function") && err.contains("synthetic scene shell"),
        "{err}"
    );
}

#[test]
fn every_data_dir_help_is_the_one_true_text() {
    let dir = common::scratch_dir("newcomer_help");
    let text = curvipeel::grid::datasets::DATA_DIR_HELP;
    for cmd in [
        "render",
        "table1",
        "table2",
        "sweep",
        "steps",
        "figure3",
        "figure4",
        "figure10",
        "error-vs-time",
        "trace",
        "view",
        "data",
    ] {
        let (ok, out, err) = curvipeel(&dir, &[cmd, "--help"]);
        assert!(ok, "{cmd}: {err}");
        // clap re-wraps long help; compare with whitespace normalised.
        let flat = out.split_whitespace().collect::<Vec<_>>().join(" ");
        assert!(
            flat.contains(text),
            "{cmd} --help lacks the --data-dir text:\n{out}"
        );
    }
}

#[test]
fn the_shared_layout_with_one_folder_per_dataset_still_loads() {
    // The benchmark scripts pass a data directory laid out as bluntfin/,
    // post/, neghip/: built here from the files the lookup found.
    use curvipeel::grid::datasets::{self, Dataset};
    let dir = common::scratch_dir("newcomer_nested");
    for d in Dataset::all() {
        for f in d.files() {
            let to = dir.join(f.nested);
            std::fs::create_dir_all(to.parent().unwrap()).unwrap();
            std::fs::copy(common::data_file(d, f.flat), &to).unwrap();
        }
    }
    for d in Dataset::all() {
        let nested = datasets::load(d, &datasets::DataLookup::folder(&dir)).unwrap();
        let flat = datasets::load(d, &common::data()).unwrap();
        assert_eq!(nested.positions(), flat.positions(), "{d}");
        assert_eq!(nested.scalars(), flat.scalars(), "{d}");
    }
}
