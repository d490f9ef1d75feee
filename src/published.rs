//! The paper's published numbers, and the files in `reference/` that say
//! how each of its Table 1 rows is rendered here.
//!
//! Table 1 ("statistics per view", 256×256, GeForce4 4200 Go) is committed
//! verbatim as `reference/table1_published.json` and embedded in the binary,
//! so `table1` can print it beside the measured values from anywhere. Table
//! 2 (datasets and cell counts) lives beside its own builder in
//! `harness::table2` (`reference/table2.json`).
//!
//! The paper publishes neither cameras nor transfer functions. For each
//! view, `reference/views/<view>_<dataset>.json` (a `CameraSpec`) and
//! `reference/tf/<dataset>.json` (a ParaView preset) are this project's
//! reconstructions of Figure 10; `render --camera … --tf …` reads the same
//! files, so a row of `table1` can be re-rendered by hand. The sample
//! distance of each row is the published one.

use crate::error::{Error, Result};
use crate::grid::deltawing;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// `reference/table1_published.json`, embedded.
pub const TABLE1_JSON: &str = include_str!("../reference/table1_published.json");
/// Where the embedded text came from (for error messages).
const TABLE1_SOURCE: &str = "reference/table1_published.json";

/// One row of the published Table 1. The paper calls its GL time "GPU".
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Table1Row {
    pub view: String,
    pub dataset: String,
    pub time_s: f64,
    pub gpu_s: f64,
    pub gpu_percent: f64,
    pub cpu_s: f64,
    pub cpu_percent: f64,
    pub rendered_cells: u64,
    pub iterations: u64,
    pub sample_distance: f64,
    pub memory_mb: f64,
}

/// The published Table 1 with its source line and notes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Table1 {
    pub source: String,
    pub columns: Vec<String>,
    pub rows: Vec<Table1Row>,
    pub notes: Vec<String>,
}

impl Table1 {
    /// The row of a view.
    pub fn row(&self, view: View) -> Result<&Table1Row> {
        self.rows
            .iter()
            .find(|r| r.view == view.letter())
            .ok_or_else(|| {
                Error::format(
                    TABLE1_SOURCE,
                    format!("a row for view ({})", view.letter()),
                    "none",
                )
            })
    }
}

/// Parses the embedded Table 1 and checks it against the views it must
/// hold: (a)–(d), each with the dataset the paper names.
pub fn table1() -> Result<Table1> {
    let t: Table1 = serde_json::from_str(TABLE1_JSON).map_err(|e| {
        Error::format(
            TABLE1_SOURCE,
            "the published Table 1 as {source, columns, rows: [{view, dataset, time_s, …}], notes}",
            e.to_string(),
        )
    })?;
    for v in View::ALL {
        let r = t.row(v)?;
        if r.dataset != v.dataset_key() {
            return Err(Error::format(
                TABLE1_SOURCE,
                format!("view ({}) on dataset {}", v.letter(), v.dataset_key()),
                r.dataset.clone(),
            ));
        }
    }
    Ok(t)
}

/// A view of Table 1 / Figure 10.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum View {
    /// (a) Blunt Fin.
    A,
    /// (b) Liquid Oxygen Post.
    B,
    /// (c) Delta Wing — rendered on the synthetic stand-in.
    C,
    /// (d) Neghip.
    D,
}

impl View {
    pub const ALL: [View; 4] = [View::A, View::B, View::C, View::D];

    pub fn letter(self) -> &'static str {
        match self {
            View::A => "a",
            View::B => "b",
            View::C => "c",
            View::D => "d",
        }
    }

    /// The dataset key (`render --dataset`, file names).
    pub fn dataset_key(self) -> &'static str {
        match self {
            View::A => "bluntfin",
            View::B => "post",
            View::C => deltawing::KEY,
            View::D => "neghip",
        }
    }

    /// The dataset's name as every output shows it. View (c) is rendered on
    /// the synthetic stand-in, and its name says so.
    pub fn dataset_name(self) -> &'static str {
        match self {
            View::A => "Blunt Fin",
            View::B => "Liquid Oxygen Post",
            View::C => deltawing::NAME,
            View::D => "Neghip",
        }
    }

    /// Whether the row is rendered on a stand-in instead of the real data.
    pub fn is_stand_in(self) -> bool {
        self == View::C
    }

    /// `reference/views/<view>_<dataset>.json`, relative to the reference folder.
    pub fn camera_file(self) -> PathBuf {
        PathBuf::from(format!(
            "views/{}_{}.json",
            self.letter(),
            self.dataset_key()
        ))
    }

    /// `reference/tf/<dataset>.json`, relative to the reference folder.
    pub fn transfer_function_file(self) -> PathBuf {
        PathBuf::from(format!("tf/{}.json", self.dataset_key()))
    }

    /// Parses "a".."d" (also "(a)").
    pub fn parse(s: &str) -> Result<View> {
        let k = s
            .trim()
            .trim_start_matches('(')
            .trim_end_matches(')')
            .to_ascii_lowercase();
        View::ALL
            .into_iter()
            .find(|v| v.letter() == k)
            .ok_or_else(|| Error::setting("view", "one of a, b, c, d (Table 1)", s))
    }
}

/// Environment variable naming the reference folder.
pub const REFERENCE_DIR_ENV: &str = "CURVIPEEL_REFERENCE_DIR";

/// The reference folder: `$CURVIPEEL_REFERENCE_DIR`, else `./reference` if
/// it exists, else the crate's own `reference/` (compile time).
pub fn reference_dir() -> PathBuf {
    if let Some(e) = std::env::var_os(REFERENCE_DIR_ENV).filter(|e| !e.is_empty()) {
        return PathBuf::from(e);
    }
    let here = Path::new("reference");
    if here.join("views").is_dir() {
        return here.to_path_buf();
    }
    Path::new(env!("CARGO_MANIFEST_DIR")).join("reference")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table1_has_the_papers_rows() {
        let t = table1().unwrap();
        assert_eq!(t.rows.len(), 4);
        // Spot values copied from the paper's Table 1 by hand: a wrong
        // column mapping in the JSON would break one of these.
        let d = t.row(View::D).unwrap();
        assert_eq!((d.iterations, d.rendered_cells), (184, 1_016_262));
        let a = t.row(View::A).unwrap();
        assert_eq!((a.iterations, a.sample_distance), (75, 0.5));
        assert_eq!(t.row(View::C).unwrap().memory_mb, 12.44);
    }

    #[test]
    fn published_percentages_add_up() {
        // GPU% + CPU% = 100 and GPU s + CPU s = time, to the paper's
        // rounding (0.1 % and 0.01 s): checks the transcription.
        for r in table1().unwrap().rows {
            assert!(
                (r.gpu_percent + r.cpu_percent - 100.0).abs() < 0.11,
                "{r:?}"
            );
            assert!((r.gpu_s + r.cpu_s - r.time_s).abs() < 0.011, "{r:?}");
        }
    }

    #[test]
    fn view_c_is_labelled_a_stand_in() {
        assert!(View::C.is_stand_in());
        assert!(View::C.dataset_name().contains("stand-in"));
        assert!(View::ALL.iter().filter(|v| v.is_stand_in()).count() == 1);
        assert_eq!(View::parse("(c)").unwrap(), View::C);
        assert!(View::parse("e")
            .unwrap_err()
            .to_string()
            .starts_with("view:"));
    }
}
