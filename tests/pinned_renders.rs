//! Pinned renders: the image bits and the loop's counts of a fixed set of
//! frames, so that a change of layout (issue 10: the literal core, the
//! repairs as a layer) provably changes no image and no count.
//!
//! Pinning, not truth: every hash and count below is what commit 37b3709
//! (main's HEAD when `literal-core` branched off) rendered itself, recorded
//! by running this very file on that commit before anything was changed
//! (each failing assertion prints the line to paste). Whether these images
//! are *right* is what tests/render_datasets.rs, tests/stress_suite.rs and
//! the reference tests check; this file only says they did not move. A
//! deliberate change of an image must update its line here and say why in
//! the commit.
//!
//! Two kinds of frame:
//! * `curvipeel render --dataset X` with every default (Blunt Fin, LOX
//!   Post, Neghip from reference/data, 256², the fast pipeline): the sha256
//!   of the PNG the binary writes and the counts of its --stats JSON;
//! * library renders of the stress cases (`harness::stress::cases(64)`,
//!   which between them run every repair: edge ties, wait cycles, the CPU
//!   step, the every-re-entry peel, neighbour cycles): the sha256 of the
//!   f32 RGBA bits (little endian, pixel order) and the same counts.
//!
//! Needs EGL + Mesa: fails loudly when missing.

mod common;

use curvipeel::frame::{FrameStats, Image};
use serde_json::Value;
use sha2::{Digest, Sha256};
use std::process::Command;

/// The counts pinned for every frame, in this order.
const COUNTS: [&str; 12] = [
    "iterations",
    "rendered_cells",
    "distinct_cells",
    "rays",
    "edge_tie_rays",
    "edge_tie_passes",
    "deadlocked_rays",
    "cpu_steps",
    "watchdog_steps",
    "stuck_rays",
    "off_grid_rays",
    "cycled_rays",
];

fn counts_of(stats: &Value) -> Vec<u64> {
    COUNTS
        .iter()
        .map(|k| {
            stats[*k]
                .as_u64()
                .unwrap_or_else(|| panic!("no count {k} in {stats}"))
        })
        .collect()
}

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

fn image_hash(image: &Image) -> String {
    let mut h = Sha256::new();
    for px in &image.rgba {
        for c in px {
            h.update(c.to_bits().to_le_bytes());
        }
    }
    hex(&h.finalize())
}

/// (name, sha256, counts in `COUNTS` order).
type Pin = (&'static str, &'static str, [u64; 12]);

fn check(name: &str, hash: &str, counts: &[u64], pins: &[Pin]) -> Option<String> {
    let line = format!("(\"{name}\", \"{hash}\", {counts:?}),");
    match pins.iter().find(|p| p.0 == name) {
        Some(p) if p.1 == hash && p.2[..] == *counts => None,
        Some(p) => Some(format!("{name}: pinned {} {:?}\n    now {line}", p.1, p.2)),
        None => Some(format!("{name}: not pinned\n    now {line}")),
    }
}

/// `curvipeel render --dataset X` (every default) at commit 37b3709.
const CLI_PINS: &[Pin] = &[
    (
        "bluntfin",
        "4e3befe9ec009b3dc2af31df41e2889addeec028c76ef77e5394ab5586ccd13d",
        [75, 35623, 19505, 19077, 9, 7, 0, 0, 0, 0, 0, 0],
    ),
    (
        "post",
        "ef2be6ea70c484be1cb1abb67168469bb76dc3fa126a2041733d0eb865c46a2c",
        [142, 181290, 62517, 63665, 83, 55, 0, 0, 0, 0, 0, 0],
    ),
    (
        "neghip",
        "a680cad146f4e843ffdf57ecff80807a1b89c11277035102eecd635542f28e96",
        [187, 955774, 235589, 42801, 40, 28, 0, 0, 0, 0, 0, 0],
    ),
];

