//! The window of `curvipeel view`: winit's X11 backend and a GLX context
//! from glutin (no EGL here: the renderer's surfaceless EGL display stays
//! the process's only one), a worker thread that owns the renderer, and the
//! two draws (the picture as a texture, the wireframe as lines).

use super::{no_display, Action, Effect, Layer, ViewOptions, ViewState};
use crate::error::{Error, Result};
use crate::frame::FrameConfig;
use crate::grid::CurvilinearGrid;
use crate::harness::trace::{self, Trace};
use crate::peel::RepairSet;
use crate::scene::{Camera, CameraSpec, TransferFunction};
use glow::HasContext;
use glutin::config::{ConfigTemplateBuilder, GlConfig};
use glutin::context::{
    ContextApi, ContextAttributesBuilder, GlProfile, NotCurrentGlContext, PossiblyCurrentContext,
    Version,
};
use glutin::display::{GetGlDisplay, GlDisplay};
use glutin::surface::{GlSurface, Surface, WindowSurface};
use glutin_winit::{DisplayBuilder, GlWindow};
use image::RgbImage;
use std::collections::VecDeque;
use std::path::Path;
use std::sync::mpsc;
use std::time::Instant;
use winit::application::ApplicationHandler;
use winit::dpi::PhysicalSize;
use winit::event::{ElementState, MouseButton, MouseScrollDelta, WindowEvent};
use winit::event_loop::{ActiveEventLoop, EventLoop, EventLoopProxy};
use winit::keyboard::{Key, NamedKey};
use winit::raw_window_handle::HasWindowHandle;
use winit::window::{Window, WindowId};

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
            let result = trace::trace(&grid, &c, &tf, request.repairs, &[])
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

/// The window's GL objects.
struct Gl {
    window: Window,
    surface: Surface<WindowSurface>,
    context: PossiblyCurrentContext,
    gl: glow::Context,
    quad: glow::Program,
    lines: glow::Program,
    empty_vao: glow::VertexArray,
    line_vao: glow::VertexArray,
    line_buffer: glow::Buffer,
    texture: glow::Texture,
    /// (generation, iteration, layer) of the picture in `texture`.
    uploaded: Option<(u64, usize, Layer)>,
}

fn gl_error(what: &str, e: impl std::fmt::Display) -> Error {
    Error::Gl(format!("view window: {what}: {e}"))
}

fn program(gl: &glow::Context, name: &str, vertex: &str, fragment: &str) -> Result<glow::Program> {
    // SAFETY: plain shader compilation on the current (GLX) context.
    unsafe {
        let p = gl.create_program().map_err(|e| gl_error(name, e))?;
        let mut shaders = Vec::new();
        for (kind, src) in [
            (glow::VERTEX_SHADER, vertex),
            (glow::FRAGMENT_SHADER, fragment),
        ] {
            let s = gl.create_shader(kind).map_err(|e| gl_error(name, e))?;
            gl.shader_source(s, src);
            gl.compile_shader(s);
            if !gl.get_shader_compile_status(s) {
                return Err(gl_error(name, gl.get_shader_info_log(s)));
            }
            gl.attach_shader(p, s);
            shaders.push(s);
        }
        gl.link_program(p);
        if !gl.get_program_link_status(p) {
            return Err(gl_error(name, gl.get_program_info_log(p)));
        }
        for s in shaders {
            gl.detach_shader(p, s);
            gl.delete_shader(s);
        }
        Ok(p)
    }
}

