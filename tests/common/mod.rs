//! Helpers shared by the end-to-end tests (each test crate compiles its own
//! copy, hence the `dead_code` allowance).
#![allow(dead_code)]

use curvipeel::grid::datasets::{self, Dataset};
use std::path::PathBuf;

/// The directory with the real datasets (`$CURVIPEEL_DATA_DIR`, else the
/// committed `reference/data/`). Panics — the test fails loudly, never
/// skips — with a message saying where the data goes when any dataset file
/// is missing.
pub fn data_dir() -> PathBuf {
    require_data(datasets::data_dir(None))
}

/// Returns `dir` if every dataset file is in it (either layout), else
/// panics saying where the data goes.
pub fn require_data(dir: PathBuf) -> PathBuf {
    for d in Dataset::all() {
        for &f in d.files() {
            if let Err(e) = datasets::locate(d, f, &dir) {
                panic!(
                    "test data missing: {e}. The public Blunt Fin, LOX Post and Neghip files \
                     are committed in reference/data/ (sources: reference/data/PROVENANCE.md); \
                     ${} points elsewhere.",
                    datasets::DATA_DIR_ENV
                );
            }
        }
    }
    dir
}

/// The path of one dataset file in the data directory (either layout),
/// panicking with where the data goes when it is missing.
pub fn data_file(dataset: Dataset, flat_name: &str) -> PathBuf {
    let dir = data_dir();
    let file = *dataset
        .files()
        .iter()
        .find(|f| f.flat == flat_name)
        .unwrap_or_else(|| panic!("{flat_name} is not a file of {}", dataset.name()));
    datasets::locate(dataset, file, &dir).unwrap_or_else(|e| panic!("{e}"))
}

/// A fresh scratch directory for one test, under the system temp dir.
pub fn scratch_dir(test: &str) -> PathBuf {
    let d = std::env::temp_dir()
        .join(format!("curvipeel-tests-{}", std::process::id()))
        .join(test);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("create scratch dir");
    d
}
