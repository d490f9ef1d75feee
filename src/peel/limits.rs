//! What the GL renderer can hold, checked before anything is allocated, so
//! that a too-large image or grid is a clear error naming the limit, never
//! a GL error later, a panic or the kernel's OOM killer:
//!
//! - the image: at most `GL_MAX_RENDERBUFFER_SIZE` and `GL_MAX_VIEWPORT_DIMS`
//!   on each side (the ID, value and depth targets are renderbuffers), and
//!   its per-pixel state within the memory the system has available;
//! - the grid: triangle IDs are `gl_VertexID` (a signed 32-bit int) and are
//!   written as 32-bit BGRA colour, so 12 vertices per cell must stay below
//!   2³¹; the static vertex buffer (12 × 16 B per cell) must fit in memory.
//!
//! A failed `glBufferData` is turned into an error naming the buffer and its
//! size by `GlContext::buffer_data`.

use crate::error::{Error, Result};
use crate::gl::GlInfo;

/// Resident memory a frame needs per pixel, measured: peak RSS grew by
/// 128 B per pixel from 1024² to 2048² (`render --dataset shell`, release,
/// 2-core VM, llvmpipe): the rays' state, the accumulated image,
/// the readback buffers and llvmpipe's three renderbuffers (of which the
/// algorithm's own structures, `memory_mb`, are 86 B). At 16384², the
/// largest renderbuffer llvmpipe allows, that is 34 GiB.
pub const BYTES_PER_PIXEL: u64 = 128;

/// Bytes per cell of the static vertex buffer: 12 vertices of 16 bytes
/// (x, y, z, value as f32), held by the GL (the CPU builds it in chunks).
pub const VERTEX_BUFFER_BYTES_PER_CELL: u64 = 12 * 16;

/// The image side limits of the context: each side at most
/// `GL_MAX_RENDERBUFFER_SIZE` and the viewport's.
pub fn check_image_size(width: usize, height: usize, info: &GlInfo) -> Result<()> {
    let max = info.max_image_size();
    if width > max || height > max {
        return Err(Error::setting(
            "size",
            format!(
                "width and height at most {max}: GL_MAX_RENDERBUFFER_SIZE {} and \
                 GL_MAX_VIEWPORT_DIMS {}×{} of {}",
                info.max_renderbuffer_size,
                info.max_viewport_dims[0],
                info.max_viewport_dims[1],
                info.renderer
            ),
            format!("{width}x{height}"),
        ));
    }
    Ok(())
}

/// The image's per-pixel state against the memory available (`available`:
/// bytes, `None` where unknown: no check).
pub fn check_image_memory(width: usize, height: usize, available: Option<u64>) -> Result<()> {
    let need = (width as u64)
        .saturating_mul(height as u64)
        .saturating_mul(BYTES_PER_PIXEL);
    match available {
        Some(avail) if need > avail => Err(Error::setting(
            "size",
            format!(
                "an image whose frame fits in the {:.1} GiB of memory available \
                 (MemAvailable or the address-space limit; about {BYTES_PER_PIXEL} B per pixel)",
                gib(avail)
            ),
            format!("{width}x{height}: about {:.1} GiB", gib(need)),
        )),
        _ => Ok(()),
    }
}

