//! The window of `curvipeel view`: winit's event loop, a worker thread that
//! owns the renderer (and its EGL context), and what keys, the mouse and a
//! script do; the GL objects and draws are in `gl` (GLX, no EGL).

use super::gl::{cell_edges, Gl};
use super::{no_display, Action, Effect, Layer, ViewOptions, ViewState};
use crate::error::{Error, Result};
use crate::frame::FrameConfig;
use crate::grid::CurvilinearGrid;
use crate::harness::trace::{self, Trace};
use crate::peel::RepairSet;
use crate::scene::{Camera, CameraSpec, TransferFunction};
use image::RgbImage;
use std::collections::VecDeque;
use std::path::Path;
use std::sync::mpsc;
use std::time::Instant;
use winit::application::ApplicationHandler;
use winit::event::{ElementState, MouseButton, MouseScrollDelta, WindowEvent};
use winit::event_loop::{ActiveEventLoop, EventLoop, EventLoopProxy};
use winit::keyboard::{Key, NamedKey};
use winit::window::WindowId;

/// A frame to trace.
struct Request {
    generation: u64,
    camera: CameraSpec,
    repairs: RepairSet,
}

/// A traced frame, back from the worker.
struct Traced {
    generation: u64,
    camera: CameraSpec,
    result: std::result::Result<Box<Trace>, String>,
    seconds: f64,
}

/// The worker: owns the renderer (and so its EGL context) in its own thread.
fn spawn_worker(
    grid: CurvilinearGrid,
    config: FrameConfig,
    tf: TransferFunction,
    seams: crate::preprocess::seams::SeamMode,
    proxy: EventLoopProxy<Traced>,
) -> mpsc::Sender<Request> {
    let (send, recv) = mpsc::channel::<Request>();
    std::thread::spawn(move || {
        while let Ok(mut request) = recv.recv() {
            // Only the newest request matters (a drag sends one per release).
            while let Ok(newer) = recv.try_recv() {
                request = newer;
            }
            let mut c = config.clone();
            c.camera = request.camera;
            let started = Instant::now();
            let result = trace::trace_with_seams(&grid, &c, &tf, request.repairs, &[], seams)
                .map(Box::new)
                .map_err(|e| e.to_string());
            let traced = Traced {
                generation: request.generation,
                camera: request.camera,
                result,
                seconds: started.elapsed().as_secs_f64(),
            };
            if proxy.send_event(traced).is_err() {
                break;
            }
        }
    });
    send
}

struct App {
    grid: CurvilinearGrid,
    local_positions: Vec<[f32; 3]>,
    config: FrameConfig,
    scale: u32,
    state: ViewState,
    script: Option<VecDeque<Action>>,
    requests: mpsc::Sender<Request>,
    generation: u64,
    pending: bool,
    frame: Option<(Box<Trace>, CameraSpec)>,
    gl: Option<Gl>,
    error: Option<Error>,
    cursor: (f64, f64),
    drag_from: Option<(f64, f64)>,
    draw_ms: Vec<f64>,
    trace_s: Vec<f64>,
}

impl App {
    fn request(&mut self) {
        self.generation += 1;
        self.pending = true;
        let request = Request {
            generation: self.generation,
            camera: self.state.camera,
            repairs: self.state.repairs(),
        };
        if self.requests.send(request).is_err() {
            self.error = Some(Error::Other("view: the renderer thread ended".into()));
        }
    }

    fn last_iteration(&self) -> usize {
        self.frame
            .as_ref()
            .map_or(0, |(t, _)| t.counters.len().saturating_sub(1))
    }

    /// Applies one action; returns false to quit.
    fn act(&mut self, action: &Action) -> Result<bool> {
        match self.state.apply(action, self.last_iteration()) {
            Effect::Redraw => {}
            Effect::Retrace => self.request(),
            Effect::Screenshot => {
                if let Action::Screenshot(path) = action {
                    self.draw(Some(path))?;
                }
            }
            Effect::Quit => return Ok(false),
        }
        self.update_title();
        if let Some(gl) = &self.gl {
            gl.window.request_redraw();
        }
        Ok(true)
    }

