//! Helpers shared by the end-to-end tests (each test crate compiles its own
//! copy, hence the `dead_code` allowance).
#![allow(dead_code)]

pub mod http;

use curvipeel::data::DataLookup;
use curvipeel::frame::{FrameConfig, FrameStats, Image};
use curvipeel::grid::datasets::Dataset;
use curvipeel::peel::{mesh_for_rendering, PeelingRenderer};
use curvipeel::scene::presets::{preset, PresetKind};
use curvipeel::scene::TransferFunction;
use std::path::PathBuf;
use std::sync::OnceLock;

/// The data lookup every command uses (`$CURVIPEEL_DATA_DIR`, else the user
/// cache, into which a user's first `cargo test` downloads the files once),
/// with every dataset file present and checked. Panics (the test fails
/// loudly, never skips) naming the three ways to provide the data when a
/// file cannot be had.
pub fn data() -> DataLookup {
    static CHECKED: OnceLock<DataLookup> = OnceLock::new();
    CHECKED
        .get_or_init(|| require_data(DataLookup::from_flag(None)))
        .clone()
}

/// The folder the data is read from (for `--data-dir` and
/// `$CURVIPEEL_DATA_DIR` of a child process), every file present in it.
pub fn data_dir() -> PathBuf {
    data().folder_path().to_path_buf()
}

/// Returns `lookup` if every dataset file can be had through it (found or
/// downloaded, and checked), else panics saying where the data goes.
pub fn require_data(lookup: DataLookup) -> DataLookup {
    for d in Dataset::all() {
        if let Err(e) = d.paths(&lookup) {
            panic!("test data missing: {e}");
        }
    }
    lookup
}

/// The checked path of one dataset file (its flat name), panicking with
/// where the data goes when it cannot be had.
pub fn data_file(dataset: Dataset, flat_name: &str) -> PathBuf {
    let file = dataset
        .files()
        .iter()
        .find(|f| f.flat == flat_name)
        .unwrap_or_else(|| panic!("{flat_name} is not a file of {}", dataset.name()));
    data()
        .path_of(dataset.name(), file)
        .unwrap_or_else(|e| panic!("{e}"))
}

/// A loopback server serving the five data files (from wherever the
/// lookup found them), started once per test binary: what a newcomer's
/// first run downloads, without the network.
pub fn data_server() -> &'static http::TestServer {
    static SERVER: OnceLock<http::TestServer> = OnceLock::new();
    SERVER.get_or_init(|| {
        let files: Vec<(&str, PathBuf)> = Dataset::all()
            .into_iter()
            .flat_map(|d| {
                d.files()
                    .iter()
                    .map(move |f| (f.flat, data_file(d, f.flat)))
            })
            .collect();
        http::TestServer::serving_files(files)
    })
}

/// A fresh scratch directory for one test, under the system temp dir.
pub fn scratch_dir(test: &str) -> PathBuf {
    let d = std::env::temp_dir()
        .join(format!("curvipeel-tests-{}", std::process::id()))
        .join(test);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("create scratch dir");
    d
}

/// Pixels whose RGBA bits differ between two images of one size (the
/// renderer's options, pools and replays must leave every bit).
pub fn differing_pixels(a: &Image, b: &Image) -> usize {
    a.rgba
        .iter()
        .zip(&b.rgba)
        .filter(|(p, q)| p.map(f32::to_bits) != q.map(f32::to_bits))
        .count()
}

/// Asserts that two frames are the same frame: every pixel's bits
/// (threshold 0: the schedule and every image bit must be kept) and every
/// schedule and repair count ([`frame_counts`]); `what` names the second
/// frame.
pub fn assert_same_frame(what: &str, a: (&Image, &FrameStats), b: (&Image, &FrameStats)) {
    assert_eq!(differing_pixels(a.0, b.0), 0, "{what}: pixels differ");
    assert_eq!(frame_counts(a.1), frame_counts(b.1), "{what}: counts");
}

/// The counts of how a frame was drawn, which frames of one schedule drawn
/// otherwise (in bands, on other contexts) do not share: the only fields
/// of `PeelSummary` that [`frame_counts`] leaves out.
pub const DRAWING_COUNTS: [&str; 5] = [
    "drawn_triangles",
    "culled_triangles",
    "pass_pixels",
    "band_passes",
    // One per iteration, one per band of a banded one.
    "exit_passes",
];

/// A frame's schedule and repair counts by name: every field of
/// `PeelSummary` as `--stats` writes it (iterations, cells, the loop's
/// end, every repair's counters, the rays given up or ended on neighbour
/// cycles; a field added later is in too) but [`DRAWING_COUNTS`], and the
/// rays that entered.
pub fn frame_counts(s: &FrameStats) -> Vec<(String, serde_json::Value)> {
    let serde_json::Value::Object(fields) = serde_json::to_value(s.peel).expect("JSON") else {
        panic!("PeelSummary is not written as an object");
    };
    let mut counts: Vec<(String, serde_json::Value)> = fields
        .into_iter()
        .filter(|(name, _)| !DRAWING_COUNTS.contains(&name.as_str()))
        .collect();
    counts.push(("rays".into(), s.rays.into()));
    counts
}

/// Calls `check` with a renderer and the preset view of Blunt Fin, LOX
/// Post and Neghip at `size`², each with and without re-entry, named
/// "dataset, re-entry on/off".
pub fn each_dataset_frame(
    size: usize,
    mut check: impl FnMut(&str, &mut PeelingRenderer, &FrameConfig, &TransferFunction),
) {
    for dataset in [Dataset::BluntFin, Dataset::Post, Dataset::Neghip] {
        let grid =
            curvipeel::grid::datasets::load(dataset, &data()).unwrap_or_else(|e| panic!("{e}"));
        let p = preset(PresetKind::from_dataset_name(dataset.key()), &grid);
        let mut renderer = PeelingRenderer::new(&grid, mesh_for_rendering(&grid))
            .unwrap_or_else(|e| panic!("{e}"));
        for reentry in [true, false] {
            let mut config = FrameConfig::new(size, size, p.camera);
            config.integration.sample_distance = p.sample_distance;
            config.reentry = reentry;
            let name = format!("{dataset}, re-entry {reentry}");
            check(&name, &mut renderer, &config, &p.transfer);
        }
    }
}

/// Calls `check` with a renderer of each stress case
/// (`harness::stress::cases(size)`, the every-reentry repair as the case
/// sets it) and the case; returns how many cases `check` counted (true).
pub fn count_stress_cases(
    size: usize,
    mut check: impl FnMut(&mut PeelingRenderer, &curvipeel::harness::stress::StressCase) -> bool,
) -> (usize, usize) {
    let cases = curvipeel::harness::stress::cases(size);
    let mut counted = 0;
    for case in &cases {
        let mut renderer = PeelingRenderer::new(&case.grid, mesh_for_rendering(&case.grid))
            .unwrap_or_else(|e| panic!("{}: {e}", case.name));
        renderer.set_every_reentry(case.every_reentry);
        if check(&mut renderer, case) {
            counted += 1;
        }
    }
    (counted, cases.len())
}
