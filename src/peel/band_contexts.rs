//! More GL contexts for the bands of an exit pass (not in the paper; the
//! schedule and the bits are the same as one pass).
//!
//! On llvmpipe the thread that calls a draw does its vertex processing,
//! triangle setup and binning; with one context that work is serial,
//! however many bands an iteration is cut into (`bands`). A
//! [`BandContext`] is a thread of its own that owns a second context with
//! the same programs, the same static vertex buffer (shared: the context is
//! made in the first one's EGL share group, so the vertices are not copied)
//! and the same target formats; it draws and reads the bands it is sent while
//! the calling thread draws the others, so the two threads' GL work runs
//! side by side.
//!
//! Why the bits cannot change: a band's pixels come from the band's own
//! triangle list, in order, drawn in one pass under the same state
//! (`GridPasses::pass_band`) on the same driver; which context draws it
//! does not enter. `tests/render_bands.rs` checks it frame by frame.

use super::geometry::TriangleList;
use super::pass_state::{PassCount, PassState};
use super::passes::{BandReadback, GridPasses, SharedVertices};
use crate::error::{Error, Result};
use crate::frame::{DepthFormat, ValueFormat};
use crate::gl::Region;
use glam::Mat4;
use std::sync::mpsc::{channel, Receiver, Sender};
use std::thread::JoinHandle;

use crate::thread_cpu::GL_CONTEXT_THREAD_PREFIX;

/// One band's exit pass, and the buffers it is read into (moved to the
/// context's thread and back, so nothing is allocated per iteration once
/// they have grown).
pub struct BandJob {
    pub view_projection: Mat4,
    pub values: bool,
    pub region: Region,
    pub list: TriangleList,
    /// The band's rows, `region.height · width` pixels each.
    pub ids: Vec<u32>,
    pub depth: Vec<f32>,
    pub value_rows: Vec<f32>,
}

enum Request {
    Prepare {
        width: usize,
        height: usize,
        depth: DepthFormat,
        value: ValueFormat,
    },
    Band(Box<BandJob>),
}

enum Reply {
    Prepared(Result<()>),
    Band(Box<BandJob>, Result<()>),
}

/// A GL context on a thread of its own that draws exit-pass bands.
pub struct BandContext {
    requests: Option<Sender<Request>>,
    replies: Receiver<Reply>,
    thread: Option<JoinHandle<()>>,
    /// The buffers of the last band, kept for the next.
    spare: Option<Box<BandJob>>,
    /// Bands sent and not yet received.
    pending: usize,
}

impl BandContext {
    /// Starts context `index` (1, 2, …) in the share group of the context
    /// whose static vertex buffer is `vertices` (which must outlive it).
    pub fn start(index: usize, vertices: SharedVertices, scalar_range: (f32, f32)) -> Result<Self> {
        let (requests, inbox) = channel::<Request>();
        let (outbox, replies) = channel::<Reply>();
        let thread = std::thread::Builder::new()
            .name(format!("{GL_CONTEXT_THREAD_PREFIX}{index}"))
            .spawn(move || {
                // The context is made, used and dropped in this thread only.
                let passes = GridPasses::sharing(vertices, scalar_range);
                let mut passes = match passes {
                    Ok(p) => {
                        let _ = outbox.send(Reply::Prepared(Ok(())));
                        p
                    }
                    Err(e) => {
                        let _ = outbox.send(Reply::Prepared(Err(e)));
                        return;
                    }
                };
                while let Ok(request) = inbox.recv() {
                    let reply = match request {
                        Request::Prepare {
                            width,
                            height,
                            depth,
                            value,
                        } => {
                            let prepared = passes.prepare(width, height, depth, value);
                            passes.set_pass_count(PassCount::One);
                            Reply::Prepared(prepared)
                        }
                        Request::Band(mut job) => {
                            let drawn = draw_band(&mut passes, &mut job);
                            Reply::Band(job, drawn)
                        }
                    };
                    if outbox.send(reply).is_err() {
                        break;
                    }
                }
            })
            .map_err(|e| {
                Error::Other(format!(
                    "starting the thread of GL band context {index}: {e}"
                ))
            })?;
        let mut context = BandContext {
            requests: Some(requests),
            replies,
            thread: Some(thread),
            spare: None,
            pending: 0,
        };
        context.wait_prepared()?;
        Ok(context)
    }