    /// Replays the script up to the next action that needs a new trace.
    fn run_script(&mut self, event_loop: &ActiveEventLoop) -> Result<()> {
        while !self.pending && self.gl.is_some() {
            let Some(action) = self.script.as_mut().and_then(|s| s.pop_front()) else {
                return Ok(());
            };
            if !self.act(&action)? {
                event_loop.exit();
                return Ok(());
            }
        }
        Ok(())
    }

    fn update_title(&self) {
        let (Some(gl), Some((t, _))) = (&self.gl, &self.frame) else {
            return;
        };
        let it = self.state.iteration.min(self.last_iteration());
        let c = &t.counters[it];
        gl.window.set_title(&format!(
            "curvipeel view — {} — iteration {it} of {} — {} — {} — {} active cells, {} rays{}",
            t.grid,
            t.iterations,
            self.state.layer.name(),
            if self.state.literal {
                "literal (Figure 6 only)"
            } else {
                "repaired"
            },
            c.active_cells,
            c.rays_after,
            if self.state.wireframe {
                " — wireframe"
            } else {
                ""
            },
        ));
    }

    fn picture(&self) -> Option<&RgbImage> {
        let (t, _) = self.frame.as_ref()?;
        let images = &t.images[self.state.iteration.min(self.last_iteration())];
        Some(match self.state.layer {
            Layer::Image => &images.image,
            Layer::Ids => &images.ids,
            Layer::Depth => &images.depth,
            Layer::Rays => &images.rays,
            Layer::Cells => &images.cells,
        })
    }

    /// Draws the window; with `screenshot`, reads the framebuffer back
    /// before the swap and writes it as PNG.
    fn draw(&mut self, screenshot: Option<&Path>) -> Result<()> {
        let started = Instant::now();
        let size = (
            self.config.width as u32 * self.scale,
            self.config.height as u32 * self.scale,
        );
        let key = (
            self.generation,
            self.state.iteration.min(self.last_iteration()),
            self.state.layer,
        );
        let picture = self.picture().cloned();
        let wireframe = match (&self.frame, self.state.wireframe) {
            (Some((t, camera)), true) => {
                let vertices =
                    cell_edges(&self.grid, &self.local_positions, &t.active_cells[key.1]);
                let bounds = self.grid.bounds();
                let cam = Camera::new(
                    *camera,
                    self.config.width,
                    self.config.height,
                    &bounds,
                    bounds.center(),
                );
                Some((vertices, cam.gl_view_projection()))
            }
            _ => None,
        };
        let Some(gl) = self.gl.as_mut() else {
            return Ok(());
        };
        gl.draw(
            size,
            picture.as_ref().map(|p| (p, key)),
            wireframe.as_ref().map(|(v, vp)| (v.as_slice(), vp)),
            screenshot,
        )?;
        self.draw_ms.push(started.elapsed().as_secs_f64() * 1e3);
        Ok(())
    }

    fn fail(&mut self, event_loop: &ActiveEventLoop, e: Error) {
        self.error.get_or_insert(e);
        event_loop.exit();
    }
}

