//! The parts of a render job that need no GL: the re-entry rule the
//! reference follows and the summary's words. The jobs themselves render
//! with the GL and run in tests/render_job.rs, a process of their own (a
//! frame's ray threads would count in `thread_cpu`'s unit tests of this
//! process).

use super::*;
use crate::frame::Renderer;
use crate::reference::Reentry;

/// `--reference` and `--error` integrate the entries the GL run does:
/// §3.2's first and farthest by default, every entry with the
/// every-reentry repair, the first only with --no-reentry (a reference
/// with every entry beside a GL run with one compares unlike frames).
#[test]
fn the_reference_takes_the_gl_runs_reentry_rule() {
    let bounds = crate::grid::Bounds {
        min: glam::DVec3::ZERO,
        max: glam::DVec3::ONE,
    };
    let mut config = FrameConfig::new(8, 8, crate::scene::CameraSpec::framing(&bounds));
    assert_eq!(
        reentry_rule(&config, RepairSet::default()),
        Reentry::GlSingle
    );
    assert_eq!(reentry_rule(&config, RepairSet::NONE), Reentry::GlSingle);
    assert_eq!(reentry_rule(&config, RepairSet::ALL), Reentry::All);
    config.reentry = false;
    assert_eq!(reentry_rule(&config, RepairSet::ALL), Reentry::FirstOnly);
}

/// The Table 1 comparison says which flags moved a frame off its row
/// instead of comparing unlike frames, and the statistics say whose the
/// schedule columns are (the oracle's for the CPU reference).
#[test]
fn the_summary_names_changed_flags_and_whose_counts_they_are() {
    let mut stats = FrameStats::default();
    let text =
        summary::beside_table1(crate::published::View::A, &["--size", "--tf"], &stats, 0).unwrap();
    assert_eq!(
        text,
        "published        Table 1 (a) Blunt Fin: not compared, --size, --tf changed the row's \
         setup\n"
    );
    let gl = summary::statistics("g", &stats);
    assert!(gl.contains("(GL loop)") && gl.contains("threads "), "{gl}");
    stats.renderer = Renderer::CpuReference;
    let cpu = summary::statistics("g", &stats);
    assert!(cpu.contains("renderer         cpu-reference\n"), "{cpu}");
    assert!(
        cpu.contains("(oracle: the GL loop predicted") && !cpu.contains("threads "),
        "{cpu}"
    );
    let compared = summary::beside_table1(crate::published::View::A, &[], &stats, 10).unwrap();
    assert!(
        compared.contains("oracle") && compared.contains("paper"),
        "{compared}"
    );
}
