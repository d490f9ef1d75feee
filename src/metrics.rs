//! Error between two images: what `curvipeel compare`, the error-against-time
//! study and the tests against the CPU reference report.
//!
//! All values are in the images' own unit, [0, 1] per channel (a PNG's 8-bit
//! level k is k/255); colour is premultiplied, as both renderers produce it.
//! Each metric is given over three channel groups: RGB, alpha, and all four
//! together (RGBA):
//!
//! - `rmse`: √(mean of squared differences over every pixel and channel of
//!   the group);
//! - `max_abs`: the largest absolute difference of any channel of the group;
//! - `psnr_db`: 10·log₁₀(1 / MSE), peak 1 (∞ for identical images);
//! - `share_above[T]`: the share of pixels for which *some* channel of the
//!   group differs by more than T (default T = 1/255 — more than one 8-bit
//!   level, i.e. more than rounding — and 8/255, a visible difference).
//!
//! The difference image is grey: each pixel is max over RGBA of |A − B|
//! times a gain (default 16, so one 8-bit level shows as 16 and 16 levels or
//! more saturate), clamped to white.

use crate::error::{Error, Result};
use crate::frame::Image;
use serde::Serialize;
use std::path::Path;

/// Thresholds of `share_above` unless told otherwise: one 8-bit level, and eight.
pub const DEFAULT_THRESHOLDS: [f64; 2] = [1.0 / 255.0, 8.0 / 255.0];

/// Gain of the difference image unless told otherwise.
pub const DEFAULT_DIFF_GAIN: f64 = 16.0;

/// Error over one channel group.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GroupError {
    pub rmse: f64,
    pub max_abs: f64,
    /// ∞ (serialised as null) when the images are equal in this group.
    pub psnr_db: f64,
    /// (threshold, share of pixels with some channel difference > threshold).
    pub share_above: Vec<(f64, f64)>,
}

/// Error between two images of the same size.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ImageError {
    pub width: usize,
    pub height: usize,
    pub rgb: GroupError,
    pub alpha: GroupError,
    pub rgba: GroupError,
}

impl ImageError {
    /// One line per metric, `name value` (the format `curvipeel compare` prints).
    pub fn lines(&self) -> Vec<String> {
        let mut out = vec![format!("size {}x{}", self.width, self.height)];
        for (name, g) in [
            ("rgb", &self.rgb),
            ("alpha", &self.alpha),
            ("rgba", &self.rgba),
        ] {
            out.push(format!("{name}_rmse {:.6e}", g.rmse));
            out.push(format!("{name}_max_abs {:.6e}", g.max_abs));
            out.push(format!("{name}_psnr_db {:.3}", g.psnr_db));
            for (t, share) in &g.share_above {
                out.push(format!(
                    "{name}_share_above_{} {:.6}",
                    threshold_name(*t),
                    share
                ));
            }
        }
        out
    }
}

/// `1/255`-style names for thresholds that are whole 8-bit levels, decimals otherwise.
fn threshold_name(t: f64) -> String {
    let levels = t * 255.0;
    if (levels - levels.round()).abs() < 1e-9 && levels >= 1.0 {
        format!("{}/255", levels.round() as u32)
    } else {
        format!("{t}")
    }
}

/// Channel groups: indices into RGBA.
const GROUPS: [&[usize]; 3] = [&[0, 1, 2], &[3], &[0, 1, 2, 3]];

/// Compares two images with the default thresholds.
pub fn compare(a: &Image, b: &Image) -> Result<ImageError> {
    compare_with(a, b, &DEFAULT_THRESHOLDS)
}

/// Compares two images; `thresholds` for `share_above`.
pub fn compare_with(a: &Image, b: &Image, thresholds: &[f64]) -> Result<ImageError> {
    compare_named(a, "image A", b, "image B", thresholds)
}

