//! curvipeel: *Parallel Peeling of Curvilinear Grids* (Grimm, Meissner,
//! Kanitsar, Gröller 2004) on the OpenGL pipeline, headless on Mesa.
//!
//! The modules follow the paper:
//!
//! | paper                                   | module                         |
//! |-----------------------------------------|--------------------------------|
//! | the data files (registry, download)     | [`data`]                       |
//! | grid input (datasets, Table 2)          | [`grid`]                       |
//! | §3.1 pre-processing                     | [`preprocess`]                 |
//! | §3.2 entry and re-entry                 | [`peel::entry`]                |
//! | Figure 6 as one loop                    | [`peel::core`]                 |
//! | §3.3 row 17: what a ray sees            | [`peel::rule`]                 |
//! | the repairs outside the paper's rule    | [`peel::repairs`]              |
//! | §3.4 volume integration                 | [`integrate`]                  |
//! | §4 the paper's published numbers        | `published`                    |
//! | §4 results harness (tables, figures)    | [`harness`]                    |
//!
//! GL plumbing (EGL context, shaders, framebuffers) lives apart in [`gl`];
//! the exact CPU reference that tests and error reports measure against is
//! [`reference`]; the exact ray casting it shares with the GL renderer's CPU
//! step is [`raycast`]. The `render` command's orchestration (renderer
//! choice, reference, error, frames) is the library's `render` module; the
//! CLI (`src/cli/`, called from `main.rs`) only parses flags, calls these
//! and prints. The README maps the paper to the code in more detail.
//!
//! Cargo features add the front ends' parts (`Cargo.toml` says what each
//! brings in): `harness` (the results harness, [`harness`]), `plots` (its
//! plots), `view` (the window), `download` (fetching a missing data file)
//! and `cli` (the command, all of them). `--no-default-features` builds
//! the renderer library alone: grid input, pre-processing, peeling,
//! integration, the reference, the GL plumbing, scenes and the data lookup.

pub mod cost_model;
pub mod data;
pub mod error;
pub mod frame;
pub mod gl;
pub mod grid;
#[cfg(feature = "harness")]
pub mod harness;
pub mod integrate;
pub mod metrics;
pub mod peel;
pub mod preprocess;
pub mod published;
pub mod raycast;
pub mod reference;
pub mod render;
pub mod scene;
pub mod thread_cpu;
pub mod thread_pools;

pub use error::{Error, Result};
