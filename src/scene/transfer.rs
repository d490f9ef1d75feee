//! The transfer function: scalar → (colour, opacity per unit length).
//!
//! The file format is a ParaView colormap preset (what "Export Preset"
//! writes): a JSON object, or an array holding one, with `RGBPoints`
//! (x, r, g, b, …) and optionally `Points` (x, opacity, midpoint, sharpness,
//! …). Both are piecewise linear in the scalar; midpoint/sharpness other than
//! ParaView's defaults (0.5, 0) are rejected rather than silently ignored.
//!
//! Opacity here is *per unit length* (`unit_length` world units): the
//! integrator corrects it to the sample distance (§3.4), so an image does not
//! change when the sample distance does.

use crate::error::{Error, Result};
use serde::Deserialize;
use std::path::Path;

#[derive(Clone, Debug, PartialEq)]
pub struct TransferFunction {
    /// (scalar, [r, g, b]) sorted by scalar, colours in [0, 1].
    pub rgb_points: Vec<(f64, [f64; 3])>,
    /// (scalar, opacity per unit length) sorted by scalar, opacity in [0, 1].
    pub opacity_points: Vec<(f64, f64)>,
    /// World length over which `opacity_points` apply.
    pub unit_length: f64,
}

#[derive(Deserialize)]
struct ParaViewPreset {
    #[serde(rename = "RGBPoints")]
    rgb_points: Vec<f64>,
    #[serde(rename = "Points", default)]
    points: Option<Vec<f64>>,
    #[serde(rename = "UnitLength", default)]
    unit_length: Option<f64>,
}

#[derive(Deserialize)]
#[serde(untagged)]
enum PresetFile {
    One(ParaViewPreset),
    Many(Vec<ParaViewPreset>),
}

/// Piecewise-linear interpolation in a sorted (x, y) table, clamped at both ends.
fn lerp_table<T: Copy>(points: &[(f64, T)], x: f64, mix: impl Fn(T, T, f64) -> T) -> T {
    let i = points.partition_point(|p| p.0 <= x);
    lerp_in(points, i, x, mix)
}

/// `lerp_table` at `x1` and at `x2` with one search where both lie in the
/// same interval of the table (the closed form's two quarter points of a
/// piece always do): `i` is the interval of `x2` exactly when the points
/// before it are ≤ `x2` and the one at it is not.
#[inline]
fn lerp_table_pair<T: Copy>(
    points: &[(f64, T)],
    x1: f64,
    x2: f64,
    mix: impl Fn(T, T, f64) -> T,
) -> (T, T) {
    let i = points.partition_point(|p| p.0 <= x1);
    let same = (i == 0 || points[i - 1].0 <= x2) && (i == points.len() || !(points[i].0 <= x2));
    let j = if same {
        i
    } else {
        points.partition_point(|p| p.0 <= x2)
    };
    (lerp_in(points, i, x1, &mix), lerp_in(points, j, x2, &mix))
}

/// The interpolation of `lerp_table` once its interval `i` is known.
#[inline]
fn lerp_in<T: Copy>(points: &[(f64, T)], i: usize, x: f64, mix: impl Fn(T, T, f64) -> T) -> T {
    if i == 0 {
        return points[0].1;
    }
    if i == points.len() {
        return points[points.len() - 1].1;
    }
    let (x0, y0) = points[i - 1];
    let (x1, y1) = points[i];
    let t = if x1 > x0 { (x - x0) / (x1 - x0) } else { 1.0 };
    mix(y0, y1, t)
}

impl TransferFunction {
    /// Colour at scalar `v` (clamped to the table's range).
    pub fn color(&self, v: f64) -> [f64; 3] {
        lerp_table(&self.rgb_points, v, |a, b, t| {
            [
                a[0] + t * (b[0] - a[0]),
                a[1] + t * (b[1] - a[1]),
                a[2] + t * (b[2] - a[2]),
            ]
        })
    }

    /// Opacity per `unit_length` at scalar `v`.
    pub fn opacity(&self, v: f64) -> f64 {
        lerp_table(&self.opacity_points, v, |a, b, t| a + t * (b - a))
    }

    /// `opacity` and `color` at `v1` and at `v2`, the same bits, with one
    /// search per table where both lie between the same control points.
    #[inline]
    pub fn lookup_pair(&self, v1: f64, v2: f64) -> ([f64; 2], [[f64; 3]; 2]) {
        let (a1, a2) = lerp_table_pair(&self.opacity_points, v1, v2, |a, b, t| a + t * (b - a));
        let (c1, c2) = lerp_table_pair(&self.rgb_points, v1, v2, |a, b, t| {
            [
                a[0] + t * (b[0] - a[0]),
                a[1] + t * (b[1] - a[1]),
                a[2] + t * (b[2] - a[2]),
            ]
        });
        ([a1, a2], [c1, c2])
    }

