//! §4 results harness: what regenerates the paper's tables and figures.
//!
//! - [`table2`]: Table 2 (datasets, grid type, cells) from the files;
//! - [`published`]: the paper's Table 1 (embedded) and the per-view files
//!   in `reference/` (camera, transfer function) that reproduce it;
//! - [`report`]: tables as CSV and Markdown, and the `index.md` of a run;
//! - [`plot`]: PNG plots (Figure 12, error against run time).
//!
//! The commands that drive the renderer (`table1`, `sweep`, `steps`,
//! `figure3/4/10`, `error-vs-time`) build on these.

pub mod plot;
pub mod published;
pub mod report;
pub mod stress;
pub mod table2;
