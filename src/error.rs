//! One error type for the whole crate.
//!
//! Every variant says *where* (a file, a setting, a GL call), *what was
//! expected* and *what was found*, so that a user can act on the message
//! without reading the source. The binary prints it and exits with status 1;
//! nothing panics on bad input.
//!
//! The library names its settings as they are called in the library
//! ([`Error::Setting`]: `size`, `sample_distance`, `repairs`, …), never a
//! front end's flag: a front end maps them to its own names (the CLI turns
//! them into its flags, `--size`, in `cli::flags`).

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

    /// A command-line flag is out of range (the front ends' errors).
    #[error("{flag}: expected {expected}, found {found}")]
    Argument {
        flag: String,
        expected: String,
        found: String,
    },

    /// A setting of the library (a field of a configuration, a parameter)
    /// is out of range, by its library name; a front end names its own
    /// flag for it (`Error::with_flags`).
    #[error("{setting}: expected {expected}, found {found}")]
    Setting {
        setting: String,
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

    /// A frame replayed from its recording asked for other GL calls than
    /// the recorded ones (`peel::pass_log`): the recording is not this
    /// frame's.
    #[error("replay of a recorded frame: {0}")]
    Replay(String),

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

    /// A library setting out of range, by its library name (see the module doc).
    pub fn setting(
        setting: impl Into<String>,
        expected: impl Into<String>,
        found: impl Into<String>,
    ) -> Self {
        Error::Setting {
            setting: setting.into(),
            expected: expected.into(),
            found: found.into(),
        }
    }

    /// This error with each [`Error::Setting`] named as the front end
    /// calls it: `flag_of` gives the front end's name of a library setting
    /// (the CLI's flag), or `None` to keep the library's name.
    pub fn with_flags(self, flag_of: impl Fn(&str) -> Option<String>) -> Self {
        match self {
            Error::Setting {
                setting,
                expected,
                found,
            } => match flag_of(&setting) {
                Some(flag) => Error::Argument {
                    flag,
                    expected,
                    found,
                },
                None => Error::Setting {
                    setting,
                    expected,
                    found,
                },
            },
            other => other,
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A front end's names replace the library's settings it knows, and
    /// only those; other errors pass unchanged.
    #[test]
    fn settings_are_named_by_the_front_end() {
        let e = Error::setting("size", "W or WxH", "0");
        assert_eq!(e.to_string(), "size: expected W or WxH, found 0");
        let flag = |s: &str| (s == "size").then(|| "--size".to_string());
        assert_eq!(
            e.with_flags(flag).to_string(),
            "--size: expected W or WxH, found 0"
        );
        let kept = Error::setting("threads", "≥ 1", "0").with_flags(flag);
        assert!(matches!(kept, Error::Setting { .. }), "{kept}");
        let other = Error::Other("size".into()).with_flags(flag);
        assert_eq!(other.to_string(), "size");
    }
}