impl ApplicationHandler<Traced> for App {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.gl.is_some() {
            return;
        }
        let (w, h) = (
            self.config.width as u32 * self.scale,
            self.config.height as u32 * self.scale,
        );
        match Gl::new(event_loop, w, h) {
            Ok(gl) => {
                self.gl = Some(gl);
                self.request();
            }
            Err(e) => self.fail(event_loop, e),
        }
    }

    fn user_event(&mut self, event_loop: &ActiveEventLoop, traced: Traced) {
        if traced.generation != self.generation {
            return;
        }
        self.pending = false;
        match traced.result {
            Ok(t) => {
                self.trace_s.push(traced.seconds);
                self.frame = Some((t, traced.camera));
                self.update_title();
                if let Some(gl) = &self.gl {
                    gl.window.request_redraw();
                }
                if let Err(e) = self.run_script(event_loop) {
                    self.fail(event_loop, e);
                }
            }
            Err(e) => self.fail(
                event_loop,
                Error::Other(format!("view: tracing the frame: {e}")),
            ),
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        let action = match event {
            WindowEvent::CloseRequested => {
                event_loop.exit();
                return;
            }
            WindowEvent::RedrawRequested => {
                if let Err(e) = self.draw(None) {
                    self.fail(event_loop, e);
                }
                return;
            }
            WindowEvent::KeyboardInput { event, .. } if event.state == ElementState::Pressed => {
                let name = match &event.logical_key {
                    Key::Named(NamedKey::ArrowRight) => "right".to_string(),
                    Key::Named(NamedKey::ArrowLeft) => "left".to_string(),
                    Key::Named(NamedKey::Home) => "home".to_string(),
                    Key::Named(NamedKey::End) => "end".to_string(),
                    Key::Named(NamedKey::Space) => "space".to_string(),
                    Key::Named(NamedKey::Backspace) => "backspace".to_string(),
                    Key::Named(NamedKey::Escape) => "escape".to_string(),
                    Key::Character(c) => c.to_string(),
                    _ => return,
                };
                match Action::from_key(&name) {
                    Some(a) => a,
                    None => return,
                }
            }
            WindowEvent::CursorMoved { position, .. } => {
                self.cursor = (position.x, position.y);
                return;
            }
            WindowEvent::MouseInput {
                state,
                button: MouseButton::Left,
                ..
            } => {
                if state == ElementState::Pressed {
                    self.drag_from = Some(self.cursor);
                    return;
                }
                match self.drag_from.take() {
                    Some((x, y)) if (x, y) != self.cursor => {
                        Action::Orbit(self.cursor.0 - x, self.cursor.1 - y)
                    }
                    _ => return,
                }
            }
            WindowEvent::MouseWheel { delta, .. } => match delta {
                MouseScrollDelta::LineDelta(_, y) => Action::Zoom(y as f64),
                MouseScrollDelta::PixelDelta(p) => Action::Zoom(p.y / 50.0),
            },
            _ => return,
        };
        match self.act(&action) {
            Ok(true) => {}
            Ok(false) => event_loop.exit(),
            Err(e) => self.fail(event_loop, e),
        }
    }
}

/// Runs the window until quit (see the module doc of `view`).
pub fn run(options: ViewOptions) -> Result<()> {
    let event_loop = EventLoop::<Traced>::with_user_event()
        .build()
        .map_err(|e| no_display(&format!("cannot open the X display: {e}")))?;
    let requests = spawn_worker(
        options.grid.clone(),
        options.config.clone(),
        options.transfer.clone(),
        options.seams,
        event_loop.create_proxy(),
    );
    let (_, local_positions) = options.grid.gl_positions();
    let mut app = App {
        local_positions,
        state: ViewState::new(options.config.camera),
        config: options.config,
        grid: options.grid,
        scale: options.scale.max(1),
        script: options.script.map(VecDeque::from),
        requests,
        generation: 0,
        pending: false,
        frame: None,
        gl: None,
        error: None,
        cursor: (0.0, 0.0),
        drag_from: None,
        draw_ms: Vec::new(),
        trace_s: Vec::new(),
    };
    event_loop
        .run_app(&mut app)
        .map_err(|e| Error::Other(format!("view: event loop: {e}")))?;
    if let Some(e) = app.error {
        return Err(e);
    }
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v.get(v.len() / 2).copied().unwrap_or(f64::NAN)
    };
    let (draws, traces) = (app.draw_ms.len(), app.trace_s.len());
    eprintln!(
        "view: {draws} draws, median {:.2} ms (texture, quad, wireframe, glFinish, swap); \
         {traces} traces, median {:.3} s",
        median(&mut app.draw_ms),
        median(&mut app.trace_s)
    );
    Ok(())
}