/// The grid against the triangle-ID encoding and the vertex buffer:
/// 12·cells vertices below 2³¹ (`gl_VertexID` is a signed int; the IDs,
/// written as 32-bit BGRA, then never reach 0xFFFFFFFF, "no triangle"),
/// and the buffer's bytes within the memory available (`None`: no check).
/// The CPU builds the buffer in chunks of 12 MiB (`peel::passes`), so the
/// GL's copy is what must fit.
pub fn check_grid_capacity(name: &str, cells: usize, available: Option<u64>) -> Result<()> {
    let vertices = (cells as u64).saturating_mul(12);
    if vertices >= i32::MAX as u64 {
        return Err(Error::grid(
            name,
            format!(
                "fewer than {} cells: 12 vertices per cell, and the triangle ID is \
                 gl_VertexID, a signed 32-bit int, written as 32-bit BGRA colour",
                i32::MAX as u64 / 12
            ),
            format!("{cells} cells ({vertices} vertices)"),
        ));
    }
    let bytes = (cells as u64).saturating_mul(VERTEX_BUFFER_BYTES_PER_CELL);
    if let Some(avail) = available {
        if bytes > avail {
            return Err(Error::grid(
                name,
                format!(
                    "a static vertex buffer (12 × 16 B per cell, held by the GL) \
                     within the {:.1} GiB of memory available",
                    gib(avail)
                ),
                format!("{cells} cells: {:.2} GiB", gib(bytes)),
            ));
        }
    }
    Ok(())
}

/// The memory this process can still take, in bytes (Linux; `None`
/// elsewhere): MemAvailable of /proc/meminfo, or less where an address-space
/// limit (`ulimit -v`, "Max address space" in /proc/self/limits) leaves less
/// above the process's present size (VmSize).
pub fn available_memory_bytes() -> Option<u64> {
    let field = |text: &str, name: &str| -> Option<u64> {
        let line = text.lines().find(|l| l.starts_with(name))?;
        line.split_whitespace().nth(1)?.parse::<u64>().ok()
    };
    let meminfo = std::fs::read_to_string("/proc/meminfo").ok()?;
    let available = field(&meminfo, "MemAvailable:")? * 1024;
    let limit = std::fs::read_to_string("/proc/self/limits")
        .ok()
        .and_then(|l| {
            let line = l.lines().find(|l| l.starts_with("Max address space"))?;
            line.split_whitespace().nth(3)?.parse::<u64>().ok()
        });
    let size = std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| field(&s, "VmSize:"))
        .map(|kib| kib * 1024);
    Some(match (limit, size) {
        (Some(limit), Some(size)) => available.min(limit.saturating_sub(size)),
        _ => available,
    })
}

/// Bytes per active cell of a band's list, at most: 12 triangles of three
/// 4-byte indices, once in the job sent to the context and once in its GL
/// index buffer.
pub const BAND_LIST_BYTES_PER_CELL: u64 = 2 * 12 * 3 * 4;

/// Why another GL context for the exit passes' bands (`peel::band_contexts`:
/// the static vertex buffer is shared, not copied; its own target, about
/// `BYTES_PER_PIXEL` per pixel, and its band lists, at most
/// `BAND_LIST_BYTES_PER_CELL` per active cell, and no more cells are active
/// than the grid has or the image has pixels: each holds a ray) is not
/// started: it would take more than half of the memory `available`. The
/// context only saves time, so it never takes what the frame itself may
/// need. `None`: it fits (or nothing is known).
pub fn band_context_shortfall(
    cells: usize,
    width: usize,
    height: usize,
    available: Option<u64>,
) -> Option<String> {
    let pixels = width as u64 * height as u64;
    let need = (cells as u64)
        .min(pixels)
        .saturating_mul(BAND_LIST_BYTES_PER_CELL)
        .saturating_add(pixels.saturating_mul(BYTES_PER_PIXEL));
    let avail = available?;
    (need > avail / 2).then(|| {
        format!(
            "its target and band lists ({:.2} GiB) would take more than half of the {:.1} GiB \
             of memory available",
            gib(need),
            gib(avail)
        )
    })
}

