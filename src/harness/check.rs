//! The regression mode of `table1 --check` and `stress --check`: each row's
//! (or stress case's) iterations and rendered cells against a bound around
//! the value recorded for this project's view, with the published value
//! beside it (Table 1's rows (b) and (c) differ from the paper by design:
//! reconstructed views, a synthetic stand-in; reference/views/README.md).
//!
//! The records are `reference/table1_recorded.json` and
//! `reference/stress_recorded.json`. Each holds, per row, the value this
//! project renders at its own view on llvmpipe (`recorded`), the bound
//! `[low, high]`, and the measurements the bound comes from (`spread`):
//! the same frame on llvmpipe and on softpipe (`--rasterizer`), at the
//! recorded view and at views turned 1° and 2° in azimuth and 1° in
//! elevation. The bound is the smallest and the largest count of that
//! spread, so it holds the recorded value on both rasterisers and whatever
//! a degree or two of camera does to the counts, and no more; a run whose
//! GL loop departs from the exact schedule oracle's iterations on the same
//! view by more than 2 % (a defect of the loop, which the check is there
//! to catch) is listed with why it is `excluded`. A test
//! (`bounds_are_the_measured_spread`) keeps every bound equal to its
//! spread.

use crate::error::{Error, Result};
use serde::Deserialize;

/// The embedded records.
pub const TABLE1_RECORDED: &str = include_str!("../../reference/table1_recorded.json");
pub const STRESS_RECORDED: &str = include_str!("../../reference/stress_recorded.json");

/// A recorded count and the bound around it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct Bound {
    pub recorded: usize,
    pub low: usize,
    pub high: usize,
}

impl Bound {
    pub fn holds(&self, value: usize) -> bool {
        (self.low..=self.high).contains(&value)
    }
}

/// One measurement of the spread.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Spread {
    pub rasterizer: String,
    /// "recorded", "azimuth -2", "elevation 1", …
    pub view: String,
    pub iterations: usize,
    pub rendered_cells: usize,
    /// The exact schedule oracle's iterations on the same view, where
    /// measured (Table 1: `render --reference`).
    #[serde(default)]
    pub oracle_iterations: Option<usize>,
    /// Why it does not count towards the bound (a defect of the loop).
    #[serde(default)]
    pub excluded: Option<String>,
}

impl Spread {
    /// The rule for `excluded`: the GL loop's iterations depart from the
    /// oracle's by more than 2 % (the measured runs are within one
    /// iteration of it, but one that took twice as many).
    pub fn departs_from_the_oracle(&self) -> bool {
        self.oracle_iterations
            .is_some_and(|o| self.iterations.abs_diff(o) as f64 > 0.02 * o as f64)
    }
}

/// One row (Table 1: its letter; stress: the case's name).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RecordedRow {
    pub name: String,
    pub iterations: Bound,
    pub rendered_cells: Bound,
    pub spread: Vec<Spread>,
}

/// A record file.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Recorded {
    /// Where it came from, for messages.
    #[serde(skip)]
    pub source: &'static str,
    /// The image size the counts were recorded at.
    pub size: usize,
    /// What was measured, how, and on which commit.
    pub notes: Vec<String>,
    pub rows: Vec<RecordedRow>,
}

fn parse(text: &str, source: &'static str) -> Result<Recorded> {
    let mut r: Recorded = serde_json::from_str(text).map_err(|e| {
        Error::format(
            source,
            "{size, notes, rows: [{name, iterations: {recorded, low, high}, rendered_cells, spread}]}",
            e.to_string(),
        )
    })?;
    r.source = source;
    Ok(r)
}

/// reference/table1_recorded.json (rows named by their letter).
pub fn table1_recorded() -> Result<Recorded> {
    parse(TABLE1_RECORDED, "reference/table1_recorded.json")
}

/// reference/stress_recorded.json (rows named as the cases).
pub fn stress_recorded() -> Result<Recorded> {
    parse(STRESS_RECORDED, "reference/stress_recorded.json")
}

/// One count against its bound.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct CheckLine {
    pub row: String,
    pub count: &'static str,
    pub value: usize,
    pub bound: Bound,
    /// The paper's value (Table 1), shown beside.
    pub published: Option<u64>,
    pub within: bool,
}

impl std::fmt::Display for CheckLine {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let b = &self.bound;
        write!(
            f,
            "check {} {} {} {} [{}, {}] around {} recorded",
            self.row,
            self.count,
            self.value,
            if self.within { "within" } else { "OUTSIDE" },
            b.low,
            b.high,
            b.recorded
        )?;
        if let Some(p) = self.published {
            write!(f, " (paper {p})")?;
        }
        Ok(())
    }
}

impl Recorded {
    /// The record, if the frame is the one it was measured on: the same
    /// size and the recorded views (no turn).
    pub fn for_frame(self, size: usize, azimuth: f64, elevation: f64) -> Result<Recorded> {
        if size != self.size {
            return Err(Error::argument(
                "--check",
                format!(
                    "--size {} (the size the counts of {} were recorded at)",
                    self.size, self.source
                ),
                format!("--size {size}"),
            ));
        }
        if azimuth != 0.0 || elevation != 0.0 {
            return Err(Error::argument(
                "--check",
                "the recorded views (no --azimuth or --elevation)",
                format!("--azimuth {azimuth} --elevation {elevation}"),
            ));
        }
        Ok(self)
    }

