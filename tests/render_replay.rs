//! The frame's GL part and CPU part, each replayed alone from a recording
//! of the frame (`peel::replay`, `render --replay`), are the recorded
//! frame's own work: the GL replay reads back the recorded bits in every
//! pass, and Figure 6 answered from the recording (no GL call) gives the
//! recorded image and counts, bit for bit. Checked on Blunt Fin, LOX Post
//! and Neghip with and without re-entry and on every stress case (which
//! between them run every repair, the filtered re-passes included), and
//! a replay that asks for other passes than were recorded is refused.
//!
//! Needs EGL + Mesa and the datasets: fails loudly when either is missing.

mod common;

use common::assert_same_frame;
use curvipeel::frame::FrameConfig;
use curvipeel::grid::datasets::{self, Dataset};
use curvipeel::peel::{mesh_for_rendering, PeelingRenderer, Pipeline};
use curvipeel::scene::presets::{preset, PresetKind};
use curvipeel::scene::TransferFunction;

/// 64² keeps each dataset's three frames (recorded, GL replay, CPU replay)
/// around a second in the test profile and still leaves thousands of rays
/// and over a hundred iterations on Neghip.
const SIZE: usize = 64;

/// Records `config`, replays its GL calls (every pass's readbacks compared
/// with the recorded ones) and its CPU work; returns the passes recorded
/// and the re-passes the frame drew.
fn check_replays(
    name: &str,
    renderer: &mut PeelingRenderer,
    config: &FrameConfig,
    tf: &TransferFunction,
) -> (usize, usize) {
    // The renderer's default pipeline draws large iterations in bands; the
    // recording is one pass per iteration, and must give the same bits.
    renderer.set_pipeline(Pipeline::default());
    let (plain, plain_stats) = renderer
        .render(config, tf)
        .unwrap_or_else(|e| panic!("{name}: {e}"));
    let (recorded, recorded_stats, recording) = renderer
        .record_frame(config, tf)
        .unwrap_or_else(|e| panic!("{name}: recording: {e}"));
    let plain = (&plain, &plain_stats);
    assert_same_frame(
        &format!("{name}: the recorded frame"),
        plain,
        (&recorded, &recorded_stats),
    );
    let passes = recording.pass_count();
    // One entry pass at least, and one exit pass per iteration.
    assert!(
        passes > recorded_stats.peel.iterations,
        "{name}: {passes} passes recorded for {} iterations",
        recorded_stats.peel.iterations
    );
    let gl = renderer
        .replay_gl(config, &recording, true)
        .unwrap_or_else(|e| panic!("{name}: GL replay: {e}"));
    assert_eq!(gl.passes, passes, "{name}: GL replay's passes");
    assert_eq!(gl.differing_passes, 0, "{name}: GL replay read other bits");
    let (answered, answered_stats) = renderer
        .render_from_recording(config, tf, recording)
        .unwrap_or_else(|e| panic!("{name}: CPU replay: {e}"));
    assert_same_frame(
        &format!("{name}: the CPU replay"),
        plain,
        (&answered, &answered_stats),
    );
    (passes, plain_stats.peel.edge_tie_passes)
}

#[test]
fn replays_are_the_recorded_frame_on_the_datasets() {
    common::each_dataset_frame(SIZE, |name, renderer, config, tf| {
        check_replays(name, renderer, config, tf);
    });
}

#[test]
fn replays_are_the_recorded_frame_on_the_stress_cases() {
    let (repassed, _) = common::count_stress_cases(48, |renderer, case| {
        let (_, repasses) = check_replays(&case.name, renderer, &case.config, &case.tf);
        repasses > 0
    });
    // The filtered re-passes (a cell filter uploaded, then a pass) must be
    // among what was recorded and replayed.
    assert!(
        repassed > 0,
        "no stress case drew a re-pass: the cell filter went untested"
    );
}