fn size_mismatch(a: &Image, name_a: &str, b: &Image, name_b: &str) -> Error {
    Error::Other(format!(
        "cannot compare images of different sizes: {name_a} is {}x{}, {name_b} is {}x{}",
        a.width, a.height, b.width, b.height
    ))
}

fn compare_named(
    a: &Image,
    name_a: &str,
    b: &Image,
    name_b: &str,
    thresholds: &[f64],
) -> Result<ImageError> {
    if a.width != b.width || a.height != b.height || a.rgba.len() != b.rgba.len() {
        return Err(size_mismatch(a, name_a, b, name_b));
    }
    let pixels = a.rgba.len();
    let group = |channels: &[usize]| {
        let mut sum_sq = 0.0f64;
        let mut max_abs = 0.0f64;
        let mut above = vec![0usize; thresholds.len()];
        for (p, q) in a.rgba.iter().zip(&b.rgba) {
            let mut worst = 0.0f64;
            for &c in channels {
                let d = (p[c] as f64 - q[c] as f64).abs();
                sum_sq += d * d;
                worst = worst.max(d);
            }
            max_abs = max_abs.max(worst);
            for (n, t) in above.iter_mut().zip(thresholds) {
                *n += usize::from(worst > *t);
            }
        }
        let samples = (pixels * channels.len()).max(1) as f64;
        let mse = sum_sq / samples;
        GroupError {
            rmse: mse.sqrt(),
            max_abs,
            psnr_db: if mse > 0.0 {
                10.0 * (1.0 / mse).log10()
            } else {
                f64::INFINITY
            },
            share_above: thresholds
                .iter()
                .zip(above)
                .map(|(t, n)| (*t, n as f64 / pixels.max(1) as f64))
                .collect(),
        }
    };
    Ok(ImageError {
        width: a.width,
        height: a.height,
        rgb: group(GROUPS[0]),
        alpha: group(GROUPS[1]),
        rgba: group(GROUPS[2]),
    })
}

/// Reads an 8-bit PNG (grey, RGB or RGBA; no alpha reads as 1) into an
/// `Image` (row 0 at the bottom, like the renderers' images).
pub fn load_png(path: &Path) -> Result<Image> {
    let img = image::open(path)
        .map_err(|e| match e {
            // A file that cannot be opened at all …
            image::ImageError::IoError(io)
                if matches!(
                    io.kind(),
                    std::io::ErrorKind::NotFound | std::io::ErrorKind::PermissionDenied
                ) =>
            {
                Error::io(path, io)
            }
            // … or one whose content is not an image it can decode.
            other => Error::format(path, "a PNG image", other.to_string()),
        })?
        .to_rgba8();
    let (w, h) = (img.width() as usize, img.height() as usize);
    let mut out = Image::new(w, h);
    for (x, y, p) in img.enumerate_pixels() {
        let row = h - 1 - y as usize;
        out.rgba[row * w + x as usize] = p.0.map(|v| v as f32 / 255.0);
    }
    Ok(out)
}

/// Compares two PNG files; a size mismatch names both files and both sizes.
pub fn compare_files(a: &Path, b: &Path, thresholds: &[f64]) -> Result<(ImageError, Image, Image)> {
    let (ia, ib) = (load_png(a)?, load_png(b)?);
    let e = compare_named(
        &ia,
        &a.display().to_string(),
        &ib,
        &b.display().to_string(),
        thresholds,
    )?;
    Ok((e, ia, ib))
}

/// The grey difference image (see module docs), top row first.
pub fn difference_image(a: &Image, b: &Image, gain: f64) -> Result<image::GrayImage> {
    if a.width != b.width || a.height != b.height {
        return Err(size_mismatch(a, "image A", b, "image B"));
    }
    let (w, h) = (a.width, a.height);
    Ok(image::GrayImage::from_fn(w as u32, h as u32, |x, y| {
        let i = (h - 1 - y as usize) * w + x as usize;
        let d = (0..4)
            .map(|c| (a.rgba[i][c] as f64 - b.rgba[i][c] as f64).abs())
            .fold(0.0, f64::max);
        image::Luma([((d * gain).clamp(0.0, 1.0) * 255.0).round() as u8])
    }))
}