    /// Whether the opacity is zero everywhere (nothing to integrate).
    pub fn is_transparent(&self) -> bool {
        self.opacity_points.iter().all(|p| p.1 == 0.0)
    }

    /// Whether colour and opacity are the same for every scalar: then the
    /// data values are not needed and the value pass can be left out.
    pub fn is_constant(&self) -> bool {
        let c0 = self.rgb_points[0].1;
        let o0 = self.opacity_points[0].1;
        self.rgb_points.iter().all(|p| p.1 == c0) && self.opacity_points.iter().all(|p| p.1 == o0)
    }

    /// A constant medium: one colour, one opacity per unit length.
    pub fn constant(rgb: [f64; 3], opacity: f64) -> TransferFunction {
        TransferFunction {
            rgb_points: vec![(0.0, rgb)],
            opacity_points: vec![(0.0, opacity)],
            unit_length: 1.0,
        }
    }

    /// The default for a scalar range: a blue→white→red diverging map (ParaView's
    /// "Cool to Warm" end points) with opacity rising linearly from 0 at the
    /// minimum to `max_opacity` per `unit_length` at the maximum.
    pub fn default_for_range(
        lo: f64,
        hi: f64,
        unit_length: f64,
        max_opacity: f64,
    ) -> TransferFunction {
        let hi = if hi > lo { hi } else { lo + 1.0 };
        let mid = 0.5 * (lo + hi);
        TransferFunction {
            rgb_points: vec![
                (lo, [0.231, 0.298, 0.753]),
                (mid, [0.865, 0.865, 0.865]),
                (hi, [0.706, 0.016, 0.150]),
            ],
            opacity_points: vec![(lo, 0.0), (hi, max_opacity)],
            unit_length,
        }
    }

    /// Reads a ParaView colormap preset JSON file.
    pub fn load(path: &Path) -> Result<TransferFunction> {
        let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
        TransferFunction::from_bytes(&bytes, path)
    }

    /// The bytes of a file already in memory (`source` names it in
    /// errors): what [`TransferFunction::load`] does after reading, and what
    /// `harness::fuzz` mutates. Text that is not UTF-8 is refused.
    pub fn from_bytes(bytes: &[u8], source: &Path) -> Result<TransferFunction> {
        let text = std::str::from_utf8(bytes).map_err(|e| {
            Error::format(source, "a UTF-8 JSON text", format!("invalid UTF-8: {e}"))
        })?;
        TransferFunction::parse(text, source)
    }

    /// Parses the text of a preset file (`source` names it in errors): what
    /// [`TransferFunction::load`] does after reading, for files embedded
    /// with `include_str!` (scene::presets).
    pub fn parse(text: &str, source: &Path) -> Result<TransferFunction> {
        let path = source;
        let file: PresetFile = serde_json::from_str(text).map_err(|e| {
            Error::format(
                path,
                "a ParaView colormap preset (JSON with RGBPoints [, Points])",
                e.to_string(),
            )
        })?;
        let preset = match file {
            PresetFile::One(p) => p,
            PresetFile::Many(mut v) => {
                if v.is_empty() {
                    return Err(Error::format(path, "one colormap preset", "an empty array"));
                }
                v.swap_remove(0)
            }
        };
        Self::from_preset(path, preset)
    }

