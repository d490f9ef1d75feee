//! Where a registered file is read from: one lookup for every command and
//! test.
//!
//! 1. `--data-dir DIR`, else `$CURVIPEEL_DATA_DIR`: a folder of the user's,
//!    flat (`bluntfinxyz.bin`) or one subfolder per dataset
//!    (`bluntfin/bluntfinxyz.bin`), the flat name tried first. Only read,
//!    never written; a file missing there is an error (the folder was named
//!    on purpose), never a download.
//! 2. Else the user cache, `$XDG_CACHE_HOME/curvipeel/data`, else
//!    `~/.cache/curvipeel/data` (flat). A file not yet there is downloaded
//!    into it on first use from `$CURVIPEEL_DATA_URL`, else the registry's
//!    pinned upstream URL ([`super::download`]).
//!
//! Wherever it is found, a file is checked against the registry's size and
//! sha256 before it is returned: a file that is not the registered one is
//! never read.

use super::registry::{DataFile, DEFAULT_BASE_URL};
use super::remote::{Remote, DEFAULT_TIMEOUT};
use super::verify;
use crate::error::{Error, Result};
use std::ffi::OsString;
use std::path::{Path, PathBuf};

/// The environment variable naming a data folder (after `--data-dir`).
pub const DATA_DIR_ENV: &str = "CURVIPEEL_DATA_DIR";
/// The environment variable replacing the base URL of downloads.
pub const DATA_URL_ENV: &str = "CURVIPEEL_DATA_URL";

/// The one sentence every "no data" message ends with: the three ways.
pub const THREE_WAYS: &str = "the paper's data files come from one of three places: \
--data-dir DIR, else $CURVIPEEL_DATA_DIR (a folder holding them flat or one subfolder per \
dataset), else the user cache ($XDG_CACHE_HOME/curvipeel/data, else ~/.cache/curvipeel/data), \
into which they are downloaded on first use ($CURVIPEEL_DATA_URL replaces the source; \
`curvipeel data fetch` fetches them ahead of time; sources and checksums: \
reference/data/PROVENANCE.md)";

/// Where the files are looked for.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum DataSource {
    /// A folder of the user's, and what named it (`--data-dir` or
    /// `$CURVIPEEL_DATA_DIR`).
    Folder { path: PathBuf, named_by: String },
    /// The user cache, filled from the remote on first use.
    Cache { path: PathBuf, remote: Remote },
}

/// The process environment the lookup reads, explicit so that tests need
/// not touch the real one.
#[derive(Clone, Debug, Default)]
pub struct LookupEnv {
    pub data_dir: Option<OsString>,
    pub data_url: Option<OsString>,
    pub xdg_cache_home: Option<OsString>,
    pub home: Option<OsString>,
}

impl LookupEnv {
    pub fn from_process() -> Self {
        LookupEnv {
            data_dir: std::env::var_os(DATA_DIR_ENV),
            data_url: std::env::var_os(DATA_URL_ENV),
            xdg_cache_home: std::env::var_os("XDG_CACHE_HOME"),
            home: std::env::var_os("HOME"),
        }
    }
}

/// The lookup of the paper's data files (see the module doc).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct DataLookup {
    source: DataSource,
}

/// An empty environment value counts as unset.
fn set(v: &Option<OsString>) -> Option<&OsString> {
    v.as_ref().filter(|v| !v.is_empty())
}

impl DataLookup {
    /// The lookup a command uses: its `--data-dir` flag and the process
    /// environment.
    pub fn from_flag(flag: Option<&Path>) -> Self {
        Self::resolve(flag, &LookupEnv::from_process())
    }

