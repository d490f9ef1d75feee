//! The real datasets of the paper's Table 2, found by name in a data
//! directory. The files are public (NASA's Blunt Fin and LOX Post via VTK's
//! test data, Neghip via VolVis; see `PROVENANCE.md` in the data directory)
//! and are never committed to this repository.
//!
//! Layout of the data directory:
//!
//! ```text
//! bluntfin/bluntfinxyz.bin  bluntfin/bluntfinq.bin
//! post/postxyz.bin          post/postq.bin
//! neghip/neghip_64x64x64_uint8.raw
//! ```
//!
//! Delta Wing, the fourth dataset of Table 2, could not be obtained.

use super::plot3d::{self, Plot3dOverrides};
use super::q_functions;
use super::raw::{self, RawType};
use super::{CurvilinearGrid, GridKind};
use crate::error::{Error, Result};
use std::ffi::OsString;
use std::fmt;
use std::path::{Path, PathBuf};
use std::str::FromStr;

/// Environment variable naming the data directory (after `--data-dir`).
pub const DATA_DIR_ENV: &str = "CURVIPEEL_DATA_DIR";

/// Where the data directory is relative to the crate (a sibling `shared/`).
pub const DEFAULT_DATA_DIR: &str = "../shared/data";

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Dataset {
    BluntFin,
    Post,
    Neghip,
}

impl Dataset {
    pub fn all() -> [Dataset; 3] {
        [Dataset::BluntFin, Dataset::Post, Dataset::Neghip]
    }

    /// The name the paper gives (Table 2).
    pub fn name(self) -> &'static str {
        match self {
            Dataset::BluntFin => "Blunt Fin",
            Dataset::Post => "Liquid Oxygen Post",
            Dataset::Neghip => "Neghip",
        }
    }

    /// The name on the command line (`bluntfin|post|neghip`).
    pub fn key(self) -> &'static str {
        match self {
            Dataset::BluntFin => "bluntfin",
            Dataset::Post => "post",
            Dataset::Neghip => "neghip",
        }
    }

    pub fn grid_kind(self) -> GridKind {
        match self {
            Dataset::BluntFin | Dataset::Post => GridKind::Curvilinear,
            Dataset::Neghip => GridKind::Rectilinear,
        }
    }

    /// Files of the dataset, relative to the data directory.
    pub fn files(self) -> &'static [&'static str] {
        match self {
            Dataset::BluntFin => &["bluntfin/bluntfinxyz.bin", "bluntfin/bluntfinq.bin"],
            Dataset::Post => &["post/postxyz.bin", "post/postq.bin"],
            Dataset::Neghip => &["neghip/neghip_64x64x64_uint8.raw"],
        }
    }

    /// The PLOT3D function shown when none is asked for (`None`: not PLOT3D).
    pub fn default_function(self) -> Option<u32> {
        match self {
            Dataset::BluntFin => Some(q_functions::DENSITY),
            // LOX Post is incompressible: ρ = 1.0 at every node, so density
            // would render a featureless fog. Its e is negative at some nodes,
            // so pressure is not physical either. Velocity magnitude is what
            // VTK's own LOx example shows (SetScalarFunctionNumber(153)).
            Dataset::Post => Some(q_functions::VELOCITY_MAGNITUDE),
            Dataset::Neghip => None,
        }
    }
}

impl fmt::Display for Dataset {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.key())
    }
}

impl FromStr for Dataset {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        let k = s.to_ascii_lowercase();
        Dataset::all()
            .into_iter()
            .find(|d| d.key() == k || d.name().eq_ignore_ascii_case(s))
            .ok_or_else(|| format!("expected bluntfin, post or neghip, found {s:?}"))
    }
}

/// Neghip: 64³ u8 voxels, unit spacing (the SLC header's 1.0 1.0 1.0).
const NEGHIP_DIMS: [usize; 3] = [64, 64, 64];

/// The data directory: the `--data-dir` flag, else `$CURVIPEEL_DATA_DIR`,
/// else `../shared/data` relative to the current directory if it exists,
/// else `../shared/data` relative to the crate's source (compile time).
pub fn data_dir(flag: Option<&Path>) -> PathBuf {
    let cwd = std::env::current_dir().unwrap_or_else(|_| PathBuf::from("."));
    resolve_data_dir(
        flag,
        std::env::var_os(DATA_DIR_ENV),
        &cwd,
        Path::new(env!("CARGO_MANIFEST_DIR")),
    )
}

