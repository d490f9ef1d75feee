//! `render::run`, the library's render job, beside frames rendered
//! independently: what the CLI could only show as printed numbers and a
//! PNG. Small frames of the built-in curved shell (no data file).

use curvipeel::frame::{FrameConfig, Renderer};
use curvipeel::integrate::IntegrationSettings;
use curvipeel::metrics;
use curvipeel::preprocess::PeelingMesh;
use curvipeel::reference::{self, OracleOptions, Reentry, ReferenceMode, ReferenceOptions};
use curvipeel::render::{run, RenderJob, RendererChoice};
use curvipeel::scene::input::{load_scene, GridInput, Scene, ViewInput};

/// The built-in curved shell (24×16×12 cells, no data file) at `size`²:
/// small enough for a few frames in a unit test.
fn shell_job(size: usize) -> RenderJob {
    RenderJob::new(
        GridInput {
            dataset: Some("shell".into()),
            ..Default::default()
        },
        ViewInput {
            camera: None,
            azimuth: 0.0,
            elevation: 0.0,
            zoom: 1.0,
            tf: None,
            size: size.to_string(),
        },
    )
}

/// The frame of `shell_job`, set up here from the scene alone (not
/// through the job's own `frame_config`).
fn shell_frame(job: &RenderJob) -> (Scene, FrameConfig) {
    let scene = load_scene(&job.input, &job.view).unwrap();
    let mut config = FrameConfig::new(scene.width, scene.height, scene.camera);
    config.integration = IntegrationSettings {
        sample_distance: scene.sample_distance,
        ..IntegrationSettings::default()
    };
    (scene, config)
}

/// `error`: the numbers in the statistics are the error of the GL image
/// against the exact reference of the same frame with §3.2's re-entry rule,
/// rendered here on its own. Threshold 0: the reference is deterministic
/// (same inputs, same bits), so any difference means the job measured
/// against another frame. The GL frame itself must be close to the truth:
/// RMSE below 1e-5. The closed-form GL integral and the exact one differ
/// by f32 rounding of the segment ends read back (`render --dataset shell
/// --size 48 --error` measures 2.8e-7); a missed or doubled cell costs
/// ~1e-2, so 1e-5 leaves room for rounding and none for a wrong frame.
#[test]
fn the_error_is_the_gl_frames_against_an_independent_exact_reference() {
    let job = RenderJob {
        error: true,
        ..shell_job(24)
    };
    let out = run(&job).unwrap();
    let (scene, config) = shell_frame(&job);
    let options = ReferenceOptions {
        keep_paths: false,
        ..ReferenceOptions::new(ReferenceMode::Exact).with_reentry(Reentry::GlSingle)
    };
    let mesh = PeelingMesh::with_seams(&scene.grid);
    let truth =
        reference::render_with(&scene.grid, &mesh, &scene.transfer, &config, &options).unwrap();
    assert_eq!(out.truth.as_ref(), Some(&truth.image));
    let e = metrics::compare(&out.image, &truth.image).unwrap();
    assert_eq!(out.stats.error_rmse, Some(e.rgba.rmse));
    assert_eq!(out.stats.error_max, Some(e.rgba.max_abs));
    assert!(e.rgba.rmse < 1e-5, "GL against the exact reference: {e:?}");
    assert_eq!(out.stats.renderer, Renderer::PeelGl);
}

/// The CPU reference renderer: its image is the sampled reference's of the
/// frame bit for bit (threshold 0: deterministic), and its schedule columns
/// are the oracle's prediction on those paths, not the GL loop's.
#[test]
fn the_reference_renderer_shows_the_sampled_reference_and_the_oracles_schedule() {
    let job = RenderJob {
        renderer: RendererChoice::Reference(ReferenceMode::Sampled),
        ..shell_job(16)
    };
    let out = run(&job).unwrap();
    let (scene, config) = shell_frame(&job);
    let mesh = PeelingMesh::with_seams(&scene.grid);
    let options = ReferenceOptions::new(ReferenceMode::Sampled).with_reentry(Reentry::GlSingle);
    let frame =
        reference::render_with(&scene.grid, &mesh, &scene.transfer, &config, &options).unwrap();
    assert_eq!(out.image, frame.image);
    let schedule = reference::simulate(&frame.paths, &OracleOptions::as_rendered());
    assert_eq!(out.stats.peel.iterations, schedule.iterations);
    assert_eq!(out.stats.peel.rendered_cells, schedule.rendered_cells);
    assert!(schedule.iterations > 0, "rays cross the shell");
    assert_eq!(out.stats.renderer, Renderer::CpuReference);
    assert!(out.truth.is_none() && out.profiles.is_empty());
}