impl Gl {
    fn new(event_loop: &ActiveEventLoop, width: u32, height: u32) -> Result<Gl> {
        let attributes = Window::default_attributes()
            .with_title("curvipeel view")
            .with_inner_size(PhysicalSize::new(width, height))
            .with_resizable(false);
        let (window, config) = DisplayBuilder::new()
            .with_window_attributes(Some(attributes))
            .build(event_loop, ConfigTemplateBuilder::new(), |configs| {
                // No multisampling: one sample per pixel, so a texel shown
                // 1:1 reads back as itself.
                configs
                    .min_by_key(|c| (c.num_samples(), c.srgb_capable()))
                    .expect("GLX offers at least one config")
            })
            .map_err(|e| no_display(&format!("no GLX window: {e}")))?;
        let window = window.ok_or_else(|| gl_error("window", "not created"))?;
        let handle = window
            .window_handle()
            .map_err(|e| gl_error("window handle", e))?
            .as_raw();
        let display = config.display();
        let context_attributes = ContextAttributesBuilder::new()
            .with_profile(GlProfile::Core)
            .with_context_api(ContextApi::OpenGl(Some(Version::new(3, 3))))
            .build(Some(handle));
        // SAFETY: the handle is the live window's; the config is the display's.
        let not_current = unsafe { display.create_context(&config, &context_attributes) }
            .map_err(|e| gl_error("GLX context", e))?;
        let surface_attributes = window
            .build_surface_attributes(Default::default())
            .map_err(|e| gl_error("surface attributes", e))?;
        // SAFETY: as above.
        let surface = unsafe { display.create_window_surface(&config, &surface_attributes) }
            .map_err(|e| gl_error("GLX surface", e))?;
        let context = not_current
            .make_current(&surface)
            .map_err(|e| gl_error("make current", e))?;
        // SAFETY: the GLX context is current in this thread.
        let gl =
            unsafe { glow::Context::from_loader_function_cstr(|s| display.get_proc_address(s)) };
        let quad = program(
            &gl,
            "picture",
            include_str!("../../../glsl/view_quad.vert"),
            include_str!("../../../glsl/view_quad.frag"),
        )?;
        let lines = program(
            &gl,
            "wireframe",
            include_str!("../../../glsl/view_lines.vert"),
            include_str!("../../../glsl/view_lines.frag"),
        )?;
        // SAFETY: object creation on the current context.
        unsafe {
            let empty_vao = gl.create_vertex_array().map_err(|e| gl_error("VAO", e))?;
            let line_vao = gl.create_vertex_array().map_err(|e| gl_error("VAO", e))?;
            let line_buffer = gl.create_buffer().map_err(|e| gl_error("buffer", e))?;
            gl.bind_vertex_array(Some(line_vao));
            gl.bind_buffer(glow::ARRAY_BUFFER, Some(line_buffer));
            gl.enable_vertex_attrib_array(0);
            gl.vertex_attrib_pointer_f32(0, 3, glow::FLOAT, false, 12, 0);
            gl.bind_vertex_array(None);
            let texture = gl.create_texture().map_err(|e| gl_error("texture", e))?;
            gl.bind_texture(glow::TEXTURE_2D, Some(texture));
            for p in [glow::TEXTURE_MIN_FILTER, glow::TEXTURE_MAG_FILTER] {
                gl.tex_parameter_i32(glow::TEXTURE_2D, p, glow::NEAREST as i32);
            }
            for p in [glow::TEXTURE_WRAP_S, glow::TEXTURE_WRAP_T] {
                gl.tex_parameter_i32(glow::TEXTURE_2D, p, glow::CLAMP_TO_EDGE as i32);
            }
            Ok(Gl {
                window,
                surface,
                context,
                gl,
                quad,
                lines,
                empty_vao,
                line_vao,
                line_buffer,
                texture,
                uploaded: None,
            })
        }
    }
}

