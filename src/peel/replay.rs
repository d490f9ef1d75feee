//! The frame's two parts, each measured alone: a frame recorded pass by
//! pass, then replayed twice (issue 19's "GL alone" and "CPU alone").
//!
//! - **GL alone** ([`PeelingRenderer::replay_gl`]): every recorded index
//!   upload, cell filter and pass (rows 02–06, 08–09, 11–16 and the
//!   repairs' re-passes) drawn and read back again, in the recorded order,
//!   on the same context, with no ray work between them.
//! - **CPU alone** ([`PeelingRenderer::render_from_recording`]): Figure 6
//!   run again with every pass answered from the recording instead of the
//!   GL (the recorded IDs, depths and values are swapped into the readback
//!   buffers: no GL call, no copy), so the rays do exactly the recorded
//!   frame's work: rows 07, 10–11, 17–19, the RLE and the repairs.
//!
//! In a frame drawn one pass per iteration the two take turns, each with
//! both cores to itself; a frame that overlaps them perfectly would take
//! max(GL alone, CPU alone). The recorded frame is drawn one pass per
//! iteration on one GL context (`Pipeline { bands: 1, gl_contexts: 1 }`),
//! whatever the renderer's pipeline otherwise says: a pass per band would
//! add passes that exist only to overlap, and the same bits come out
//! either way (`tests/render_bands.rs`).
//!
//! Each pass keeps whole copies of the three readback buffers (12 bytes a
//! pixel; LOX Post at 512², 150 passes: about 470 MB) and each upload its
//! indices. A replay that asks for other passes than were recorded (a
//! different view, transfer function or pipeline) stops with an error at
//! the first pass that differs; it never renders from the wrong readbacks.

use super::pass_state::PassState;
use super::passes::GridPasses;
use super::{PeelingRenderer, Pipeline};
use crate::error::{Error, Result};
use crate::frame::{FrameConfig, FrameStats, Image};
use crate::gl::{Attachment, Region};
use crate::scene::TransferFunction;
use crate::thread_cpu::{calling_thread_cpu, Snapshot, ThreadCpu};
use glam::Mat4;
use std::time::{Duration, Instant};

/// One GL call of a recorded frame that changes what a pass reads back.
enum PassEvent {
    /// `GridPasses::upload`: the render list's indices.
    Upload(Vec<u32>),
    /// `GridPasses::set_cell_filter` under `region`: the re-passes' cells
    /// and depth floors (whole images), or `None` to end filtering.
    CellFilter {
        region: Option<Region>,
        filter: Option<(Vec<u32>, Vec<f32>)>,
    },
    /// A draw and its readbacks, and the three readback buffers as they
    /// were after it.
    Pass(RecordedPass),
}

struct RecordedPass {
    view_projection: Mat4,
    state: PassState,
    attachment: Attachment,
    region: Option<Region>,
    filtered: bool,
    ids: Vec<u32>,
    depth: Vec<f32>,
    values: Vec<f32>,
}

impl RecordedPass {
    /// Whether a pass asked for now is the one recorded here.
    fn matches(
        &self,
        vp: &Mat4,
        state: PassState,
        attachment: Attachment,
        region: Option<Region>,
        filtered: bool,
    ) -> bool {
        self.view_projection == *vp
            && self.state == state
            && self.attachment == attachment
            && self.region == region
            && self.filtered == filtered
    }
}

/// A frame's GL calls in order, with what each pass read back.
#[derive(Default)]
pub struct PassRecording {
    events: Vec<PassEvent>,
    /// The frame's size, which every readback buffer has.
    width: usize,
    height: usize,
}

impl PassRecording {
    /// The passes recorded (draws with readbacks).
    pub fn pass_count(&self) -> usize {
        self.events
            .iter()
            .filter(|e| matches!(e, PassEvent::Pass(_)))
            .count()
    }

    /// Bytes held: readback copies, index lists, cell filters.
    pub fn bytes(&self) -> usize {
        self.events
            .iter()
            .map(|e| match e {
                PassEvent::Upload(indices) => 4 * indices.len(),
                PassEvent::CellFilter { filter, .. } => {
                    filter.as_ref().map_or(0, |(c, f)| 4 * (c.len() + f.len()))
                }
                PassEvent::Pass(p) => 4 * (p.ids.len() + p.depth.len() + p.values.len()),
            })
            .sum()
    }
}

