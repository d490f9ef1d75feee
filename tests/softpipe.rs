//! The counts and the agreement with the exact reference on a second,
//! independent rasteriser: Mesa's softpipe (its own triangle setup, f32
//! edges without vertex snapping, the opposite tie rule;
//! tests/raster_support), the same checks the suite makes on llvmpipe:
//! Table 1's rows at 128² against the schedule oracle and the reference
//! (tests/render_datasets.rs at 256²), Table 1 (a) at 256² against the
//! paper's 75 iterations and the exact reference, `table1 --check`, the
//! stress cases (tests/stress_suite.rs), and the paper's literal waits
//! (tests/render_properties.rs).
//!
//! Mesa reads `GALLIUM_DRIVER` once per process, when the one EGL display
//! opens: every test here selects softpipe first ([`softpipe`]), so this
//! test binary is softpipe's process (the other binaries stay on the
//! default driver). softpipe ships in Debian's libgl1-mesa-dri, as llvmpipe
//! does; a Mesa built without it fails here, saying so.

mod common;
mod raster_support;

use curvipeel::frame::{FrameConfig, LoopEnd};
use curvipeel::gl::{GlContext, Rasterizer};
use curvipeel::grid::synthetic;
use curvipeel::harness::views::ViewSetup;
use curvipeel::harness::{stress, table1};
use curvipeel::peel::{PeelingRenderer, RepairSet};
use curvipeel::preprocess::PeelingMesh;
use curvipeel::published::View;
use curvipeel::reference::{self, OracleOptions, Reentry, ReferenceMode, ReferenceOptions};
use curvipeel::scene::presets::{self, PresetKind};
use std::sync::OnceLock;

/// Selects softpipe for this process, once, before any GL context, and
/// checks that the driver is softpipe on OpenGL 3.3 core or newer.
fn softpipe() {
    static SELECTED: OnceLock<()> = OnceLock::new();
    SELECTED.get_or_init(|| {
        Rasterizer::Softpipe
            .select()
            .unwrap_or_else(|e| panic!("{e}"));
        let context = GlContext::new().unwrap_or_else(|e| panic!("{e}"));
        let info = context.info();
        assert_eq!(info.rasterizer, Some(Rasterizer::Softpipe), "{info:?}");
        assert!(info.version.starts_with("3.3") || info.version.starts_with('4'));
    });
}

#[test]
fn softpipe_is_watertight_does_not_snap_and_breaks_ties_the_other_way() {
    softpipe();
    let context = GlContext::new().unwrap();
    raster_support::check_rasteriser_facts(context.info());
}

/// One Table 1 row at 128² on softpipe against the reference's oracle and
/// image, with the thresholds of tests/render_datasets.rs: the paper's
/// sampling (§3.4) on both sides, the reference with the GL's one
/// re-entry; the loop takes exactly the oracle's iterations (the re-passes
/// restore what an exact rasteriser shows); the cells drawn are the
/// oracle's up to the re-passes' second draws (1 %); no channel differs by
/// one 8-bit level.
fn row_agrees_with_the_oracle(view: View) {
    softpipe();
    let setup = ViewSetup::load(view, &common::data()).unwrap_or_else(|e| panic!("{e}"));
    let mut config = setup.config(128, 128);
    config.integration.method = curvipeel::integrate::IntegrationMethod::Sampled;
    let mesh = PeelingMesh::with_seams(&setup.grid);
    let options = ReferenceOptions::new(ReferenceMode::Sampled).with_reentry(Reentry::GlSingle);
    let exact =
        reference::render_with(&setup.grid, &mesh, &setup.transfer, &config, &options).unwrap();
    let schedule = reference::simulate(&exact.paths, &OracleOptions::as_rendered());
    let mut renderer = PeelingRenderer::new(&setup.grid, mesh).unwrap();
    let (image, stats) = renderer.render(&config, &setup.transfer).unwrap();
    let e = curvipeel::metrics::compare(&image, &exact.image).unwrap();
    eprintln!(
        "softpipe {} at 128²: {} iterations (oracle {}), {} cells (oracle {}), {} re-passes, \
         max {:.2e}, rmse {:.2e}, {:.2} s",
        setup.label(),
        stats.peel.iterations,
        schedule.iterations,
        stats.peel.rendered_cells,
        schedule.rendered_cells,
        stats.peel.edge_tie_passes,
        e.rgba.max_abs,
        e.rgba.rmse,
        stats.total_s
    );
    assert_eq!(stats.peel.end, LoopEnd::Finished);
    assert_eq!(stats.peel.stuck_rays, 0);
    assert_eq!(stats.peel.iterations, schedule.iterations, "GL vs oracle");
    let (drawn, predicted) = (
        stats.peel.rendered_cells as f64,
        schedule.rendered_cells as f64,
    );
    assert!(
        (drawn - predicted).abs() <= 0.01 * predicted,
        "{drawn} vs {predicted} cells"
    );
    assert!(e.rgba.max_abs < 1.0 / 255.0, "{:?}", e.rgba);
}

#[test]
fn table1_a_at_128_agrees_with_the_oracle_and_the_reference() {
    row_agrees_with_the_oracle(View::A);
}

#[test]
fn table1_b_at_128_agrees_with_the_oracle_and_the_reference() {
    row_agrees_with_the_oracle(View::B);
}

#[test]
fn table1_c_at_128_agrees_with_the_oracle_and_the_reference() {
    row_agrees_with_the_oracle(View::C);
}

