//! The four Table 1 / Figure 10 views as ready-to-render setups: grid
//! (Delta Wing: the synthetic stand-in), camera, transfer function and
//! sample distance, all from the reference files through `scene::presets`,
//! so every harness command renders exactly what `render --dataset X`
//! renders.

use crate::data::DataLookup;
use crate::error::Result;
use crate::frame::FrameConfig;
use crate::grid::datasets::{self, Dataset};
use crate::grid::{deltawing, CurvilinearGrid};
use crate::preprocess::seams::SeamMode;
use crate::preprocess::PeelingMesh;
use crate::published::View;
use crate::scene::presets::{preset, PresetKind, ScenePreset};
use crate::scene::{CameraSpec, TransferFunction};

/// One view, loaded.
pub struct ViewSetup {
    pub view: View,
    pub grid: CurvilinearGrid,
    pub camera: CameraSpec,
    pub transfer: TransferFunction,
    pub sample_distance: f64,
    /// Whether the periodic seam is joined (`render --seams`; on by default).
    pub seams: SeamMode,
}

impl ViewSetup {
    /// Loads the dataset of `view` through `data` (the stand-in for (c)).
    pub fn load(view: View, data: &DataLookup) -> Result<ViewSetup> {
        let key = view.dataset_key();
        let grid = if view.is_stand_in() {
            deltawing::stand_in()
        } else {
            let dataset: Dataset = key.parse().expect("views (a), (b), (d) are data files");
            datasets::load(dataset, data)?
        };
        let ScenePreset {
            camera,
            transfer,
            sample_distance,
        } = preset(PresetKind::from_dataset_name(key), &grid);
        Ok(ViewSetup {
            view,
            grid,
            camera,
            transfer,
            sample_distance,
            seams: SeamMode::On,
        })
    }

    /// The same setup with the seams `seams`.
    pub fn with_seams(self, seams: SeamMode) -> ViewSetup {
        ViewSetup { seams, ..self }
    }

    /// §3.1's mesh of this view's grid, with its seams as `seams` says.
    pub fn mesh(&self) -> PeelingMesh {
        PeelingMesh::with_seam_mode(&self.grid, self.seams)
    }

    /// The frame of this view at `width`×`height`, everything else default
    /// (D24 depth, R32F values, re-entry on, termination 0.99), as `render`.
    pub fn config(&self, width: usize, height: usize) -> FrameConfig {
        let mut c = FrameConfig::new(width, height, self.camera);
        c.integration.sample_distance = self.sample_distance;
        c
    }

    /// "(a) Blunt Fin", "(c) Delta Wing (synthetic stand-in)".
    pub fn label(&self) -> String {
        format!("({}) {}", self.view.letter(), self.view.dataset_name())
    }
}

/// The view of a dataset key (`bluntfin|post|deltawing|neghip`).
pub fn view_of_dataset(key: &str, flag: &str) -> Result<View> {
    View::ALL
        .into_iter()
        .find(|v| v.dataset_key() == key)
        .ok_or_else(|| {
            crate::error::Error::argument(
                flag,
                "bluntfin, post, deltawing (the synthetic stand-in) or neghip",
                key,
            )
        })
}
