//! The log of a frame's GL calls (`replay`): while a frame is recorded,
//! [`LoggedPasses`] (a [`PassBackend`] around the GL's `GridPasses`) keeps
//! every index upload, cell filter and pass, with whole copies of the
//! three readback buffers after each pass; while one is replayed for its
//! CPU work, it answers each call from the recording, in order, and makes
//! none. A call that is not the one recorded at its place is an error
//! naming the call, never an answer from the wrong pass. Only the replays
//! (`render --replay`, the bench) use it: an ordinary frame's passes go to
//! the GL directly.

use super::geometry::TriangleList;
use super::pass_backend::PassBackend;
use super::pass_state::{PassCount, PassState};
use super::passes::{CellFilter, GridPasses, Readback};
use crate::error::{Error, Result};
use crate::gl::{Attachment, Region};
use glam::Mat4;

/// One GL call of a recorded frame that changes what a pass reads back.
pub(crate) enum PassEvent {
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

/// What a pass's readbacks depend on besides the uploaded list and the
/// cell filter: a pass asked for in a replay must be the recorded one.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct PassKey {
    pub(crate) view_projection: Mat4,
    pub(crate) state: PassState,
    pub(crate) attachment: Attachment,
    pub(crate) region: Option<Region>,
    pub(crate) filtered: bool,
}

pub(crate) struct RecordedPass {
    pub(crate) key: PassKey,
    pub(crate) ids: Vec<u32>,
    pub(crate) depth: Vec<f32>,
    pub(crate) values: Vec<f32>,
}

/// A frame's GL calls in order, with what each pass read back.
#[derive(Default)]
pub struct PassRecording {
    pub(crate) events: Vec<PassEvent>,
    /// The frame's size, which every readback buffer has.
    pub(crate) width: usize,
    pub(crate) height: usize,
    /// Bytes the recording may hold (`None`: no bound), and holds.
    pub(crate) budget_bytes: Option<u64>,
    pub(crate) held_bytes: u64,
}

impl PassRecording {
    /// Counts `bytes` more against the budget: a recording that would not
    /// fit is an error naming the flag, not a process the system kills.
    fn keep(&mut self, bytes: usize) -> Result<()> {
        self.held_bytes += bytes as u64;
        match self.budget_bytes {
            Some(budget) if self.held_bytes > budget => Err(Error::setting(
                "recording",
                format!(
                    "a recording of the frame within {} MB, three quarters of the memory \
                     available (a smaller --size, or fewer passes)",
                    budget >> 20
                ),
                format!(
                    "{} MB held after {} GL calls of a {}x{} frame, and more to come",
                    self.held_bytes >> 20,
                    self.events.len(),
                    self.width,
                    self.height
                ),
            )),
            _ => Ok(()),
        }
    }

    /// The passes recorded (draws with readbacks).
    pub fn pass_count(&self) -> usize {
        self.events
            .iter()
            .filter(|e| matches!(e, PassEvent::Pass(_)))
            .count()
    }

    /// Bytes held: readback copies, index lists, cell filters (counted
    /// as each is kept).
    pub fn bytes(&self) -> usize {
        self.held_bytes as usize
    }
}

/// What [`LoggedPasses`] does with the GL calls of a frame.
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
    Error::Replay(format!(
        "GL call {index} asked for {what}, which is not what the \
         recorded frame did there (a different view, transfer function or pipeline?)"
    ))
}

