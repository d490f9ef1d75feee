//! §4, Table 2: the datasets (name, grid type, number of cells), computed from
//! the data files themselves and set beside the published values kept in
//! `reference/table2.json`. Delta Wing could not be obtained: its row says
//! "not available" and never carries a computed number.

use crate::data::DataLookup;
use crate::error::{Error, Result};
use crate::grid::datasets::{self, Dataset};
use crate::grid::plot3d::dims_str;
use serde::{Deserialize, Serialize};

/// The published Table 2, as committed in `reference/table2.json`.
pub const PUBLISHED_JSON: &str = include_str!("../../reference/table2.json");

/// One row of the published table.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
pub struct PublishedRow {
    pub name: String,
    pub grid_type: String,
    pub cells: usize,
    /// The dataset key (`bluntfin|post|neghip`), `null` where no data exists.
    pub dataset: Option<String>,
    /// Why there is no data, for rows without a dataset.
    #[serde(default)]
    pub unavailable: Option<String>,
}

#[derive(Deserialize)]
struct PublishedTable {
    rows: Vec<PublishedRow>,
}

/// The published rows, in the paper's order.
pub fn published() -> Result<Vec<PublishedRow>> {
    serde_json::from_str::<PublishedTable>(PUBLISHED_JSON)
        .map(|t| t.rows)
        .map_err(|e| {
            Error::format(
                "reference/table2.json",
                "the published Table 2 as {rows: [{name, grid_type, cells, dataset}]}",
                e.to_string(),
            )
        })
}

/// One row of Table 2: what the files give beside what the paper prints.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Table2Row {
    pub name: String,
    /// From the file where there is one, else the published type.
    pub grid_type: String,
    pub published_grid_type: String,
    /// (ni−1)(nj−1)(nk−1) from the file; `None` = not available.
    pub cells: Option<usize>,
    pub published_cells: usize,
    pub note: String,
}

/// Builds Table 2 by loading every available dataset through `data`.
pub fn table2(data: &DataLookup) -> Result<Vec<Table2Row>> {
    published()?
        .into_iter()
        .map(|p| {
            let Some(key) = &p.dataset else {
                return Ok(Table2Row {
                    note: format!(
                        "not available: {}",
                        p.unavailable.as_deref().unwrap_or("no data file")
                    ),
                    grid_type: p.grid_type.clone(),
                    published_grid_type: p.grid_type,
                    cells: None,
                    published_cells: p.cells,
                    name: p.name,
                });
            };
            let dataset: Dataset = key.parse().map_err(|e: datasets::UnknownDataset| {
                Error::format(
                    "reference/table2.json",
                    "a dataset key: bluntfin, post or neghip",
                    e.to_string(),
                )
            })?;
            let grid = datasets::load(dataset, data)?;
            let cells = grid.cell_count();
            let grid_type = grid.kind().as_str().to_string();
            let agrees = cells == p.cells && grid_type == p.grid_type;
            let note = format!(
                "{} nodes; {}",
                dims_str(grid.node_dims()),
                if agrees {
                    "matches the paper".to_string()
                } else {
                    format!(
                        "DIFFERS from the paper ({} {} cells published)",
                        p.grid_type,
                        thousands(p.cells)
                    )
                }
            );
            Ok(Table2Row {
                name: p.name,
                grid_type,
                published_grid_type: p.grid_type,
                cells: Some(cells),
                published_cells: p.cells,
                note,
            })
        })
        .collect()
}

/// 250047 → "250,047", the paper's notation.
pub fn thousands(n: usize) -> String {
    let s = n.to_string();
    let mut out = String::new();
    for (i, c) in s.chars().enumerate() {
        if i > 0 && (s.len() - i).is_multiple_of(3) {
            out.push(',');
        }
        out.push(c);
    }
    out
}

/// Table 2 as a Markdown table.
pub fn format_table2(rows: &[Table2Row]) -> String {
    let mut s = String::from(
        "| Name | grid type | number of cells (from the files) | number of cells (published) | note |\n\
         |---|---|---:|---:|---|\n",
    );
    for r in rows {
        s += &format!(
            "| {} | {} | {} | {} | {} |\n",
            r.name,
            r.grid_type,
            r.cells.map_or("not available".to_string(), thousands),
            thousands(r.published_cells),
            r.note
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thousands_separators() {
        assert_eq!(thousands(7), "7");
        assert_eq!(thousands(37479), "37,479");
        assert_eq!(thousands(250047), "250,047");
        assert_eq!(thousands(1000000), "1,000,000");
    }

    #[test]
    fn published_json_parses_with_four_rows() {
        let rows = published().unwrap();
        let names: Vec<_> = rows.iter().map(|r| r.name.as_str()).collect();
        assert_eq!(
            names,
            ["Blunt Fin", "Liquid Oxygen Post", "Delta Wing", "Neghip"]
        );
        assert!(rows[2].dataset.is_none() && rows[2].unavailable.is_some());
    }

    #[test]
    fn not_available_row_prints_no_number() {
        let row = Table2Row {
            name: "Delta Wing".into(),
            grid_type: "curvilinear".into(),
            published_grid_type: "curvilinear".into(),
            cells: None,
            published_cells: 201135,
            note: "not available: x".into(),
        };
        let t = format_table2(&[row]);
        assert!(
            t.contains("| Delta Wing | curvilinear | not available | 201,135 |"),
            "{t}"
        );
    }
}