#[test]
fn table1_d_at_128_agrees_with_the_oracle_and_the_reference() {
    row_agrees_with_the_oracle(View::D);
}

/// Table 1 (a) at the paper's 256² on softpipe, through `table1 --check
/// --rasterizer softpipe --json` (a process of its own): the paper's 75
/// iterations (llvmpipe takes 75 too), both counts within the bounds
/// recorded for both rasterisers (reference/table1_recorded.json: exit 0),
/// and the default closed-form frame within 1e-5 RMSE of the exact
/// reference (llvmpipe: 1.1e-6; what is left is the 24-bit depth of the
/// segment ends; one missed segment costs its pixel ~1e-2, 6e-5 of RMSE
/// over the 19,077 rays).
#[test]
fn table1_a_at_256_keeps_75_iterations_its_bounds_and_the_reference_within_1e_5() {
    let dir = common::scratch_dir("softpipe_table1");
    let json = dir.join("t1.json");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_curvipeel"))
        .args([
            "table1",
            "--views",
            "a",
            "--check",
            "--rasterizer",
            "softpipe",
        ])
        .arg("--json")
        .arg(&json)
        .env("CURVIPEEL_DATA_DIR", common::data_dir())
        .output()
        .unwrap();
    let (stdout, stderr) = (
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr),
    );
    assert!(out.status.success(), "{stdout}\n{stderr}");
    assert!(
        stdout.contains("check (a) iterations 75 within"),
        "{stdout}"
    );
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(v["gl"]["rasterizer"], "softpipe", "{}", v["gl"]);
    let row = &v["rows"][0];
    eprintln!(
        "softpipe (a) at 256²: {} iterations, {} cells, {} re-passes, rmse {}, max {}",
        row["stats"]["iterations"],
        row["stats"]["rendered_cells"],
        row["stats"]["edge_tie_passes"],
        row["error_rmse"],
        row["error_max"]
    );
    assert_eq!(row["stats"]["iterations"], 75);
    let rmse = row["error_rmse"].as_f64().unwrap();
    assert!(rmse < 1e-5, "{rmse}");
}

/// Every stress case at 64² within its bounds on softpipe
/// (harness::stress states each bound and why).
#[test]
fn every_stress_case_terminates_within_its_bounds_on_softpipe() {
    softpipe();
    let rows: Vec<_> = stress::cases(64).iter().map(stress::run_case).collect();
    let table = stress::table(&rows);
    eprintln!("{table}");
    assert!(rows.iter().all(|r| r.passed()), "{table}");
    assert!(rows.iter().all(|r| r.rays > 0), "{table}");
}

/// The paper's literal waits (Figure 6 alone, no repair) deadlock on
/// llvmpipe (tests/render_properties.rs on the default scene at 128²;
/// tests/verify_cli.rs: Blunt Fin stops at iteration 72 with 4,176 of
/// 19,077 rays unfinished), because its vertex snapping gives pixel
/// centres near a shared edge to the neighbour's face. softpipe does not
/// snap (tests/raster_support), and the same frames finish every ray: the
/// default scene at 128² with the repaired loop's iterations and image
/// bits (no repair had anything to do: no tie), Table 1 (a) at 256² in the
/// paper's 75 iterations.
#[test]
fn literal_waits_finish_on_softpipe() {
    softpipe();
    let grid = synthetic::default_scene();
    let preset = presets::preset(PresetKind::DefaultScene, &grid);
    let mut config = FrameConfig::new(128, 128, preset.camera);
    config.integration.sample_distance = preset.sample_distance;
    let mut r = PeelingRenderer::new(&grid, PeelingMesh::new(&grid)).unwrap();
    let (repaired_image, fixed) = r.render(&config, &preset.transfer).unwrap();
    r.set_repairs(RepairSet::NONE);
    let (literal_image, literal) = r.render(&config, &preset.transfer).unwrap();
    eprintln!(
        "softpipe default scene 128²: repaired {} iterations, {} tie rays; literal {:?}, {} \
         iterations, {} of {} rays unfinished",
        fixed.peel.iterations,
        fixed.peel.edge_tie_rays,
        literal.peel.end,
        literal.peel.iterations,
        literal.unfinished_rays,
        literal.rays
    );
    assert_eq!(
        fixed.peel.edge_tie_rays + fixed.peel.deadlocked_rays,
        0,
        "{fixed:?}"
    );
    assert_eq!(literal.peel.end, LoopEnd::Finished, "{literal:?}");
    assert_eq!(literal.peel.iterations, fixed.peel.iterations);
    let bits = |i: &curvipeel::frame::Image| -> Vec<u32> {
        i.rgba.iter().flatten().map(|c| c.to_bits()).collect()
    };
    assert!(
        bits(&literal_image) == bits(&repaired_image),
        "the images differ"
    );

    let setup = ViewSetup::load(View::A, &common::data()).unwrap();
    let mut r = PeelingRenderer::new(&setup.grid, setup.mesh()).unwrap();
    r.set_repairs(RepairSet::NONE);
    let (_, s) = r
        .render(&setup.config(table1::SIZE, table1::SIZE), &setup.transfer)
        .unwrap();
    eprintln!(
        "softpipe (a) 256², literal: {:?}, {} iterations, {} unfinished",
        s.peel.end, s.peel.iterations, s.unfinished_rays
    );
    assert_eq!(s.peel.end, LoopEnd::Finished, "{s:?}");
    assert_eq!((s.peel.iterations, s.unfinished_rays), (75, 0));
}
