//! One OpenGL context on the process-wide EGL display (`gl::display`): an
//! OpenGL 3.3 core context (the renderer's floor, `gl::info`), which
//! drivers give as their newest core version (4.5 on llvmpipe, 3.3 on
//! softpipe). Each [`GlContext`] is its own EGL context, made current
//! without any surface (EGL_KHR_surfaceless_context); rendering goes to
//! framebuffer objects only.

use super::display::{display, load_gl, offered, Display};
use super::info::{GlFeatures, GlInfo, FLOOR};
use super::rasterizer::Rasterizer;
use crate::error::{Error, Result};
use glow::HasContext;
use khronos_egl as egl;
use std::ffi::c_void;
use std::marker::PhantomData;

pub use super::display::{display_is_open, DEBIAN_PACKAGES};

/// One GL core context (3.3 or newer) on the process-wide display, with the glow
/// function table. Not `Send`: a context is current in one thread at a time,
/// so it stays in the thread that made it (tests in parallel threads each
/// make their own). Several contexts in one thread are fine: every user calls
/// [`GlContext::make_current`] before issuing GL commands.
pub struct GlContext {
    gl: glow::Context,
    context: egl::Context,
    display: &'static Display,
    info: GlInfo,
    _not_send: PhantomData<*const ()>,
}

/// A context's EGL share group, named so that a context made in another
/// thread can join it ([`GlContext::sharing`]): the contexts of a group
/// share buffers, textures and programs (not vertex arrays or
/// framebuffers).
#[derive(Clone, Copy, Debug)]
pub struct ShareGroup(usize);

// SAFETY: the EGLContext handle is an opaque name that EGL accepts from any
// thread as eglCreateContext's share_context; it is never made current or
// dereferenced through this type.
unsafe impl Send for ShareGroup {}

impl GlContext {
    /// Creates a GL 3.3 (or newer) core context and makes it current in
    /// this thread. Fails with [`Error::GlUnavailable`] (naming the Debian
    /// packages) when EGL or the Mesa driver is missing, and with an error
    /// naming the version asked and what the driver offers when it has no
    /// such context.
    pub fn new() -> Result<GlContext> {
        GlContext::create(None, FLOOR)
    }

    /// As [`GlContext::new`], asking for core `version` (major, minor)
    /// instead of the floor: only for seeing what a driver refuses (the
    /// renderer itself needs no more than 3.3).
    pub fn with_version(version: (u32, u32)) -> Result<GlContext> {
        GlContext::create(None, version)
    }

    /// As [`GlContext::new`], in `group`'s share group: the objects of the
    /// context that named it are this one's too. That context must outlive
    /// this one's use of them.
    pub fn sharing(group: ShareGroup) -> Result<GlContext> {
        GlContext::create(Some(group), FLOOR)
    }

    /// This context's share group, for [`GlContext::sharing`].
    pub fn share_group(&self) -> ShareGroup {
        ShareGroup(self.context.as_ptr() as usize)
    }

    fn create(group: Option<ShareGroup>, (major, minor): (u32, u32)) -> Result<GlContext> {
        let d = display()?;
        // eglBindAPI is per thread (the default is OpenGL ES): bind desktop
        // GL in every thread that creates or makes current a context.
        d.egl
            .bind_api(egl::OPENGL_API)
            .map_err(|e| Error::Gl(format!("eglBindAPI(OPENGL): {e}")))?;
        let attribs = [
            egl::CONTEXT_MAJOR_VERSION,
            major as egl::Int,
            egl::CONTEXT_MINOR_VERSION,
            minor as egl::Int,
            egl::CONTEXT_OPENGL_PROFILE_MASK,
            egl::CONTEXT_OPENGL_CORE_PROFILE_BIT,
            egl::NONE,
        ];
        // SAFETY: the handle came from `share_group` of a live context.
        let share = group.map(|g| unsafe { egl::Context::from_ptr(g.0 as egl::EGLContext) });
        let context = d
            .egl
            .create_context(d.display, d.config, share, &attribs)
            .map_err(|e| {
                Error::Gl(format!(
                    "eglCreateContext(OpenGL {major}.{minor} core) on {} failed ({e}); asked \
                     for: OpenGL {major}.{minor} core profile; the driver offers: {}",
                    d.platform,
                    offered(d)
                ))
            })?;
        d.egl
            .make_current(d.display, None, None, Some(context))
            .map_err(|e| Error::Gl(format!("eglMakeCurrent without surface: {e}")))?;
        // SAFETY: a context is current; the loader returns EGL's entry points.
        let gl = unsafe { load_gl(d) };
        let used = match GlFeatures::floor_forced() {
            true => GlFeatures::FLOOR,
            false => GlFeatures::offered(&gl),
        };
        let mut info = GlInfo::query(&gl, d.platform, used);
        info.requested = format!("OpenGL {major}.{minor} core");
        let made = GlContext {
            gl,
            context,
            display: d,
            info,
            _not_send: PhantomData,
        };
        Rasterizer::check_renderer(&made.info.renderer)?;
        Ok(made)
    }

