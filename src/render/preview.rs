//! Fast previews: the knobs a user picks when time matters more than the
//! last digit. **Image sample distance** k (as VTK's ray caster's
//! `ImageSampleDistance`): the frame is rendered at ⌈W/k⌉ × ⌈H/k⌉ pixels
//! with the same camera (the same view angle, so the same picture, k
//! times coarser), then upsampled bilinearly to W × H. Fewer rays, fewer
//! pixels per pass, and many of the smaller image's triangles cover no
//! pixel centre (the CPU cull leaves them out); the number of iterations
//! stays what the grid's depth complexity makes it. Its error against the
//! exact reference is measured by `error-vs-time` (the "preview" points).

use crate::error::{Error, Result};
use crate::frame::{FrameConfig, FrameStats, Image};
use crate::peel::PeelingRenderer;
use crate::scene::TransferFunction;
use std::time::Instant;

/// The largest image sample distance accepted (a 1024² frame at 16 is 64²).
pub const MAX_IMAGE_SAMPLE_DISTANCE: usize = 16;

/// Checks an image sample distance (the setting `image_sample_distance`).
pub fn check_image_sample_distance(k: usize) -> Result<()> {
    if (1..=MAX_IMAGE_SAMPLE_DISTANCE).contains(&k) {
        Ok(())
    } else {
        Err(Error::setting(
            "image_sample_distance",
            format!("a whole number of pixels from 1 to {MAX_IMAGE_SAMPLE_DISTANCE}"),
            k.to_string(),
        ))
    }
}

/// `image` (a frame of ⌈W/k⌉ × ⌈H/k⌉) upsampled bilinearly to `width` ×
/// `height`: pixel (x, y) of the result reads the small image at
/// ((x + ½)/k − ½, (y + ½)/k − ½), clamped to its edge pixels, so that
/// each small pixel's centre lands on the centre of the k × k block it
/// stands for.
pub fn upsample(image: &Image, width: usize, height: usize, k: usize) -> Image {
    let mut out = Image::new(width, height);
    let (w, h) = (image.width, image.height);
    if w == 0 || h == 0 {
        return out;
    }
    let axis = |x: usize, n: usize| {
        let s = ((x as f64 + 0.5) / k as f64 - 0.5).clamp(0.0, (n - 1) as f64);
        let i = (s.floor() as usize).min(n - 1);
        let j = (i + 1).min(n - 1);
        (i, j, (s - i as f64) as f32)
    };
    let columns: Vec<_> = (0..width).map(|x| axis(x, w)).collect();
    for y in 0..height {
        let (y0, y1, ty) = axis(y, h);
        for (x, &(x0, x1, tx)) in columns.iter().enumerate() {
            let p = |xx: usize, yy: usize| image.rgba[yy * w + xx];
            let (a, b, c, d) = (p(x0, y0), p(x1, y0), p(x0, y1), p(x1, y1));
            let mut px = [0.0f32; 4];
            for ch in 0..4 {
                let top = a[ch] + tx * (b[ch] - a[ch]);
                let bottom = c[ch] + tx * (d[ch] - c[ch]);
                px[ch] = top + ty * (bottom - top);
            }
            out.rgba[y * width + x] = px;
        }
    }
    out
}

/// A frame of `config` at image sample distance `k` (1: the frame
/// itself): rendered at ⌈W/k⌉ × ⌈H/k⌉ and upsampled; the statistics are
/// the small frame's, with the upsampling in `total_s` and `cpu_s`.
pub fn render(
    renderer: &mut PeelingRenderer,
    config: &FrameConfig,
    tf: &TransferFunction,
    k: usize,
) -> Result<(Image, FrameStats)> {
    check_image_sample_distance(k)?;
    if k == 1 {
        return renderer.render(config, tf);
    }
    let mut small = config.clone();
    small.width = config.width.div_ceil(k);
    small.height = config.height.div_ceil(k);
    let (image, mut stats) = renderer.render(&small, tf)?;
    let started = Instant::now();
    let image = upsample(&image, config.width, config.height, k);
    let spent = started.elapsed().as_secs_f64();
    stats.total_s += spent;
    stats.cpu_s += spent;
    stats.pipeline = format!(
        "{}, image sample distance {k} (rendered at {}x{}, upsampled bilinearly)",
        stats.pipeline, small.width, small.height
    );
    (stats.width, stats.height) = (config.width, config.height);
    Ok((image, stats))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A linear ramp upsampled is the same ramp at the pixel centres
    /// inside the small image's centres (bilinear interpolation of a
    /// linear function is exact), and the edges are clamped.
    #[test]
    fn upsampling_reproduces_a_linear_ramp() {
        let (w, h, k) = (8, 4, 2);
        let mut small = Image::new(w, h);
        for y in 0..h {
            for x in 0..w {
                small.rgba[y * w + x] = [x as f32, y as f32, 0.5, 1.0];
            }
        }
        let big = upsample(&small, 16, 8, k);
        for y in 0..8 {
            for x in 0..16 {
                let px = big.rgba[y * 16 + x];
                let sx = ((x as f32 + 0.5) / 2.0 - 0.5).clamp(0.0, 7.0);
                let sy = ((y as f32 + 0.5) / 2.0 - 0.5).clamp(0.0, 3.0);
                assert!(
                    (px[0] - sx).abs() < 1e-6 && (px[1] - sy).abs() < 1e-6,
                    "{x} {y}: {px:?}"
                );
                assert_eq!((px[2], px[3]), (0.5, 1.0));
            }
        }
    }

    #[test]
    fn image_sample_distance_is_checked() {
        assert!(check_image_sample_distance(1).is_ok());
        assert!(check_image_sample_distance(4).is_ok());
        let e = check_image_sample_distance(0).unwrap_err().to_string();
        assert!(e.contains("image_sample_distance"), "{e}");
        assert!(check_image_sample_distance(17).is_err());
    }
}
