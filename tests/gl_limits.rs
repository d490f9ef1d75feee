//! GL limits as clear errors, never a panic or a GL error later: an image
//! beyond GL_MAX_RENDERBUFFER_SIZE, and a glBufferData the driver cannot
//! satisfy (GL_OUT_OF_MEMORY, named with its size). The grid-capacity and
//! memory bounds are closed-form checks, unit-tested in `peel::limits`.
//!
//! Needs EGL + Mesa; fails loudly, naming the Debian packages, without them.

use curvipeel::gl::GlContext;
use std::process::Command;

#[test]
fn an_image_beyond_the_renderbuffer_limit_is_refused_naming_it() {
    let out = Command::new(env!("CARGO_BIN_EXE_curvipeel"))
        .args(["render", "--dataset", "shell", "--size", "100000", "--out"])
        .arg(std::env::temp_dir().join("curvipeel-gl-limits.png"))
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    for part in [
        "--size",
        "GL_MAX_RENDERBUFFER_SIZE",
        "GL_MAX_VIEWPORT_DIMS",
        "100000x100000",
    ] {
        assert!(stderr.contains(part), "{part:?} missing: {stderr}");
    }
    assert!(!stderr.contains("panicked"), "{stderr}");
}

#[test]
fn a_buffer_the_driver_cannot_allocate_is_an_error_naming_its_size() {
    let context = GlContext::new().unwrap_or_else(|e| panic!("{e}"));
    let gl = context.gl();
    // SAFETY: a buffer object of our own on the current context.
    let buffer = unsafe {
        use glow::HasContext;
        let b = gl.create_buffer().unwrap();
        gl.bind_buffer(glow::ARRAY_BUFFER, Some(b));
        b
    };
    // 2⁴⁵ bytes (32 TiB): more than any machine this runs on can hold, so
    // the driver's allocation fails whatever the overcommit policy.
    let huge = 1u64 << 45;
    let e = context
        .buffer_data(
            glow::ARRAY_BUFFER,
            huge,
            None,
            glow::STATIC_DRAW,
            "a 32 TiB test buffer",
        )
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("GL_OUT_OF_MEMORY")
            && e.contains(&huge.to_string())
            && e.contains("32 TiB test buffer"),
        "{e}"
    );
    // The context is still usable: a small allocation succeeds afterwards.
    context
        .buffer_data(
            glow::ARRAY_BUFFER,
            1024,
            Some(&[7u8; 1024]),
            glow::STATIC_DRAW,
            "1 KiB",
        )
        .unwrap();
    // A size beyond GLsizeiptr is refused before the GL is called.
    let e = context
        .buffer_data(
            glow::ARRAY_BUFFER,
            u64::MAX,
            None,
            glow::STATIC_DRAW,
            "u64::MAX",
        )
        .unwrap_err()
        .to_string();
    assert!(e.contains("GLsizeiptr"), "{e}");
    // SAFETY: the buffer made above.
    unsafe {
        use glow::HasContext;
        gl.delete_buffer(buffer);
    }
}
