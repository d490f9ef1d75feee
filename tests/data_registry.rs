//! The registry of the paper's data files (`src/data/registry.rs`) against
//! reference/data/PROVENANCE.md (size and sha256 read from its summary
//! table), no dataset kept in the repository, every file the lookup finds
//! being the registered one, and Neghip as the loader builds it from
//! neghip.slc bit for bit the grid the project used to read from the 64³
//! raw file (whose sha512 open-scivis-datasets publishes, PROVENANCE.md
//! "Neghip").

mod common;

use curvipeel::data::registry;
use curvipeel::grid::datasets::{self, Dataset};
use curvipeel::grid::raw::{self, RawType};
use sha2::{Digest, Sha256, Sha512};
use std::path::Path;

/// The folder of PROVENANCE.md, in the crate's source tree.
const PROVENANCE_DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/reference/data");

/// (file, bytes, sha256) of every row of PROVENANCE.md's summary table
/// that is downloaded (rows marked "not downloaded" are skipped).
fn provenance_rows() -> Vec<(String, u64, String)> {
    let path = Path::new(PROVENANCE_DIR).join("PROVENANCE.md");
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let rows: Vec<_> = text
        .lines()
        .filter(|l| l.starts_with("| ") && !l.starts_with("| dataset") && !l.starts_with("|---"))
        .map(|l| l.split('|').map(str::trim).collect::<Vec<_>>())
        .filter(|c| c.len() > 4 && !c[2].contains("not downloaded"))
        .map(|c| {
            let bytes = c[3].replace(',', "").parse().expect("a byte count");
            (c[2].to_string(), bytes, c[4].to_string())
        })
        .collect();
    assert!(!rows.is_empty(), "no rows read from {}", path.display());
    rows
}

#[test]
fn the_registry_is_what_provenance_records() {
    let mut recorded = provenance_rows();
    recorded.sort();
    let mut registered: Vec<(String, u64, String)> = registry::all_files()
        .map(|f| (f.flat.to_string(), f.bytes, f.sha256.to_string()))
        .collect();
    registered.sort();
    assert_eq!(
        registered, recorded,
        "src/data/registry.rs against PROVENANCE.md"
    );
    // The loader's files are exactly the registered ones.
    let mut loaded: Vec<&str> = Dataset::all()
        .into_iter()
        .flat_map(|d| d.files().iter().map(|f| f.flat))
        .collect();
    loaded.sort();
    let names: Vec<&str> = registered.iter().map(|r| r.0.as_str()).collect();
    assert_eq!(loaded, names);
    // The URLs are pinned to the commit PROVENANCE names.
    let text = std::fs::read_to_string(Path::new(PROVENANCE_DIR).join("PROVENANCE.md")).unwrap();
    assert!(text.contains(registry::UPSTREAM_COMMIT) && text.contains(registry::DEFAULT_BASE_URL));
}

#[test]
fn no_dataset_is_kept_in_the_repository() {
    // reference/data/ holds the provenance and nothing else …
    let present: Vec<String> = std::fs::read_dir(PROVENANCE_DIR)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(present, ["PROVENANCE.md"]);
    // … and no file anywhere in the tracked tree is a registered file (by
    // sha256), under any name.
    let listed = std::process::Command::new("git")
        .args(["ls-files", "-z"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("git, to list the tracked files");
    assert!(listed.status.success(), "git ls-files failed");
    let registered: Vec<&str> = registry::all_files().map(|f| f.sha256).collect();
    for name in listed.stdout.split(|&b| b == 0).filter(|n| !n.is_empty()) {
        let path =
            Path::new(env!("CARGO_MANIFEST_DIR")).join(String::from_utf8_lossy(name).as_ref());
        let Ok(bytes) = std::fs::read(&path) else {
            continue;
        };
        let sha = format!("{:x}", Sha256::digest(&bytes));
        assert!(
            !registered.contains(&sha.as_str()),
            "{} is a copy of a dataset file",
            path.display()
        );
    }
}

#[test]
fn every_file_the_lookup_finds_is_the_registered_one() {
    // common::data() has every file checked by the lookup itself; read them
    // once more here with an independent hash.
    for d in Dataset::all() {
        for f in d.files() {
            let p = common::data_file(d, f.flat);
            let data = std::fs::read(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
            assert_eq!(data.len() as u64, f.bytes, "{}: size", f.flat);
            assert_eq!(
                format!("{:x}", Sha256::digest(&data)),
                f.sha256,
                "{}: sha256",
                f.flat
            );
        }
    }
}

/// The sha512 open-scivis-datasets publishes for neghip_64x64x64_uint8.raw,
/// the file Neghip was read from before it was read from neghip.slc.
const NEGHIP_RAW_SHA512: &str = "d00f95d1f4cb1da2f3260a722059527ace73514cd57e1c31b6724d18468fd81002f5da704a0c3c7ccf06a329a975dede38cfacf13387dea9ffd8d7542cae62d0";

#[test]
fn neghip_from_the_slc_is_bit_identical_to_the_raw_file_grid() {
    let from_slc = datasets::load(Dataset::Neghip, &common::data()).unwrap();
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
    let path = dir.join("neghip.slc");
    std::fs::write(&path, &bytes).unwrap();
    // Through the loader's reader: the lookup itself refuses such a file
    // before any reader sees it (it is not the registered neghip.slc).
    let e = datasets::neghip_from_slc_bytes(&path, &bytes)
        .unwrap_err()
        .to_string();
    for part in ["neghip.slc", "66×66×66", "found 3×3×3 voxels"] {
        assert!(e.contains(part), "{part:?} missing from: {e}");
    }
    // By name, the same file never reaches the reader: it is not the
    // registered one, and the error says what was expected and found.
    let e =
        datasets::load(Dataset::Neghip, &curvipeel::data::DataLookup::folder(&dir)).unwrap_err();
    assert!(matches!(e, curvipeel::Error::DataIntegrity(_)), "{e}");
    let e = e.to_string();
    for part in [
        path.to_string_lossy().as_ref(),
        "expected 156045 bytes with sha256 f0fd58fb",
        &format!("found {} bytes", bytes.len()),
    ] {
        assert!(e.contains(part), "{part:?} missing from: {e}");
    }
}
