//! The real datasets of the paper's Table 2, by name. The files are public
//! (NASA's Blunt Fin and LOX Post via VTK's test data, Neghip via VolVis);
//! none is kept in the repository: [`crate::data`] registers them (URL,
//! size, sha256) and finds them in a data folder or the user cache,
//! downloading them there on first use (sources, checksums and pitfalls:
//! `reference/data/PROVENANCE.md`).
//!
//! ```text
//! flat / cache             one folder per dataset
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
use crate::data::registry;
pub use crate::data::{DataFile, DataLookup, DATA_DIR_ENV};
use crate::error::{Error, Result};
use std::fmt;
use std::path::{Path, PathBuf};
use std::str::FromStr;

/// The one help text of every `--data-dir` flag: the lookup order of
/// [`DataLookup`] and the two layouts a folder may use.
pub const DATA_DIR_HELP: &str = "Folder with the paper's data files: --data-dir DIR, else \
$CURVIPEEL_DATA_DIR (only read; files flat in it — bluntfinxyz.bin, bluntfinq.bin, postxyz.bin, \
postq.bin, neghip.slc — or one folder per dataset, bluntfin/, post/, neghip/, the flat name \
tried first), else the user cache ($XDG_CACHE_HOME/curvipeel/data, else ~/.cache/curvipeel/data), \
into which a missing file is downloaded on first use ($CURVIPEEL_DATA_URL replaces the source). \
Every file is checked against its registered size and sha256.";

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
        match self {
            Dataset::BluntFin => &registry::BLUNT_FIN,
            Dataset::Post => &registry::POST,
            Dataset::Neghip => &registry::NEGHIP,
        }
    }

    /// The paths of the dataset's files, each found or fetched and checked
    /// by `lookup`.
    pub fn paths(self, lookup: &DataLookup) -> Result<Vec<PathBuf>> {
        self.files()
            .iter()
            .map(|f| lookup.path_of(self.name(), f))
            .collect()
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

/// Loads a dataset with its default scalar.
pub fn load(dataset: Dataset, lookup: &DataLookup) -> Result<CurvilinearGrid> {
    load_with_function(dataset, lookup, None)
}

/// Loads a dataset; `function` picks the PLOT3D function (Blunt Fin, Post).
/// LOX Post keeps its iblank (−1 on the periodic planes j = 0, 74, 75).
pub fn load_with_function(
    dataset: Dataset,
    lookup: &DataLookup,
    function: Option<u32>,
) -> Result<CurvilinearGrid> {
    let paths = dataset.paths(lookup)?;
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
                return Err(Error::setting(
                    "function",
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
}
