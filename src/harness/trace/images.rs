//! The trace's pictures: one set per iteration (IDs, depth, the active
//! cells' wireframe, ray states, accumulated image), written as PNGs, and
//! the whole frame as one animated PNG (APNG, the `png` crate's encoder;
//! browsers and most viewers play it, others show its first frame).

use super::{IterationImages, RayEvent, Trace};
use crate::error::{Error, Result};
use crate::gl::NO_TRIANGLE;
use crate::harness::figures::{buffer_image, id_image, save, side_by_side};
use image::{Rgb, RgbImage};
use std::path::{Path, PathBuf};

/// The five pictures of one observed iteration; `buffers` are the pass's
/// ID and depth readbacks and the wireframe's IDs, `depth_range` the
/// frame's (min, max) window depth over drawn pixels, `rays` every ray's
/// pixel and event and the accumulated image.
pub(super) fn iteration_images(
    width: usize,
    height: usize,
    buffers: (&[u32], &[f32], &[u32]),
    depth_range: (f32, f32),
    rays: (&[u32], &[RayEvent], &RgbImage),
) -> IterationImages {
    let (ray_pixels, events, accumulated) = rays;
    let (ids, depth, lines) = buffers;
    let (dmin, dmax) = depth_range;
    let span = (dmax - dmin).max(f32::MIN_POSITIVE);
    let pixels: Vec<(u32, f32)> = ids.iter().copied().zip(depth.iter().copied()).collect();
    let depth_image = buffer_image(width, height, &pixels, |(id, d)| {
        if id == NO_TRIANGLE {
            [0, 0, 0]
        } else {
            // Brighter is closer, as Figure 4(d); 40 keeps the farthest
            // face apart from the black background.
            let g = (255.0 - 215.0 * (d - dmin) / span).round() as u8;
            [g, g, g]
        }
    });
    let mut state = vec![None; width * height];
    for (&pixel, event) in ray_pixels.iter().zip(events) {
        state[pixel as usize] = Some(*event);
    }
    IterationImages {
        ids: id_image(width, height, ids, true),
        depth: depth_image,
        cells: id_image(width, height, lines, true),
        rays: buffer_image(width, height, &state, |e| {
            e.map_or([0, 0, 0], |e| e.color())
        }),
        image: accumulated.clone(),
    }
}

/// One animation frame: the five pictures side by side, and under them a
/// bar whose length is the iteration's share of the frame.
pub fn panel(images: &IterationImages, iteration: usize, iterations: usize) -> RgbImage {
    let row = side_by_side(
        &[
            &images.ids,
            &images.depth,
            &images.cells,
            &images.rays,
            &images.image,
        ],
        4,
    );
    let bar = 4;
    let mut out = RgbImage::from_pixel(row.width(), row.height() + bar + 2, Rgb([40, 40, 40]));
    image::imageops::replace(&mut out, &row, 0, 0);
    let filled = (out.width() as usize * iteration / iterations.max(1)) as u32;
    for x in 0..filled {
        for y in row.height() + 2..out.height() {
            out.put_pixel(x, y, Rgb([230, 200, 40]));
        }
    }
    out
}

/// Writes the whole frame as an APNG to `path`, `delay_ms` per iteration
/// (the last frame held four times as long).
pub fn write_apng(trace: &Trace, path: &Path, delay_ms: u16) -> Result<()> {
    let frames: Vec<RgbImage> = trace
        .images
        .iter()
        .zip(&trace.counters)
        .map(|(img, c)| panel(img, c.iteration, trace.iterations))
        .collect();
    let first = frames
        .first()
        .ok_or_else(|| Error::Other("a trace without iterations has no animation".into()))?;
    let fail =
        |e: png::EncodingError| Error::Other(format!("{}: cannot write APNG: {e}", path.display()));
    let file = std::fs::File::create(path).map_err(|e| Error::io(path, e))?;
    let mut encoder =
        png::Encoder::new(std::io::BufWriter::new(file), first.width(), first.height());
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    encoder.set_animated(frames.len() as u32, 0).map_err(fail)?;
    encoder.set_frame_delay(delay_ms, 1000).map_err(fail)?;
    let mut writer = encoder.write_header().map_err(fail)?;
    for (k, frame) in frames.iter().enumerate() {
        if k + 1 == frames.len() {
            writer
                .set_frame_delay(delay_ms.saturating_mul(4), 1000)
                .map_err(fail)?;
        }
        writer.write_image_data(frame.as_raw()).map_err(fail)?;
    }
    writer.finish().map_err(fail)?;
    Ok(())
}

/// Writes every iteration's pictures (`iter_NNN_{ids,depth,cells,rays,image}.png`),
/// `trace.json` and the animation `trace.png` into `dir`; returns the
/// files written.
pub fn write_trace(trace: &Trace, dir: &Path) -> Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    let mut written = Vec::new();
    for (img, c) in trace.images.iter().zip(&trace.counters) {
        for (name, picture) in [
            ("ids", &img.ids),
            ("depth", &img.depth),
            ("cells", &img.cells),
            ("rays", &img.rays),
            ("image", &img.image),
        ] {
            let path = dir.join(format!("iter_{:03}_{name}.png", c.iteration));
            save(picture, &path)?;
            written.push(path);
        }
    }
    let json = dir.join("trace.json");
    let text = serde_json::to_string_pretty(trace).map_err(|e| {
        Error::Other(format!(
            "{}: cannot serialise the trace: {e}",
            json.display()
        ))
    })?;
    std::fs::write(&json, text + "\n").map_err(|e| Error::io(&json, e))?;
    written.push(json);
    let apng = dir.join("trace.png");
    write_apng(trace, &apng, 250)?;
    written.push(apng);
    Ok(written)
}
