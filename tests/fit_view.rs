//! `fit-view` and its record (reference/views/fitted.json): every view the
//! search recorded for Table 1's rows (a), (b), (d) is re-counted here with
//! the schedule oracle and with the GL loop at 256².
//!
//! What is asserted, and what is not:
//! - the oracle reproduces the recorded counts exactly (the record is what
//!   the search measured, not hand-edited numbers);
//! - the GL loop takes exactly the oracle's iterations and draws its cells
//!   within 1 % (the tie re-passes draw some cells twice, as in
//!   tests/render_datasets.rs);
//! - a view recorded as `fitted` is plausible and meets the published pair
//!   under its reading. That is FITTED, not predicted: the view was chosen
//!   by searching for the pair, so this pins the record, it does not
//!   confirm the paper;
//! - a view recorded as `closest` is plausible and does NOT meet the pair:
//!   this pins that the recorded closest view is honest, not that no other
//!   view exists (the README gives the space that was searched).
//!
//! Needs EGL + Mesa and the datasets; fails loudly when either is missing.

mod common;

use curvipeel::harness::fit_view::{self, CellReading, FitScene, Plausibility, Target};
use curvipeel::harness::fitted::{self, Verdict};
use curvipeel::harness::views::ViewSetup;
use curvipeel::preprocess::PeelingMesh;
use curvipeel::published::{self, View};
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_curvipeel");

#[test]
fn every_recorded_view_is_reproduced_by_the_oracle_and_the_gl_loop() {
    let table = published::table1().unwrap();
    for record in fitted::fitted().unwrap() {
        let view = View::parse(&record.view).unwrap();
        let setup = ViewSetup::load(view, &common::data()).unwrap_or_else(|e| panic!("{e}"));
        // The record's seam mode (fit-view --seams; on unless recorded off).
        let mesh = PeelingMesh::with_seam_mode(&setup.grid, record.seams);
        let transfer = fit_view::scale_opacity(&setup.transfer, record.opacity);
        let scene = FitScene {
            grid: &setup.grid,
            mesh: &mesh,
            transfer: &transfer,
            size: 256,
            sample_distance: setup.sample_distance,
        };
        let params = record.params();
        let c = scene.evaluate(&params).unwrap();
        let label = format!(
            "({}) {}, opacity × {}, seams {}",
            record.view,
            params.label(),
            record.opacity,
            record.seams
        );
        assert_eq!(
            (
                c.iterations,
                c.rendered_cells,
                CellReading::WithEntryPasses.cells(&c)
            ),
            (
                record.iterations,
                record.rendered_cells_loop,
                record.rendered_cells_with_entry_passes
            ),
            "{label}: oracle against the record"
        );
        let gl = &fit_view::gl_counts(&scene, &[params]).unwrap_or_else(|e| panic!("{e}"))[0];
        assert_eq!(
            gl.peel.iterations, c.iterations,
            "{label}: GL against the oracle"
        );
        let (drawn, predicted) = (gl.peel.rendered_cells as f64, c.rendered_cells as f64);
        assert!(
            (drawn - predicted).abs() <= 0.01 * predicted,
            "{label}: GL draws {drawn} cells, the oracle {predicted}"
        );
        let row = table.row(view).unwrap();
        let target = Target {
            iterations: row.iterations as usize,
            rendered_cells: row.rendered_cells as usize,
        };
        let reading = record.cell_reading().unwrap();
        let plausibility = Plausibility::of_view(&record.view);
        assert!(
            plausibility.accepts(&params, &c),
            "{label}: recorded, but not {}",
            plausibility.describe()
        );
        let met = target.is_met_by(&c, reading);
        match record.verdict {
            // FITTED: found by searching for the published pair.
            Verdict::Fitted => assert!(met, "{label}: recorded as fitted, but misses {target:?}"),
            Verdict::Closest => assert!(!met, "{label}: recorded as closest, but meets {target:?}"),
        }
        eprintln!(
            "{label}: {:?} under {reading:?}; {} iterations, {} loop cells ({} GL), {} with the \
             entry passes; paper {} / {}",
            record.verdict,
            c.iterations,
            c.rendered_cells,
            gl.peel.rendered_cells,
            CellReading::WithEntryPasses.cells(&c),
            target.iterations,
            target.rendered_cells
        );
    }
}

