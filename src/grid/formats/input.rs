//! Which grid a front end names ([`GridInput`]): a named dataset, or a
//! file in one of the formats of the table ([`super::FORMATS`]) with the
//! options it takes, checked against the table. Loading it with its view
//! is `scene::input`'s.

use super::{self as formats, Format, InputFlag, Takes};
use crate::error::{Error, Result};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// What `render` shows without an input: Table 1's row (a).
pub const DEFAULT_DATASET: &str = "bluntfin";

/// Which grid to read: a named scene (`dataset`), or a file in one of the
/// formats of `grid::formats::FORMATS` with the options it takes (a PLOT3D
/// grid with its Q file, a raw volume with its dims, …); Blunt Fin when
/// none. The CLI's input flags fill it (`--xyz FILE --q FILE`: the file
/// `(xyz, FILE)` and the option `q`).
#[derive(Clone, Debug, Default)]
pub struct GridInput {
    pub dataset: Option<String>,
    pub data_dir: Option<PathBuf>,
    /// The file named, and its format.
    pub file: Option<(&'static Format, PathBuf)>,
    /// The options given, by their flag's name (`InputFlag::name`).
    pub options: BTreeMap<String, InputValue>,
}

/// The value of an input option, as its flag takes it (`formats::Takes`).
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum InputValue {
    File(PathBuf),
    Number(u64),
    Text(String),
}

impl GridInput {
    /// The named scene `name` (a dataset of the paper's, or a synthetic one).
    pub fn dataset(name: impl Into<String>) -> GridInput {
        GridInput {
            dataset: Some(name.into()),
            ..Default::default()
        }
    }

    /// The file `path` in the format whose file flag is `flag` (`vts`).
    pub fn file(flag: &str, path: impl Into<PathBuf>) -> Result<GridInput> {
        let format = formats::by_flag(flag).ok_or_else(|| {
            let names: Vec<&str> = formats::FORMATS.iter().map(|f| f.file.name).collect();
            Error::setting("format", names.join(", "), flag)
        })?;
        Ok(GridInput {
            file: Some((format, path.into())),
            ..Default::default()
        })
    }

    /// The file `path` in the format its name's ending says (`.vts`).
    pub fn detect(path: impl Into<PathBuf>) -> Result<GridInput> {
        let path = path.into();
        let format = formats::detect(&path).ok_or_else(|| {
            let endings: Vec<&str> = formats::FORMATS
                .iter()
                .flat_map(|f| f.endings.iter().copied())
                .collect();
            Error::format(
                &path,
                format!("a grid file whose name ends in {}", endings.join(", ")),
                "another name",
            )
        })?;
        Ok(GridInput {
            file: Some((format, path)),
            ..Default::default()
        })
    }

    /// This input with option `name` (`InputFlag::name`) set to `value`.
    pub fn with(mut self, name: &str, value: InputValue) -> GridInput {
        self.options.insert(name.to_string(), value);
        self
    }

    fn value(&self, flag: &InputFlag) -> Option<&InputValue> {
        self.options.get(flag.name)
    }

    /// The file of option `flag`, if given.
    pub fn path(&self, flag: &InputFlag) -> Option<&Path> {
        match self.value(flag) {
            Some(InputValue::File(p)) => Some(p),
            _ => None,
        }
    }

    /// The text of option `flag`, if given.
    pub fn text(&self, flag: &InputFlag) -> Option<&str> {
        match self.value(flag) {
            Some(InputValue::Text(t)) => Some(t),
            _ => None,
        }
    }

    /// The number of option `flag`, if given, in `T`'s range.
    pub fn number<T: TryFrom<u64>>(&self, flag: &InputFlag) -> Result<Option<T>> {
        match self.value(flag) {
            None => Ok(None),
            Some(InputValue::Number(n)) => T::try_from(*n)
                .map(Some)
                .map_err(|_| Error::setting(flag.name, "a number in range", n.to_string())),
            Some(other) => Err(Error::setting(flag.name, "a number", format!("{other:?}"))),
        }
    }

    /// Each option given is one the input takes, with the value its flag
    /// takes (a number for `function`, a file for `q`).
    pub(crate) fn check_options(&self) -> Result<()> {
        let (takes, what): (&[&InputFlag], String) = match (&self.file, &self.dataset) {
            (Some((format, path)), _) => (
                format.options,
                format!(
                    "the {} file {} (--{})",
                    format.name,
                    path.display(),
                    format.file.name
                ),
            ),
            (None, name) => (
                &formats::DATASET_OPTIONS,
                format!("the dataset {}", name.as_deref().unwrap_or(DEFAULT_DATASET)),
            ),
        };
        for (name, value) in &self.options {
            let Some(flag) = takes.iter().find(|f| f.name == name) else {
                return Err(Error::setting(
                    name.as_str(),
                    format!("an input that takes it ({})", formats::takers(name)),
                    what,
                ));
            };
            let fits = matches!(
                (flag.takes, value),
                (Takes::File, InputValue::File(_))
                    | (Takes::Number, InputValue::Number(_))
                    | (Takes::Text, InputValue::Text(_))
            );
            if !fits {
                return Err(Error::setting(
                    name.as_str(),
                    format!("{:?} ({})", flag.takes, flag.value_name),
                    format!("{value:?}"),
                ));
            }
        }
        Ok(())
    }
}
