//! What `fit-view` found for Table 1's rows (a), (b) and (d), as recorded in
//! `reference/views/fitted.json` (embedded): per row, the view the search
//! kept because it is plausible *and* meets the published pair, or, where no
//! plausible view does, the closest plausible view and its distance. How each
//! was found is in reference/views/README.md; `tests/fit_view.rs` re-counts
//! every recorded view with the oracle and the GL loop.

use super::fit_view::{CellReading, ViewParams};
use crate::error::{Error, Result};
use crate::preprocess::seams::SeamMode;
use crate::published::View;
use serde::Deserialize;

/// `reference/views/fitted.json`, embedded.
pub const FITTED_JSON: &str = include_str!("../../reference/views/fitted.json");
const FITTED_SOURCE: &str = "reference/views/fitted.json";

/// How a recorded view relates to the published pair.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    /// Plausible, and meets the pair (iterations exact, cells within 5 %)
    /// under `reading`: kept *because* it meets it (a fitted view).
    Fitted,
    /// No plausible view tried meets the pair: the closest plausible one.
    Closest,
}

/// One row's record.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FittedView {
    pub view: String,
    pub verdict: Verdict,
    /// The reading of "rendered cells" the verdict is under.
    pub reading: String,
    pub azimuth: f64,
    pub elevation: f64,
    pub zoom: f64,
    pub parallel: bool,
    /// Factor on the opacity of the row's reference/tf file
    /// (`fit_view::scale_opacity`; 1: the file as it is).
    pub opacity: f64,
    /// Whether the record's search joined the periodic seam (`fit-view
    /// --seams`; "on" when absent).
    #[serde(default)]
    pub seams: SeamMode,
    /// What the oracle counted at this view when it was recorded.
    pub iterations: usize,
    pub rendered_cells_loop: usize,
    pub rendered_cells_with_entry_passes: usize,
    /// One sentence for `table1`'s notes.
    pub note: String,
}

impl FittedView {
    pub fn params(&self) -> ViewParams {
        ViewParams {
            azimuth: self.azimuth,
            elevation: self.elevation,
            zoom: self.zoom,
            parallel: self.parallel,
        }
    }

    pub fn cell_reading(&self) -> Result<CellReading> {
        match self.reading.as_str() {
            "loop" => Ok(CellReading::Loop),
            "with_entry_passes" => Ok(CellReading::WithEntryPasses),
            other => Err(Error::format(
                FITTED_SOURCE,
                "reading \"loop\" or \"with_entry_passes\"",
                other,
            )),
        }
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FittedFile {
    #[allow(dead_code)]
    source: String,
    rows: Vec<FittedView>,
}

/// The recorded rows, checked: known views, valid readings.
pub fn fitted() -> Result<Vec<FittedView>> {
    let f: FittedFile = serde_json::from_str(FITTED_JSON).map_err(|e| {
        Error::format(
            FITTED_SOURCE,
            "{source, rows: [{view, verdict, reading, azimuth, …, note}]}",
            e.to_string(),
        )
    })?;
    for r in &f.rows {
        View::parse(&r.view)?;
        r.cell_reading()?;
    }
    Ok(f.rows)
}

/// The records of one view (none, or one per transfer function tried).
pub fn fitted_views(view: View) -> Result<Vec<FittedView>> {
    Ok(fitted()?
        .into_iter()
        .filter(|r| r.view == view.letter())
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The embedded file parses, and holds (a), (b) and (d), each with the
    /// reference/tf file as it is (opacity 1) among its records; not (c):
    /// its Delta Wing is a synthetic stand-in.
    #[test]
    fn the_record_holds_rows_a_b_d() {
        let rows = fitted().unwrap();
        let mut letters: Vec<&str> = rows
            .iter()
            .filter(|r| r.opacity == 1.0)
            .map(|r| r.view.as_str())
            .collect();
        letters.sort();
        letters.dedup();
        assert_eq!(letters, ["a", "b", "d"]);
        assert!(rows.iter().all(|r| r.view != "c"));
    }
}
