//! The library's errors as Python exceptions, with the command's messages.
//!
//! The library names a setting as it calls it (`size`, `sample_distance`,
//! `repairs`, an input flag's name: `curvipeel::Error::Setting`); those are
//! the keywords of the Python functions too, with `_` for `-`
//! (`function_file`), and `type` for the raw volume's voxel type. The message is the one
//! the command prints, with the keyword in place of the flag.
//!
//! | library error | Python |
//! |---|---|
//! | a file that does not exist (`Io`, not found), a data file in no data folder and not downloadable (`DataUnavailable`) | `FileNotFoundError` |
//! | another I/O error | `OSError` |
//! | EGL or Mesa missing or refusing (`GlUnavailable`), a GL call failing (`Gl`) | `curvipeel.GLError` |
//! | a file's content, a setting, a grid, a data file's checksum | `ValueError` |
//! | anything else | `RuntimeError` |

use curvipeel::Error;
use pyo3::exceptions::{PyFileNotFoundError, PyOSError, PyRuntimeError, PyValueError};
use pyo3::PyErr;

pyo3::create_exception!(
    curvipeel,
    GLError,
    PyRuntimeError,
    "Headless OpenGL (EGL and Mesa's llvmpipe or softpipe) is missing, or a GL call failed; \
     the message names the Debian packages to install where they are missing."
);

/// The Python keyword of a library setting, where it is not the setting's
/// own name: an input flag's name with `_` for `-` (`function-file` is the
/// keyword `function_file`), the raw volume's voxel type (`raw_type`, the
/// command's `--type`) the keyword `type`.
fn keyword_of(setting: &str) -> Option<String> {
    match setting {
        "raw_type" => Some("type".to_string()),
        s if s.contains('-') => Some(s.replace('-', "_")),
        _ => None,
    }
}

/// The exception a library error becomes (the module doc's table).
pub fn to_py(e: Error) -> PyErr {
    let e = e.with_flags(keyword_of);
    let message = e.to_string();
    match &e {
        Error::Io { source, .. } if source.kind() == std::io::ErrorKind::NotFound => {
            PyFileNotFoundError::new_err(message)
        }
        Error::DataUnavailable(_) => PyFileNotFoundError::new_err(message),
        Error::Io { .. } => PyOSError::new_err(message),
        Error::GlUnavailable(_) | Error::Gl(_) => GLError::new_err(message),
        Error::Format { .. }
        | Error::Argument { .. }
        | Error::Setting { .. }
        | Error::Grid { .. }
        | Error::DataIntegrity(_) => PyValueError::new_err(message),
        // Replay, Other, and whatever the library adds later.
        _ => PyRuntimeError::new_err(message),
    }
}

/// A setting out of range, as the library words it.
pub fn setting(setting: &str, expected: &str, found: impl Into<String>) -> PyErr {
    to_py(Error::setting(setting, expected, found))
}

/// `Result<T, curvipeel::Error>` into a `PyResult`.
pub trait OrPy<T> {
    fn or_py(self) -> pyo3::PyResult<T>;
}

impl<T> OrPy<T> for curvipeel::Result<T> {
    fn or_py(self) -> pyo3::PyResult<T> {
        self.map_err(to_py)
    }
}
