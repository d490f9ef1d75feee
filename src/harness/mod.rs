//! §4 results harness: what regenerates the paper's tables and figures.
//!
//! - [`table2`]: Table 2 (datasets, grid type, cells) from the files;
//! - the paper's published numbers it compares with: `crate::published`;
//! - [`views`]: the four Table 1 / Figure 10 views, loaded and ready;
//! - [`fit_view`]: which views give Table 1's published iterations and
//!   rendered cells (`fit-view`); [`fitted`]: what it found, recorded;
//! - [`table1`]: Table 1 measured beside the published values, with error
//!   against the exact reference;
//! - [`sweep`]: Figure 12, a 360° rotation (time and cells per frame);
//! - [`steps`]: Figure 9, remaining cells and accumulated image;
//! - [`figures`]: Figures 3 (re-entry), 4 (the passes) and 10 (the views);
//! - [`error_vs_time`]: error against run time over the precision knobs;
//! - [`report`]: tables as CSV and Markdown, and the `index.md` of a run;
//! - [`index`]: stitches the sections of a run into one `index.md`;
//! - [`plot`]: PNG plots (Figure 12, error against run time);
//! - [`trace`]: one frame iteration by iteration, for teaching (IDs, depth,
//!   cells, ray states, image; JSON; the walkthrough's worked example);
//! - [`view`]: a window on the trace (X11, GLX), to step through a frame;
//! - [`stress`]: the stiff and extreme cases of reference/stability.md against the reference.
//! - [`fuzz`]: a seeded mutation fuzzer for every input format (`curvipeel fuzz`).
//! - [`check`]: the regression mode of `table1 --check` and `stress --check`.
//!
//! The harness is the cargo feature `harness`; [`plot`], [`sweep`] and
//! [`error_vs_time`] come with `plots` (plotters), [`view`] with `view`
//! (winit, glutin).

pub mod check;
#[cfg(feature = "plots")]
pub mod error_vs_time;
pub mod figures;
pub mod fit_view;
pub mod fitted;
pub mod fuzz;
pub mod index;
#[cfg(feature = "plots")]
pub mod plot;
pub mod report;
pub mod seam_cost;
pub mod steps;
pub mod stress;
#[cfg(feature = "plots")]
pub mod sweep;
pub mod table1;
pub mod table2;
pub mod trace;
#[cfg(feature = "view")]
pub mod view;
pub mod views;