/// What `GridPasses` does with its GL calls while a log is set.
pub(crate) enum PassLog {
    /// Make every call, and keep it (and each pass's readbacks).
    Recording(PassRecording),
    /// Make none: answer each call from the recording, in order.
    Serving {
        recording: PassRecording,
        next: usize,
    },
}

fn diverged(what: &str, index: usize) -> Error {
    Error::Gl(format!(
        "replay of a recorded frame: GL call {index} asked for {what}, which is not what the \
         recorded frame did there (a different view, transfer function or pipeline?)"
    ))
}

impl PassLog {
    /// Keeps an upload (recording) or checks it against the recording.
    pub(crate) fn upload(&mut self, indices: &[u32]) -> Result<()> {
        match self {
            PassLog::Recording(r) => {
                r.events.push(PassEvent::Upload(indices.to_vec()));
                Ok(())
            }
            PassLog::Serving { recording, next } => {
                let index = *next;
                *next += 1;
                match recording.events.get(index) {
                    Some(PassEvent::Upload(recorded)) if recorded.len() == indices.len() => Ok(()),
                    _ => Err(diverged("an upload", index)),
                }
            }
        }
    }

    pub(crate) fn cell_filter(
        &mut self,
        region: Option<Region>,
        filter: Option<(&[u32], &[f32])>,
    ) -> Result<()> {
        match self {
            PassLog::Recording(r) => {
                r.events.push(PassEvent::CellFilter {
                    region,
                    filter: filter.map(|(c, f)| (c.to_vec(), f.to_vec())),
                });
                Ok(())
            }
            PassLog::Serving { recording, next } => {
                let index = *next;
                *next += 1;
                match recording.events.get(index) {
                    Some(PassEvent::CellFilter {
                        region: r,
                        filter: f,
                    }) if *r == region && f.is_some() == filter.is_some() => Ok(()),
                    _ => Err(diverged("a cell filter", index)),
                }
            }
        }
    }

    /// Whether the calls are only answered (no GL).
    pub(crate) fn serving(&self) -> bool {
        matches!(self, PassLog::Serving { .. })
    }

    /// Recording: keeps a copy of the readbacks a pass just left.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn record_pass(
        &mut self,
        vp: &Mat4,
        state: PassState,
        attachment: Attachment,
        region: Option<Region>,
        filtered: bool,
        buffers: (&[u32], &[f32], &[f32]),
    ) {
        if let PassLog::Recording(r) = self {
            r.events.push(PassEvent::Pass(RecordedPass {
                view_projection: *vp,
                state,
                attachment,
                region,
                filtered,
                ids: buffers.0.to_vec(),
                depth: buffers.1.to_vec(),
                values: buffers.2.to_vec(),
            }));
        }
    }

    /// Serving: the recorded readbacks of the next pass swapped into
    /// `buffers` (the recording is used up by one replay).
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn serve_pass(
        &mut self,
        vp: &Mat4,
        state: PassState,
        attachment: Attachment,
        region: Option<Region>,
        filtered: bool,
        buffers: (&mut Vec<u32>, &mut Vec<f32>, &mut Vec<f32>),
    ) -> Result<()> {
        let PassLog::Serving { recording, next } = self else {
            return Ok(());
        };
        let index = *next;
        *next += 1;
        match recording.events.get_mut(index) {
            Some(PassEvent::Pass(p)) if p.matches(vp, state, attachment, region, filtered) => {
                std::mem::swap(buffers.0, &mut p.ids);
                std::mem::swap(buffers.1, &mut p.depth);
                std::mem::swap(buffers.2, &mut p.values);
                Ok(())
            }
            _ => Err(diverged("a pass", index)),
        }
    }

    /// Serving: every recorded call was asked for.
    fn finish(&self) -> Result<()> {
        match self {
            PassLog::Serving { recording, next } if *next != recording.events.len() => {
                Err(Error::Gl(format!(
                    "replay of a recorded frame: the frame made {next} of the recording's {} GL \
                     calls and finished",
                    recording.events.len()
                )))
            }
            _ => Ok(()),
        }
    }
}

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
            bands: 1,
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
            return Err(Error::Gl(format!(
                "replay of a recorded frame: recorded at {}x{}, asked for {}x{}",
                recording.width, recording.height, config.width, config.height
            )));
        }
        let (image, stats, log) =
            self.render_logged(config, tf, PassLog::Serving { recording, next: 0 })?;
        log.finish()?;
        Ok((image, stats))
    }

    fn render_logged(
        &mut self,
        config: &FrameConfig,
        tf: &TransferFunction,
        log: PassLog,
    ) -> Result<(Image, FrameStats, PassLog)> {
        let pipeline = self.pipeline;
        self.pipeline = self.recorded_pipeline();
        self.pending_log = Some(log);
        let frame = self.render(config, tf);
        self.pipeline = pipeline;
        let log = self.pending_log.take();
        let (image, stats) = frame?;
        Ok((image, stats, log.expect("render_impl hands the log back")))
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
                    passes.set_region(p.region);
                    passes.replay_pass(&p.view_projection, p.state, p.attachment)?;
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
    let ids_and_depth = recorded.attachment == Attachment::Values
        || (passes.ids == recorded.ids && bits(&passes.depth, &recorded.depth));
    let values = recorded.attachment == Attachment::Ids || bits(&passes.values, &recorded.values);
    ids_and_depth && values
}