    /// The features past GL 3.3 this context uses (`gl::info`).
    pub fn features(&self) -> GlFeatures {
        self.info.features_used
    }

    /// Makes this context current in the calling thread (a no-op when it is).
    pub fn make_current(&self) -> Result<()> {
        let egl = &self.display.egl;
        if egl.get_current_context() == Some(self.context) {
            return Ok(());
        }
        egl.bind_api(egl::OPENGL_API)
            .map_err(|e| Error::Gl(format!("eglBindAPI(OPENGL): {e}")))?;
        egl.make_current(self.display.display, None, None, Some(self.context))
            .map_err(|e| Error::Gl(format!("eglMakeCurrent: {e}")))
    }

    /// The GL function table. Call [`GlContext::make_current`] first when
    /// several contexts share the thread.
    pub fn gl(&self) -> &glow::Context {
        &self.gl
    }

    pub fn info(&self) -> &GlInfo {
        &self.info
    }

    /// glProvokingVertex(GL_LAST_VERTEX_CONVENTION): flat attributes come
    /// from a triangle's last vertex. GL's default, set explicitly; glow has
    /// no wrapper, so the entry point comes from eglGetProcAddress.
    pub fn provoking_vertex_last(&self) -> Result<()> {
        const LAST_VERTEX_CONVENTION: u32 = 0x8E4E;
        let f = self
            .display
            .egl
            .get_proc_address("glProvokingVertex")
            .ok_or_else(|| Error::Gl("glProvokingVertex is missing".into()))?;
        // SAFETY: glProvokingVertex(GLenum) has this signature (GL 3.2 core).
        let f: extern "system" fn(u32) =
            unsafe { std::mem::transmute::<extern "system" fn(), extern "system" fn(u32)>(f) };
        f(LAST_VERTEX_CONVENTION);
        check_gl(&self.gl, "glProvokingVertex")
    }

    /// glBufferSubData of `data` at byte `offset` of the buffer bound to
    /// `target`, with a 64-bit offset (glow's takes an i32, which ends at
    /// 2 GiB: 11 million cells of the static vertex buffer).
    pub fn buffer_sub_data(&self, target: u32, offset: u64, data: &[u8], what: &str) -> Result<()> {
        let gl_offset = isize::try_from(offset).map_err(|_| {
            Error::Gl(format!(
                "glBufferSubData of {what}: offset {offset} does not fit GLintptr"
            ))
        })?;
        let f = self
            .display
            .egl
            .get_proc_address("glBufferSubData")
            .ok_or_else(|| Error::Gl("glBufferSubData is missing".into()))?;
        type BufferSubData = extern "system" fn(u32, isize, isize, *const c_void);
        // SAFETY: glBufferSubData(GLenum, GLintptr, GLsizeiptr, const void*)
        // has this signature (GL 1.5 core); `data` holds `data.len()` bytes.
        let f: BufferSubData =
            unsafe { std::mem::transmute::<extern "system" fn(), BufferSubData>(f) };
        f(target, gl_offset, data.len() as isize, data.as_ptr().cast());
        check_gl(&self.gl, &format!("glBufferSubData of {what}"))
    }

