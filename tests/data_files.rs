//! The committed datasets in reference/data/: every file is the one that
//! reference/data/PROVENANCE.md records (sha256 and size read from its
//! summary table), nothing else is committed there, and Neghip as the
//! loader builds it from neghip.slc is bit for bit the grid the project used
//! to read from the 64³ raw file (whose sha512 open-scivis-datasets
//! publishes, PROVENANCE.md "Neghip").

mod common;

use curvipeel::grid::datasets::{self, Dataset, DEFAULT_DATA_DIR};
use curvipeel::grid::raw::{self, RawType};
use sha2::{Digest, Sha256, Sha512};
use std::path::Path;

/// (file, bytes, sha256) of every row of PROVENANCE.md's summary table
/// whose file is in this folder (rows marked "not here" are skipped).
fn provenance_rows() -> Vec<(String, u64, String)> {
    let path = Path::new(DEFAULT_DATA_DIR).join("PROVENANCE.md");
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let rows: Vec<_> = text
        .lines()
        .filter(|l| l.starts_with("| ") && !l.starts_with("| dataset") && !l.starts_with("|---"))
        .map(|l| l.split('|').map(str::trim).collect::<Vec<_>>())
        .filter(|c| c.len() > 4 && !c[2].contains("not here"))
        .map(|c| {
            let bytes = c[3].replace(',', "").parse().expect("a byte count");
            (c[2].to_string(), bytes, c[4].to_string())
        })
        .collect();
    assert!(!rows.is_empty(), "no rows read from {}", path.display());
    rows
}

#[test]
fn committed_files_match_the_recorded_checksums() {
    let rows = provenance_rows();
    let names: Vec<&str> = rows.iter().map(|r| r.0.as_str()).collect();
    // The loader's flat names are exactly the recorded files.
    let mut flat: Vec<&str> = Dataset::all()
        .into_iter()
        .flat_map(|d| d.files().iter().map(|f| f.flat))
        .collect();
    flat.sort();
    let mut sorted = names.clone();
    sorted.sort();
    assert_eq!(sorted, flat, "PROVENANCE.md's files against the loader's");
    for (name, bytes, sha) in &rows {
        let p = Path::new(DEFAULT_DATA_DIR).join(name);
        let data = std::fs::read(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
        assert_eq!(data.len() as u64, *bytes, "{name}: size");
        assert_eq!(
            &format!("{:x}", Sha256::digest(&data)),
            sha,
            "{name}: sha256"
        );
    }
    // Nothing but the datasets and their provenance in the folder.
    let mut present: Vec<String> = std::fs::read_dir(DEFAULT_DATA_DIR)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n != "PROVENANCE.md")
        .collect();
    present.sort();
    assert_eq!(present, sorted);
}

/// The sha512 open-scivis-datasets publishes for neghip_64x64x64_uint8.raw,
/// the file Neghip was read from before it was read from neghip.slc.
const NEGHIP_RAW_SHA512: &str = "d00f95d1f4cb1da2f3260a722059527ace73514cd57e1c31b6724d18468fd81002f5da704a0c3c7ccf06a329a975dede38cfacf13387dea9ffd8d7542cae62d0";

#[test]
fn neghip_from_the_slc_is_bit_identical_to_the_raw_file_grid() {
    let from_slc = datasets::load(Dataset::Neghip, Path::new(DEFAULT_DATA_DIR)).unwrap();
    // The voxels as the raw file held them: u8, x fastest.
    let voxels: Vec<u8> = from_slc.scalars().iter().map(|&v| v as u8).collect();
    assert!(from_slc
        .scalars()
        .iter()
        .zip(&voxels)
        .all(|(&s, &b)| s == f32::from(b)));
    assert_eq!(format!("{:x}", Sha512::digest(&voxels)), NEGHIP_RAW_SHA512);
    // Those bytes through the old path (the raw reader, as the loader called
    // it): the same grid, field by field, so the same frames.
    let raw_path = common::scratch_dir("neghip_raw").join("neghip_64x64x64_uint8.raw");
    std::fs::write(&raw_path, &voxels).unwrap();
    let from_raw =
        raw::read_raw_named("Neghip", &raw_path, [64; 3], RawType::U8, [1.0; 3]).unwrap();
    assert_eq!(from_slc.name(), from_raw.name());
    assert_eq!(from_slc.kind(), from_raw.kind());
    assert_eq!(from_slc.node_dims(), from_raw.node_dims());
    assert_eq!(from_slc.positions(), from_raw.positions());
    assert_eq!(from_slc.scalars(), from_raw.scalars());
    assert_eq!(from_slc.scalar_name(), from_raw.scalar_name());
    assert_eq!(from_slc.iblank(), from_raw.iblank());
}

#[test]
fn a_neghip_slc_of_another_size_is_refused_naming_the_file() {
    // A valid 3×3×3 SLC, uncompressed, no icon pixels.
    let dir = common::scratch_dir("neghip_small");
    let mut bytes = b"11111\n3 3 3 8\n1.0 1.0 1.0\n1 6 0 0\n0 0 X".to_vec();
    bytes.extend_from_slice(&[0u8; 27]);
    std::fs::write(dir.join("neghip.slc"), &bytes).unwrap();
    let e = datasets::load(Dataset::Neghip, &dir)
        .unwrap_err()
        .to_string();
    for part in ["neghip.slc", "66×66×66", "found 3×3×3 voxels"] {
        assert!(e.contains(part), "{part:?} missing from: {e}");
    }
}
