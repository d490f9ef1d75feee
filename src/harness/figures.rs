//! Figures 3, 4 and 10, and the pictures Figure 9 is made of.
//!
//! - Figure 4: the passes of §3.2 on the Blunt Fin hull: (a) triangles in
//!   line mode, (b) shaded by ID in false colour (IDs hashed to colours),
//!   (c) shaded by data value (through the transfer function's colours),
//!   (d) the depth buffer, brighter is closer;
//! - Figure 3: LOX Post without and with re-entry (`FrameConfig::reentry`);
//! - Figure 10: the four Table 1 views, rendered.

use super::views::ViewSetup;
use crate::error::{Error, Result};
use crate::frame::Image;
use crate::gl::NO_TRIANGLE;
use crate::grid::datasets::DataLookup;
use crate::peel::{Cull, PassState, PeelingRenderer};
use crate::preprocess::seams::SeamMode;
use crate::preprocess::TRIANGLES_PER_CELL;
use crate::published::View;
use image::{Rgb, RgbImage};
use std::path::Path;

/// A colour for an ID: a 32-bit integer hash (Wang's), its three low bytes
/// lifted so that no ID comes out black (black is "no triangle").
pub fn false_color(id: u32) -> [u8; 3] {
    let mut h = id;
    h = (h ^ 61) ^ (h >> 16);
    h = h.wrapping_add(h << 3);
    h ^= h >> 4;
    h = h.wrapping_mul(0x27d4_eb2d);
    h ^= h >> 15;
    let lift = |b: u32| (64 + (b & 0xFF) * 191 / 255) as u8;
    [lift(h), lift(h >> 8), lift(h >> 16)]
}

/// A per-pixel buffer (row 0 at the bottom, GL order) as an image with the
/// top row first.
pub fn buffer_image<T: Copy>(
    width: usize,
    height: usize,
    buffer: &[T],
    color: impl Fn(T) -> [u8; 3],
) -> RgbImage {
    RgbImage::from_fn(width as u32, height as u32, |x, y| {
        let row = height - 1 - y as usize;
        Rgb(color(buffer[row * width + x as usize]))
    })
}

/// Pixel IDs in false colour (black where none); `per_cell` colours by
/// cell (ID / 12) instead of by triangle.
pub fn id_image(width: usize, height: usize, ids: &[u32], per_cell: bool) -> RgbImage {
    buffer_image(width, height, ids, |id| {
        if id == NO_TRIANGLE {
            [0, 0, 0]
        } else if per_cell {
            false_color(id / TRIANGLES_PER_CELL)
        } else {
            false_color(id)
        }
    })
}

/// Images side by side, with a `gap` of dark grey between them.
pub fn side_by_side(images: &[&RgbImage], gap: u32) -> RgbImage {
    let h = images.iter().map(|i| i.height()).max().unwrap_or(1);
    let w: u32 =
        images.iter().map(|i| i.width()).sum::<u32>() + gap * images.len().saturating_sub(1) as u32;
    let mut out = RgbImage::from_pixel(w.max(1), h, Rgb([40, 40, 40]));
    let mut x0 = 0;
    for img in images {
        image::imageops::replace(&mut out, *img, x0 as i64, 0);
        x0 += img.width() + gap;
    }
    out
}

pub fn save(img: &RgbImage, path: &Path) -> Result<()> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    }
    img.save(path)
        .map_err(|e| Error::Other(format!("{}: cannot write PNG: {e}", path.display())))
}

/// Figure 4's four pictures of `setup` at `size`²: lines, IDs, values, depth.
pub struct Figure4 {
    pub lines: RgbImage,
    pub ids: RgbImage,
    pub values: RgbImage,
    pub depth: RgbImage,
    /// Hull triangles drawn, and pixels covered.
    pub triangles: usize,
    pub covered_pixels: usize,
}

