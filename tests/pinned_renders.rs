//! Pinned renders: the image bits and the loop's counts of a fixed set of
//! frames, so that a change of layout (issue 10: the literal core, the
//! repairs as a layer) provably changes no image and no count.
//!
//! Pinning, not truth: every hash and count below is what commit 37b3709
//! (main's HEAD when `literal-core` branched off) rendered itself, recorded
//! by running this very file on that commit before anything was changed
//! (each failing assertion prints the line to paste). Two deliberate
//! changes since, re-pinned at the merge of `literal-core`: the closed
//! form takes the endpoint-corrected trapezoid rule on short pieces (f32
//! bits of 20 stress frames move within its 1e-9 bound; no count moves),
//! and the cyclic-overlap case's transfer function went from an invalid
//! opacity 2 per unit length to 1 (its counts change with its image).
//! Then the closed form's endpoint rule with two and three Euler–Maclaurin
//! corrections where one is not enough (pieces that took 4-point Gauss
//! before): 18 stress frames re-pinned, their f32 values moved by at most
//! 2.98e-8 (two ulps; 3 to 150 values of 16,384 each, measured against
//! the frames before), no count moved. Whether these images
//! are *right* is what tests/render_datasets.rs, tests/stress_suite.rs and
//! the reference tests check; this file only says they did not move. A
//! deliberate change of an image must update its line here and say why in
//! the commit.
//!
//! Two kinds of frame:
//! * `curvipeel render --dataset X` with every default (Blunt Fin, LOX
//!   Post, Neghip through the data lookup, 256², the fast pipeline): the sha256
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
    // Re-pinned in issue 13: the default view (d) changed on purpose, from
    // the perspective view 41°, 33°, zoom 1.1 (187 iterations, 955,774
    // cells: hash a680cad1…, counts [187, 955774, 235589, 42801, 40, 28,
    // 0…]) to the view `fit-view` found, parallel, 2.2° from the diagonal,
    // which takes the paper's 184 (reference/views/README.md). The renderer
    // did not change: Blunt Fin, LOX Post and the stress frames keep their pins.
    (
        "neghip",
        "e06f247e7d9059b23ebd1ac253ff80a5e83c9bfb3e6cc0059a6b6f94d4a48643",
        [184, 968993, 236593, 36956, 25, 7, 0, 0, 0, 0, 0, 0],
    ),
];

