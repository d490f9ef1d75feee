//! What `curvipeel data` reports and does: each registered file's state
//! under a lookup, and fetching a chosen set ahead of time.

use super::lookup::DataLookup;
use super::registry::{self, DataFile, RegisteredDataset};
use super::verify::{self, Mismatch};
use crate::error::{Error, Result};
use std::path::PathBuf;

/// Where one registered file stands.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum FileState {
    /// Not in the lookup's folder (to be downloaded on first use, when the
    /// folder is the cache).
    Missing,
    /// Present, and the registered bytes.
    Verified(PathBuf),
    /// Present, but not the registered bytes.
    Mismatch(PathBuf, Mismatch),
}

/// One row of `data list` / `data verify`.
#[derive(Clone, Debug)]
pub struct FileStatus {
    pub dataset: &'static RegisteredDataset,
    pub file: &'static DataFile,
    pub state: FileState,
}

/// The state of every registered file under `lookup` (each present file
/// read and hashed; nothing downloaded).
pub fn status(lookup: &DataLookup) -> Result<Vec<FileStatus>> {
    registry::all_entries()
        .map(|(dataset, file)| {
            let state = match lookup.find(file) {
                None => FileState::Missing,
                Some(path) => match verify::mismatch(file, &path)? {
                    None => FileState::Verified(path),
                    Some(m) => FileState::Mismatch(path, m),
                },
            };
            Ok(FileStatus {
                dataset,
                file,
                state,
            })
        })
        .collect()
}

/// The files `names` name: dataset keys (`bluntfin`) or file names
/// (`postq.bin`); none means every file.
pub fn select(names: &[String]) -> Result<Vec<(&'static RegisteredDataset, &'static DataFile)>> {
    if names.is_empty() {
        return Ok(registry::all_entries().collect());
    }
    let mut chosen = Vec::new();
    for name in names {
        let matched: Vec<_> = registry::all_entries()
            .filter(|(d, f)| d.key == name.as_str() || f.flat == name.as_str())
            .collect();
        if matched.is_empty() {
            let files: Vec<&str> = registry::all_files().map(|f| f.flat).collect();
            return Err(Error::setting(
                "data file name",
                format!(
                    "bluntfin, post, neghip or a file name ({})",
                    files.join(", ")
                ),
                format!("{name:?}"),
            ));
        }
        for m in matched {
            if !chosen.contains(&m) {
                chosen.push(m);
            }
        }
    }
    Ok(chosen)
}

/// Makes every file of `names` available under `lookup` (downloading into
/// the cache what is missing there) and returns their checked paths.
pub fn fetch(lookup: &DataLookup, names: &[String]) -> Result<Vec<PathBuf>> {
    select(names)?
        .into_iter()
        .map(|(d, f)| lookup.path_of(d.name, f))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_select_datasets_or_files_without_repeats() {
        let keys = |v: Vec<(&RegisteredDataset, &DataFile)>| -> Vec<&str> {
            v.into_iter().map(|(_, f)| f.flat).collect()
        };
        assert_eq!(select(&[]).unwrap().len(), 5);
        assert_eq!(
            keys(select(&["post".into(), "postq.bin".into()]).unwrap()),
            ["postxyz.bin", "postq.bin"]
        );
        assert_eq!(
            keys(select(&["neghip.slc".into()]).unwrap()),
            ["neghip.slc"]
        );
        let e = select(&["deltawing".into()]).unwrap_err().to_string();
        assert!(
            e.contains("\"deltawing\"") && e.contains("bluntfin, post, neghip"),
            "{e}"
        );
    }

    #[test]
    fn status_says_missing_verified_or_mismatched() {
        let dir = tempfile::tempdir().unwrap();
        let lookup = DataLookup::folder(dir.path());
        assert!(status(&lookup)
            .unwrap()
            .iter()
            .all(|s| s.state == FileState::Missing));
        std::fs::write(dir.path().join("neghip.slc"), b"not neghip").unwrap();
        let rows = status(&lookup).unwrap();
        let neghip = rows.iter().find(|r| r.file.flat == "neghip.slc").unwrap();
        assert!(matches!(
            &neghip.state,
            FileState::Mismatch(_, Mismatch::Content { bytes: 10, .. })
        ));
    }
}