    fn from_preset(path: &Path, p: ParaViewPreset) -> Result<TransferFunction> {
        let rgb = &p.rgb_points;
        if rgb.is_empty() || !rgb.len().is_multiple_of(4) {
            return Err(Error::format(
                path,
                "RGBPoints as a non-empty list of (x, r, g, b) quadruples",
                format!("{} numbers", rgb.len()),
            ));
        }
        if rgb.iter().any(|v| !v.is_finite()) {
            return Err(Error::format(path, "finite RGBPoints", "NaN or infinity"));
        }
        let rgb_points: Vec<(f64, [f64; 3])> =
            rgb.chunks(4).map(|c| (c[0], [c[1], c[2], c[3]])).collect();
        if rgb_points
            .iter()
            .any(|(_, c)| c.iter().any(|v| !(0.0..=1.0).contains(v)))
        {
            return Err(Error::format(
                path,
                "RGBPoints colours in [0, 1]",
                "a colour outside [0, 1]",
            ));
        }
        check_sorted(path, "RGBPoints", rgb_points.iter().map(|p| p.0))?;
        let opacity_points = match &p.points {
            None => {
                let (lo, hi) = (rgb_points[0].0, rgb_points[rgb_points.len() - 1].0);
                vec![(lo, 0.0), (hi, 1.0)]
            }
            Some(pts) => {
                if pts.is_empty() || pts.len() % 4 != 0 {
                    return Err(Error::format(
                        path,
                        "Points as (x, opacity, midpoint, sharpness) quadruples",
                        format!("{} numbers", pts.len()),
                    ));
                }
                let mut out = Vec::new();
                for c in pts.chunks(4) {
                    if !c.iter().all(|v| v.is_finite()) || !(0.0..=1.0).contains(&c[1]) {
                        return Err(Error::format(path, "opacity in [0, 1]", format!("{:?}", c)));
                    }
                    if (c[2] - 0.5).abs() > 1e-9 || c[3].abs() > 1e-9 {
                        return Err(Error::format(
                            path,
                            "midpoint 0.5 and sharpness 0 (piecewise-linear opacity)",
                            format!("midpoint {} sharpness {}", c[2], c[3]),
                        ));
                    }
                    out.push((c[0], c[1]));
                }
                check_sorted(path, "Points", out.iter().map(|p| p.0))?;
                out
            }
        };
        let unit_length = p.unit_length.unwrap_or(1.0);
        if !(unit_length > 0.0 && unit_length.is_finite()) {
            return Err(Error::format(
                path,
                "UnitLength > 0",
                format!("{unit_length}"),
            ));
        }
        Ok(TransferFunction {
            rgb_points,
            opacity_points,
            unit_length,
        })
    }
}

fn check_sorted(path: &Path, what: &str, xs: impl Iterator<Item = f64>) -> Result<()> {
    let xs: Vec<f64> = xs.collect();
    if xs.windows(2).any(|w| w[1] < w[0]) {
        return Err(Error::format(
            path,
            format!("{what} sorted by scalar"),
            format!("{xs:?}"),
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The pair lookup gives `opacity` and `color`'s bits at both values:
    /// random pairs, pairs on control points, outside the range, across
    /// intervals, and a table with a step (two points at one scalar).
    #[test]
    fn pair_lookup_is_the_single_lookups() {
        let mut tf = TransferFunction::default_for_range(0.0, 2.0, 1.0, 0.5);
        tf.opacity_points = vec![(0.0, 0.0), (0.7, 0.1), (0.7, 0.4), (2.0, 0.5)];
        let mut seed = 0x2545_F491_4F6C_DD1Du64;
        let mut next = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut pairs: Vec<(f64, f64)> = (0..2000)
            .map(|_| (3.0 * next() - 0.5, 3.0 * next() - 0.5))
            .collect();
        for x in [0.0, 0.7, 1.0, 2.0] {
            pairs.extend([(x, x), (x, x + 1e-12), (x - 1e-12, x), (x, 0.5), (1.5, x)]);
        }
        for (v1, v2) in pairs {
            let ([a1, a2], [c1, c2]) = tf.lookup_pair(v1, v2);
            assert_eq!(a1.to_bits(), tf.opacity(v1).to_bits(), "{v1}");
            assert_eq!(a2.to_bits(), tf.opacity(v2).to_bits(), "{v2}");
            assert_eq!(c1.map(f64::to_bits), tf.color(v1).map(f64::to_bits), "{v1}");
            assert_eq!(c2.map(f64::to_bits), tf.color(v2).map(f64::to_bits), "{v2}");
        }
    }

    #[test]
    fn piecewise_linear_and_clamped() {
        let tf = TransferFunction::default_for_range(0.0, 2.0, 1.0, 0.5);
        assert_eq!(tf.opacity(-1.0), 0.0);
        assert!((tf.opacity(1.0) - 0.25).abs() < 1e-12);
        assert_eq!(tf.opacity(9.0), 0.5);
        assert_eq!(tf.color(1.0), [0.865, 0.865, 0.865]);
    }

    #[test]
    fn reads_paraview_preset_and_rejects_bad_ones() {
        let dir = std::env::temp_dir().join(format!("curvipeel-tf-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let good = dir.join("good.json");
        std::fs::write(
            &good,
            r#"[{"Name":"x","RGBPoints":[0,0,0,1, 1,1,0,0],"Points":[0,0,0.5,0, 1,0.8,0.5,0]}]"#,
        )
        .unwrap();
        let tf = TransferFunction::load(&good).unwrap();
        assert!((tf.opacity(0.5) - 0.4).abs() < 1e-12);
        let bad = dir.join("bad.json");
        std::fs::write(&bad, r#"{"RGBPoints":[0,0,0]}"#).unwrap();
        let e = TransferFunction::load(&bad).unwrap_err().to_string();
        assert!(e.contains("bad.json") && e.contains("quadruples"), "{e}");
    }
}