fn gib(bytes: u64) -> f64 {
    bytes as f64 / (1u64 << 30) as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    fn llvmpipe() -> GlInfo {
        GlInfo {
            vendor: "Mesa".into(),
            renderer: "llvmpipe".into(),
            version: "4.5".into(),
            shading_language_version: "4.50".into(),
            platform: "test".into(),
            max_renderbuffer_size: 16384,
            max_viewport_dims: [16384, 16384],
            max_texture_size: 16384,
            subpixel_bits: 8,
            ..Default::default()
        }
    }

    /// A second context is started only within half of what is available.
    #[test]
    fn a_band_context_takes_at_most_half_the_memory() {
        // 10⁶ cells, 512²: at most 262,144 active cells (one per pixel),
        // 72 MiB of band lists, and 32 MiB of target; no vertices.
        let pixels = 512 * 512;
        let need = pixels * (BAND_LIST_BYTES_PER_CELL + BYTES_PER_PIXEL);
        assert!(band_context_shortfall(1_000_000, 512, 512, Some(2 * need)).is_none());
        let short = band_context_shortfall(1_000_000, 512, 512, Some(2 * need - 1))
            .expect("one byte short of twice the need");
        assert!(short.contains("more than half"), "{short}");
        assert!(band_context_shortfall(1_000_000, 512, 512, None).is_none());
        // Fewer cells than pixels: the cells bound the lists.
        let need = 1000 * BAND_LIST_BYTES_PER_CELL + pixels * BYTES_PER_PIXEL;
        assert!(band_context_shortfall(1000, 512, 512, Some(2 * need)).is_none());
        assert!(band_context_shortfall(1000, 512, 512, Some(2 * need - 1)).is_some());
    }

    #[test]
    fn an_image_beyond_the_renderbuffer_limit_names_it() {
        let e = check_image_size(100_000, 100_000, &llvmpipe())
            .unwrap_err()
            .to_string();
        for part in [
            "size:",
            "GL_MAX_RENDERBUFFER_SIZE 16384",
            "GL_MAX_VIEWPORT_DIMS",
            "100000x100000",
        ] {
            assert!(e.contains(part), "{e}");
        }
        assert!(check_image_size(16384, 16384, &llvmpipe()).is_ok());
        assert!(check_image_size(16385, 1, &llvmpipe()).is_err());
    }

    #[test]
    fn an_image_whose_state_exceeds_the_memory_is_refused() {
        // 16384² needs 32 GiB at 128 B per pixel: refused with 24 GiB available.
        let e = check_image_memory(16384, 16384, Some(24 << 30))
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("size:") && e.contains("32.0 GiB") && e.contains("24.0 GiB"),
            "{e}"
        );
        // 1024² needs 128 MiB.
        assert!(check_image_memory(1024, 1024, Some(24 << 30)).is_ok());
        assert!(check_image_memory(1024, 1024, Some(100 << 20)).is_err());
        assert!(check_image_memory(100_000, 100_000, None).is_ok());
    }

    #[test]
    fn a_grid_beyond_the_id_encoding_or_the_memory_is_refused() {
        // 2³²/12 cells (the bound of 32-bit IDs) and 2³¹/12 (gl_VertexID).
        for cells in [(1usize << 32) / 12 + 1, (1usize << 31) / 12 + 1] {
            let e = check_grid_capacity("big", cells, None)
                .unwrap_err()
                .to_string();
            assert!(
                e.contains("gl_VertexID") && e.contains(&cells.to_string()),
                "{e}"
            );
        }
        assert!(check_grid_capacity("ok", (1usize << 31) / 12 - 1, None).is_ok());
        // 2M cells: 366 MiB of vertex buffer, refused within 256 MiB.
        let e = check_grid_capacity("2M", 2_000_000, Some(256 << 20))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("vertex buffer") && e.contains("2000000 cells"),
            "{e}"
        );
        assert!(check_grid_capacity("2M", 2_000_000, Some(512 << 20)).is_ok());
    }

    #[test]
    fn available_memory_is_known_on_linux_and_below_the_machine() {
        if cfg!(target_os = "linux") {
            let avail = available_memory_bytes().unwrap();
            let total: u64 = std::fs::read_to_string("/proc/meminfo")
                .unwrap()
                .lines()
                .next()
                .unwrap()
                .split_whitespace()
                .nth(1)
                .unwrap()
                .parse()
                .unwrap();
            assert!(avail > 0 && avail <= total * 1024, "{avail} of {total} KiB");
        }
    }
}