/// A recording answers only the frame it was made of: asked for another
/// view, the replay stops with an error, and a recording of one size is
/// refused for another.
#[test]
fn a_replay_of_another_frame_is_refused() {
    let grid = datasets::load(Dataset::BluntFin, &common::data()).unwrap_or_else(|e| panic!("{e}"));
    let p = preset(PresetKind::BluntFin, &grid);
    let mut renderer =
        PeelingRenderer::new(&grid, mesh_for_rendering(&grid)).unwrap_or_else(|e| panic!("{e}"));
    let mut config = FrameConfig::new(SIZE, SIZE, p.camera);
    config.integration.sample_distance = p.sample_distance;
    let (_, _, recording) = renderer.record_frame(&config, &p.transfer).unwrap();
    let mut turned = config.clone();
    turned.camera = turned.camera.azimuth(10.0);
    let err = renderer
        .render_from_recording(&turned, &p.transfer, recording)
        .expect_err("a recording served to another view");
    assert!(
        err.to_string().contains("replay of a recorded frame"),
        "unexpected error: {err}"
    );
    let (_, _, recording) = renderer.record_frame(&config, &p.transfer).unwrap();
    let larger = FrameConfig::new(SIZE + 1, SIZE, p.camera);
    let err = renderer
        .render_from_recording(&larger, &p.transfer, recording)
        .expect_err("a recording served at another size");
    assert!(
        err.to_string().contains("recorded at 64x64"),
        "unexpected error: {err}"
    );
    // The renderer is whole again after a refused replay.
    let (_, stats) = renderer.render(&config, &p.transfer).unwrap();
    assert!(stats.peel.iterations > 0);
}

/// `assert_same_frame` compares every count of the schedule and of the
/// repairs: a frame that differs from another in any one of them (the
/// re-entries, entry peels, no-progress iterations and off-grid look-ups
/// among them, which it once left out) is not the same frame, while the
/// drawing's counts may differ. Every repair's counters (the table of
/// `peel::repairs`) are among those compared.
#[test]
fn same_frame_compares_every_schedule_and_repair_count() {
    use curvipeel::frame::{FrameStats, LoopEnd, PeelSummary};
    use curvipeel::peel::RepairKind;
    /// A count's name and a change of that count alone.
    type Change = (&'static str, fn(&mut PeelSummary));
    let base = FrameStats::default();
    let changes: [Change; 19] = [
        ("iterations", |p| p.iterations += 1),
        ("rendered_cells", |p| p.rendered_cells += 1),
        ("distinct_cells", |p| p.distinct_cells += 1),
        ("loop_end", |p| {
            p.end = LoopEnd::Bound {
                iteration: 1,
                unfinished_rays: 1,
            }
        }),
        ("stuck_rays", |p| p.stuck_rays += 1),
        ("stuck_resolutions", |p| p.stuck_resolutions += 1),
        ("edge_tie_rays", |p| p.edge_tie_rays += 1),
        ("edge_tie_passes", |p| p.edge_tie_passes += 1),
        ("deadlocked_rays", |p| p.deadlocked_rays += 1),
        ("cpu_steps", |p| p.cpu_steps += 1),
        ("watchdog_steps", |p| p.watchdog_steps += 1),
        ("reentries", |p| p.reentries += 1),
        ("entry_peels", |p| p.entry_peels += 1),
        ("cycled_rays", |p| p.cycled_rays += 1),
        ("off_grid_rays", |p| p.off_grid_rays += 1),
        // The work the schedule did (the cost model's counts).
        ("ray_visits", |p| p.ray_visits += 1),
        ("segments", |p| p.segments += 1),
        ("pieces", |p| p.pieces += 1),
        ("fragments", |p| p.fragments += 1),
    ];
    for (name, change) in changes {
        let mut other = base.clone();
        change(&mut other.peel);
        assert_ne!(
            common::frame_counts(&base),
            common::frame_counts(&other),
            "a different {name} passed for the same frame"
        );
    }
    let mut fewer_rays = base.clone();
    fewer_rays.rays += 1;
    assert_ne!(
        common::frame_counts(&base),
        common::frame_counts(&fewer_rays)
    );
    // Drawn in bands or not, the schedule is the same.
    let mut drawn_otherwise = base.clone();
    drawn_otherwise.peel.drawn_triangles += 7;
    drawn_otherwise.peel.pass_pixels += 7;
    drawn_otherwise.peel.band_passes += 1;
    drawn_otherwise.peel.culled_triangles += 7;
    drawn_otherwise.peel.exit_passes += 1;
    assert_eq!(
        common::frame_counts(&base),
        common::frame_counts(&drawn_otherwise)
    );
    let names: Vec<String> = common::frame_counts(&base)
        .into_iter()
        .map(|(n, _)| n)
        .collect();
    for kind in RepairKind::ALL {
        for (counter, _, _) in kind.counters(&base.peel) {
            assert!(
                names.iter().any(|n| n == counter),
                "{counter} of {} not compared",
                kind.name()
            );
        }
    }
}
