//! `curvipeel._curvipeel`: the renderer library seen from Python.
//!
//! The Python package (`python/curvipeel/`) takes what a user hands it
//! (paths with the command's flags as keywords, numpy arrays, pyvista or
//! VTK grids, cameras and transfer functions as parsed JSON) and turns it
//! into the few calls of this module; everything that renders, reads a
//! file or measures is the library's, through its public entry points:
//! `render::run_scene` (the `render` command's orchestration),
//! `scene::input` (the readers and presets), `grid::multiblock` (blocks
//! from memory), `harness::{table1, table2, trace}`.
//!
//! - [`grid`]: `Grid`, a grid read by the command's readers or built from
//!   arrays, with the preset that `render` would pick for it;
//! - [`frame`]: one `render` frame, the GIL released while it renders;
//! - [`harness`]: Tables 1 and 2, the per-iteration trace and its page,
//!   the Table 1 views' camera and transfer function files;
//! - [`errors`]: the library's errors as `ValueError`,
//!   `FileNotFoundError`, `OSError` or `curvipeel.GLError`.
//!
//! One EGL display serves the whole process (the library keeps it in a
//! `OnceLock`): every frame makes its own GL context on it, so frames may
//! render at once from several Python threads.

mod errors;
mod frame;
mod grid;
mod harness;

use pyo3::prelude::*;

#[pymodule]
fn _curvipeel(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("GLError", m.py().get_type::<errors::GLError>())?;
    m.add("__version__", curvipeel::render::record::VERSION)?;
    m.add("COMMIT", curvipeel::render::record::COMMIT)?;
    m.add_class::<grid::Grid>()?;
    m.add_class::<harness::Trace>()?;
    m.add_class::<frame::FrameImage>()?;
    m.add_function(wrap_pyfunction!(grid::load, m)?)?;
    m.add_function(wrap_pyfunction!(grid::input_flags, m)?)?;
    m.add_function(wrap_pyfunction!(grid::from_blocks, m)?)?;
    m.add_function(wrap_pyfunction!(frame::render_frame, m)?)?;
    m.add_function(wrap_pyfunction!(harness::table1, m)?)?;
    m.add_function(wrap_pyfunction!(harness::table2, m)?)?;
    m.add_function(wrap_pyfunction!(harness::published_table1, m)?)?;
    m.add_function(wrap_pyfunction!(harness::published_table2, m)?)?;
    m.add_function(wrap_pyfunction!(harness::view_files, m)?)?;
    m.add_function(wrap_pyfunction!(harness::trace_frame, m)?)?;
    m.add_function(wrap_pyfunction!(harness::data_folder, m)?)?;
    Ok(())
}
