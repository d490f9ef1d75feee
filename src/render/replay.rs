//! `render --replay`: the job's frame beside its GL part and its CPU part,
//! each run alone on a recording of the frame (`peel::replay`), the
//! measure of how far the frame is from "max(GL alone, CPU alone)", the
//! floor of a frame whose two parts overlap perfectly.
//!
//! Each round, on the job's first view: the frame drawn one pass per
//! iteration on one context (not recorded: its time), the same frame
//! recorded, the recording's GL calls made again (GL alone, the readbacks
//! compared bit for bit with the recorded ones outside the clock), and
//! Figure 6 answered from the recording (CPU alone, its image compared
//! with the recorded frame's). A difference is an error, not a number.

use crate::error::{Error, Result};
use crate::frame::{FrameConfig, Image, ReplayTimes};
use crate::peel::PeelingRenderer;
use crate::scene::TransferFunction;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// `rounds` rounds of the replays of `config`; `frame_s` is the job's own
/// frame (the median of its later frames, if any), which
/// `frame_over_bound` divides.
pub fn measure(
    renderer: &mut PeelingRenderer,
    config: &FrameConfig,
    tf: &TransferFunction,
    rounds: usize,
    frame_s: f64,
) -> Result<ReplayTimes> {
    let rounds = rounds.max(1);
    let mut one_pass = Vec::new();
    let mut gl_alone = Vec::new();
    let mut cpu_alone = Vec::new();
    let (mut passes, mut recording_mb) = (0, 0.0);
    let mut cores = 1;
    for _ in 0..rounds {
        let (image, stats) = renderer.render_one_pass(config, tf)?;
        one_pass.push(stats.total_s);
        let (recorded_image, _, recording) = renderer.record_frame(config, tf)?;
        if !same_bits(&recorded_image, &image) {
            return Err(replay_error(
                "the recorded frame's image differs from the frame's",
            ));
        }
        passes = recording.pass_count();
        recording_mb = recording.bytes() as f64 / (1024.0 * 1024.0);
        let gl = renderer.replay_gl(config, &recording, true)?;
        if gl.differing_passes > 0 {
            return Err(replay_error(&format!(
                "{} of {} replayed passes read back other bits than the recorded frame",
                gl.differing_passes, gl.passes
            )));
        }
        gl_alone.push((gl.seconds, gl.thread_cpu.cores_used));
        cores = gl.thread_cpu.cores;
        let (cpu_image, cpu_stats) = renderer.render_from_recording(config, tf, recording)?;
        if !same_bits(&cpu_image, &image) {
            return Err(replay_error(
                "the frame answered from the recording gave another image",
            ));
        }
        cpu_alone.push((
            cpu_stats.total_s,
            cpu_stats.cores_used,
            cpu_stats.loop_phases,
        ));
    }
    // The median round of each replay, by its time.
    gl_alone.sort_by(|a, b| a.0.total_cmp(&b.0));
    cpu_alone.sort_by(|a, b| a.0.total_cmp(&b.0));
    let (gl_alone_s, gl_alone_cores) = gl_alone[gl_alone.len() / 2];
    let (cpu_alone_s, cpu_alone_cores, cpu_alone_phases) = cpu_alone[cpu_alone.len() / 2];
    let one_pass_s = median(one_pass);
    let bound = gl_alone_s.max(cpu_alone_s);
    let cpu_seconds = gl_alone_s * gl_alone_cores + cpu_alone_s * cpu_alone_cores;
    Ok(ReplayTimes {
        rounds,
        one_pass_s,
        gl_alone_s,
        cpu_alone_s,
        gl_alone_cores,
        cpu_alone_cores,
        cpu_alone_phases,
        frame_s,
        frame_over_bound: frame_s / bound,
        one_pass_over_bound: one_pass_s / bound,
        passes,
        recording_mb,
        cores,
        cpu_seconds_floor_s: cpu_seconds / cores as f64,
    })
}

fn replay_error(what: &str) -> Error {
    Error::Replay(format!("{what} (the frame is not deterministic: a bug)"))
}

/// The same image, bit for bit.
fn same_bits(a: &Image, b: &Image) -> bool {
    fn bits(i: &Image) -> impl Iterator<Item = u32> + '_ {
        i.rgba.iter().flatten().map(|v| v.to_bits())
    }
    (a.width, a.height) == (b.width, b.height) && bits(a).eq(bits(b))
}
