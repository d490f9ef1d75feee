//! The scene a front end names: which grid (a named dataset or files in one
//! of the readers' formats) and how it is looked at (camera, transfer
//! function, image size), loaded with the preset that fits it
//! (`scene::presets`). The `render`, `trace` and other commands' input
//! flags fill [`GridInput`] and [`ViewInput`]; the errors name their
//! settings as these call them (the CLI names its flags for them).

use crate::error::{Error, Result};
use crate::grid::datasets::{self, Dataset, UnknownDataset};
use crate::grid::formats;
pub use crate::grid::formats::input::{GridInput, InputValue, DEFAULT_DATASET};
use crate::grid::{deltawing, synthetic, CurvilinearGrid};
use crate::published::View;
use crate::scene::presets::{self, PresetKind, ScenePreset};
use crate::scene::{CameraSpec, TransferFunction};
use std::path::PathBuf;

/// Every name `--dataset` accepts, as its help and its errors say it.
pub const DATASET_NAMES: &str = "bluntfin, post or neghip (the paper's data files, from the data \
directory), deltawing (the synthetic Delta Wing stand-in) or shell (the synthetic curved shell)";

/// How the grid is looked at: a camera file or the preset's camera, turned
/// and zoomed (vtkCamera's Azimuth, Elevation, Zoom), a transfer function
/// file or the preset's, and the image size `W` or `WxH`.
#[derive(Clone, Debug)]
pub struct ViewInput {
    pub camera: Option<PathBuf>,
    pub azimuth: f64,
    pub elevation: f64,
    pub zoom: f64,
    pub tf: Option<PathBuf>,
    pub size: String,
}

/// A grid and what to look at it with.
pub struct Scene {
    pub grid: CurvilinearGrid,
    pub camera: CameraSpec,
    pub transfer: TransferFunction,
    /// The preset's sample distance (used unless one is given).
    pub sample_distance: f64,
    pub width: usize,
    pub height: usize,
}

/// Parses `W` or `WxH` (positive integers).
pub fn parse_size(s: &str) -> Result<(usize, usize)> {
    let bad = || Error::setting("size", "W or WxH with integers ≥ 1, e.g. 256 or 320x200", s);
    let (w, h) = match s.split_once(['x', 'X']) {
        Some((w, h)) => (w.trim(), h.trim()),
        None => (s.trim(), s.trim()),
    };
    let w: usize = w.parse().map_err(|_| bad())?;
    let h: usize = h.parse().map_err(|_| bad())?;
    if w == 0 || h == 0 {
        return Err(bad());
    }
    Ok((w, h))
}

/// `function` for a dataset without PLOT3D functions.
fn no_function_for(what: &str) -> Error {
    Error::setting(
        "function",
        "a PLOT3D input (the dataset bluntfin or post, or an xyz file with a q file)",
        what,
    )
}

/// Reads a scene by its `--dataset` name, and which preset fits it.
fn load_named(name: &str, input: &GridInput) -> Result<(CurvilinearGrid, PresetKind)> {
    // Table 1 (c) and the curved shell are built in code, not read.
    if name == deltawing::KEY || name == synthetic::SHELL_KEY {
        if let Some(f) = input.number::<u32>(&formats::FUNCTION)? {
            return Err(no_function_for(&format!(
                "function {f} for the synthetic scene {name}"
            )));
        }
        return Ok(if name == deltawing::KEY {
            (deltawing::stand_in(), PresetKind::DeltaWing)
        } else {
            (synthetic::default_scene(), PresetKind::DefaultScene)
        });
    }
    let dataset: Dataset = name
        .parse()
        .map_err(|e: UnknownDataset| Error::setting("dataset", DATASET_NAMES, e.to_string()))?;
    let dir = datasets::DataLookup::from_flag(input.data_dir.as_deref());
    let function = input.number::<u32>(&formats::FUNCTION)?;
    let grid = datasets::load_with_function(dataset, &dir, function)?;
    Ok((grid, PresetKind::from_dataset_name(dataset.key())))
}

/// Reads the grid the input flags name, and which preset fits it, with
/// the copies of the nodes its joined faces share welded onto one position
/// (`preprocess::seams::weld`: blocks written separately store them a few
/// ulps apart; bit-equal copies, as the paper's datasets have, are left as
/// they are).
pub fn load_grid(input: &GridInput) -> Result<(CurvilinearGrid, PresetKind)> {
    let (mut grid, preset) = read_grid(input)?;
    crate::preprocess::seams::weld(&mut grid);
    Ok((grid, preset))
}

