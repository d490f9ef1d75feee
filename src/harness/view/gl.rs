//! The GL side of the `view` window: a GLX context from glutin on winit's
//! X11 window (no EGL: the renderer's surfaceless EGL display stays the
//! process's only one), and its two draws: the picture as a texture, one
//! texel per pixel at scale 1, and the active cells' edges as lines.

use super::{no_display, Layer};
use crate::error::{Error, Result};
use crate::grid::CurvilinearGrid;
use glam::Mat4;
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
use std::path::Path;
use winit::dpi::PhysicalSize;
use winit::event_loop::ActiveEventLoop;
use winit::raw_window_handle::HasWindowHandle;
use winit::window::Window;

/// What identifies the picture in the texture: (trace generation,
/// iteration, layer).
pub type PictureKey = (u64, usize, Layer);

/// The window's GL objects.
pub struct Gl {
    pub window: Window,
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
    uploaded: Option<PictureKey>,
}

pub fn gl_error(what: &str, e: impl std::fmt::Display) -> Error {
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
    pub fn new(event_loop: &ActiveEventLoop, width: u32, height: u32) -> Result<Gl> {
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

    /// Draws `picture` (uploaded only when its key changed) and the
    /// `wireframe` (line vertices, view-projection) into the back buffer of
    /// `size`; with `screenshot`, reads it back before the swap (as PNG).
    pub fn draw(
        &mut self,
        size: (u32, u32),
        picture: Option<(&RgbImage, PictureKey)>,
        wireframe: Option<(&[f32], &Mat4)>,
        screenshot: Option<&Path>,
    ) -> Result<()> {
        let (w, h) = size;
        let g = &self.gl;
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
            if let Some((p, key)) = picture {
                g.active_texture(glow::TEXTURE0);
                g.bind_texture(glow::TEXTURE_2D, Some(self.texture));
                if self.uploaded != Some(key) {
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
                    self.uploaded = Some(key);
                }
                g.use_program(Some(self.quad));
                let loc = g.get_uniform_location(self.quad, "u_picture");
                g.uniform_1_i32(loc.as_ref(), 0);
                g.bind_vertex_array(Some(self.empty_vao));
                g.draw_arrays(glow::TRIANGLE_STRIP, 0, 4);
            }
            if let Some((vertices, vp)) = wireframe {
                g.use_program(Some(self.lines));
                let loc = g.get_uniform_location(self.lines, "u_view_projection");
                g.uniform_matrix_4_f32_slice(loc.as_ref(), false, &vp.to_cols_array());
                let loc = g.get_uniform_location(self.lines, "u_color");
                g.uniform_3_f32(loc.as_ref(), 1.0, 0.85, 0.1);
                g.bind_vertex_array(Some(self.line_vao));
                g.bind_buffer(glow::ARRAY_BUFFER, Some(self.line_buffer));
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
        self.surface
            .swap_buffers(&self.context)
            .map_err(|e| gl_error("swap", e))?;
        Ok(())
    }
}

/// The 12 edges of each of `cells`, as line vertices in the renderer's
/// re-centred f32 positions.
pub fn cell_edges(grid: &CurvilinearGrid, local: &[[f32; 3]], cells: &[u32]) -> Vec<f32> {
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
