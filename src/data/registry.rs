//! The registry of the paper's public data files: for each file its name,
//! where it lives upstream, its size and its sha256 (the same facts as
//! `reference/data/PROVENANCE.md`, which `tests/data_registry.rs` keeps in
//! step with this table).
//!
//! The files are read from repository `pyvista/vtk-data` (the history of
//! VTK's test-data tree, binaries committed directly), pinned to one
//! snapshot, so a URL always names the same bytes.

/// The upstream repository and the commit every URL is pinned to.
pub const UPSTREAM_REPOSITORY: &str = "pyvista/vtk-data";
pub const UPSTREAM_COMMIT: &str = "126ee906165a8b2f984f08259a4a2d32cf3b3409";

/// The base URL the files are fetched from as `BASE/<file name>` (the raw
/// files of [`UPSTREAM_REPOSITORY`]'s `Data/` folder at [`UPSTREAM_COMMIT`]);
/// `$CURVIPEEL_DATA_URL` replaces it.
pub const DEFAULT_BASE_URL: &str = "https://raw.githubusercontent.com/pyvista/vtk-data/126ee906165a8b2f984f08259a4a2d32cf3b3409/Data";

/// One file of a dataset.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct DataFile {
    /// Its name upstream, in the cache and in a flat data folder.
    pub flat: &'static str,
    /// Its name in a data folder with one subfolder per dataset.
    pub nested: &'static str,
    /// Its size in bytes.
    pub bytes: u64,
    /// Its sha256, lowercase hex.
    pub sha256: &'static str,
}

impl DataFile {
    /// Where the file is fetched from under `base_url` (no trailing slash
    /// needed).
    pub fn url(&self, base_url: &str) -> String {
        format!("{}/{}", base_url.trim_end_matches('/'), self.flat)
    }
}

/// The paper's Blunt Fin (NASA), PLOT3D, big-endian f32.
pub const BLUNT_FIN: [DataFile; 2] = [
    DataFile {
        flat: "bluntfinxyz.bin",
        nested: "bluntfin/bluntfinxyz.bin",
        bytes: 491_532,
        sha256: "b0748b066152c7001d2979245e729da32b44eb6f171b0c49cf6ed0eb84fe0e6a",
    },
    DataFile {
        flat: "bluntfinq.bin",
        nested: "bluntfin/bluntfinq.bin",
        bytes: 819_712,
        sha256: "1fa8642d08f6bbbda6a7bc95571a06ec26afa8abac556a7330bfc74b60899397",
    },
];

/// The paper's Liquid Oxygen Post (NASA), PLOT3D with iblank.
pub const POST: [DataFile; 2] = [
    DataFile {
        flat: "postxyz.bin",
        nested: "post/postxyz.bin",
        bytes: 1_755_916,
        sha256: "578733b095c9a4776ad35c11c0e0f95a563bd7e9da0922045620c09991992da6",
    },
    DataFile {
        flat: "postq.bin",
        nested: "post/postq.bin",
        bytes: 2_194_908,
        sha256: "25ac2ed16d9df263541f3daa1ddda097210f31ca73b192cbac9d5182c042adfb",
    },
];

/// The paper's Neghip (VolVis), SLC: 66³ u8, the 64³ of Table 2 inside a
/// zero border.
pub const NEGHIP: [DataFile; 1] = [DataFile {
    flat: "neghip.slc",
    nested: "neghip/neghip.slc",
    bytes: 156_045,
    sha256: "f0fd58fb6004e733511a8e8d47894bd4d85d4d57ddd89c64433f4d32fc51ba75",
}];

/// A dataset's files under its command-line key and the paper's name.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RegisteredDataset {
    pub key: &'static str,
    pub name: &'static str,
    pub files: &'static [DataFile],
}

/// The registered datasets, in Table 2's order.
pub const DATASETS: [RegisteredDataset; 3] = [
    RegisteredDataset {
        key: "bluntfin",
        name: "Blunt Fin",
        files: &BLUNT_FIN,
    },
    RegisteredDataset {
        key: "post",
        name: "Liquid Oxygen Post",
        files: &POST,
    },
    RegisteredDataset {
        key: "neghip",
        name: "Neghip",
        files: &NEGHIP,
    },
];

/// Every registered file with its dataset, in the order `data list`
/// prints them.
pub fn all_entries() -> impl Iterator<Item = (&'static RegisteredDataset, &'static DataFile)> {
    DATASETS
        .iter()
        .flat_map(|d| d.files.iter().map(move |f| (d, f)))
}

/// Every registered file.
pub fn all_files() -> impl Iterator<Item = &'static DataFile> {
    all_entries().map(|(_, f)| f)
}

/// The registered file called `name` (its flat name).
pub fn by_name(name: &str) -> Option<&'static DataFile> {
    all_files().find(|f| f.flat == name)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn urls_are_base_slash_name_and_pinned() {
        let f = &BLUNT_FIN[0];
        assert_eq!(
            f.url("http://127.0.0.1:8000/"),
            "http://127.0.0.1:8000/bluntfinxyz.bin"
        );
        assert_eq!(f.url("http://m/d"), "http://m/d/bluntfinxyz.bin");
        assert!(DEFAULT_BASE_URL.contains(UPSTREAM_REPOSITORY));
        assert!(DEFAULT_BASE_URL.contains(UPSTREAM_COMMIT));
    }

    #[test]
    fn names_are_unique_and_checksums_well_formed() {
        let names: std::collections::HashSet<_> = all_files().map(|f| f.flat).collect();
        assert_eq!(names.len(), 5);
        for f in all_files() {
            assert_eq!(f.sha256.len(), 64, "{}", f.flat);
            assert!(f
                .sha256
                .bytes()
                .all(|b| b.is_ascii_hexdigit() && !b.is_ascii_uppercase()));
            assert!(f.nested.ends_with(f.flat));
            assert_eq!(by_name(f.flat), Some(f));
        }
        // The sizes the README states: Blunt Fin 1.3 MB, all five 5.4 MB.
        let blunt_fin: u64 = BLUNT_FIN.iter().map(|f| f.bytes).sum();
        let total: u64 = all_files().map(|f| f.bytes).sum();
        assert_eq!((blunt_fin, total), (1_311_244, 5_418_113));
    }
}