/// `frames`: the image and the counts are the first frame's, the same bits
/// as a job of one frame (threshold 0: determinism), and the series holds
/// every frame's time.
#[test]
fn later_frames_leave_the_first_frames_image_and_counts() {
    let one = run(&shell_job(16)).unwrap();
    let three = run(&RenderJob {
        frames: 3,
        azimuth_step: 30.0,
        ..shell_job(16)
    })
    .unwrap();
    assert_eq!(one.image, three.image);
    assert_eq!(one.stats.peel, three.stats.peel);
    let series = three.stats.frames.expect("three frames");
    assert_eq!(series.count, 3);
    assert_eq!(series.frames_s.len(), 3);
    assert_eq!(three.profiles.len(), 3);
    assert!(one.stats.frames.is_none());
}

/// No frame at all is refused before anything is read, naming the
/// setting by its library name (the CLI maps it to `--frames`).
#[test]
fn zero_frames_is_refused_naming_the_setting() {
    let e = run(&RenderJob {
        frames: 0,
        ..shell_job(16)
    })
    .err()
    .expect("refused");
    assert!(
        matches!(&e, curvipeel::Error::Setting { setting, .. } if setting == "frames"),
        "{e}"
    );
    assert!(
        !e.to_string().contains("--"),
        "no CLI flag in a library error: {e}"
    );
}

/// `--profile`'s loop parts are laps of one clock inside the frame's: they
/// add up to no more than the frame's wall time, and to most of it (96 %
/// was measured on a 32² frame; 50 % leaves the entry passes and the
/// set-up room on a loaded machine, and still catches a lap that is never
/// timed, the draw or the steps, or one counted twice). A frame of one-pass iterations (this grid is
/// far below `--band-cells`) has draw and step time and no band time.
#[test]
fn the_loop_parts_add_up_to_most_of_the_frame() {
    let out = run(&shell_job(32)).unwrap();
    let p = out.stats.loop_phases;
    let total = out.stats.total_s;
    assert!(p.total_s() <= total, "{p:?} over {total} s");
    assert!(p.total_s() >= 0.5 * total, "{p:?} of {total} s");
    assert!(
        p.draw_s > 0.0 && p.step_s > 0.0 && p.active_cells_s > 0.0,
        "{p:?}"
    );
    assert_eq!(p.bands_s, 0.0, "{p:?}");
    assert_eq!(out.profiles[0].1, p);
}

/// `replay_rounds` (`render --replay`): the statistics carry the frame's
/// GL part and CPU part, each measured alone on a recording of the frame
/// (the job itself fails where a replay is not the recorded frame bit for
/// bit, `render::replay`), and the image and counts stay the frame's own.
#[test]
fn the_replays_measure_the_gl_part_and_the_cpu_part_alone() {
    let plain = run(&shell_job(32)).unwrap();
    let out = run(&RenderJob {
        replay_rounds: 2,
        ..shell_job(32)
    })
    .unwrap();
    assert_eq!(plain.image, out.image);
    assert_eq!(plain.stats.peel, out.stats.peel);
    let r = out.stats.replay.expect("replay times");
    assert_eq!(r.rounds, 2);
    // An entry pass and one exit pass per iteration at least.
    assert!(r.passes > out.stats.peel.iterations, "{r:?}");
    assert!(
        r.gl_alone_s > 0.0 && r.cpu_alone_s > 0.0 && r.one_pass_s > 0.0,
        "{r:?}"
    );
    let bound = r.gl_alone_s.max(r.cpu_alone_s);
    // The job's frame (one frame: its first), over the larger part.
    assert_eq!(r.frame_s, out.stats.total_s);
    assert!(
        (r.frame_over_bound - r.frame_s / bound).abs() < 1e-9,
        "{r:?}"
    );
    // The floor is both parts' CPU seconds shared over the cores.
    let cpu_seconds = r.gl_alone_s * r.gl_alone_cores + r.cpu_alone_s * r.cpu_alone_cores;
    assert!(r.cores >= 1 && r.cpu_seconds_floor_s > 0.0, "{r:?}");
    assert!(
        (r.cpu_seconds_floor_s - cpu_seconds / r.cores as f64).abs() < 1e-9,
        "{r:?}"
    );
    assert!(plain.stats.replay.is_none());
    let e = run(&RenderJob {
        replay_rounds: 1,
        renderer: RendererChoice::Reference(ReferenceMode::Exact),
        ..shell_job(16)
    });
    // The reference has no GL part: the job ignores the rounds there (the
    // CLI refuses --replay with --reference, tests/verify_cli.rs).
    assert!(e.unwrap().stats.replay.is_none());
}
