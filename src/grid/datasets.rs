//! The real datasets of the paper's Table 2, found by name in a data
//! directory. The files are public (NASA's Blunt Fin and LOX Post via VTK's
//! test data, Neghip via VolVis) and ship with the crate in
//! `reference/data/` (sources, checksums and pitfalls:
//! `reference/data/PROVENANCE.md`).
//!
//! A data directory may use either of two layouts, file by file: flat (the
//! committed `reference/data/`) or one folder per dataset (the project's
//! shared data directory). For each file the flat name is tried first:
//!
//! ```text
//! flat                     one folder per dataset
//! bluntfinxyz.bin          bluntfin/bluntfinxyz.bin     PLOT3D, big-endian f32
//! bluntfinq.bin            bluntfin/bluntfinq.bin
//! postxyz.bin              post/postxyz.bin             PLOT3D with iblank
//! postq.bin                post/postq.bin
//! neghip.slc               neghip/neghip.slc            VolVis SLC, 66³ u8 (64³ inside a zero border)
//! ```
//!
//! Delta Wing, the fourth dataset of Table 2, could not be obtained.

use super::plot3d::{self, Plot3dOverrides};
use super::q_functions;
use super::raw::{self, slc};
use super::{CurvilinearGrid, GridKind};
use crate::error::{Error, Result};
use std::ffi::OsString;
use std::fmt;
use std::path::{Path, PathBuf};
use std::str::FromStr;

/// Environment variable naming the data directory (after `--data-dir`).
pub const DATA_DIR_ENV: &str = "CURVIPEEL_DATA_DIR";

/// The committed datasets: `reference/data/` of the crate's source folder,
/// fixed at compile time so that every test and every working directory
/// finds it.
pub const DEFAULT_DATA_DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/reference/data");

/// The one help text of every `--data-dir` flag: the lookup order of
/// [`data_dir`] and the two layouts [`locate`] accepts.
pub const DATA_DIR_HELP: &str = "Directory with the paper's datasets: --data-dir DIR, else \
$CURVIPEEL_DATA_DIR, else reference/data/ of the crate's source folder (the committed copies). \
Files may sit flat in it (bluntfinxyz.bin, bluntfinq.bin, postxyz.bin, postq.bin, neghip.slc) \
or one folder per dataset (bluntfin/, post/, neghip/); the flat name is tried first.";

/// One file of a dataset, under its two names (see the module doc).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct DataFile {
    /// The name in a flat data directory.
    pub flat: &'static str,
    /// The name in a data directory with one folder per dataset.
    pub nested: &'static str,
}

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

    /// Files of the dataset, each under its flat and its nested name.
    pub fn files(self) -> &'static [DataFile] {
        const fn f(flat: &'static str, nested: &'static str) -> DataFile {
            DataFile { flat, nested }
        }
        const BLUNT_FIN: [DataFile; 2] = [
            f("bluntfinxyz.bin", "bluntfin/bluntfinxyz.bin"),
            f("bluntfinq.bin", "bluntfin/bluntfinq.bin"),
        ];
        const POST: [DataFile; 2] = [
            f("postxyz.bin", "post/postxyz.bin"),
            f("postq.bin", "post/postq.bin"),
        ];
        const NEGHIP: [DataFile; 1] = [f("neghip.slc", "neghip/neghip.slc")];
        match self {
            Dataset::BluntFin => &BLUNT_FIN,
            Dataset::Post => &POST,
            Dataset::Neghip => &NEGHIP,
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

/// What a failed [`Dataset`] parse found: the name, quoted.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct UnknownDataset(pub String);

impl fmt::Display for UnknownDataset {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{:?}", self.0)
    }
}

impl FromStr for Dataset {
    type Err = UnknownDataset;
    /// A key (`bluntfin`) or the paper's name (`Blunt Fin`), any case.
    fn from_str(s: &str) -> std::result::Result<Self, UnknownDataset> {
        let k = s.to_ascii_lowercase();
        Dataset::all()
            .into_iter()
            .find(|d| d.key() == k || d.name().eq_ignore_ascii_case(s))
            .ok_or_else(|| UnknownDataset(s.to_string()))
    }
}

/// Neghip's SLC volume: 66³ voxels, the 64³ of Table 2 inside a one-voxel
/// border of zeros that is dropped (PROVENANCE.md, "Neghip").
const NEGHIP_SLC_DIMS: [usize; 3] = [66, 66, 66];

/// The data directory: the `--data-dir` flag, else `$CURVIPEEL_DATA_DIR`
/// (an empty value counts as unset), else [`DEFAULT_DATA_DIR`].
pub fn data_dir(flag: Option<&Path>) -> PathBuf {
    resolve_data_dir(flag, std::env::var_os(DATA_DIR_ENV))
}

/// [`data_dir`] with the environment explicit (testable without touching
/// the process environment).
pub fn resolve_data_dir(flag: Option<&Path>, env: Option<OsString>) -> PathBuf {
    if let Some(f) = flag {
        return f.to_path_buf();
    }
    if let Some(e) = env.filter(|e| !e.is_empty()) {
        return PathBuf::from(e);
    }
    PathBuf::from(DEFAULT_DATA_DIR)
}

