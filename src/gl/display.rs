//! The process-wide EGL display, the config every context uses, and what a
//! driver offers when a context is refused.
//!
//! There is **one EGL display per process**, kept in a `OnceLock` and never
//! terminated: Mesa hands the same `EGLDisplay` to every caller of
//! `eglGetPlatformDisplay`, so an `eglTerminate` in one thread breaks
//! `eglCreateContext` in another (measured: 4 failures in 6 runs of parallel
//! tests; see shared/notes/headless-gl-on-llvmpipe.md §1). Mesa reads its
//! environment (`LP_NUM_THREADS`, `GALLIUM_DRIVER`) when the display is
//! initialised: [`display_is_open`] says whether that has happened.
//!
//! Display selection, in order:
//! 1. `eglGetPlatformDisplay(EGL_PLATFORM_SURFACELESS_MESA)`;
//! 2. `eglGetPlatformDisplay(EGL_PLATFORM_DEVICE_EXT)` on the device whose
//!    extensions name `EGL_MESA_device_software` (llvmpipe), found with
//!    `eglQueryDevicesEXT`.
//!
//! `eglGetDisplay(EGL_DEFAULT_DISPLAY)` is deliberately not tried: without X
//! or Wayland it fails unless `EGL_PLATFORM=surfaceless` is set.

use crate::error::{Error, Result};
use glow::HasContext;
use khronos_egl as egl;
use std::ffi::c_void;
use std::sync::OnceLock;

/// EGL_PLATFORM_SURFACELESS_MESA (EGL_MESA_platform_surfaceless).
const PLATFORM_SURFACELESS_MESA: egl::Enum = 0x31DD;
/// EGL_PLATFORM_DEVICE_EXT (EGL_EXT_platform_device).
const PLATFORM_DEVICE_EXT: egl::Enum = 0x313F;

/// The Debian packages that provide EGL and the llvmpipe and softpipe
/// rasterisers (both in libgl1-mesa-dri's swrast_dri.so).
pub const DEBIAN_PACKAGES: &str = "libegl1 libegl-mesa0 libgl1-mesa-dri";

pub(super) fn unavailable(detail: impl std::fmt::Display) -> Error {
    Error::GlUnavailable(format!(
        "headless OpenGL (EGL + Mesa) is not available: {detail}. \
         Install the Debian packages {DEBIAN_PACKAGES} \
         (apt-get install -y {DEBIAN_PACKAGES})"
    ))
}

pub(super) type EglInstance = egl::DynamicInstance<egl::EGL1_5>;

/// The process-wide EGL display and the config every context uses.
pub(super) struct Display {
    pub(super) egl: EglInstance,
    pub(super) display: egl::Display,
    pub(super) config: egl::Config,
    pub(super) platform: &'static str,
}

// SAFETY: an EGLDisplay is a process-wide handle that EGL allows any thread to
// use; the instance holds only the loaded library and function pointers.
unsafe impl Send for Display {}
unsafe impl Sync for Display {}

static DISPLAY: OnceLock<std::result::Result<Display, String>> = OnceLock::new();

/// Whether this process has opened its EGL display (after which Mesa's
/// environment variables, `LP_NUM_THREADS` among them, are read).
pub fn display_is_open() -> bool {
    DISPLAY.get().is_some()
}

pub(super) fn display() -> Result<&'static Display> {
    DISPLAY
        .get_or_init(open_display)
        .as_ref()
        .map_err(unavailable)
}

