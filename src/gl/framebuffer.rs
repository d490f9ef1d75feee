//! The offscreen target every pass renders into: one framebuffer object with
//!
//! * colour attachment 0, RGBA8: triangle IDs, packed so that
//!   `glReadPixels(GL_BGRA, GL_UNSIGNED_BYTE)` returns each pixel's ID as a
//!   little-endian `u32` (bit-exact for every 32-bit ID, notes §2);
//! * colour attachment 1: data values, R32F (exact, unclamped) or R8 (a
//!   2004 card's 8-bit framebuffer, values normalised to the scalar range);
//! * depth: DEPTH_COMPONENT24 (the paper's card) or DEPTH_COMPONENT32F,
//!   read back as float.
//!
//! Rows come back bottom row first (window y = 0), index y·width + x, which
//! is also `frame::Image`'s order.

use super::context::check_gl;
use crate::error::{Error, Result};
use crate::frame::{DepthFormat, ValueFormat};
use glow::HasContext;

/// Clear colour of the ID attachment: reads back as 0xFFFFFFFF, "no triangle".
pub const NO_TRIANGLE: u32 = u32::MAX;

/// Which colour attachments a pass writes: the paper's two passes write
/// one each (`Ids`, then `Values`); the one-draw default writes `Both`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Attachment {
    Ids,
    Values,
    Both,
}

/// A pixel rectangle of the target (window coordinates, y up): what a pass
/// clears, draws and reads back (the scissor box of the live rays).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Region {
    pub x: usize,
    pub y: usize,
    pub width: usize,
    pub height: usize,
}

impl Region {
    /// The whole `width`×`height` target.
    pub fn whole(width: usize, height: usize) -> Region {
        Region {
            x: 0,
            y: 0,
            width,
            height,
        }
    }

    pub fn pixel_count(&self) -> usize {
        self.width * self.height
    }
}

pub struct OffscreenTarget {
    pub width: usize,
    pub height: usize,
    pub depth_format: DepthFormat,
    pub value_format: ValueFormat,
    fbo: glow::Framebuffer,
    renderbuffers: [glow::Renderbuffer; 3],
}

impl OffscreenTarget {
    pub fn new(
        gl: &glow::Context,
        width: usize,
        height: usize,
        depth_format: DepthFormat,
        value_format: ValueFormat,
    ) -> Result<OffscreenTarget> {
        let depth_internal = match depth_format {
            DepthFormat::Depth24 => glow::DEPTH_COMPONENT24,
            DepthFormat::Depth32F => glow::DEPTH_COMPONENT32F,
        };
        let value_internal = match value_format {
            ValueFormat::R32F => glow::R32F,
            ValueFormat::Unorm8 => glow::R8,
        };
        // SAFETY: object creation and attachment on the current context;
        // completeness is checked before the target is handed out.
        unsafe {
            let fbo = gl
                .create_framebuffer()
                .map_err(|e| Error::Gl(format!("glCreateFramebuffers: {e}")))?;
            gl.bind_framebuffer(glow::FRAMEBUFFER, Some(fbo));
            let mut rbs = Vec::new();
            for (internal, attachment) in [
                (glow::RGBA8, glow::COLOR_ATTACHMENT0),
                (value_internal, glow::COLOR_ATTACHMENT1),
                (depth_internal, glow::DEPTH_ATTACHMENT),
            ] {
                let rb = gl
                    .create_renderbuffer()
                    .map_err(|e| Error::Gl(format!("glCreateRenderbuffers: {e}")))?;
                gl.bind_renderbuffer(glow::RENDERBUFFER, Some(rb));
                gl.renderbuffer_storage(glow::RENDERBUFFER, internal, width as i32, height as i32);
                gl.framebuffer_renderbuffer(
                    glow::FRAMEBUFFER,
                    attachment,
                    glow::RENDERBUFFER,
                    Some(rb),
                );
                rbs.push(rb);
            }
            gl.bind_renderbuffer(glow::RENDERBUFFER, None);
            let status = gl.check_framebuffer_status(glow::FRAMEBUFFER);
            check_gl(gl, "offscreen framebuffer")?;
            let target = OffscreenTarget {
                width,
                height,
                depth_format,
                value_format,
                fbo,
                renderbuffers: [rbs[0], rbs[1], rbs[2]],
            };
            if status != glow::FRAMEBUFFER_COMPLETE {
                target.delete(gl);
                return Err(Error::Gl(format!(
                    "framebuffer {width}x{height} ({depth_format:?}, {value_format:?}) incomplete: 0x{status:04X}"
                )));
            }
            Ok(target)
        }
    }

