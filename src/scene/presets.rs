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

/// The default view of `grid` as dataset `kind`. The transfer function
/// spans the grid's scalar range; its opacity unit is a fraction of the
/// bounding-box diagonal, so a preset does not depend on the grid's units.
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
            transfer: TransferFunction {
                rgb_points: vec![
                    (lo, [0.10, 0.20, 0.70]),
                    (lo + 0.35 * (hi - lo), [0.20, 0.75, 0.80]),
                    (lo + 0.65 * (hi - lo), [0.95, 0.85, 0.30]),
                    (hi, [0.90, 0.15, 0.10]),
                ],
                opacity_points: vec![(lo, 0.02), (lo + 0.3 * (hi - lo), 0.10), (hi, 0.95)],
                unit_length: diagonal / 12.0,
            },
            sample_distance: diagonal / 400.0,
        },
        PresetKind::BluntFin => ScenePreset {
            camera: base,
            transfer: TransferFunction::default_for_range(lo, hi, diagonal / 20.0, 0.8),
            // Table 1, view (a).
            sample_distance: 0.5_f64.min(diagonal / 64.0),
        },
        PresetKind::LoxPost => ScenePreset {
            camera: base,
            transfer: TransferFunction::default_for_range(lo, hi, diagonal / 20.0, 0.8),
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