    /// [`DataLookup::from_flag`] with the environment explicit.
    pub fn resolve(flag: Option<&Path>, env: &LookupEnv) -> Self {
        if let Some(path) = flag {
            return Self::folder_named_by(path, "--data-dir");
        }
        if let Some(dir) = set(&env.data_dir) {
            return Self::folder_named_by(Path::new(dir), &format!("${DATA_DIR_ENV}"));
        }
        let base_url = set(&env.data_url)
            .map(|u| u.to_string_lossy().into_owned())
            .unwrap_or_else(|| DEFAULT_BASE_URL.to_string());
        DataLookup::cache(
            user_cache_dir(env),
            Remote {
                base_url,
                timeout: DEFAULT_TIMEOUT,
            },
        )
    }

    /// A folder of the user's, as `--data-dir` names one.
    pub fn folder(path: impl Into<PathBuf>) -> Self {
        Self::folder_named_by(&path.into(), "--data-dir")
    }

    fn folder_named_by(path: &Path, named_by: &str) -> Self {
        DataLookup {
            source: DataSource::Folder {
                path: path.to_path_buf(),
                named_by: named_by.to_string(),
            },
        }
    }

    /// A cache folder filled from `remote`.
    pub fn cache(path: impl Into<PathBuf>, remote: Remote) -> Self {
        DataLookup {
            source: DataSource::Cache {
                path: path.into(),
                remote,
            },
        }
    }

    pub fn source(&self) -> &DataSource {
        &self.source
    }

    /// The folder files are read from (the user's, or the cache).
    pub fn folder_path(&self) -> &Path {
        match &self.source {
            DataSource::Folder { path, .. } | DataSource::Cache { path, .. } => path,
        }
    }

    /// True when missing files are downloaded (the cache).
    pub fn downloads(&self) -> bool {
        matches!(self.source, DataSource::Cache { .. })
    }

    /// Where `file` is now, without checking or downloading it.
    pub fn find(&self, file: &DataFile) -> Option<PathBuf> {
        let folder = self.folder_path();
        let candidates = match &self.source {
            DataSource::Folder { .. } => vec![folder.join(file.flat), folder.join(file.nested)],
            DataSource::Cache { .. } => vec![folder.join(file.flat)],
        };
        candidates.into_iter().find(|p| p.is_file())
    }

    /// The path of `file` (of the dataset called `dataset`), checked against
    /// the registry; downloaded into the cache first when the cache is the
    /// source and it is not there yet.
    pub fn path_of(&self, dataset: &str, file: &DataFile) -> Result<PathBuf> {
        if let Some(path) = self.find(file) {
            verify::check(file, &path)?;
            return Ok(path);
        }
        match &self.source {
            DataSource::Folder { path, named_by } => Err(Error::DataUnavailable(format!(
                "{}: no such file, nor {}: the {dataset} data file {} is not in the data folder \
                 {} (named by {named_by}); {THREE_WAYS}",
                path.join(file.flat).display(),
                path.join(file.nested).display(),
                file.flat,
                path.display(),
            ))),
            DataSource::Cache { path, remote } => {
                fetch_into(file, remote, path).map_err(|e| match e {
                    Error::DataUnavailable(m) => Error::DataUnavailable(format!(
                        "{m}. The {dataset} data is not cached; {THREE_WAYS}"
                    )),
                    other => other,
                })
            }
        }
    }
}

/// A missing file of the cache, downloaded (`super::download`).
#[cfg(feature = "download")]
fn fetch_into(file: &DataFile, remote: &Remote, cache_dir: &Path) -> Result<PathBuf> {
    super::download::fetch_into(file, remote, cache_dir)
}

/// A missing file of the cache, in a build without downloads: said so.
#[cfg(not(feature = "download"))]
fn fetch_into(file: &DataFile, remote: &Remote, cache_dir: &Path) -> Result<PathBuf> {
    Err(Error::DataUnavailable(format!(
        "{}: not in the cache {}, and this build downloads nothing (built without the cargo \
         feature `download`; it would come from {})",
        file.flat,
        cache_dir.display(),
        file.url(&remote.base_url)
    )))
}