fn open_display() -> std::result::Result<Display, String> {
    // SAFETY: dlopen of libEGL.so.1; the library stays loaded for the process.
    let egl = unsafe { EglInstance::load_required() }
        .map_err(|e| format!("cannot load libEGL.so.1 ({e})"))?;
    let client_ext = egl
        .query_string(None, egl::EXTENSIONS)
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let mut tried = Vec::new();

    if client_ext.contains("EGL_MESA_platform_surfaceless") {
        // SAFETY: the surfaceless platform takes EGL_DEFAULT_DISPLAY (null).
        let d = unsafe {
            egl.get_platform_display(
                PLATFORM_SURFACELESS_MESA,
                egl::DEFAULT_DISPLAY,
                &[egl::ATTRIB_NONE],
            )
        };
        match d.map_err(|e| e.to_string()).and_then(|d| init(&egl, d)) {
            Ok(config_display) => {
                return Ok(Display {
                    config: config_display.1,
                    display: config_display.0,
                    egl,
                    platform: "EGL surfaceless (EGL_PLATFORM_SURFACELESS_MESA)",
                })
            }
            Err(e) => tried.push(format!("surfaceless platform: {e}")),
        }
    } else {
        tried.push("EGL_MESA_platform_surfaceless not offered".into());
    }

    if client_ext.contains("EGL_EXT_platform_device") {
        match software_device(&egl).and_then(|dev| {
            // SAFETY: `dev` came from eglQueryDevicesEXT on this instance.
            let d =
                unsafe { egl.get_platform_display(PLATFORM_DEVICE_EXT, dev, &[egl::ATTRIB_NONE]) }
                    .map_err(|e| e.to_string())?;
            init(&egl, d)
        }) {
            Ok((display, config)) => {
                return Ok(Display {
                    egl,
                    display,
                    config,
                    platform: "EGL device (EGL_MESA_device_software)",
                })
            }
            Err(e) => tried.push(format!("device platform: {e}")),
        }
    } else {
        tried.push("EGL_EXT_platform_device not offered".into());
    }

    if client_ext.is_empty() {
        tried.push("the EGL client extension string is empty (no Mesa EGL vendor library)".into());
    }
    Err(tried.join("; "))
}

/// eglInitialize, bind the desktop GL API and choose a config that needs no
/// window (pbuffer-capable or, failing that, any GL-renderable one).
fn init(
    egl: &EglInstance,
    display: egl::Display,
) -> std::result::Result<(egl::Display, egl::Config), String> {
    egl.initialize(display)
        .map_err(|e| format!("eglInitialize: {e}"))?;
    egl.bind_api(egl::OPENGL_API)
        .map_err(|e| format!("eglBindAPI(OPENGL): {e}"))?;
    let with_pbuffer = [
        egl::RENDERABLE_TYPE,
        egl::OPENGL_BIT,
        egl::SURFACE_TYPE,
        egl::PBUFFER_BIT,
        egl::NONE,
    ];
    let any_surface = [
        egl::RENDERABLE_TYPE,
        egl::OPENGL_BIT,
        egl::SURFACE_TYPE,
        0,
        egl::NONE,
    ];
    for attribs in [&with_pbuffer[..], &any_surface[..]] {
        if let Ok(Some(config)) = egl.choose_first_config(display, attribs) {
            return Ok((display, config));
        }
    }
    Err("no EGL config renders desktop OpenGL".into())
}

/// The llvmpipe software device from eglQueryDevicesEXT (not wrapped by
/// khronos-egl, so it is loaded with eglGetProcAddress).
fn software_device(egl: &EglInstance) -> std::result::Result<*mut c_void, String> {
    type QueryDevices = unsafe extern "system" fn(i32, *mut *mut c_void, *mut i32) -> u32;
    type QueryDeviceString = unsafe extern "system" fn(*mut c_void, i32) -> *const i8;
    let query_devices = egl
        .get_proc_address("eglQueryDevicesEXT")
        .ok_or("eglQueryDevicesEXT missing")?;
    let query_string = egl
        .get_proc_address("eglQueryDeviceStringEXT")
        .ok_or("eglQueryDeviceStringEXT missing")?;
    // SAFETY: both symbols have the signatures of EGL_EXT_device_enumeration
    // and EGL_EXT_device_query.
    let (query_devices, query_string): (QueryDevices, QueryDeviceString) = unsafe {
        (
            std::mem::transmute::<extern "system" fn(), QueryDevices>(query_devices),
            std::mem::transmute::<extern "system" fn(), QueryDeviceString>(query_string),
        )
    };
    let mut devices = [std::ptr::null_mut::<c_void>(); 16];
    let mut count = 0i32;
    // SAFETY: the buffer holds 16 entries and EGL writes at most that many.
    if unsafe { query_devices(16, devices.as_mut_ptr(), &mut count) } == 0 {
        return Err("eglQueryDevicesEXT failed".into());
    }
    for &dev in &devices[..count.clamp(0, 16) as usize] {
        // SAFETY: a device handle from eglQueryDevicesEXT; EGL returns a
        // NUL-terminated static string or null.
        let ext = unsafe { query_string(dev, egl::EXTENSIONS) };
        if !ext.is_null() {
            let ext = unsafe { std::ffi::CStr::from_ptr(ext) }.to_string_lossy();
            if ext.contains("EGL_MESA_device_software") {
                return Ok(dev);
            }
        }
    }
    Err(format!(
        "none of {count} EGL devices is EGL_MESA_device_software"
    ))
}

