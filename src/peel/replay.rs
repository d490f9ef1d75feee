//! The frame's two parts, each measured alone: a frame recorded pass by
//! pass, then replayed twice ("GL alone" and "CPU alone").
//!
//! - **GL alone** ([`PeelingRenderer::replay_gl`]): every recorded index
//!   upload, cell filter and pass (rows 02–06, 08–09, 11–16 and the
//!   repairs' re-passes) drawn and read back again, in the recorded order,
//!   on the same context, with no ray work between them.
//! - **CPU alone** ([`PeelingRenderer::render_from_recording`]): Figure 6
//!   run again with every pass answered from the recording instead of the
//!   GL (`pass_log::LoggedPasses`: the recorded IDs, depths and values are
//!   swapped into its readback buffers: no GL call, no copy), so the rays
//!   do exactly the recorded
//!   frame's work: rows 07, 10–11, 17–19, the RLE and the repairs.
//!
//! In a frame drawn one pass per iteration the two take turns, each with
//! both cores to itself; a frame that overlaps them perfectly would take
//! max(GL alone, CPU alone). The recorded frame is drawn one pass per
//! iteration on one GL context (`Pipeline { gl_contexts: 1 }`),
//! whatever the renderer's pipeline otherwise says: a pass per band would
//! add passes that exist only to overlap, and the same bits come out
//! either way (`tests/render_bands.rs`).
//!
//! Each pass keeps whole copies of the three readback buffers (12 bytes a
//! pixel) and each upload its indices: LOX Post at 512², 230 passes, holds
//! 871 MB. A replay that asks for other passes than were recorded (a
//! different view, transfer function or pipeline) stops with an error at
//! the first pass that differs; it never renders from the wrong readbacks.

use super::limits;
pub use super::pass_log::PassRecording;
use super::pass_log::{PassEvent, PassLog, RecordedPass};
use super::passes::GridPasses;
use super::{PeelingRenderer, Pipeline};
use crate::error::{Error, Result};
use crate::frame::{FrameConfig, FrameStats, Image};
use crate::gl::Attachment;
use crate::scene::TransferFunction;
use crate::thread_cpu::{calling_thread_cpu, Snapshot, ThreadCpu};
use std::time::{Duration, Instant};

/// The GL alone: seconds, per-thread CPU, and how many passes read back
/// other bits than were recorded (0, or the GL is not deterministic).
#[derive(Clone, Copy, Debug)]
pub struct GlReplay {
    pub seconds: f64,
    pub thread_cpu: ThreadCpu,
    pub passes: usize,
    pub differing_passes: usize,
}

impl PeelingRenderer {
    /// The pipeline of a recorded frame: this one, drawn one pass per
    /// iteration on one context.
    fn recorded_pipeline(&self) -> Pipeline {
        Pipeline {
            gl_contexts: 1,
            ..self.pipeline
        }
    }

    /// One frame as `render` draws it, one pass per iteration on one GL
    /// context, with every GL call and readback kept for the replays. Its
    /// times include the copies: time the frame itself without recording.
    pub fn record_frame(
        &mut self,
        config: &FrameConfig,
        tf: &TransferFunction,
    ) -> Result<(Image, FrameStats, PassRecording)> {
        let recording = PassRecording {
            width: config.width,
            height: config.height,
            budget_bytes: limits::available_memory_bytes().map(|a| a / 4 * 3),
            ..Default::default()
        };
        let (image, stats, log) = self.render_logged(config, tf, PassLog::Recording(recording))?;
        let PassLog::Recording(recording) = log else {
            unreachable!("a recording log stays a recording");
        };
        Ok((image, stats, recording))
    }

    /// The CPU alone: Figure 6 again on `config` and `tf`, every pass
    /// answered from `recording` (which this uses up), no GL call in the
    /// frame. The image and counts are the recorded frame's.
    pub fn render_from_recording(
        &mut self,
        config: &FrameConfig,
        tf: &TransferFunction,
        recording: PassRecording,
    ) -> Result<(Image, FrameStats)> {
        if (recording.width, recording.height) != (config.width, config.height) {
            return Err(Error::Replay(format!(
                "recorded at {}x{}, asked for {}x{}",
                recording.width, recording.height, config.width, config.height
            )));
        }
        let (image, stats, log) =
            self.render_logged(config, tf, PassLog::Serving { recording, next: 0 })?;
        log.finish()?;
        Ok((image, stats))
    }

