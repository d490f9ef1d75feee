//! Tables and the index of the results harness: CSV files, Markdown tables
//! and the `index.md` that shows every table and image of a run.
//!
//! A [`Table`] is a header and rows of strings, plus the names of its
//! *timing columns*: values measured with a clock (seconds, percentages of
//! time, frames per second), which change from run to run. Every other
//! column must come out the same, bit for bit, whenever the inputs are the
//! same (iterations, rendered cells, errors, memory of the data structures,
//! …), and [`Table::without_timings`] gives the part of a table that a test
//! can compare across runs. Markdown marks timing columns with a dagger (†)
//! and says so under the table; CSV headers stay plain names.
//!
//! Nothing here writes a date, a host name or a path outside the output
//! folder: the index of two runs differs only in timing cells.

use crate::error::{Error, Result};
use serde::Serialize;
use std::path::{Component, Path, PathBuf};

/// Marker of a timing column in Markdown headers.
pub const TIMING_MARK: &str = "†";

/// A table of strings with named columns.
#[derive(Clone, Debug, PartialEq)]
pub struct Table {
    pub title: String,
    pub header: Vec<String>,
    pub rows: Vec<Vec<String>>,
    /// Names (from `header`) of the columns measured with a clock.
    pub timing_columns: Vec<String>,
    /// Sentences printed under the table (sources, caveats, stand-ins).
    pub notes: Vec<String>,
}

impl Table {
    pub fn new<S: Into<String>>(
        title: impl Into<String>,
        header: impl IntoIterator<Item = S>,
    ) -> Table {
        Table {
            title: title.into(),
            header: header.into_iter().map(Into::into).collect(),
            rows: Vec::new(),
            timing_columns: Vec::new(),
            notes: Vec::new(),
        }
    }

    /// A table from serializable records (structs of plain fields): the
    /// header is the field names, each record a row, written the way the
    /// `csv` crate writes them (floats in Rust's shortest round-trip form,
    /// `None` as an empty cell).
    pub fn from_records<T: Serialize>(title: impl Into<String>, records: &[T]) -> Result<Table> {
        let title = title.into();
        let fail =
            |e: csv::Error| Error::Other(format!("table \"{title}\": cannot serialize a row: {e}"));
        let mut writer = csv::Writer::from_writer(Vec::new());
        for r in records {
            writer.serialize(r).map_err(fail)?;
        }
        let bytes = writer
            .into_inner()
            .map_err(|e| Error::Other(format!("table \"{title}\": {e}")))?;
        if records.is_empty() {
            return Err(Error::Other(format!(
                "table \"{title}\": no records (the header comes from the first one)"
            )));
        }
        let mut reader = csv::Reader::from_reader(bytes.as_slice());
        let header = reader
            .headers()
            .map_err(fail)?
            .iter()
            .map(str::to_string)
            .collect();
        let rows = reader
            .records()
            .map(|r| r.map(|r| r.iter().map(str::to_string).collect()))
            .collect::<std::result::Result<Vec<Vec<String>>, _>>()
            .map_err(fail)?;
        Ok(Table {
            title,
            header,
            rows,
            timing_columns: Vec::new(),
            notes: Vec::new(),
        })
    }

    /// Appends a row; it must have one cell per column.
    pub fn push_row<S: Into<String>>(&mut self, row: impl IntoIterator<Item = S>) -> Result<()> {
        let row: Vec<String> = row.into_iter().map(Into::into).collect();
        if row.len() != self.header.len() {
            return Err(Error::Other(format!(
                "table \"{}\": expected {} cells per row ({}), found {}",
                self.title,
                self.header.len(),
                self.header.join(", "),
                row.len()
            )));
        }
        self.rows.push(row);
        Ok(())
    }

    /// Index of the column called `name`.
    pub fn column_index(&self, name: &str) -> Result<usize> {
        self.header.iter().position(|h| h == name).ok_or_else(|| {
            Error::Other(format!(
                "table \"{}\": expected a column \"{name}\", found only {}",
                self.title,
                self.header.join(", ")
            ))
        })
    }

    /// The cells of column `name`, top to bottom.
    pub fn column(&self, name: &str) -> Result<Vec<&str>> {
        let c = self.column_index(name)?;
        Ok(self.rows.iter().map(|r| r[c].as_str()).collect())
    }

    /// Declares columns as timings (they must exist).
    pub fn with_timing_columns(mut self, names: &[&str]) -> Result<Table> {
        for n in names {
            self.column_index(n)?;
            if !self.timing_columns.iter().any(|t| t == n) {
                self.timing_columns.push(n.to_string());
            }
        }
        Ok(self)
    }

    pub fn with_note(mut self, note: impl Into<String>) -> Table {
        self.notes.push(note.into());
        self
    }