/// The command end to end on one view (the straight view from above onto
/// Blunt Fin, the reconstructed row (a)): it reports both readings and the
/// GL check, and refuses row (c) by name.
#[test]
fn fit_view_command_on_one_view() {
    let out = Command::new(BIN)
        .args([
            "fit-view",
            "--view",
            "a",
            "--azimuth",
            "0:0:1",
            "--elevation",
            "90:90:1",
            "--projection",
            "persp",
            "--refine",
            "0",
            "--opacity-scale",
            "0,1",
            "--gl",
        ])
        .env("CURVIPEEL_DATA_DIR", common::data_dir())
        .output()
        .expect("run curvipeel");
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{text}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(text.contains("1 views tried"), "{text}");
    assert!(text.contains("GL loop against the oracle"), "{text}");
    // The loop alone misses the paper's 48,275 cells by 26 %; with the
    // entry passes this view meets the pair (as reference/views/fitted.json
    // records and the test above re-counts).
    let sections: Vec<&str> = text.split("## rendered cells read as").collect();
    assert_eq!(sections.len(), 3, "{text}");
    assert!(
        sections[1].contains("views meeting both counts: 0"),
        "{}",
        sections[1]
    );
    assert!(
        sections[2].contains("views meeting both counts: 1 (1 of them plausible)"),
        "{}",
        sections[2]
    );

    let bad = Command::new(BIN)
        .args(["fit-view", "--view", "c"])
        .output()
        .expect("run curvipeel");
    let err = String::from_utf8_lossy(&bad.stderr);
    assert!(!bad.status.success());
    assert!(err.contains("--view") && err.contains("stand-in"), "{err}");
}

/// `--seams both` on one LOX Post view: both searches, then the side-by-side
/// table with a row per reading and seam mode; a bad value names the flag.
#[test]
fn fit_view_puts_the_two_seam_modes_side_by_side() {
    let out = Command::new(BIN)
        .args([
            "fit-view",
            "--view",
            "b",
            "--seams",
            "both",
            "--azimuth",
            "0:0:1",
            "--elevation",
            "0:0:1",
            "--projection",
            "persp",
            "--refine",
            "0",
            "--opacity-scale",
            "1",
        ])
        .env("CURVIPEEL_DATA_DIR", common::data_dir())
        .output()
        .expect("run curvipeel");
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{text}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        text.contains("# seams on") && text.contains("# seams off"),
        "{text}"
    );
    let table = text
        .split("## seams on and off side by side")
        .nth(1)
        .unwrap_or_else(|| panic!("no side-by-side table: {text}"));
    for row in [
        "| loop | on |",
        "| loop | off |",
        "| with entry passes | on |",
        "| with entry passes | off |",
    ] {
        assert!(table.contains(row), "{row}: {table}");
    }
    let bad = Command::new(BIN)
        .args(["fit-view", "--view", "b", "--seams", "maybe"])
        .env("CURVIPEEL_DATA_DIR", common::data_dir())
        .output()
        .expect("run curvipeel");
    let err = String::from_utf8_lossy(&bad.stderr);
    assert!(!bad.status.success());
    assert!(err.contains("--seams") && err.contains("maybe"), "{err}");
}

/// The "64³ cells" of §4.1 against Table 2's 250,047 = 63³: on a grid of
/// 64³ cells the diagonal view takes the Manhattan bound 3·64 − 2 = 190
/// (geometry only, transparent), farther from the paper's 184 than the 187
/// of 63³ cells (tests/oracle_neghip.rs), so reading the text's "64³" as
/// the cell count does not explain 184.
#[test]
fn sixty_four_cubed_cells_take_190_on_the_diagonal() {
    let grid = curvipeel::grid::synthetic::rectilinear(64, 64, 64);
    let mesh = PeelingMesh::new(&grid);
    let tf = curvipeel::scene::TransferFunction::constant([1.0; 3], 0.0);
    let scene = FitScene {
        grid: &grid,
        mesh: &mesh,
        transfer: &tf,
        size: 256,
        sample_distance: 0.1,
    };
    let diagonal = fit_view::ViewParams {
        azimuth: 45.0,
        elevation: 35.26,
        zoom: 1.0,
        parallel: true,
    };
    let c = scene.evaluate(&diagonal).unwrap();
    assert_eq!(c.iterations, 3 * 64 - 2, "{c:?}");
}