/// The 12 edges of each of `cells`, as line vertices in the renderer's
/// re-centred f32 positions.
fn cell_edges(grid: &CurvilinearGrid, local: &[[f32; 3]], cells: &[u32]) -> Vec<f32> {
    let [cx, cy, _] = grid.cell_dims();
    let mut out = Vec::with_capacity(cells.len() * 72);
    for &cell in cells {
        let c = cell as usize;
        let (i, j, k) = (c % cx, (c / cx) % cy, c / (cx * cy));
        let node = |a: usize, b: usize, d: usize| local[grid.node_index(i + a, j + b, k + d)];
        for u in 0..2 {
            for v in 0..2 {
                for (p, q) in [
                    (node(0, u, v), node(1, u, v)),
                    (node(u, 0, v), node(u, 1, v)),
                    (node(u, v, 0), node(u, v, 1)),
                ] {
                    out.extend_from_slice(&p);
                    out.extend_from_slice(&q);
                }
            }
        }
    }
    out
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
        let (w, h) = (
            self.config.width as u32 * self.scale,
            self.config.height as u32 * self.scale,
        );
        let key = (
            self.generation,
            self.state.iteration.min(self.last_iteration()),
            self.state.layer,
        );
        let picture = self.picture().cloned();
        let wire = match (&self.frame, self.state.wireframe) {
            (Some((t, camera)), true) => {
                let it = key.1;
                let vertices = cell_edges(&self.grid, &self.local_positions, &t.active_cells[it]);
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
        let g = &gl.gl;
        // SAFETY: GL calls on the window's current context with objects it made.
        unsafe {
            g.viewport(0, 0, w as i32, h as i32);
            for cap in [
                glow::DITHER,
                glow::BLEND,
                glow::DEPTH_TEST,
                glow::CULL_FACE,
                glow::FRAMEBUFFER_SRGB,
                glow::MULTISAMPLE,
            ] {
                g.disable(cap);
            }
            g.clear_color(0.16, 0.16, 0.16, 1.0);
            g.clear(glow::COLOR_BUFFER_BIT);
            if let Some(p) = &picture {
                g.active_texture(glow::TEXTURE0);
                g.bind_texture(glow::TEXTURE_2D, Some(gl.texture));
                if gl.uploaded != Some(key) {
                    g.pixel_store_i32(glow::UNPACK_ALIGNMENT, 1);
                    g.tex_image_2d(
                        glow::TEXTURE_2D,
                        0,
                        glow::RGB8 as i32,
                        p.width() as i32,
                        p.height() as i32,
                        0,
                        glow::RGB,
                        glow::UNSIGNED_BYTE,
                        glow::PixelUnpackData::Slice(Some(p.as_raw())),
                    );
                    gl.uploaded = Some(key);
                }
                g.use_program(Some(gl.quad));
                let loc = g.get_uniform_location(gl.quad, "u_picture");
                g.uniform_1_i32(loc.as_ref(), 0);
                g.bind_vertex_array(Some(gl.empty_vao));
                g.draw_arrays(glow::TRIANGLE_STRIP, 0, 4);
            }
            if let Some((vertices, vp)) = &wire {
                g.use_program(Some(gl.lines));
                let loc = g.get_uniform_location(gl.lines, "u_view_projection");
                g.uniform_matrix_4_f32_slice(loc.as_ref(), false, &vp.to_cols_array());
                let loc = g.get_uniform_location(gl.lines, "u_color");
                g.uniform_3_f32(loc.as_ref(), 1.0, 0.85, 0.1);
                g.bind_vertex_array(Some(gl.line_vao));
                g.bind_buffer(glow::ARRAY_BUFFER, Some(gl.line_buffer));
                let bytes =
                    std::slice::from_raw_parts(vertices.as_ptr() as *const u8, vertices.len() * 4);
                g.buffer_data_u8_slice(glow::ARRAY_BUFFER, bytes, glow::STREAM_DRAW);
                g.draw_arrays(glow::LINES, 0, (vertices.len() / 3) as i32);
            }
            g.bind_vertex_array(None);
            let err = g.get_error();
            if err != glow::NO_ERROR {
                return Err(gl_error("draw", format!("GL error 0x{err:x}")));
            }
            if let Some(path) = screenshot {
                let mut rgba = vec![0u8; (w * h * 4) as usize];
                g.read_buffer(glow::BACK);
                g.pixel_store_i32(glow::PACK_ALIGNMENT, 1);
                g.read_pixels(
                    0,
                    0,
                    w as i32,
                    h as i32,
                    glow::RGBA,
                    glow::UNSIGNED_BYTE,
                    glow::PixelPackData::Slice(Some(&mut rgba)),
                );
                // Row 0 of the readback is the bottom row.
                let shot = RgbImage::from_fn(w, h, |x, y| {
                    let p = (((h - 1 - y) * w + x) * 4) as usize;
                    image::Rgb([rgba[p], rgba[p + 1], rgba[p + 2]])
                });
                crate::harness::figures::save(&shot, path)?;
            }
            g.finish();
        }
        gl.surface
            .swap_buffers(&gl.context)
            .map_err(|e| gl_error("swap", e))?;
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