    /// Rewrites the numbers of column `name` with `decimals` digits after
    /// the point (cells that are not numbers, e.g. empty ones, stay).
    pub fn with_precision(mut self, name: &str, decimals: usize) -> Result<Table> {
        let c = self.column_index(name)?;
        for row in &mut self.rows {
            if let Ok(v) = row[c].parse::<f64>() {
                if v.is_finite() {
                    row[c] = format!("{v:.decimals$}");
                }
            }
        }
        Ok(self)
    }

    fn is_timing(&self, column: usize) -> bool {
        self.timing_columns
            .iter()
            .any(|t| *t == self.header[column])
    }

    /// The table with every timing cell replaced by "—": what two runs with
    /// the same inputs must agree on exactly.
    pub fn without_timings(&self) -> Table {
        let mut t = self.clone();
        for row in &mut t.rows {
            for (c, cell) in row.iter_mut().enumerate() {
                if self.is_timing(c) {
                    *cell = "—".to_string();
                }
            }
        }
        t
    }

    /// Writes the table as CSV (header line, then one line per row).
    pub fn write_csv(&self, path: &Path) -> Result<()> {
        create_parent(path)?;
        let io = |e: csv::Error| Error::Other(format!("{}: cannot write CSV: {e}", path.display()));
        let mut w = csv::Writer::from_path(path).map_err(io)?;
        w.write_record(&self.header).map_err(io)?;
        for r in &self.rows {
            w.write_record(r).map_err(io)?;
        }
        w.flush().map_err(|e| Error::io(path, e))
    }

    /// Reads a CSV written by [`Table::write_csv`] (timings and notes are
    /// not stored in CSV; declare them again if needed).
    pub fn read_csv(path: &Path, title: impl Into<String>) -> Result<Table> {
        let bad =
            |e: csv::Error| Error::format(path, "a CSV table with a header line", e.to_string());
        let mut r = csv::Reader::from_path(path).map_err(bad)?;
        let header: Vec<String> = r
            .headers()
            .map_err(bad)?
            .iter()
            .map(str::to_string)
            .collect();
        let mut table = Table::new(title, header);
        for rec in r.records() {
            let rec = rec.map_err(bad)?;
            table
                .push_row(rec.iter())
                .map_err(|e| Error::format(path, "rows as long as the header", e.to_string()))?;
        }
        Ok(table)
    }

    /// The table as GitHub-flavoured Markdown: a pipe table (numeric columns
    /// right-aligned), timing headers marked †, then the notes.
    pub fn to_markdown(&self) -> String {
        let cell = |s: &str| s.replace('|', "\\|").replace(['\n', '\r'], " ");
        let mut out = String::new();
        let header: Vec<String> = self
            .header
            .iter()
            .enumerate()
            .map(|(c, h)| {
                if self.is_timing(c) {
                    format!("{} {TIMING_MARK}", cell(h))
                } else {
                    cell(h)
                }
            })
            .collect();
        out.push_str(&format!("| {} |\n", header.join(" | ")));
        let align: Vec<&str> = (0..self.header.len())
            .map(|c| {
                let mut cells = self
                    .rows
                    .iter()
                    .map(|r| r[c].as_str())
                    .filter(|s| !s.is_empty());
                let numeric =
                    cells.clone().next().is_some() && cells.all(|s| s.parse::<f64>().is_ok());
                if numeric {
                    "---:"
                } else {
                    "---"
                }
            })
            .collect();
        out.push_str(&format!("| {} |\n", align.join(" | ")));
        for r in &self.rows {
            let cells: Vec<String> = r.iter().map(|s| cell(s)).collect();
            out.push_str(&format!("| {} |\n", cells.join(" | ")));
        }
        if !self.timing_columns.is_empty() {
            out.push_str(&format!(
                "\n{TIMING_MARK} measured time: changes from run to run; every other column is deterministic.\n"
            ));
        }
        for n in &self.notes {
            out.push_str(&format!("\n{n}\n"));
        }
        out
    }
}

fn create_parent(path: &Path) -> Result<()> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    }
    Ok(())
}

/// One block of the index.
#[derive(Clone, Debug, PartialEq)]
enum Block {
    Heading(usize, String),
    Text(String),
    Table { table: Table, csv: Option<String> },
    Image { caption: String, path: String },
}

/// The `index.md` of an output folder: headings, text, tables (embedded as
/// Markdown, with a link to their CSV) and images (relative links).
#[derive(Clone, Debug, PartialEq)]
pub struct Index {
    title: String,
    blocks: Vec<Block>,
}

impl Index {
    pub fn new(title: impl Into<String>) -> Index {
        Index {
            title: title.into(),
            blocks: Vec::new(),
        }
    }

    /// A section heading (level 2; `level` 3 for a subsection).
    pub fn heading(&mut self, level: usize, text: impl Into<String>) -> &mut Index {
        self.blocks
            .push(Block::Heading(level.clamp(2, 6), text.into()));
        self
    }

    pub fn text(&mut self, text: impl Into<String>) -> &mut Index {
        self.blocks.push(Block::Text(text.into()));
        self
    }