impl GridPasses {
    /// Sets (or ends, with `None`) the log of the following GL calls.
    pub(crate) fn set_log(&mut self, log: Option<PassLog>) {
        self.log = log;
    }

    pub(crate) fn take_log(&mut self) -> Option<PassLog> {
        self.log.take()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::peel::pass_state::PassState;

    fn pass(region: Option<Region>, ids: Vec<u32>) -> PassEvent {
        PassEvent::Pass(RecordedPass {
            view_projection: Mat4::IDENTITY,
            state: PassState::EXIT,
            attachment: Attachment::Both,
            region,
            filtered: false,
            depth: vec![0.5; ids.len()],
            values: vec![1.0; ids.len()],
            ids,
        })
    }

    fn serving(events: Vec<PassEvent>) -> PassLog {
        PassLog::Serving {
            recording: PassRecording {
                events,
                width: 2,
                height: 1,
            },
            next: 0,
        }
    }

    #[test]
    fn a_served_pass_hands_over_the_recorded_readbacks() {
        let mut log = serving(vec![
            PassEvent::Upload(vec![0, 1, 2]),
            pass(None, vec![7, 9]),
        ]);
        let (mut ids, mut depth, mut values) = (vec![0; 2], vec![0.0; 2], vec![0.0; 2]);
        log.upload(&[5, 6, 7]).unwrap();
        log.serve_pass(
            &Mat4::IDENTITY,
            PassState::EXIT,
            Attachment::Both,
            None,
            false,
            (&mut ids, &mut depth, &mut values),
        )
        .unwrap();
        assert_eq!(ids, [7, 9]);
        assert_eq!(depth, [0.5, 0.5]);
        assert_eq!(values, [1.0, 1.0]);
        log.finish().unwrap();
    }

    #[test]
    fn a_replay_that_asks_for_other_passes_stops_with_an_error() {
        let region = Some(Region {
            x: 0,
            y: 0,
            width: 1,
            height: 1,
        });
        let (mut ids, mut depth, mut values) = (vec![0; 2], vec![0.0; 2], vec![0.0; 2]);
        // Another region than recorded.
        let mut log = serving(vec![pass(None, vec![7, 9])]);
        let asked = log.serve_pass(
            &Mat4::IDENTITY,
            PassState::EXIT,
            Attachment::Both,
            region,
            false,
            (&mut ids, &mut depth, &mut values),
        );
        assert!(asked
            .unwrap_err()
            .to_string()
            .contains("GL call 0 asked for a pass"));
        assert_eq!(ids, [0, 0], "nothing was handed over");
        // Another camera.
        let mut log = serving(vec![pass(None, vec![7, 9])]);
        let other = Mat4::from_scale(glam::Vec3::splat(2.0));
        let asked = log.serve_pass(
            &other,
            PassState::EXIT,
            Attachment::Both,
            None,
            false,
            (&mut ids, &mut depth, &mut values),
        );
        assert!(asked.is_err());
        // An upload where a pass was recorded, and a frame that ends early.
        let mut log = serving(vec![pass(None, vec![7, 9])]);
        assert!(log.upload(&[0, 1, 2]).is_err());
        let log = serving(vec![PassEvent::Upload(vec![0, 1, 2])]);
        assert!(log
            .finish()
            .unwrap_err()
            .to_string()
            .contains("made 0 of the recording's 1"));
    }
}