/// `harness::stress::cases(64)` through `stress::render_gl` at 37b3709.
const LIBRARY_PINS: &[Pin] = &[
    (
        "dented 4x4x1, dent 0.1 (8 non-convex)",
        "3cd2ebfb713ff0ff391a953a902893045f1dc9754bb8ed66d83147216f7b21ff",
        [7, 64, 16, 1849, 0, 0, 0, 0, 0, 0, 0, 0],
    ),
    (
        "dented 4x4x1 grazing 4°, every re-entry",
        "b8ef90ba3d14f24c3dbdeb0efa1b9841b7ef7a4ce940e8f3d40e3b1ede38d6b4",
        [6, 52, 16, 1996, 0, 0, 0, 0, 0, 0, 0, 0],
    ),
    (
        "dented_interior 4x4x2 dent 0.3, 8° elevation",
        "791e5e1552e4a84d317bda0fde65603a70d828aebab7c962ea69dd9b0494cd23",
        [13, 207, 32, 2120, 3, 5, 29, 0, 0, 0, 0, 0],
    ),
    (
        "dented_interior 4x4x2 dent 0.3, 60° elevation",
        "83701da48ed5e357c261cdb6e3e1e39f720fd710c99026f9ef957c4c29d48bd0",
        [8, 135, 32, 2090, 0, 0, 0, 0, 0, 0, 0, 0],
    ),
    (
        "o_grid 3x16x2 seam j=0/16",
        "c086591fd3792336b39592784a6328f4f3958130fe283e6bce18f682616432f5",
        [14, 608, 96, 1273, 0, 0, 0, 0, 0, 0, 0, 0],
    ),
    (
        "serpentine 5 layers (5 entries), every re-entry",
        "d7ba3f9ed8cb6e4b94ee12e760fa2d8c092c8b163943c0ab06d88694d65bbe75",
        [10, 221, 98, 584, 1, 1, 0, 0, 0, 0, 0, 0],
    ),
    (
        "graded 60x2x2 ratio 1e6",
        "3526ea0fdfffbb9a37f7e1d29ae7ec6faf13e2a0dd1ebe6084d279e964c8dfc9",
        [62, 1087, 240, 1670, 0, 0, 0, 0, 0, 0, 0, 0],
    ),
    (
        "graded ratio 1e6, min_segment_length = diag/2^24",
        "3526ea0fdfffbb9a37f7e1d29ae7ec6faf13e2a0dd1ebe6084d279e964c8dfc9",
        [62, 1087, 240, 1670, 0, 0, 0, 0, 0, 0, 0, 0],
    ),
    (
        "graded ratio 1e6, min_segment_length = diag*1e-3",
        "80e4af264aedc681243e71acf5acab60d3f5ef04e83c5f3f1a05b755f7ed618e",
        [62, 1087, 240, 1670, 0, 0, 0, 0, 0, 0, 0, 0],
    ),
    (
        "zero_volume_layer",
        "4aa879464654269eede068c35df86e3a0157e56dfca83f16cd458d33d057c125",
        [7, 82, 27, 2146, 151, 1, 0, 0, 0, 0, 0, 0],
    ),
    (
        "o_grid collapsed axis r0=0",
        "233a6b57d87855935b9db7ae8fabda27b5d6522e7d765f9042ad968b7a796ee9",
        [14, 599, 96, 1424, 0, 0, 0, 0, 0, 0, 0, 0],
    ),
    (
        "folded (inverted cell): termination only",
        "c80d87ea92d33aefb694cf4a6b2e8ef20567140615e9690ef797b87d1c517187",
        [9, 36, 3, 1477, 591, 9, 145, 282, 0, 0, 0, 42],
    ),
    (
        "cyclic_overlap (3 sticks)",
        "5e6fec65bac13d4d09cfc874af6d728e9c4ffd4be2bafe6419f4b85009414158",
        [3, 28, 19, 332, 0, 0, 0, 0, 0, 0, 0, 0],
    ),
    (
        "offset_tiny 1e6, cells 1e-3",
        "5a85df671cd7923f4b53b492f8c080ca88cf3a6d4b5a714d08e02a1a12e55b01",
        [10, 198, 64, 1978, 0, 0, 0, 0, 0, 0, 0, 0],
    ),
    (
        "camera inside warped 6^3",
        "6f5d000a21242adca81015e1c7c6dcede88adaef6592efef112a2c1be2233185",
        [6, 10, 10, 4096, 0, 0, 0, 0, 0, 0, 0, 0],
    ),
    (
        "camera inside warped 24^3",
        "88aa15c1bae4d6eaaf9977c3fedcabe74e9c186bb6068e02b1be32728f96f202",
        [23, 201, 201, 4096, 0, 0, 0, 0, 0, 0, 0, 0],
    ),
    (
        "axis-aligned ortho, pixel centres on vertices/edges/faces",
        "8fb92d37e4ea3d62cbc16813e81b9b72e1acaa5ba9b30e7e1aab976c317e58db",
        [6, 216, 216, 121, 0, 0, 0, 0, 0, 0, 0, 0],
    ),
    (
        "axis-aligned ortho, pixel centres on face interiors",
        "800da3f34b651e5b695dc58115990d94528293223848e7ca2074c37518f7ab1a",
        [6, 216, 216, 144, 0, 0, 0, 0, 0, 0, 0, 0],
    ),
    (
        "grazing: warped 6^3 from 0.1° off the top",
        "e6b65c4b93c2b7d760e0d4aebdc31d0b56110b5ff631067d3642e6c7d38bd31d",
        [10, 358, 216, 1681, 0, 0, 0, 1, 0, 0, 1, 0],
    ),
    (
        "fully opaque TF (opacity 1e3 per unit)",
        "9fe97a26d3fa424eaa6bc02054f824018b27779fa65e0996f7ed52a6d30cc61f",
        [1, 91, 91, 2080, 0, 0, 0, 0, 0, 0, 0, 0],
    ),
    (
        "fully transparent TF",
        "de2f256064a0af797747c2b97505dc0b9f3df0de4f489eac731c23ae9ca9cc31",
        [16, 771, 216, 2080, 0, 0, 0, 0, 0, 0, 0, 0],
    ),
    (
        "single cell",
        "818edd14552564c32b8dce9f614e1665620da310f53f0ea9bcb8226682cee145",
        [1, 1, 1, 2169, 0, 0, 0, 0, 0, 0, 0, 0],
    ),
    (
        "long thin 1000x2x2",
        "25ff9ab0fb630d778ad49d5cf6af8e3179e508ab6ff1b72a50ccd03861f12378",
        [5, 29, 29, 9, 0, 0, 0, 0, 0, 0, 0, 0],
    ),
];