    /// A table, with the path of its CSV relative to the index (if written).
    pub fn table(&mut self, table: &Table, csv: Option<&str>) -> &mut Index {
        self.blocks.push(Block::Table {
            table: table.clone(),
            csv: csv.map(str::to_string),
        });
        self
    }

    /// An image by its path relative to the index.
    pub fn image(&mut self, caption: impl Into<String>, path: &str) -> &mut Index {
        self.blocks.push(Block::Image {
            caption: caption.into(),
            path: path.to_string(),
        });
        self
    }

    /// Every file the index links to, relative to its folder.
    pub fn links(&self) -> Vec<&str> {
        self.blocks
            .iter()
            .filter_map(|b| match b {
                Block::Table { csv: Some(c), .. } => Some(c.as_str()),
                Block::Image { path, .. } => Some(path.as_str()),
                _ => None,
            })
            .collect()
    }

    /// The Markdown text.
    pub fn render(&self) -> String {
        let mut out = format!("# {}\n", self.title);
        for b in &self.blocks {
            out.push('\n');
            match b {
                Block::Heading(level, t) => out.push_str(&format!("{} {t}\n", "#".repeat(*level))),
                Block::Text(t) => out.push_str(&format!("{}\n", t.trim_end())),
                Block::Table { table, csv } => {
                    out.push_str(&format!("**{}**", table.title));
                    if let Some(c) = csv {
                        out.push_str(&format!(" ([CSV]({}))", link_target(c)));
                    }
                    out.push_str("\n\n");
                    out.push_str(&table.to_markdown());
                }
                Block::Image { caption, path } => {
                    out.push_str(&format!(
                        "![{caption}]({})\n\n*{caption}*\n",
                        link_target(path)
                    ));
                }
            }
        }
        out
    }

    /// Writes `dir/index.md`, after checking that every link is a relative
    /// path inside `dir` to a file that exists (a broken index is an error,
    /// not a page with missing pictures).
    pub fn write(&self, dir: &Path) -> Result<PathBuf> {
        for link in self.links() {
            let rel = Path::new(link);
            let inside = rel
                .components()
                .all(|c| matches!(c, Component::Normal(_) | Component::CurDir));
            if !inside {
                return Err(Error::argument(
                    format!("index link {link:?}"),
                    format!("a path relative to {} without ..", dir.display()),
                    link,
                ));
            }
            if !dir.join(rel).is_file() {
                return Err(Error::format(
                    dir.join(rel),
                    "a file the index links to",
                    "no such file",
                ));
            }
        }
        std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
        let path = dir.join("index.md");
        std::fs::write(&path, self.render()).map_err(|e| Error::io(&path, e))?;
        Ok(path)
    }
}

/// A relative path as a Markdown link target: `/` separators, spaces and
/// parentheses percent-encoded.
fn link_target(path: &str) -> String {
    path.replace('\\', "/")
        .replace(' ', "%20")
        .replace('(', "%28")
        .replace(')', "%29")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn markdown_escapes_pipes_and_aligns_numbers() {
        let mut t = Table::new("t", ["name", "n"]);
        t.push_row(["a|b", "12"]).unwrap();
        t.push_row(["c", ""]).unwrap();
        let md = t.to_markdown();
        assert!(md.contains("| a\\|b | 12 |"), "{md}");
        assert!(md.contains("| --- | ---: |"), "{md}");
    }

    #[test]
    fn rows_must_fit_the_header() {
        let mut t = Table::new("t", ["a", "b"]);
        let e = t.push_row(["1"]).unwrap_err().to_string();
        assert!(
            e.contains("expected 2 cells") && e.contains("found 1"),
            "{e}"
        );
    }

    #[test]
    fn timing_columns_must_exist_and_are_blanked() {
        let mut t = Table::new("t", ["view", "time_s"]);
        t.push_row(["a", "1.25"]).unwrap();
        assert!(t.clone().with_timing_columns(&["gl_s"]).is_err());
        let t = t.with_timing_columns(&["time_s"]).unwrap();
        assert_eq!(t.without_timings().rows, vec![vec!["a", "—"]]);
        assert!(t.to_markdown().contains("time_s †"));
    }

    #[test]
    fn precision_rewrites_numbers_only() {
        let mut t = Table::new("t", ["x"]);
        t.push_row(["0.123456"]).unwrap();
        t.push_row(["n/a"]).unwrap();
        let t = t.with_precision("x", 2).unwrap();
        assert_eq!(t.column("x").unwrap(), vec!["0.12", "n/a"]);
    }

    #[test]
    fn index_links_are_relative_and_percent_encoded() {
        let mut i = Index::new("run");
        i.image("Figure 3 (a)", "figure 3/a.png");
        assert!(i.render().contains("](figure%203/a.png)"));
        let mut bad = Index::new("run");
        bad.image("x", "../outside.png");
        let e = bad.write(&std::env::temp_dir()).unwrap_err().to_string();
        assert!(e.contains("without .."), "{e}");
    }
}