    pub fn matches(&self, w: usize, h: usize, d: DepthFormat, v: ValueFormat) -> bool {
        self.width == w && self.height == h && self.depth_format == d && self.value_format == v
    }

    pub fn pixel_count(&self) -> usize {
        self.width * self.height
    }

    /// Binds the framebuffer for drawing into `attachment`'s colour
    /// attachments (fragment output 0 → IDs, 1 → values); sets the viewport
    /// to the whole target.
    pub fn bind(&self, gl: &glow::Context, attachment: Attachment) {
        let buffers = match attachment {
            Attachment::Ids => [glow::COLOR_ATTACHMENT0, glow::NONE],
            Attachment::Values => [glow::NONE, glow::COLOR_ATTACHMENT1],
            Attachment::Both => [glow::COLOR_ATTACHMENT0, glow::COLOR_ATTACHMENT1],
        };
        // SAFETY: state changes on the current context.
        unsafe {
            gl.bind_framebuffer(glow::FRAMEBUFFER, Some(self.fbo));
            gl.draw_buffers(&buffers);
            gl.viewport(0, 0, self.width as i32, self.height as i32);
        }
    }

    /// Triangle IDs of the last pass that wrote them, inside `region`, into
    /// `out` (the whole target, y·width + x; pixels outside keep their value).
    pub fn read_ids(&self, gl: &glow::Context, region: Region, out: &mut Vec<u32>) -> Result<()> {
        out.resize(self.pixel_count(), 0);
        self.read_ids_rows(gl, region, out, 0)
    }

    /// As `read_ids`, into `out` holding the rows from `first_row` on
    /// (index (y − first_row)·width + x): one band of the image.
    pub fn read_ids_rows(
        &self,
        gl: &glow::Context,
        region: Region,
        out: &mut [u32],
        first_row: usize,
    ) -> Result<()> {
        // SAFETY: `out` holds u32 = 4 bytes per BGRA pixel;
        // PACK_ALIGNMENT 1 and ROW_LENGTH = width add no row padding.
        let bytes =
            unsafe { std::slice::from_raw_parts_mut(out.as_mut_ptr() as *mut u8, out.len() * 4) };
        self.read_region(
            gl,
            glow::COLOR_ATTACHMENT0,
            region,
            glow::BGRA,
            glow::UNSIGNED_BYTE,
            4,
            bytes,
            first_row,
        );
        // BGRA bytes in memory are B,G,R,A = ID bytes 0,1,2,3: on a
        // big-endian host the u32 must be byte-swapped.
        if cfg!(target_endian = "big") {
            for id in out.iter_mut() {
                *id = id.swap_bytes();
            }
        }
        check_gl(gl, "glReadPixels(GL_BGRA, GL_UNSIGNED_BYTE)")
    }

    /// Window depth in [0, 1] of the last pass inside `region`, as float.
    pub fn read_depth(&self, gl: &glow::Context, region: Region, out: &mut Vec<f32>) -> Result<()> {
        out.resize(self.pixel_count(), 0.0);
        self.read_depth_rows(gl, region, out, 0)
    }

    /// As `read_depth`, into the rows from `first_row` on.
    pub fn read_depth_rows(
        &self,
        gl: &glow::Context,
        region: Region,
        out: &mut [f32],
        first_row: usize,
    ) -> Result<()> {
        // SAFETY: `out` holds f32, 4 bytes each.
        let bytes =
            unsafe { std::slice::from_raw_parts_mut(out.as_mut_ptr() as *mut u8, out.len() * 4) };
        self.read_region(
            gl,
            glow::NONE,
            region,
            glow::DEPTH_COMPONENT,
            glow::FLOAT,
            4,
            bytes,
            first_row,
        );
        check_gl(gl, "glReadPixels(GL_DEPTH_COMPONENT, GL_FLOAT)")
    }