    /// The frame a recording is made of, not recorded: `render` drawn one
    /// pass per iteration on one context (the replays' comparison).
    pub fn render_one_pass(
        &mut self,
        config: &FrameConfig,
        tf: &TransferFunction,
    ) -> Result<(Image, FrameStats)> {
        let (image, stats, _) = self.render_with_log(config, tf, None)?;
        Ok((image, stats))
    }

    fn render_logged(
        &mut self,
        config: &FrameConfig,
        tf: &TransferFunction,
        log: PassLog,
    ) -> Result<(Image, FrameStats, PassLog)> {
        let (image, stats, log) = self.render_with_log(config, tf, Some(log))?;
        Ok((image, stats, log.expect("render_impl hands the log back")))
    }

    /// `render` in the recorded pipeline, its GL calls going to `log`.
    fn render_with_log(
        &mut self,
        config: &FrameConfig,
        tf: &TransferFunction,
        log: Option<PassLog>,
    ) -> Result<(Image, FrameStats, Option<PassLog>)> {
        let pipeline = self.pipeline;
        self.pipeline = self.recorded_pipeline();
        self.pending_log = log;
        let frame = self.render(config, tf);
        self.pipeline = pipeline;
        let log = self.pending_log.take();
        let (image, stats) = frame?;
        Ok((image, stats, log))
    }

    /// The GL alone: every call of `recording` made again, in order, timed
    /// from the first to the last (the bit comparison with the recording,
    /// when `compare`, is outside the clock).
    pub fn replay_gl(
        &mut self,
        config: &FrameConfig,
        recording: &PassRecording,
        compare: bool,
    ) -> Result<GlReplay> {
        let pipeline = self.pipeline;
        self.pipeline = self.recorded_pipeline();
        let prepared = self.prepare_passes(config);
        self.pipeline = pipeline;
        prepared?;
        let passes = &mut self.passes;
        let before = Snapshot::now();
        let mut gl_wall = Duration::ZERO;
        let mut gl_cpu = Duration::ZERO;
        let mut differing_passes = 0;
        for event in &recording.events {
            let started = Instant::now();
            let cpu = calling_thread_cpu();
            match event {
                PassEvent::Upload(indices) => passes.upload_indices(indices)?,
                PassEvent::CellFilter { region, filter } => {
                    passes.set_region(*region);
                    passes.set_cell_filter(
                        filter
                            .as_ref()
                            .map(|(cells, floors)| super::passes::CellFilter { cells, floors }),
                    )?
                }
                PassEvent::Pass(p) => {
                    passes.set_region(p.key.region);
                    passes.draw_and_read(&p.key.view_projection, p.key.state, p.key.attachment)?;
                }
            }
            gl_cpu += calling_thread_cpu().saturating_sub(cpu);
            gl_wall += started.elapsed();
            if let (true, PassEvent::Pass(p)) = (compare, event) {
                if !same_readbacks(passes, p) {
                    differing_passes += 1;
                }
            }
        }
        passes.set_region(None);
        let seen = Snapshot::now().since(&before, gl_cpu, gl_wall);
        // The comparisons ran on the calling thread outside GL calls (its
        // "ray" seconds here): they are no part of the GL's work.
        let thread_cpu = ThreadCpu::new(
            seen.gl_calls_s,
            seen.raster_s,
            0.0,
            seen.other_s,
            gl_wall.as_secs_f64(),
        );
        Ok(GlReplay {
            seconds: gl_wall.as_secs_f64(),
            thread_cpu,
            passes: recording.pass_count(),
            differing_passes,
        })
    }
}

/// Whether the pass just replayed read back what `recorded` holds, in the
/// buffers that pass writes.
fn same_readbacks(passes: &GridPasses, recorded: &RecordedPass) -> bool {
    let bits = |a: &[f32], b: &[f32]| {
        a.iter()
            .map(|v| v.to_bits())
            .eq(b.iter().map(|v| v.to_bits()))
    };
    let ids_and_depth = recorded.key.attachment == Attachment::Values
        || (passes.ids == recorded.ids && bits(&passes.depth, &recorded.depth));
    let values =
        recorded.key.attachment == Attachment::Ids || bits(&passes.values, &recorded.values);
    ids_and_depth && values
}