    fn wait_prepared(&mut self) -> Result<()> {
        match self.replies.recv() {
            Ok(Reply::Prepared(r)) => r,
            Ok(Reply::Band(..)) => Err(Error::Other(
                "GL band context: a band reply out of turn".into(),
            )),
            Err(_) => Err(Error::Other("GL band context: its thread ended".into())),
        }
    }

    fn send(&self, request: Request) -> Result<()> {
        self.requests
            .as_ref()
            .and_then(|s| s.send(request).ok())
            .ok_or_else(|| Error::Other("GL band context: its thread ended".into()))
    }

    /// The same target as the calling context's `GridPasses::prepare`
    /// (a no-op when it already has it; warmed up when it is new).
    pub fn prepare(
        &mut self,
        width: usize,
        height: usize,
        depth: DepthFormat,
        value: ValueFormat,
    ) -> Result<()> {
        self.send(Request::Prepare {
            width,
            height,
            depth,
            value,
        })?;
        self.wait_prepared()
    }

    /// Sends band `region`'s exit pass of `list` (drawn and read on this
    /// context's thread; [`BandContext::receive`] returns it).
    pub fn send_band(
        &mut self,
        view_projection: &Mat4,
        values: bool,
        region: Region,
        list: &TriangleList,
    ) -> Result<()> {
        let mut job = self.spare.take().unwrap_or_else(|| {
            Box::new(BandJob {
                view_projection: Mat4::IDENTITY,
                values: false,
                region,
                list: TriangleList::default(),
                ids: Vec::new(),
                depth: Vec::new(),
                value_rows: Vec::new(),
            })
        });
        job.view_projection = *view_projection;
        job.values = values;
        job.region = region;
        job.list.indices.clear();
        job.list.indices.extend_from_slice(&list.indices);
        self.send(Request::Band(job))?;
        self.pending += 1;
        Ok(())
    }

    /// Waits for the oldest band sent and hands its readback to `take`
    /// (the band's rows: ids, depth, values).
    pub fn receive<T>(&mut self, take: impl FnOnce(&BandJob) -> T) -> Result<T> {
        let reply = self
            .replies
            .recv()
            .map_err(|_| Error::Other("GL band context: its thread ended".into()))?;
        self.pending -= 1;
        match reply {
            Reply::Band(job, drawn) => {
                drawn?;
                let out = take(&job);
                self.spare = Some(job);
                Ok(out)
            }
            Reply::Prepared(_) => Err(Error::Other(
                "GL band context: a prepare reply out of turn".into(),
            )),
        }
    }

    /// Drops the replies of bands sent and not received (after an error of
    /// another band), so the next iteration starts in turn.
    pub fn drain(&mut self) {
        while self.pending > 0 {
            self.pending -= 1;
            if let Ok(Reply::Band(job, _)) = self.replies.recv() {
                self.spare = Some(job);
            }
        }
    }
}

/// The band's exit pass on this thread's context (`GridPasses::pass_band`).
fn draw_band(passes: &mut GridPasses, job: &mut BandJob) -> Result<()> {
    let n = job.region.height * passes.target_width()?;
    job.ids.resize(n, 0);
    job.depth.resize(n, 0.0);
    job.value_rows.resize(if job.values { n } else { 0 }, 0.0);
    passes.upload(&job.list)?;
    let drawn = passes.pass_band(
        &job.view_projection,
        PassState::EXIT,
        job.values,
        job.region,
        BandReadback {
            ids: &mut job.ids,
            depth: &mut job.depth,
            values: &mut job.value_rows,
            first_row: job.region.y,
        },
    );
    passes.set_region(None);
    drawn
}

impl Drop for BandContext {
    fn drop(&mut self) {
        // Closing the channel ends the thread's loop; it drops its context.
        self.requests.take();
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}