/// `$XDG_CACHE_HOME/curvipeel/data`, else `$HOME/.cache/curvipeel/data`,
/// else (no home at all) the system temporary folder's `curvipeel/data`.
pub fn user_cache_dir(env: &LookupEnv) -> PathBuf {
    if let Some(x) = set(&env.xdg_cache_home) {
        return Path::new(x).join("curvipeel/data");
    }
    if let Some(h) = set(&env.home) {
        return Path::new(h).join(".cache/curvipeel/data");
    }
    std::env::temp_dir().join("curvipeel/data")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn env(pairs: &[(&str, &str)]) -> LookupEnv {
        let get = |k: &str| pairs.iter().find(|p| p.0 == k).map(|p| OsString::from(p.1));
        LookupEnv {
            data_dir: get("dir"),
            data_url: get("url"),
            xdg_cache_home: get("xdg"),
            home: get("home"),
        }
    }

    #[test]
    fn the_flag_then_the_variable_then_the_cache() {
        let all = env(&[("dir", "/env"), ("xdg", "/x"), ("home", "/h")]);
        let flag = DataLookup::resolve(Some(Path::new("/flag")), &all);
        assert_eq!(flag.folder_path(), Path::new("/flag"));
        assert!(!flag.downloads());
        let var = DataLookup::resolve(None, &all);
        assert_eq!(var.folder_path(), Path::new("/env"));
        assert!(
            matches!(var.source(), DataSource::Folder { named_by, .. } if named_by == "$CURVIPEEL_DATA_DIR")
        );
        // An empty variable counts as unset.
        let cache = DataLookup::resolve(None, &env(&[("dir", ""), ("xdg", "/x"), ("home", "/h")]));
        assert_eq!(cache.folder_path(), Path::new("/x/curvipeel/data"));
        assert!(cache.downloads());
        let home = DataLookup::resolve(None, &env(&[("home", "/h")]));
        assert_eq!(home.folder_path(), Path::new("/h/.cache/curvipeel/data"));
    }

    #[test]
    fn the_url_variable_replaces_the_pinned_source() {
        let pinned = DataLookup::resolve(None, &env(&[("home", "/h")]));
        let mirror = DataLookup::resolve(
            None,
            &env(&[("home", "/h"), ("url", "http://127.0.0.1:9/d")]),
        );
        let url = |l: &DataLookup| match l.source() {
            DataSource::Cache { remote, .. } => remote.base_url.clone(),
            _ => unreachable!("a cache lookup"),
        };
        assert_eq!(url(&pinned), DEFAULT_BASE_URL);
        assert_eq!(url(&mirror), "http://127.0.0.1:9/d");
    }

    #[test]
    fn a_folder_is_read_flat_first_and_never_downloads() {
        let dir = tempfile::tempdir().unwrap();
        let file = DataFile {
            flat: "f.bin",
            nested: "ds/f.bin",
            bytes: 3,
            sha256: "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad",
        };
        let lookup = DataLookup::folder(dir.path());
        let e = lookup.path_of("Test", &file).unwrap_err();
        assert!(matches!(e, Error::DataUnavailable(_)));
        let msg = e.to_string();
        for part in [
            "f.bin",
            "ds/f.bin",
            "--data-dir",
            DATA_DIR_ENV,
            "~/.cache/curvipeel/data",
        ] {
            assert!(msg.contains(part), "{part:?} missing from: {msg}");
        }
        std::fs::create_dir_all(dir.path().join("ds")).unwrap();
        std::fs::write(dir.path().join(file.nested), b"abc").unwrap();
        assert_eq!(
            lookup.path_of("Test", &file).unwrap(),
            dir.path().join(file.nested)
        );
        std::fs::write(dir.path().join(file.flat), b"abc").unwrap();
        assert_eq!(
            lookup.path_of("Test", &file).unwrap(),
            dir.path().join(file.flat)
        );
        // Found but not the registered bytes: refused.
        std::fs::write(dir.path().join(file.flat), b"abd").unwrap();
        assert!(matches!(
            lookup.path_of("Test", &file),
            Err(Error::DataIntegrity(_))
        ));
    }
}