    /// Data values of the last pass that wrote them, inside `region`. R32F
    /// is read as is; R8 is de-normalised from [0, 1] back to `range` (lo,
    /// hi), the inverse of the value shader's normalisation.
    pub fn read_values(
        &self,
        gl: &glow::Context,
        region: Region,
        range: (f32, f32),
        bytes_scratch: &mut Vec<u8>,
        out: &mut Vec<f32>,
    ) -> Result<()> {
        out.resize(self.pixel_count(), 0.0);
        self.read_values_rows(gl, region, range, bytes_scratch, out, 0)
    }

    /// As `read_values`, into the rows from `first_row` on.
    pub fn read_values_rows(
        &self,
        gl: &glow::Context,
        region: Region,
        range: (f32, f32),
        bytes_scratch: &mut Vec<u8>,
        out: &mut [f32],
        first_row: usize,
    ) -> Result<()> {
        let n = out.len();
        match self.value_format {
            ValueFormat::R32F => {
                // SAFETY: `out` holds f32 = 4 bytes per R32F pixel.
                let bytes =
                    unsafe { std::slice::from_raw_parts_mut(out.as_mut_ptr() as *mut u8, n * 4) };
                self.read_region(
                    gl,
                    glow::COLOR_ATTACHMENT1,
                    region,
                    glow::RED,
                    glow::FLOAT,
                    4,
                    bytes,
                    first_row,
                );
            }
            ValueFormat::Unorm8 => {
                // Alignment 1 for the 1-byte R8 rows.
                bytes_scratch.resize(n, 0);
                self.read_region(
                    gl,
                    glow::COLOR_ATTACHMENT1,
                    region,
                    glow::RED,
                    glow::UNSIGNED_BYTE,
                    1,
                    bytes_scratch,
                    first_row,
                );
                let (lo, hi) = range;
                for row in region.y - first_row..region.y + region.height - first_row {
                    let span =
                        row * self.width + region.x..row * self.width + region.x + region.width;
                    for (v, &b) in out[span.clone()].iter_mut().zip(&bytes_scratch[span]) {
                        *v = lo + (hi - lo) * (b as f32 / 255.0);
                    }
                }
            }
        }
        check_gl(gl, "glReadPixels(GL_RED)")
    }

    /// glReadPixels of `region` from colour attachment `buffer` (`NONE`
    /// for depth) into `bytes`, which holds the target's rows from
    /// `first_row` on in (`format`, `ty`) with `pixel_bytes` per pixel: rows
    /// land at their place in the image (GL_PACK_ROW_LENGTH = width), so
    /// nothing is copied twice.
    #[allow(clippy::too_many_arguments)]
    fn read_region(
        &self,
        gl: &glow::Context,
        buffer: u32,
        region: Region,
        format: u32,
        ty: u32,
        pixel_bytes: usize,
        bytes: &mut [u8],
        first_row: usize,
    ) {
        assert!(
            region.x + region.width <= self.width
                && region.y >= first_row
                && region.y + region.height <= self.height
                && bytes.len() >= (region.y + region.height - first_row) * self.width * pixel_bytes,
            "readback region {region:?} outside the {}x{} target's rows from {first_row}",
            self.width,
            self.height
        );
        if region.pixel_count() == 0 {
            return;
        }
        let first = ((region.y - first_row) * self.width + region.x) * pixel_bytes;
        // SAFETY: `bytes` holds every row from `first_row` to the region's
        // last (asserted above), and the region's last row ends at or before
        // its end; PACK_ALIGNMENT 1 and ROW_LENGTH = width make row r land
        // at first + r·width·pixel_bytes.
        unsafe {
            if buffer != glow::NONE {
                gl.read_buffer(buffer);
            }
            gl.pixel_store_i32(glow::PACK_ALIGNMENT, 1);
            gl.pixel_store_i32(glow::PACK_ROW_LENGTH, self.width as i32);
            gl.read_pixels(
                region.x as i32,
                region.y as i32,
                region.width as i32,
                region.height as i32,
                format,
                ty,
                glow::PixelPackData::Slice(Some(&mut bytes[first..])),
            );
            gl.pixel_store_i32(glow::PACK_ROW_LENGTH, 0);
        }
    }

    pub fn delete(&self, gl: &glow::Context) {
        // SAFETY: deleting objects this target created.
        unsafe {
            gl.bind_framebuffer(glow::FRAMEBUFFER, None);
            gl.delete_framebuffer(self.fbo);
            for rb in self.renderbuffers {
                gl.delete_renderbuffer(rb);
            }
        }
    }
}
