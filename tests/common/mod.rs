//! Helpers shared by the end-to-end tests (each test crate compiles its own
//! copy, hence the `dead_code` allowance).
#![allow(dead_code)]

use curvipeel::grid::datasets::{self, Dataset};
use std::path::PathBuf;

/// The directory with the real datasets (`$CURVIPEEL_DATA_DIR`, else
/// `../shared/data`). Panics — the test fails loudly, never skips — with a
/// message saying where the data goes when any dataset file is missing.
pub fn data_dir() -> PathBuf {
    require_data(datasets::data_dir(None))
}

/// Returns `dir` if every dataset file is in it, else panics saying where
/// the data goes.
pub fn require_data(dir: PathBuf) -> PathBuf {
    for d in Dataset::all() {
        for f in d.files() {
            let p = dir.join(f);
            assert!(
                p.is_file(),
                "test data missing: {} not found. The public Blunt Fin, LOX Post and Neghip \
                 files go in ../shared/data beside the crate (layout and sources: README and \
                 PROVENANCE.md), or point ${} at a directory holding them.",
                p.display(),
                datasets::DATA_DIR_ENV
            );
        }
    }
    dir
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