/// [`data_dir`] with its inputs explicit (testable without touching the
/// process environment).
pub fn resolve_data_dir(
    flag: Option<&Path>,
    env: Option<OsString>,
    cwd: &Path,
    manifest_dir: &Path,
) -> PathBuf {
    if let Some(f) = flag {
        return f.to_path_buf();
    }
    if let Some(e) = env.filter(|e| !e.is_empty()) {
        return PathBuf::from(e);
    }
    let beside_cwd = cwd.join(DEFAULT_DATA_DIR);
    if beside_cwd.is_dir() {
        return beside_cwd;
    }
    manifest_dir.join(DEFAULT_DATA_DIR)
}

/// Loads a dataset with its default scalar.
pub fn load(dataset: Dataset, data_dir: &Path) -> Result<CurvilinearGrid> {
    load_with_function(dataset, data_dir, None)
}

/// Loads a dataset; `function` picks the PLOT3D function (Blunt Fin, Post).
/// LOX Post keeps its iblank (−1 on the periodic planes j = 0, 74, 75).
pub fn load_with_function(
    dataset: Dataset,
    data_dir: &Path,
    function: Option<u32>,
) -> Result<CurvilinearGrid> {
    let paths: Vec<PathBuf> = dataset.files().iter().map(|f| data_dir.join(f)).collect();
    for p in &paths {
        if !p.is_file() {
            return Err(Error::format(
                p,
                format!(
                    "the public {} data file (see README: the data directory is --data-dir, \
                     else ${DATA_DIR_ENV}, else {DEFAULT_DATA_DIR})",
                    dataset.name()
                ),
                "no such file",
            ));
        }
    }
    match dataset {
        Dataset::BluntFin | Dataset::Post => plot3d::read_grid_named(
            dataset.name(),
            &paths[0],
            Some(&paths[1]),
            function.or(dataset.default_function()),
            &Plot3dOverrides::default(),
        ),
        Dataset::Neghip => {
            if let Some(f) = function {
                return Err(Error::argument(
                    "--function",
                    "no PLOT3D function for Neghip (a raw volume with one u8 value per node)",
                    format!("{f}"),
                ));
            }
            raw::read_raw_named(
                dataset.name(),
                &paths[0],
                NEGHIP_DIMS,
                RawType::U8,
                [1.0; 3],
            )
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_parse_both_ways() {
        for d in Dataset::all() {
            assert_eq!(d.key().parse::<Dataset>(), Ok(d));
            assert_eq!(d.name().parse::<Dataset>(), Ok(d));
        }
        assert!("deltawing".parse::<Dataset>().is_err());
    }

    #[test]
    fn data_dir_precedence() {
        let tmp = std::env::temp_dir().join(format!("curvipeel-dd-{}", std::process::id()));
        let cwd = tmp.join("crate");
        let manifest = Path::new("/nowhere/crate");
        std::fs::create_dir_all(&cwd).unwrap();
        // Flag beats everything.
        let flag = Path::new("/flag/dir");
        assert_eq!(
            resolve_data_dir(Some(flag), Some("/env".into()), &cwd, manifest),
            flag
        );
        // Then the environment variable (an empty one counts as unset).
        assert_eq!(
            resolve_data_dir(None, Some("/env".into()), &cwd, manifest),
            Path::new("/env")
        );
        // No ../shared/data beside the cwd: relative to the manifest.
        assert_eq!(
            resolve_data_dir(None, Some("".into()), &cwd, manifest),
            manifest.join(DEFAULT_DATA_DIR)
        );
        // With one beside the cwd: that one.
        std::fs::create_dir_all(tmp.join("shared/data")).unwrap();
        assert_eq!(
            resolve_data_dir(None, None, &cwd, manifest),
            cwd.join(DEFAULT_DATA_DIR)
        );
        std::fs::remove_dir_all(&tmp).unwrap();
    }

    #[test]
    fn missing_file_says_where_data_goes() {
        let e = load(Dataset::BluntFin, Path::new("/no/such/dir"))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("/no/such/dir/bluntfin/bluntfinxyz.bin")
                && e.contains(DATA_DIR_ENV)
                && e.contains("no such file"),
            "{e}"
        );
    }
}