/// `harness::stress::cases(64)` through `stress::render_gl` (see the
/// module docs for the two re-pinned changes).
const LIBRARY_PINS: &[Pin] = &[
    (
        "dented 4x4x1, dent 0.1 (8 non-convex)",
        "aea5b93d331b10839eda9061172a18cb7ab1f79f0ac5575b431e26f1bf035514",
        [7, 64, 16, 1849, 0, 0, 0, 0, 0, 0, 0, 0],
    ),
    (
        "dented 4x4x1 grazing 4°, every re-entry",
        "ef047885796fa9866b6b1d082a370e7c7f65907d2c41d523289ab139e27f1b50",
        [6, 52, 16, 1996, 0, 0, 0, 0, 0, 0, 0, 0],
    ),
    (
        "dented_interior 4x4x2 dent 0.3, 8° elevation",
        "86e5e65220bb7035cf5207a59496d1be12b7ecf449ce24e50af63456a553b153",
        [13, 207, 32, 2120, 3, 5, 29, 0, 0, 0, 0, 0],
    ),
    (
        "dented_interior 4x4x2 dent 0.3, 60° elevation",
        "e0dd572c7dcbb0beb009fef32d5642e66a8b104cd11e8dd5aca69d34c262dfa8",
        [8, 135, 32, 2090, 0, 0, 0, 0, 0, 0, 0, 0],
    ),
    (
        "o_grid 3x16x2 seam j=0/16",
        "9ea55da8dbfdb098527022b801a441a858b2a81bcb68e02d895358226cfc736c",
        [14, 608, 96, 1273, 0, 0, 0, 0, 0, 0, 0, 0],
    ),
    (
        "serpentine 5 layers (5 entries), every re-entry",
        "9c41bad3a001321f08258d619db6bd05ecb714ef0c79b3f3c7474e311313d05c",
        [10, 221, 98, 584, 1, 1, 0, 0, 0, 0, 0, 0],
    ),
    (
        "graded 60x2x2 ratio 1e6",
        "9932d94c76082fde421d01f6822c0a0adeb50d7eed8327b02a40ca9a13861ae6",
        [62, 1087, 240, 1670, 0, 0, 0, 0, 0, 0, 0, 0],
    ),
    (
        "graded ratio 1e6, min_segment_length = diag/2^24",
        "9932d94c76082fde421d01f6822c0a0adeb50d7eed8327b02a40ca9a13861ae6",
        [62, 1087, 240, 1670, 0, 0, 0, 0, 0, 0, 0, 0],
    ),
    (
        "graded ratio 1e6, min_segment_length = diag*1e-3",
        "4e8e47d7b5afcd5b6c3890fd8188ab8923361c5436817aa4d2307704a7534983",
        [62, 1087, 240, 1670, 0, 0, 0, 0, 0, 0, 0, 0],
    ),
    (
        "zero_volume_layer",
        "2e9f42ff8605c2f671794381949ff5d4fd8d88793e35f264ba4837aaae39bf65",
        [7, 82, 27, 2146, 151, 1, 0, 0, 0, 0, 0, 0],
    ),
    (
        "o_grid collapsed axis r0=0",
        "cd1dc19bdea32fcd578db463d944cde96d1036cc8cfe6bd914af7071848adc00",
        [14, 599, 96, 1424, 0, 0, 0, 0, 0, 0, 0, 0],
    ),
    (
        "folded (inverted cell): termination only",
        "afe57fb52494af38239b93345b2af2c09476954a749df4764f8705fcb1cc9f46",
        [9, 36, 3, 1477, 591, 9, 145, 282, 0, 0, 0, 42],
    ),
    (
        "cyclic_overlap (3 sticks)",
        "268bc83d81aa8158be0b59eb7b93c3e05f1411ee919b381fbee78800fe10ff52",
        [4, 39, 19, 332, 0, 1, 25, 0, 0, 0, 0, 0],
    ),
    (
        "offset_tiny 1e6, cells 1e-3",
        "69121fe0b4ae58b7f53cdd079c3730f1bbbaa1cfe5eb18e63c906d37f9148e47",
        [10, 198, 64, 1978, 0, 0, 0, 0, 0, 0, 0, 0],
    ),
    (
        "camera inside warped 6^3",
        "b317e871f60ad961df52b24e2ca8a8ce445cbba808794a0a675a742966c59d80",
        [6, 10, 10, 4096, 0, 0, 0, 0, 0, 0, 0, 0],
    ),
    (
        "camera inside warped 24^3",
        "6980e24aae77fe39503eac0dd3872b21ae9759832e2e4d4bbdc412219d9bdddc",
        [23, 201, 201, 4096, 0, 0, 0, 0, 0, 0, 0, 0],
    ),
    (
        "axis-aligned ortho, pixel centres on vertices/edges/faces",
        "b98cac785118b254ba95304b92ef38955110cb124bf795a23e3b4746bdca8b53",
        [6, 216, 216, 121, 0, 0, 0, 0, 0, 0, 0, 0],
    ),
    (
        "axis-aligned ortho, pixel centres on face interiors",
        "0b70bb0efe91795a1ccde16df3cbf527191c04e3950e4de2a15ad048f7195438",
        [6, 216, 216, 144, 0, 0, 0, 0, 0, 0, 0, 0],
    ),
    (
        "grazing: warped 6^3 from 0.1° off the top",
        "0ab187c06f8f0e933e5ce5725900d941d94270bd8227cf0f7399df31d26d85ef",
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
        "85979469ae1f7dd8007129605c0dff67f9b691cfef094df1cbd75e09d2e09815",
        [1, 1, 1, 2169, 0, 0, 0, 0, 0, 0, 0, 0],
    ),
    (
        "long thin 1000x2x2",
        "c638401b34c9a2cd74bd777e794e88ec589ef528e963ef3572868309538f07c6",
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