#[test]
fn default_renders_of_the_datasets_are_unchanged() {
    let dir = common::scratch_dir("pinned_renders");
    let data = common::data_dir();
    let mut wrong = Vec::new();
    for name in ["bluntfin", "post", "neghip"] {
        let png = dir.join(format!("{name}.png"));
        let json = dir.join(format!("{name}.json"));
        let out = Command::new(env!("CARGO_BIN_EXE_curvipeel"))
            .args(["render", "--dataset", name, "--data-dir"])
            .arg(&data)
            .arg("--out")
            .arg(&png)
            .arg("--stats")
            .arg(&json)
            .output()
            .expect("runs the binary");
        assert!(
            out.status.success(),
            "{name}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let hash = hex(&Sha256::digest(std::fs::read(&png).unwrap()));
        let stats: Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
        wrong.extend(check(name, &hash, &counts_of(&stats), CLI_PINS));
    }
    assert!(wrong.is_empty(), "changed renders:\n{}", wrong.join("\n"));
}

#[test]
fn library_renders_of_the_stress_cases_are_unchanged() {
    let mut wrong = Vec::new();
    for case in curvipeel::harness::stress::cases(64) {
        let (image, _, stats) = curvipeel::harness::stress::render_gl(&case)
            .unwrap_or_else(|e| panic!("{}: {e}", case.name));
        let stats: Value = serde_json::to_value::<&FrameStats>(&stats).unwrap();
        let name: &'static str = Box::leak(case.name.clone().into_boxed_str());
        wrong.extend(check(
            name,
            &image_hash(&image),
            &counts_of(&stats),
            LIBRARY_PINS,
        ));
    }
    assert!(wrong.is_empty(), "changed renders:\n{}", wrong.join("\n"));
}
