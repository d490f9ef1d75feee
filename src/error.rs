//! One error type for the whole crate.
//!
//! Every variant says *where* (a file, a flag, a GL call), *what was expected*
//! and *what was found*, so that a user can act on the message without reading
//! the source. The binary prints it and exits with status 1; nothing panics on
//! bad input.

use std::path::{Path, PathBuf};

#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A file could not be opened or read at all.
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },

    /// A file was read but its content does not fit the format.
    #[error("{path}: expected {expected}, found {found}")]
    Format {
        path: PathBuf,
        expected: String,
        found: String,
    },

    /// A command-line flag or configuration value is out of range.
    #[error("{flag}: expected {expected}, found {found}")]
    Argument {
        flag: String,
        expected: String,
        found: String,
    },

    /// A grid that cannot be rendered (built in code or read from a file).
    #[error("grid {name}: expected {expected}, found {found}")]
    Grid {
        name: String,
        expected: String,
        found: String,
    },

    /// A data file of the paper is in no data folder and could not be
    /// downloaded (no connection, an HTTP error, a timeout).
    #[error("{0}")]
    DataUnavailable(String),

    /// A data file of the paper was found or arrived, but it is not the
    /// registered one (size or sha256): it is never read.
    #[error("{0}")]
    DataIntegrity(String),

    /// EGL or the Mesa driver is missing or refused a request.
    #[error("{0}")]
    GlUnavailable(String),

    /// A GL call failed (shader compile, framebuffer incomplete, glGetError).
    #[error("OpenGL: {0}")]
    Gl(String),

    /// Anything else, with a sentence that says what went wrong.
    #[error("{0}")]
    Other(String),
}

pub type Result<T, E = Error> = std::result::Result<T, E>;

impl Error {
    pub fn io(path: impl AsRef<Path>, source: std::io::Error) -> Self {
        Error::Io {
            path: path.as_ref().to_path_buf(),
            source,
        }
    }

    pub fn format(
        path: impl AsRef<Path>,
        expected: impl Into<String>,
        found: impl Into<String>,
    ) -> Self {
        Error::Format {
            path: path.as_ref().to_path_buf(),
            expected: expected.into(),
            found: found.into(),
        }
    }

    pub fn argument(
        flag: impl Into<String>,
        expected: impl Into<String>,
        found: impl Into<String>,
    ) -> Self {
        Error::Argument {
            flag: flag.into(),
            expected: expected.into(),
            found: found.into(),
        }
    }

    pub fn grid(
        name: impl Into<String>,
        expected: impl Into<String>,
        found: impl Into<String>,
    ) -> Self {
        Error::Grid {
            name: name.into(),
            expected: expected.into(),
            found: found.into(),
        }
    }
}