    /// glBufferData of `size` bytes into the buffer bound to `target`, from
    /// `data` (`None`: allocate only), in every build: a failed allocation
    /// (GL_OUT_OF_MEMORY) or any other GL error of the call is an error
    /// naming `what` and the size, never a silent empty buffer. The size is a
    /// u64 (glow's own entry points take i32 or a slice), checked against
    /// GLsizeiptr.
    pub fn buffer_data(
        &self,
        target: u32,
        size: u64,
        data: Option<&[u8]>,
        usage: u32,
        what: &str,
    ) -> Result<()> {
        let gl_size = isize::try_from(size).map_err(|_| {
            Error::Gl(format!(
                "glBufferData of {what}: {size} bytes do not fit GLsizeiptr"
            ))
        })?;
        if let Some(d) = data {
            if d.len() as u64 != size {
                return Err(Error::Gl(format!(
                    "glBufferData of {what}: {size} bytes asked, {} given",
                    d.len()
                )));
            }
        }
        let f = self
            .display
            .egl
            .get_proc_address("glBufferData")
            .ok_or_else(|| Error::Gl("glBufferData is missing".into()))?;
        type BufferData = extern "system" fn(u32, isize, *const c_void, u32);
        // SAFETY: glBufferData(GLenum, GLsizeiptr, const void*, GLenum) has
        // this signature (GL 1.5 core); `data`, when given, holds `size` bytes.
        let f: BufferData = unsafe { std::mem::transmute::<extern "system" fn(), BufferData>(f) };
        // Errors pending from earlier calls are theirs: reported in debug
        // builds (check_gl), dropped in release, so that what follows is
        // this call's own.
        check_gl(
            &self.gl,
            &format!("the GL calls before glBufferData of {what}"),
        )?;
        for _ in 0..8 {
            // SAFETY: glGetError has no preconditions.
            if unsafe { self.gl.get_error() } == glow::NO_ERROR {
                break;
            }
        }
        f(
            target,
            gl_size,
            data.map_or(std::ptr::null(), |d| d.as_ptr().cast()),
            usage,
        );
        // SAFETY: as above.
        let e = unsafe { self.gl.get_error() };
        let mib = size as f64 / (1024.0 * 1024.0);
        match e {
            glow::NO_ERROR => Ok(()),
            glow::OUT_OF_MEMORY => Err(Error::Gl(format!(
                "glBufferData of {what}: GL_OUT_OF_MEMORY for {size} bytes ({mib:.1} MiB): \
                 the driver could not allocate the buffer"
            ))),
            other => Err(Error::Gl(format!(
                "glBufferData of {what} ({size} bytes, {mib:.1} MiB): {}",
                gl_error_name(other)
            ))),
        }
    }
}

impl Drop for GlContext {
    fn drop(&mut self) {
        // Release and destroy only this context; the display stays (see the
        // module comment). GL objects go with the context.
        let egl = &self.display.egl;
        let _ = egl.bind_api(egl::OPENGL_API);
        if egl.get_current_context() == Some(self.context) {
            let _ = egl.make_current(self.display.display, None, None, None);
        }
        let _ = egl.destroy_context(self.display.display, self.context);
    }
}

/// Debug builds: checks `glGetError` after a group of GL calls and turns a
/// pending error into [`Error::Gl`] naming the group. Release builds: nothing.
#[inline]
pub fn check_gl(gl: &glow::Context, what: &str) -> Result<()> {
    if cfg!(debug_assertions) {
        // SAFETY: glGetError has no preconditions.
        let mut codes = Vec::new();
        loop {
            let e = unsafe { gl.get_error() };
            if e == glow::NO_ERROR || codes.len() >= 8 {
                break;
            }
            codes.push(e);
        }
        if !codes.is_empty() {
            let names: Vec<String> = codes.iter().map(|&c| gl_error_name(c)).collect();
            return Err(Error::Gl(format!("{what}: {}", names.join(", "))));
        }
    }
    Ok(())
}

fn gl_error_name(code: u32) -> String {
    match code {
        glow::INVALID_ENUM => "GL_INVALID_ENUM".into(),
        glow::INVALID_VALUE => "GL_INVALID_VALUE".into(),
        glow::INVALID_OPERATION => "GL_INVALID_OPERATION".into(),
        glow::INVALID_FRAMEBUFFER_OPERATION => "GL_INVALID_FRAMEBUFFER_OPERATION".into(),
        glow::OUT_OF_MEMORY => "GL_OUT_OF_MEMORY".into(),
        other => format!("GL error 0x{other:04X}"),
    }
}