/// glow's function table for the current context.
///
/// # Safety
/// A context of `d` must be current in this thread.
pub(super) unsafe fn load_gl(d: &Display) -> glow::Context {
    glow::Context::from_loader_function(|name| {
        d.egl
            .get_proc_address(name)
            .map_or(std::ptr::null(), |f| f as *const c_void)
    })
}

/// Core versions tried, newest first, to say what a driver offers.
const CORE_VERSIONS: [(i32, i32); 10] = [
    (4, 6),
    (4, 5),
    (4, 4),
    (4, 3),
    (4, 2),
    (4, 1),
    (4, 0),
    (3, 3),
    (3, 2),
    (3, 1),
];

/// GL_VERSION and GL_RENDERER of a context made with `attribs`, made
/// current for the two queries and destroyed; the thread's current
/// context is restored. None where EGL refuses it.
fn probe(d: &Display, attribs: &[egl::Int]) -> Option<(String, String)> {
    let context = d
        .egl
        .create_context(d.display, d.config, None, attribs)
        .ok()?;
    let previous = d.egl.get_current_context();
    let strings = d
        .egl
        .make_current(d.display, None, None, Some(context))
        .ok()
        .map(|()| {
            // SAFETY: `context` is current in this thread.
            let gl = unsafe { load_gl(d) };
            // SAFETY: two string queries on the current context.
            unsafe {
                (
                    gl.get_parameter_string(glow::VERSION),
                    gl.get_parameter_string(glow::RENDERER),
                )
            }
        });
    let _ = d.egl.make_current(d.display, None, None, previous);
    let _ = d.egl.destroy_context(d.display, context);
    strings
}

/// What the driver offers where a core context was refused, for the
/// error: its newest core context (the versions of [`CORE_VERSIONS`] tried
/// in turn) and the context EGL's default attributes give.
pub(super) fn offered(d: &Display) -> String {
    let core = CORE_VERSIONS.iter().find_map(|&(major, minor)| {
        probe(
            d,
            &[
                egl::CONTEXT_MAJOR_VERSION,
                major,
                egl::CONTEXT_MINOR_VERSION,
                minor,
                egl::CONTEXT_OPENGL_PROFILE_MASK,
                egl::CONTEXT_OPENGL_CORE_PROFILE_BIT,
                egl::NONE,
            ],
        )
    });
    let default = probe(d, &[egl::NONE]);
    let renderer = core
        .as_ref()
        .or(default.as_ref())
        .map_or("?".to_string(), |(_, r)| r.clone());
    match (core, default) {
        (None, None) => "no desktop OpenGL context at all (eglCreateContext fails with \
                         EGL's default attributes too)"
            .into(),
        (core, default) => format!(
            "core profile up to {}, and {} with EGL's default attributes (renderer \"{renderer}\")",
            core.map_or("none (3.1 or newer)".into(), |(v, _)| format!("\"{v}\"")),
            default.map_or("nothing".into(), |(v, _)| format!("\"{v}\""))
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn missing_gl_error_names_the_debian_packages() {
        let e = unavailable("cannot load libEGL.so.1").to_string();
        for package in ["libegl1", "libegl-mesa0", "libgl1-mesa-dri"] {
            assert!(e.contains(package), "{e}");
        }
        assert!(matches!(unavailable("x"), Error::GlUnavailable(_)));
    }
}