impl PassLog {
    /// Keeps an upload (recording) or checks it against the recording.
    pub(crate) fn upload(&mut self, indices: &[u32]) -> Result<()> {
        match self {
            PassLog::Recording(r) => {
                r.keep(4 * indices.len())?;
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
                r.keep(filter.map_or(0, |(c, f)| 4 * (c.len() + f.len())))?;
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
    pub(crate) fn record_pass(
        &mut self,
        key: PassKey,
        buffers: (&[u32], &[f32], &[f32]),
    ) -> Result<()> {
        if let PassLog::Recording(r) = self {
            r.keep(4 * (buffers.0.len() + buffers.1.len() + buffers.2.len()))?;
            r.events.push(PassEvent::Pass(RecordedPass {
                key,
                ids: buffers.0.to_vec(),
                depth: buffers.1.to_vec(),
                values: buffers.2.to_vec(),
            }));
        }
        Ok(())
    }

    /// Serving: the recorded readbacks of the next pass swapped into
    /// `buffers` (the recording is used up by one replay).
    pub(crate) fn serve_pass(
        &mut self,
        key: PassKey,
        buffers: (&mut Vec<u32>, &mut Vec<f32>, &mut Vec<f32>),
    ) -> Result<()> {
        let PassLog::Serving { recording, next } = self else {
            return Ok(());
        };
        let index = *next;
        *next += 1;
        match recording.events.get_mut(index) {
            Some(PassEvent::Pass(p)) if p.key == key => {
                std::mem::swap(buffers.0, &mut p.ids);
                std::mem::swap(buffers.1, &mut p.depth);
                std::mem::swap(buffers.2, &mut p.values);
                Ok(())
            }
            _ => Err(diverged("a pass", index)),
        }
    }

    /// Serving: every recorded call was asked for.
    pub(crate) fn finish(&self) -> Result<()> {
        match self {
            PassLog::Serving { recording, next } if *next != recording.events.len() => {
                Err(Error::Replay(format!(
                    "the frame made {next} of the recording's {} GL \
                     calls and finished",
                    recording.events.len()
                )))
            }
            _ => Ok(()),
        }
    }
}

/// The GL's passes with a log: recording (every call made and kept) or
/// serving (every call answered from the recording, none made).
pub(crate) struct LoggedPasses<'a> {
    gl: &'a mut GridPasses,
    log: PassLog,
    /// The region and whether the cell filter is on, as the frame set them
    /// (a recorded pass's `PassKey`).
    region: Option<Region>,
    filtered: bool,
    /// Serving: the readbacks of the last pass answered.
    ids: Vec<u32>,
    depth: Vec<f32>,
    values: Vec<f32>,
}

impl<'a> LoggedPasses<'a> {
    pub(crate) fn new(gl: &'a mut GridPasses, log: PassLog) -> Self {
        LoggedPasses {
            gl,
            log,
            region: None,
            filtered: false,
            ids: Vec::new(),
            depth: Vec::new(),
            values: Vec::new(),
        }
    }

    /// The log, after the frame.
    pub(crate) fn into_log(self) -> PassLog {
        self.log
    }
}

impl PassBackend for LoggedPasses<'_> {
    fn upload(&mut self, list: &TriangleList) -> Result<()> {
        self.log.upload(&list.indices)?;
        if self.log.serving() {
            return Ok(());
        }
        self.gl.upload(list)
    }

    fn set_region(&mut self, region: Option<Region>) {
        self.region = region;
        if !self.log.serving() {
            self.gl.set_region(region);
        }
    }

    fn set_cell_filter(&mut self, filter: Option<CellFilter<'_>>) -> Result<()> {
        self.log
            .cell_filter(self.region, filter.map(|f| (f.cells, f.floors)))?;
        self.filtered = filter.is_some();
        if self.log.serving() {
            return Ok(());
        }
        self.gl.set_cell_filter(filter)
    }

    fn draw_and_read(&mut self, vp: &Mat4, state: PassState, attachment: Attachment) -> Result<()> {
        let key = PassKey {
            view_projection: *vp,
            state,
            attachment,
            region: self.region,
            filtered: self.filtered,
        };
        if self.log.serving() {
            let buffers = (&mut self.ids, &mut self.depth, &mut self.values);
            return self.log.serve_pass(key, buffers);
        }
        self.gl.draw_and_read(vp, state, attachment)?;
        let gl = &*self.gl;
        let buffers = (&gl.ids[..], &gl.depth[..], &gl.values[..]);
        self.log.record_pass(key, buffers)
    }

    fn pass_count(&self) -> PassCount {
        self.gl.pass_count()
    }

    fn readback(&self) -> Readback<'_> {
        if !self.log.serving() {
            return self.gl.readback();
        }
        Readback {
            ids: &self.ids,
            depth: &self.depth,
            values: &self.values,
            first: 0,
        }
    }

    fn for_bands(&mut self) -> Option<&mut GridPasses> {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pass(region: Option<Region>, ids: Vec<u32>) -> PassEvent {
        PassEvent::Pass(RecordedPass {
            key: key(&Mat4::IDENTITY, region),
            depth: vec![0.5; ids.len()],
            values: vec![1.0; ids.len()],
            ids,
        })
    }

    fn key(view_projection: &Mat4, region: Option<Region>) -> PassKey {
        PassKey {
            view_projection: *view_projection,
            state: PassState::EXIT,
            attachment: Attachment::Both,
            region,
            filtered: false,
        }
    }

    fn serving(events: Vec<PassEvent>) -> PassLog {
        PassLog::Serving {
            recording: PassRecording {
                events,
                width: 2,
                height: 1,
                ..Default::default()
            },
            next: 0,
        }
    }

    /// A recording stops, naming the flag, at the first call that would
    /// take it past its budget: here a pass of 2 pixels (24 bytes of
    /// readbacks) after an upload of 3 indices (12 bytes), within 30.
    #[test]
    fn a_recording_past_its_memory_budget_is_an_error() {
        let mut log = PassLog::Recording(PassRecording {
            width: 2,
            height: 1,
            budget_bytes: Some(30),
            ..Default::default()
        });
        log.upload(&[0, 1, 2]).unwrap();
        let (ids, depth, values) = (vec![7u32; 2], vec![0.5f32; 2], vec![1.0f32; 2]);
        let err = log
            .record_pass(key(&Mat4::IDENTITY, None), (&ids, &depth, &values))
            .unwrap_err()
            .to_string();
        assert!(
            err.starts_with("recording:") && err.contains("2x1 frame"),
            "{err}"
        );
        // Without a budget (no /proc/meminfo) the same pass is kept.
        let mut log = PassLog::Recording(PassRecording::default());
        log.upload(&[0, 1, 2]).unwrap();
        log.record_pass(key(&Mat4::IDENTITY, None), (&ids, &depth, &values))
            .unwrap();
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
            key(&Mat4::IDENTITY, None),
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
            key(&Mat4::IDENTITY, region),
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
        let asked = log.serve_pass(key(&other, None), (&mut ids, &mut depth, &mut values));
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