pub fn figure4(setup: &ViewSetup, size: usize) -> Result<Figure4> {
    let config = setup.config(size, size);
    let mesh = setup.mesh();
    let mut r = PeelingRenderer::new(&setup.grid, mesh)?;
    let hull = r.hull_triangles().to_vec();
    // (a) glPolygonMode(GL_LINE), back faces culled: the hull's front edges.
    let line_ids = r.draw_triangle_lines(&config, &hull, Cull::Back)?;
    // (b), (d): the §3.2 entry pass (back-face culling, GL_LESS).
    let (ids, depth) = r.draw_triangle_ids(&config, &hull, PassState::ENTRY)?;
    // (c): the value pass with the same state.
    let values = r.draw_triangle_values(&config, &hull, PassState::ENTRY)?;
    let covered: Vec<usize> = (0..ids.len()).filter(|&p| ids[p] != NO_TRIANGLE).collect();
    // Depth: the covered range mapped to 255 (nearest) … 40 (farthest).
    let (dmin, dmax) = covered.iter().fold((f32::MAX, f32::MIN), |(a, b), &p| {
        (a.min(depth[p]), b.max(depth[p]))
    });
    let span = if dmax > dmin { dmax - dmin } else { 1.0 };
    let grey: Vec<u8> = (0..ids.len())
        .map(|p| {
            if ids[p] == NO_TRIANGLE {
                0
            } else {
                (255.0 - 215.0 * (depth[p] - dmin) / span).round() as u8
            }
        })
        .collect();
    let tf = &setup.transfer;
    let value_colors: Vec<[u8; 3]> = (0..ids.len())
        .map(|p| {
            if ids[p] == NO_TRIANGLE {
                [0, 0, 0]
            } else {
                tf.color(values[p] as f64)
                    .map(|c| (c.clamp(0.0, 1.0) * 255.0).round() as u8)
            }
        })
        .collect();
    Ok(Figure4 {
        lines: id_image(size, size, &line_ids, false),
        ids: id_image(size, size, &ids, false),
        values: buffer_image(size, size, &value_colors, |c| c),
        depth: buffer_image(size, size, &grey, |g| [g, g, g]),
        triangles: hull.len(),
        covered_pixels: covered.len(),
    })
}

/// Figure 3: the same frame without and with re-entry.
pub struct Figure3 {
    pub without: Image,
    pub with: Image,
    pub rays: usize,
    pub rays_with_reentry: usize,
    /// Pixels that differ by more than one 8-bit level between the two.
    pub pixels_changed: usize,
}

pub fn figure3(setup: &ViewSetup, config: &crate::frame::FrameConfig) -> Result<Figure3> {
    let mesh = setup.mesh();
    let mut r = PeelingRenderer::new(&setup.grid, mesh)?;
    let mut off = config.clone();
    off.reentry = false;
    let (without, _) = r.render(&off, &setup.transfer)?;
    let mut on = config.clone();
    on.reentry = true;
    let (with, s) = r.render(&on, &setup.transfer)?;
    let pixels_changed = without
        .rgba
        .iter()
        .zip(&with.rgba)
        .filter(|(a, b)| (0..4).any(|c| (a[c] - b[c]).abs() > 1.0 / 255.0))
        .count();
    Ok(Figure3 {
        without,
        with,
        rays: s.rays,
        rays_with_reentry: s.rays_with_reentry,
        pixels_changed,
    })
}

/// One panel of Figure 10: a Table 1 view rendered as its row is set up,
/// with the counts its caption gives.
pub struct Figure10Panel {
    pub view: View,
    /// The view's label (`ViewSetup::label`: dataset, and the stand-in's note).
    pub label: String,
    pub image: Image,
    pub iterations: usize,
    pub rendered_cells: usize,
}

/// Figure 10: the four Table 1 views (`View::ALL`, (c) the synthetic Delta
/// Wing stand-in) with the GL peeling loop at `size`², each as its row is
/// set up (`ViewSetup::config`), the seam as `seams` says.
pub fn figure10(data: &DataLookup, size: usize, seams: SeamMode) -> Result<Vec<Figure10Panel>> {
    View::ALL
        .into_iter()
        .map(|view| {
            let setup = ViewSetup::load(view, data)?.with_seams(seams);
            let config = setup.config(size, size);
            let mut renderer = PeelingRenderer::new(&setup.grid, setup.mesh())?;
            let (image, stats) = renderer.render(&config, &setup.transfer)?;
            Ok(Figure10Panel {
                view,
                label: setup.label(),
                image,
                iterations: stats.peel.iterations,
                rendered_cells: stats.peel.rendered_cells,
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn false_colors_are_never_black_and_differ_for_neighbours() {
        for id in 0..1000u32 {
            let c = false_color(id);
            assert!(c.iter().all(|&v| v >= 64), "{id}: {c:?}");
            assert_ne!(c, false_color(id + 1), "{id}");
        }
    }

    #[test]
    fn side_by_side_puts_images_next_to_each_other() {
        let a = RgbImage::from_pixel(3, 2, Rgb([255, 0, 0]));
        let b = RgbImage::from_pixel(2, 4, Rgb([0, 255, 0]));
        let c = side_by_side(&[&a, &b], 1);
        assert_eq!((c.width(), c.height()), (6, 4));
        assert_eq!(c.get_pixel(0, 0), &Rgb([255, 0, 0]));
        assert_eq!(c.get_pixel(3, 0), &Rgb([40, 40, 40]));
        assert_eq!(c.get_pixel(5, 3), &Rgb([0, 255, 0]));
    }
}