/// [`load_grid`] without the weld: the grid as the file holds it.
pub fn read_grid(input: &GridInput) -> Result<(CurvilinearGrid, PresetKind)> {
    input.check_options()?;
    if let Some(name) = &input.dataset {
        return load_named(name, input);
    }
    if let Some((format, path)) = &input.file {
        return Ok(((format.read)(path, input)?, PresetKind::Generic));
    }
    load_named(DEFAULT_DATASET, input)
}

impl GridInput {
    /// True when a flag names the grid (otherwise `render` shows Table 1 (a)).
    pub fn names_an_input(&self) -> bool {
        self.dataset.is_some() || self.names_a_file()
    }

    /// True when a flag names a grid file of the user's (not a named scene).
    pub fn names_a_file(&self) -> bool {
        self.file.is_some()
    }
}

/// `render` without an input flag renders Table 1 (a), Blunt Fin, from
/// wherever the data lookup finds it. When the lookup is the user cache,
/// Blunt Fin is not cached and cannot be downloaded, it renders the
/// built-in Delta Wing stand-in instead (a frame the user can look at),
/// and returns the notice to print as the output's first line. A file that
/// arrived but is not the registered one, or a data folder named by the
/// user that lacks it, stays an error.
pub fn stand_in_when_data_unreachable(input: &mut GridInput) -> Result<Option<String>> {
    if input.names_an_input() {
        return Ok(None);
    }
    let lookup = datasets::DataLookup::from_flag(input.data_dir.as_deref());
    match Dataset::BluntFin.paths(&lookup) {
        Err(Error::DataUnavailable(why)) if lookup.downloads() => {
            input.dataset = Some(deltawing::KEY.to_string());
            Ok(Some(format!(
                "NOTICE: rendering the synthetic Delta Wing stand-in, not Table 1 (a): Blunt Fin \
                 is not cached and could not be downloaded. To get the real data: connect and run \
                 again, or `curvipeel data fetch bluntfin`, or --data-dir DIR / ${} naming a \
                 folder with bluntfinxyz.bin and bluntfinq.bin.\n(why: {why})",
                datasets::DATA_DIR_ENV
            )))
        }
        Err(e) => Err(e),
        Ok(_) => Ok(None),
    }
}

/// The Table 1 row a scene renders, when it is one of the paper's views
/// (its preset, unchanged: no --camera, --tf, --azimuth, --elevation,
/// --zoom, --size or --sample-distance of its own).
pub fn table1_view(input: &GridInput) -> Option<View> {
    if input.names_a_file() {
        return None;
    }
    let name = input.dataset.as_deref().unwrap_or(DEFAULT_DATASET);
    View::ALL.into_iter().find(|v| v.dataset_key() == name)
}

/// `--zoom`: a finite factor > 0.
pub fn check_zoom(zoom: f64) -> Result<()> {
    if zoom > 0.0 && zoom.is_finite() {
        Ok(())
    } else {
        Err(Error::setting(
            "zoom",
            "a finite factor > 0",
            format!("{zoom}"),
        ))
    }
}

/// Grid, camera, transfer function and size from the shared flags.
pub fn load_scene(input: &GridInput, view: &ViewInput) -> Result<Scene> {
    let (width, height) = parse_size(&view.size)?;
    check_zoom(view.zoom)?;
    for (flag, v) in [("azimuth", view.azimuth), ("elevation", view.elevation)] {
        if !v.is_finite() {
            return Err(Error::setting(
                flag,
                "a finite angle in degrees",
                format!("{v}"),
            ));
        }
    }
    let (grid, kind) = load_grid(input)?;
    let ScenePreset {
        camera,
        transfer,
        sample_distance,
    } = presets::preset(kind, &grid);
    let camera = match &view.camera {
        Some(path) => CameraSpec::load(path)?,
        None => camera,
    };
    let camera = camera
        .azimuth(view.azimuth)
        .elevation(view.elevation)
        .zoom(view.zoom);
    camera.validate("azimuth/elevation/zoom")?;
    let transfer = match &view.tf {
        Some(path) => TransferFunction::load(path)?,
        None => transfer,
    };
    Ok(Scene {
        grid,
        camera,
        transfer,
        sample_distance,
        width,
        height,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_parse_and_bad_ones_name_the_flag() {
        assert_eq!(parse_size("256").unwrap(), (256, 256));
        assert_eq!(parse_size("320x200").unwrap(), (320, 200));
        for bad in ["0", "12x0", "x", "-3", "1.5"] {
            let e = parse_size(bad).unwrap_err().to_string();
            assert!(e.starts_with("size:") && e.contains(bad), "{e}");
        }
    }
}