    /// The lines of row `name` (its iterations, its rendered cells), with
    /// the published values beside where given.
    pub fn check(
        &self,
        name: &str,
        iterations: usize,
        rendered_cells: usize,
        published: Option<(u64, u64)>,
    ) -> Result<Vec<CheckLine>> {
        let row =
            self.rows.iter().find(|r| r.name == name).ok_or_else(|| {
                Error::format(self.source, format!("a recorded row {name}"), "none")
            })?;
        let label = match name.len() {
            1 => format!("({name})"),
            _ => name.to_string(),
        };
        Ok(vec![
            CheckLine {
                row: label.clone(),
                count: "iterations",
                value: iterations,
                bound: row.iterations,
                published: published.map(|p| p.0),
                within: row.iterations.holds(iterations),
            },
            CheckLine {
                row: label,
                count: "rendered cells",
                value: rendered_cells,
                bound: row.rendered_cells,
                published: published.map(|p| p.1),
                within: row.rendered_cells.holds(rendered_cells),
            },
        ])
    }
}

/// Fails naming every count outside its bound.
pub fn outcome(lines: &[CheckLine]) -> Result<()> {
    let out: Vec<String> = lines
        .iter()
        .filter(|l| !l.within)
        .map(|l| {
            format!(
                "{} {} {} outside [{}, {}]",
                l.row, l.count, l.value, l.bound.low, l.bound.high
            )
        })
        .collect();
    match out.is_empty() {
        true => Ok(()),
        false => Err(Error::Other(format!(
            "--check: {} count(s) outside their recorded bounds: {}",
            out.len(),
            out.join("; ")
        ))),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every bound is the smallest and largest count of its spread (the
    /// runs not excluded), holds the recorded value, and the recorded value
    /// is llvmpipe's at the recorded view; an excluded run says why.
    #[test]
    fn bounds_are_the_measured_spread() {
        for r in [table1_recorded().unwrap(), stress_recorded().unwrap()] {
            assert!(!r.rows.is_empty(), "{}", r.source);
            for row in &r.rows {
                let kept: Vec<&Spread> =
                    row.spread.iter().filter(|s| s.excluded.is_none()).collect();
                for (bound, count) in [
                    (
                        row.iterations,
                        kept.iter().map(|s| s.iterations).collect::<Vec<_>>(),
                    ),
                    (
                        row.rendered_cells,
                        kept.iter().map(|s| s.rendered_cells).collect(),
                    ),
                ] {
                    let (low, high) = (count.iter().min(), count.iter().max());
                    assert_eq!(
                        (Some(&bound.low), Some(&bound.high)),
                        (low, high),
                        "{} {}: {bound:?}",
                        r.source,
                        row.name
                    );
                    assert!(bound.holds(bound.recorded), "{}", row.name);
                }
                let recorded = row
                    .spread
                    .iter()
                    .find(|s| s.rasterizer == "llvmpipe" && s.view == "recorded")
                    .unwrap_or_else(|| {
                        panic!("{}: no llvmpipe run at the recorded view", row.name)
                    });
                assert_eq!(
                    (recorded.iterations, recorded.rendered_cells),
                    (row.iterations.recorded, row.rendered_cells.recorded),
                    "{}",
                    row.name
                );
                // Both rasterisers at the recorded view are in the spread.
                assert!(row
                    .spread
                    .iter()
                    .any(|s| s.rasterizer == "softpipe" && s.view == "recorded"));
                // Excluded exactly where the loop departs from the oracle.
                for s in &row.spread {
                    assert_eq!(s.excluded.is_some(), s.departs_from_the_oracle(), "{s:?}");
                    assert!(s.excluded.as_ref().is_none_or(|w| !w.is_empty()));
                }
            }
        }
    }

    /// A count outside its bound fails, naming the row, the value and the
    /// bound; the published value is shown beside.
    #[test]
    fn a_count_outside_its_bound_names_the_row_value_and_bound() {
        let r = table1_recorded().unwrap();
        let row = r.rows.iter().find(|row| row.name == "a").unwrap();
        let a = &row.iterations;
        let cells = row.rendered_cells.recorded;
        let lines = r.check("a", a.high + 1, cells, Some((75, 48_275))).unwrap();
        assert!(!lines[0].within && lines[1].within);
        let text = lines[0].to_string();
        assert!(
            text.contains("(a) iterations") && text.contains("OUTSIDE"),
            "{text}"
        );
        assert!(text.contains("(paper 75)"), "{text}");
        let e = outcome(&lines).unwrap_err().to_string();
        assert!(
            e.contains(&format!(
                "(a) iterations {} outside [{}, {}]",
                a.high + 1,
                a.low,
                a.high
            )),
            "{e}"
        );
        assert!(outcome(&lines[1..]).is_ok());
        let e = r.clone().for_frame(128, 0.0, 0.0).unwrap_err().to_string();
        assert!(e.contains("--size 256"), "{e}");
        assert!(r.check("z", 1, 1, None).is_err());
    }
}