/// Where `file` of `dataset` is in `data_dir`: the flat name if it is a
/// file, else the nested one; else an error naming both paths and the
/// lookup order of the data directory.
pub fn locate(dataset: Dataset, file: DataFile, data_dir: &Path) -> Result<PathBuf> {
    let flat = data_dir.join(file.flat);
    let nested = data_dir.join(file.nested);
    for p in [&flat, &nested] {
        if p.is_file() {
            return Ok(p.clone());
        }
    }
    Err(Error::format(
        &flat,
        format!(
            "the public {} data file {} (flat, or {} in a data directory with one folder \
             per dataset; the data directory is --data-dir DIR, else ${DATA_DIR_ENV}, \
             else {DEFAULT_DATA_DIR}; sources in reference/data/PROVENANCE.md)",
            dataset.name(),
            file.flat,
            file.nested
        ),
        format!("no such file, nor {}", nested.display()),
    ))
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
    let paths = dataset
        .files()
        .iter()
        .map(|&f| locate(dataset, f, data_dir))
        .collect::<Result<Vec<PathBuf>>>()?;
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
            read_neghip(&paths[0])
        }
    }
}

/// Neghip from its original SLC file: the inner 64³ voxels (the border is
/// all zeros), x fastest, unit spacing from the header. Byte for byte the
/// `neghip_64x64x64_uint8.raw` that open-scivis-datasets publishes
/// (PROVENANCE.md; `tests/data_files.rs` checks its sha512).
fn read_neghip(path: &Path) -> Result<CurvilinearGrid> {
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    neghip_from_slc_bytes(path, &bytes)
}

/// [`read_neghip`] for a file already in memory (`path` names it in errors).
pub fn neghip_from_slc_bytes(path: &Path, bytes: &[u8]) -> Result<CurvilinearGrid> {
    let vol = slc::decode_slc(path, bytes)?;
    if vol.dims != NEGHIP_SLC_DIMS {
        return Err(Error::format(
            path,
            "Neghip's 66×66×66 voxels (64³ inside a one-voxel zero border)",
            format!("{}×{}×{} voxels", vol.dims[0], vol.dims[1], vol.dims[2]),
        ));
    }
    slc_grid(Dataset::Neghip.name(), &vol, 1)
}

/// An SLC volume without a border of `border` voxels as a rectilinear grid
/// (the last step of reading Neghip; any dims, for `harness::fuzz`).
pub fn slc_grid(name: &str, vol: &slc::SlcVolume, border: usize) -> Result<CurvilinearGrid> {
    if vol.dims.iter().any(|&d| d < 2 * border + 2) {
        return Err(Error::grid(
            name,
            format!(
                "at least {} voxels along every axis (2 inside a {border}-voxel border)",
                2 * border + 2
            ),
            format!("{}×{}×{} voxels", vol.dims[0], vol.dims[1], vol.dims[2]),
        ));
    }
    let inner = vol.without_border(border);
    let scalars = inner.voxels.iter().map(|&v| f32::from(v)).collect();
    raw::rectilinear_grid(name, inner.dims, inner.spacing, scalars, "u8 voxel value")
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
        // Flag beats everything.
        let flag = Path::new("/flag/dir");
        assert_eq!(resolve_data_dir(Some(flag), Some("/env".into())), flag);
        // Then the environment variable (an empty one counts as unset).
        assert_eq!(
            resolve_data_dir(None, Some("/env".into())),
            Path::new("/env")
        );
        // Else the committed copies, wherever the process runs.
        let default = resolve_data_dir(None, Some("".into()));
        assert_eq!(
            default,
            Path::new(env!("CARGO_MANIFEST_DIR")).join("reference/data")
        );
        assert_eq!(resolve_data_dir(None, None), default);
    }

    #[test]
    fn both_layouts_are_found_flat_first() {
        let tmp = std::env::temp_dir().join(format!("curvipeel-layout-{}", std::process::id()));
        let file = Dataset::Neghip.files()[0];
        std::fs::create_dir_all(tmp.join("neghip")).unwrap();
        std::fs::write(tmp.join(file.nested), b"nested").unwrap();
        assert_eq!(
            locate(Dataset::Neghip, file, &tmp).unwrap(),
            tmp.join(file.nested)
        );
        std::fs::write(tmp.join(file.flat), b"flat").unwrap();
        assert_eq!(
            locate(Dataset::Neghip, file, &tmp).unwrap(),
            tmp.join(file.flat)
        );
        std::fs::remove_dir_all(&tmp).unwrap();
    }

    #[test]
    fn missing_file_says_where_data_goes() {
        let e = load(Dataset::BluntFin, Path::new("/no/such/dir"))
            .unwrap_err()
            .to_string();
        for part in [
            "/no/such/dir/bluntfinxyz.bin",
            "nor /no/such/dir/bluntfin/bluntfinxyz.bin",
            DATA_DIR_ENV,
            DEFAULT_DATA_DIR,
            "no such file",
        ] {
            assert!(e.contains(part), "{part:?} missing from: {e}");
        }
    }
}