/// Writes the difference image as PNG.
pub fn save_difference_png(a: &Image, b: &Image, gain: f64, path: &Path) -> Result<()> {
    let img = difference_image(a, b, gain)?;
    if let Some(dir) = path.parent() {
        if !dir.as_os_str().is_empty() {
            std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
        }
    }
    img.save(path)
        .map_err(|e| Error::Other(format!("{}: cannot write PNG: {e}", path.display())))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn image(w: usize, h: usize, f: impl Fn(usize) -> [f32; 4]) -> Image {
        let mut img = Image::new(w, h);
        for (i, p) in img.rgba.iter_mut().enumerate() {
            *p = f(i);
        }
        img
    }

    /// Hand-computed: one pixel of four differs by 0.1 in red and 0.02 in alpha.
    #[test]
    fn metrics_by_hand() {
        let a = image(2, 2, |_| [0.5, 0.5, 0.5, 1.0]);
        let b = image(2, 2, |i| {
            if i == 3 {
                [0.6, 0.5, 0.5, 0.98]
            } else {
                [0.5, 0.5, 0.5, 1.0]
            }
        });
        let e = compare(&a, &b).unwrap();
        // f32 storage: 0.6 − 0.5 and 1 − 0.98 are exact to ~1e-8.
        let tol = 1e-7;
        assert!((e.rgb.rmse - (0.01f64 / 12.0).sqrt()).abs() < tol);
        assert!((e.rgb.max_abs - 0.1).abs() < tol);
        assert!((e.alpha.rmse - (0.0004f64 / 4.0).sqrt()).abs() < tol);
        assert!((e.rgba.rmse - (0.0104f64 / 16.0).sqrt()).abs() < tol);
        assert!((e.rgb.psnr_db - 10.0 * (12.0f64 / 0.01).log10()).abs() < 1e-4);
        // Share above 1/255 and 8/255: the one pixel in each group that differs
        // (0.02 alpha is above 1/255 ≈ 0.0039 and below 8/255 ≈ 0.031).
        assert_eq!(
            e.rgb.share_above,
            vec![(1.0 / 255.0, 0.25), (8.0 / 255.0, 0.25)]
        );
        assert_eq!(
            e.alpha.share_above,
            vec![(1.0 / 255.0, 0.25), (8.0 / 255.0, 0.0)]
        );
        let same = compare(&a, &a).unwrap();
        assert_eq!(same.rgba.rmse, 0.0);
        assert!(same.rgba.psnr_db.is_infinite());
    }

    #[test]
    fn size_mismatch_names_both_sizes() {
        let e = compare(&Image::new(3, 2), &Image::new(2, 3))
            .unwrap_err()
            .to_string();
        assert!(e.contains("3x2") && e.contains("2x3"), "{e}");
    }

    #[test]
    fn png_round_trip_keeps_levels_and_orientation() {
        let dir = std::env::temp_dir().join(format!("curvipeel-metrics-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let a = image(3, 2, |i| [i as f32 / 255.0, 0.0, 1.0, 1.0]);
        let pa = dir.join("a.png");
        a.save_png(&pa).unwrap();
        let back = load_png(&pa).unwrap();
        assert_eq!(back, a, "8-bit levels and row order survive the PNG");
        let pb = dir.join("b.png");
        Image::new(2, 2).save_png(&pb).unwrap();
        let e = compare_files(&pa, &pb, &DEFAULT_THRESHOLDS)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("a.png") && e.contains("b.png") && e.contains("3x2") && e.contains("2x2"),
            "{e}"
        );
        let d = difference_image(&a, &a, 16.0).unwrap();
        assert!(d.pixels().all(|p| p.0[0] == 0));
    }
}
