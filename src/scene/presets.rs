//! Default views: camera, transfer function and sample distance for the
//! synthetic curved shell and for each of the paper's datasets, used when
//! the user gives none.
//!
//! **One source of truth.** For the datasets of Table 1 the default view
//! *is* the Table 1 row: the camera `reference/views/<view>_<dataset>.json`,
//! the transfer function `reference/tf/<dataset>.json` (embedded here with
//! `include_str!` and parsed by the same loaders as `render --camera/--tf`)
//! and the published sample distance (`reference/table1_published.json`).
//! So `render --dataset bluntfin` with no other flag renders Table 1 row (a),
//! and so does `render --dataset bluntfin --camera reference/views/a_bluntfin.json
//! --tf reference/tf/bluntfin.json --sample-distance 0.5`.
//!
//! The paper publishes neither cameras nor transfer functions; the files are
//! this project's reconstructions of Figure 10 (reference/views/README.md).
//! The curved shell and any other grid get a view built in code from
//! `CameraSpec::framing` (the bounding sphere fills the view angle).

use crate::grid::CurvilinearGrid;
use crate::scene::{CameraSpec, TransferFunction};
use std::path::Path;

/// The Table 1 files of one dataset, embedded: (camera path, camera text,
/// TF path, TF text, Table 1 view letter).
struct ReferenceView {
    camera_path: &'static str,
    camera: &'static str,
    tf_path: &'static str,
    tf: &'static str,
    view: &'static str,
}

macro_rules! reference_view {
    ($view:literal, $camera:literal, $tf:literal) => {
        ReferenceView {
            camera_path: concat!("reference/", $camera),
            camera: include_str!(concat!("../../reference/", $camera)),
            tf_path: concat!("reference/", $tf),
            tf: include_str!(concat!("../../reference/", $tf)),
            view: $view,
        }
    };
}

const BLUNT_FIN: ReferenceView = reference_view!("a", "views/a_bluntfin.json", "tf/bluntfin.json");
const LOX_POST: ReferenceView = reference_view!("b", "views/b_post.json", "tf/post.json");
const DELTA_WING: ReferenceView =
    reference_view!("c", "views/c_deltawing.json", "tf/deltawing.json");
const NEGHIP: ReferenceView = reference_view!("d", "views/d_neghip.json", "tf/neghip.json");

impl ReferenceView {
    /// Parses the embedded files. They are part of the source, and the unit
    /// test below parses every one, so a failure here is a build defect.
    fn preset(&self) -> ScenePreset {
        let camera = CameraSpec::parse(self.camera, Path::new(self.camera_path))
            .unwrap_or_else(|e| panic!("embedded reference file: {e}"));
        let transfer = TransferFunction::parse(self.tf, Path::new(self.tf_path))
            .unwrap_or_else(|e| panic!("embedded reference file: {e}"));
        let table =
            crate::published::table1().unwrap_or_else(|e| panic!("embedded reference file: {e}"));
        let sample_distance = table
            .rows
            .iter()
            .find(|r| r.view == self.view)
            .map(|r| r.sample_distance)
            .unwrap_or_else(|| panic!("Table 1 has no row ({})", self.view));
        ScenePreset {
            camera,
            transfer,
            sample_distance,
        }
    }
}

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
    /// `synthetic::default_scene()`, the curved shell (`--dataset shell`).
    DefaultScene,
    BluntFin,
    LoxPost,
    Neghip,
    /// The synthetic Delta Wing stand-in (`grid::deltawing`), Table 1 (c).
    DeltaWing,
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
            crate::grid::deltawing::KEY => PresetKind::DeltaWing,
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

/// The default view of `grid` as dataset `kind`: for the Table 1 datasets
/// the reference files (independent of `grid`); otherwise built from the
/// grid: transfer functions span its scalar range and their opacity unit is
/// a fraction of the bounding-box diagonal.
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
        // Table 1 rows (a)–(d): the files in reference/.
        PresetKind::BluntFin => BLUNT_FIN.preset(),
        PresetKind::LoxPost => LOX_POST.preset(),
        PresetKind::DeltaWing => DELTA_WING.preset(),
        PresetKind::Neghip => NEGHIP.preset(),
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

    /// Every embedded Table 1 file parses with the `--camera`/`--tf`
    /// loaders, and the sample distance is the published one (values
    /// copied from the paper's Table 1 by hand).
    #[test]
    fn dataset_presets_are_the_table_1_files() {
        let g = synthetic::default_scene();
        for (kind, file, ds) in [
            (PresetKind::BluntFin, "views/a_bluntfin.json", 0.5),
            (PresetKind::LoxPost, "views/b_post.json", 0.01),
            (PresetKind::DeltaWing, "views/c_deltawing.json", 0.1),
            (PresetKind::Neghip, "views/d_neghip.json", 0.1),
        ] {
            let p = preset(kind, &g);
            let path = Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("reference")
                .join(file);
            assert_eq!(p.camera, CameraSpec::load(&path).unwrap(), "{file}");
            assert_eq!(p.sample_distance, ds, "{file}");
        }
    }
}
