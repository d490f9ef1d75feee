//! Default views: camera, transfer function and sample distance for the
//! embedded default scene and for each of the paper's datasets, used when
//! the user gives none.
//!
//! The paper publishes neither cameras nor transfer functions (Table 1 only
//! gives the sample distances, in unstated units); these are this project's
//! reconstructions, chosen to show what Figure 10 shows. Every camera starts
//! from `CameraSpec::framing` (the grid's bounding sphere fills the view
//! angle) and turns by azimuth/elevation, as vtkCamera would.

use crate::grid::CurvilinearGrid;
use crate::scene::{CameraSpec, TransferFunction};

/// A complete default view of a grid.
#[derive(Clone, Debug)]
pub struct ScenePreset {
    pub camera: CameraSpec,
    pub transfer: TransferFunction,
    /// Global sample distance Δs in the grid's world units.
    pub sample_distance: f64,
}

/// The datasets with a preset of their own.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PresetKind {
    /// `synthetic::default_scene()`.
    DefaultScene,
    BluntFin,
    LoxPost,
    Neghip,
    /// Any other grid: a framing view and a range-based transfer function.
    Generic,
}

impl PresetKind {
    /// The preset for a dataset name as the CLI spells it.
    pub fn from_dataset_name(name: &str) -> PresetKind {
        match name {
            "bluntfin" => PresetKind::BluntFin,
            "post" => PresetKind::LoxPost,
            "neghip" => PresetKind::Neghip,
            _ => PresetKind::Generic,
        }
    }
}

/// A transfer function given in fractions of the scalar range [lo, hi]:
/// colour and opacity (per `unit_length`) points at lo + f·(hi − lo).
fn ramp(
    lo: f64,
    hi: f64,
    rgb: &[(f64, [f64; 3])],
    opacity: &[(f64, f64)],
    unit_length: f64,
) -> TransferFunction {
    let hi = if hi > lo { hi } else { lo + 1.0 };
    let at = |f: f64| lo + f * (hi - lo);
    TransferFunction {
        rgb_points: rgb.iter().map(|&(f, c)| (at(f), c)).collect(),
        opacity_points: opacity.iter().map(|&(f, a)| (at(f), a)).collect(),
        unit_length,
    }
}

/// The default view of `grid` as dataset `kind`. Transfer functions span
/// the grid's own scalar range and their opacity unit is a fraction of the
/// bounding-box diagonal, so a preset does not depend on the grid's units
/// or on which PLOT3D function was loaded.
pub fn preset(kind: PresetKind, grid: &CurvilinearGrid) -> ScenePreset {
    let bounds = grid.bounds();
    let diagonal = bounds.diagonal().max(f64::MIN_POSITIVE);
    let (lo, hi) = grid.scalar_range();
    let (lo, hi) = (lo as f64, hi as f64);
    let base = CameraSpec::framing(&bounds);
    match kind {
        PresetKind::DefaultScene => ScenePreset {
            // Three-quarter view from above onto the curved shell.
            camera: base.azimuth(-30.0).elevation(35.0).zoom(1.25),
            transfer: ramp(
                lo,
                hi,
                &[
                    (0.0, [0.10, 0.20, 0.70]),
                    (0.35, [0.20, 0.75, 0.80]),
                    (0.65, [0.95, 0.85, 0.30]),
                    (1.0, [0.90, 0.15, 0.10]),
                ],
                &[(0.0, 0.02), (0.3, 0.10), (1.0, 0.95)],
                diagonal / 12.0,
            ),
            sample_distance: diagonal / 400.0,
        },
        // Density around the fin: transparent near the free stream (about
        // a fifth of the range), the bow shock ahead of the fin and the
        // compressed flow at its root opaque and warm, the expansion behind
        // it faint blue. Seen from the side, above the plate.
        PresetKind::BluntFin => ScenePreset {
            camera: base.azimuth(-20.0).elevation(15.0).zoom(1.1),
            transfer: ramp(
                lo,
                hi,
                &[
                    (0.0, [0.05, 0.15, 0.90]),
                    (0.09, [0.10, 0.60, 0.90]),
                    (0.17, [0.30, 0.80, 0.40]),
                    (0.38, [0.95, 0.85, 0.20]),
                    (0.59, [1.00, 0.40, 0.10]),
                    (1.0, [0.85, 0.05, 0.10]),
                ],
                &[
                    (0.0, 0.8),
                    (0.06, 0.15),
                    (0.13, 0.0),
                    (0.23, 0.0),
                    (0.38, 0.4),
                    (0.59, 0.9),
                    (1.0, 1.0),
                ],
                diagonal / 24.0,
            ),
            // Table 1, view (a).
            sample_distance: 0.5_f64.min(diagonal / 48.0),
        },
        // Velocity magnitude: the slow fluid around the post and its wake
        // opaque (blue to cyan), faster flow faint, the free stream clear.
        // Oblique from above, zoomed on the post.
        PresetKind::LoxPost => ScenePreset {
            camera: base.elevation(-65.0).zoom(2.5),
            transfer: ramp(
                lo,
                hi,
                &[
                    (0.0, [0.20, 0.20, 0.90]),
                    (0.11, [0.10, 0.80, 0.90]),
                    (0.29, [0.95, 0.90, 0.30]),
                    (0.58, [1.00, 0.40, 0.10]),
                    (1.0, [0.80, 0.10, 0.10]),
                ],
                &[
                    (0.0, 0.0),
                    (0.022, 0.4),
                    (0.14, 0.5),
                    (0.32, 0.15),
                    (0.5, 0.0),
                    (1.0, 0.0),
                ],
                diagonal / 43.0,
            ),
            sample_distance: diagonal / 400.0,
        },
        PresetKind::Neghip => ScenePreset {
            // Table 1 (d): "an almost diagonal view" (184 iterations).
            camera: base.azimuth(40.0).elevation(30.0).zoom(1.3),
            transfer: TransferFunction::default_for_range(lo, hi, diagonal / 20.0, 0.8),
            // Table 1, view (d).
            sample_distance: 0.1,
        },
        PresetKind::Generic => ScenePreset {
            camera: base.azimuth(-30.0).elevation(25.0),
            transfer: TransferFunction::default_for_range(lo, hi, diagonal / 10.0, 0.8),
            sample_distance: diagonal / 400.0,
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::synthetic;

    #[test]
    fn presets_are_valid_for_the_default_scene() {
        let g = synthetic::default_scene();
        for kind in [PresetKind::DefaultScene, PresetKind::Generic] {
            let p = preset(kind, &g);
            p.camera.validate("preset").unwrap();
            assert!(p.sample_distance > 0.0);
            assert!(!p.transfer.is_transparent());
        }
    }
}
