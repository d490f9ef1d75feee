//! The re-passes' per-pixel textures (the held cell, R32UI, and the depth
//! floor, R32F; `peel::passes::CellFilter`): one level, NEAREST-filtered
//! (integer textures need NEAREST to be complete), allocated with
//! glTexStorage2D where the driver offers it (GL 4.2) and with glTexImage2D
//! and no data on GL 3.3. The passes write the whole level with
//! glTexSubImage2D before any shader samples it, so both give the same
//! bits (tests/gl_floor.rs).

use super::context::GlContext;
use crate::error::{Error, Result};
use glow::HasContext;

/// A `width`×`height` texture of `internal` (R32UI or R32F), bound to
/// TEXTURE_2D of the active unit.
pub fn nearest_texture_2d(
    context: &GlContext,
    internal: u32,
    width: usize,
    height: usize,
) -> Result<glow::Texture> {
    let gl = context.gl();
    let (format, kind) = match internal {
        glow::R32UI => (glow::RED_INTEGER, glow::UNSIGNED_INT),
        glow::R32F => (glow::RED, glow::FLOAT),
        other => {
            return Err(Error::Gl(format!(
                "a re-pass texture of R32UI or R32F, not format 0x{other:04X}"
            )))
        }
    };
    let (w, h) = (width as i32, height as i32);
    // SAFETY: texture creation on the current context; glTexImage2D gets no
    // data (PixelUnpackData::Slice(None) is a null pointer).
    unsafe {
        let tex = gl
            .create_texture()
            .map_err(|e| Error::Gl(format!("glGenTextures: {e}")))?;
        gl.bind_texture(glow::TEXTURE_2D, Some(tex));
        if context.features().texture_storage {
            gl.tex_storage_2d(glow::TEXTURE_2D, 1, internal, w, h);
        } else {
            gl.tex_image_2d(
                glow::TEXTURE_2D,
                0,
                internal as i32,
                w,
                h,
                0,
                format,
                kind,
                glow::PixelUnpackData::Slice(None),
            );
            gl.tex_parameter_i32(glow::TEXTURE_2D, glow::TEXTURE_MAX_LEVEL, 0);
        }
        for filter in [glow::TEXTURE_MIN_FILTER, glow::TEXTURE_MAG_FILTER] {
            gl.tex_parameter_i32(glow::TEXTURE_2D, filter, glow::NEAREST as i32);
        }
        Ok(tex)
    }
}
