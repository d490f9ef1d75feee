//! The seeded mutation fuzzer (`curvipeel fuzz`, `harness::fuzz`) in short,
//! and every input it found as a regression test.
//!
//! The long run (10⁶ inputs per kind) is a command, not a test: README,
//! "Hardening". This file runs 10⁴ per kind (a few seconds).

use curvipeel::harness::fuzz::{self, FuzzConfig, InputKind, Outcome};
use std::path::{Path, PathBuf};
use std::process::Command;

fn regression(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fuzz_regressions")
        .join(name)
}

/// The kind called `name` (every kind of the formats' table and the harness).
fn kind(name: &str) -> InputKind {
    InputKind::named(name).unwrap_or_else(|| panic!("no input kind {name}"))
}

#[test]
fn ten_thousand_mutations_per_kind_give_no_panic_and_no_garbage() {
    // A seed other than the CLI's default, so the test and a default
    // `curvipeel fuzz` run cover different inputs.
    // The face matcher's kind below: its inputs are scenes, not files.
    let config = FuzzConfig {
        kinds: InputKind::all()
            .into_iter()
            .filter(|k| k.as_str() != "seams")
            .collect(),
        count: 10_000,
        seed: 20261215,
        out_dir: None,
    };
    let stats = fuzz::run(&config, |_| {}).unwrap();
    let table = fuzz::table(&stats);
    println!("{table}");
    for s in &stats {
        assert_eq!(s.inputs, 10_000, "{table}");
        // The goal of issue 12: no panic escapes a reader, nothing accepted is unusable.
        assert_eq!(s.panics, 0, "{:?} panicked:\n{table}", s.kind);
        assert_eq!(s.garbage, 0, "{:?} accepted garbage:\n{table}", s.kind);
        // No reader contains a panic any more (the .vts reader is our own).
        assert_eq!(s.contained_panics, 0, "{table}");
        // The mutations must exercise both paths. In the 10⁶-input run the
        // smallest accepted share was 1.8 % (camera JSON: most mutations
        // break the syntax) and the smallest refused share 81 % (Q): 0.5 %
        // and 50 % leave room for sampling noise at 10⁴ and still catch a
        // mutator that does nothing or a reader that accepts everything.
        assert!(
            s.accepted >= 50,
            "{:?}: {} accepted\n{table}",
            s.kind,
            s.accepted
        );
        assert!(
            s.clean_errors >= 5_000,
            "{:?}: {} refused\n{table}",
            s.kind,
            s.clean_errors
        );
    }
}

/// The face matcher (`harness::fuzz::seams`): every mutated scene keeps
/// its invariants (joins within the tolerance, welds that merge no two
/// nodes of a cell, a consistent table, the shared face joined when its
/// copies are within half the tolerance). 2,000 scenes of up to two 4³-cell
/// blocks take a few seconds; `curvipeel fuzz --input seams` runs more.
#[test]
fn the_face_matcher_keeps_its_invariants_on_mutated_scenes() {
    let config = FuzzConfig {
        kinds: vec![kind("seams")],
        count: 2_000,
        seed: 20261215,
        out_dir: None,
    };
    let stats = fuzz::run(&config, |_| {}).unwrap();
    let table = fuzz::table(&stats);
    println!("{table}");
    let s = &stats[0];
    assert_eq!((s.panics, s.garbage), (0, 0), "{table}");
    // Nearly every mutation still names a scene (only those cut below
    // nine bytes do not): the invariants were checked on most inputs.
    assert!(s.accepted >= 1_500, "{table}");
}

#[test]
fn the_same_seed_gives_the_same_inputs_and_outcomes() {
    let seeds = kind("xyz").seeds();
    for i in [0u64, 1, 977] {
        let a = fuzz::input(kind("xyz"), &seeds, 5, i);
        assert_eq!(a, fuzz::input(kind("xyz"), &seeds, 5, i));
        assert_eq!(
            fuzz::run_one(kind("xyz"), &a),
            fuzz::run_one(kind("xyz"), &a)
        );
    }
    assert_ne!(
        fuzz::input(kind("xyz"), &seeds, 5, 3),
        fuzz::input(kind("xyz"), &seeds, 6, 3)
    );
}

/// A panicking target is counted as a panic with its message, not a crash
/// of the run; an accepted but unusable result is garbage.
#[test]
fn the_driver_classifies_panics_and_garbage() {
    let (outcome, _) = fuzz::classify(|| panic!("a reader bug"));
    // The message, with its location when the fuzz hook is installed (by
    // the run in the test beside this one).
    assert!(
        matches!(&outcome, Outcome::Panic(m) if m.starts_with("a reader bug")),
        "{outcome:?}"
    );
    let (outcome, _) = fuzz::classify(|| {
        Err(curvipeel::Error::Other(format!(
            "{} NaN bounds",
            fuzz::targets::GARBAGE
        )))
    });
    assert!(matches!(outcome, Outcome::Garbage(m) if m.contains("NaN bounds")));
    let (outcome, _) = fuzz::classify(|| Err(curvipeel::Error::Other("refused".into())));
    assert_eq!(outcome, Outcome::CleanError);
}

#[test]
fn seeds_are_accepted_and_an_empty_file_is_a_clean_error() {
    for kind in InputKind::all() {
        for seed in kind.seeds() {
            assert_eq!(fuzz::run_one(kind, &seed).0, Outcome::Accepted, "{kind:?}");
        }
        assert_eq!(fuzz::run_one(kind, b"").0, Outcome::CleanError, "{kind:?}");
    }
}

#[test]
fn vts_files_on_which_vtkio_panicked_are_clean_errors() {
    for name in ["vts-appended-past-end.vts", "vts-appended-offset-10000.vts"] {
        let path = regression(name);
        let e = curvipeel::grid::vts::read_vts(&path, None)
            .err()
            .unwrap_or_else(|| panic!("{name} was accepted"))
            .to_string();
        assert!(
            e.contains(name) && e.contains("expected") && e.contains("found"),
            "{e}"
        );
        // Through the driver: a clean error, no panic raised on the way.
        let bytes = std::fs::read(&path).unwrap();
        let (outcome, contained) = fuzz::run_one(kind("vts"), &bytes);
        assert_eq!(outcome, Outcome::CleanError);
        assert_eq!(contained, None);
    }
}

#[test]
fn a_camera_too_far_for_any_depth_resolution_is_refused_by_the_cli() {
    let path = regression("camera-eye-1e19-away.json");
    let out = Command::new(env!("CARGO_BIN_EXE_curvipeel"))
        .args(["render", "--size", "16", "--out"])
        .arg(std::env::temp_dir().join("curvipeel-fuzz-camera.png"))
        .arg("--camera")
        .arg(&path)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("--camera")
            && stderr.contains("depth resolution")
            && stderr.contains("near"),
        "{stderr}"
    );
    assert!(!stderr.contains("panicked"), "{stderr}");
}
