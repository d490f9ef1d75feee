//! Flags shared by the subcommands that render: which grid (input), how it
//! is looked at (camera, transfer function, image size).

use curvipeel::grid::{synthetic, CurvilinearGrid};
use curvipeel::scene::presets::{self, PresetKind, ScenePreset};
use curvipeel::scene::{CameraSpec, TransferFunction};
use curvipeel::{Error, Result};
use std::path::PathBuf;

/// Input selection: the embedded default scene when none is given.
#[derive(clap::Args, Clone, Debug, Default)]
pub struct InputArgs {
    /// One of the paper's datasets, read from the data directory: bluntfin | post | neghip.
    #[arg(long, value_name = "NAME")]
    pub dataset: Option<String>,
    /// Directory holding bluntfin/, post/, neghip/ (default: ../shared/data or $CURVIPEEL_DATA).
    #[arg(long, value_name = "DIR")]
    pub data_dir: Option<PathBuf>,
    /// A PLOT3D grid (XYZ) file.
    #[arg(long, value_name = "FILE", conflicts_with_all = ["dataset", "raw"])]
    pub xyz: Option<PathBuf>,
    /// The PLOT3D solution (Q) file of --xyz.
    #[arg(long, value_name = "FILE", requires = "xyz")]
    pub q: Option<PathBuf>,
    /// PLOT3D function number of the scalar (VTK's numbering, e.g. 100 density).
    #[arg(long, value_name = "N")]
    pub function: Option<u32>,
    /// A raw rectilinear volume.
    #[arg(
        long,
        value_name = "FILE",
        conflicts_with = "dataset",
        requires = "dims"
    )]
    pub raw: Option<PathBuf>,
    /// Node dimensions of --raw.
    #[arg(long, value_name = "X,Y,Z", requires = "raw")]
    pub dims: Option<String>,
    /// Voxel type of --raw: u8 | u16 | f32.
    #[arg(long = "type", value_name = "TYPE", requires = "raw")]
    pub raw_type: Option<String>,
}

/// How the grid is looked at.
#[derive(clap::Args, Clone, Debug)]
pub struct ViewArgs {
    /// Camera JSON in VTK's terms (position, focal_point, view_up, view_angle, parallel_projection, parallel_scale).
    #[arg(long, value_name = "FILE")]
    pub camera: Option<PathBuf>,
    /// Rotate the camera about the view-up vector (degrees, vtkCamera::Azimuth).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub azimuth: f64,
    /// Rotate the camera up or down about the focal point (degrees, vtkCamera::Elevation).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub elevation: f64,
    /// Zoom factor (> 1 magnifies, vtkCamera::Zoom).
    #[arg(long, default_value_t = 1.0)]
    pub zoom: f64,
    /// Transfer function: a ParaView colormap preset JSON (RGBPoints, Points).
    #[arg(long, value_name = "FILE")]
    pub tf: Option<PathBuf>,
    /// Image size W or WxH in pixels.
    #[arg(long, value_name = "W[xH]", default_value = "256")]
    pub size: String,
}

/// A grid and what to look at it with.
pub struct Scene {
    pub grid: CurvilinearGrid,
    pub camera: CameraSpec,
    pub transfer: TransferFunction,
    /// The preset's sample distance (used unless --sample-distance is given).
    pub sample_distance: f64,
    pub width: usize,
    pub height: usize,
}

/// Parses `W` or `WxH` (positive integers).
pub fn parse_size(s: &str) -> Result<(usize, usize)> {
    let bad = || {
        Error::argument(
            "--size",
            "W or WxH with integers ≥ 1, e.g. 256 or 320x200",
            s,
        )
    };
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

/// Reads the grid the input flags name, and which preset fits it.
pub fn load_grid(input: &InputArgs) -> Result<(CurvilinearGrid, PresetKind)> {
    if let Some(name) = &input.dataset {
        return Err(Error::argument(
            "--dataset",
            "bluntfin | post | neghip (once the dataset readers are merged)",
            format!("{name}: the readers are not in this build yet"),
        ));
    }
    if let Some(xyz) = &input.xyz {
        return Err(Error::argument(
            "--xyz",
            "a PLOT3D file (once the PLOT3D reader is merged)",
            format!("{}: the reader is not in this build yet", xyz.display()),
        ));
    }
    if let Some(raw) = &input.raw {
        return Err(Error::argument(
            "--raw",
            "a raw volume (once the raw reader is merged)",
            format!("{}: the reader is not in this build yet", raw.display()),
        ));
    }
    Ok((synthetic::default_scene(), PresetKind::DefaultScene))
}

/// Grid, camera, transfer function and size from the shared flags.
pub fn load_scene(input: &InputArgs, view: &ViewArgs) -> Result<Scene> {
    let (width, height) = parse_size(&view.size)?;
    if !(view.zoom > 0.0 && view.zoom.is_finite()) {
        return Err(Error::argument(
            "--zoom",
            "a finite factor > 0",
            format!("{}", view.zoom),
        ));
    }
    for (flag, v) in [("--azimuth", view.azimuth), ("--elevation", view.elevation)] {
        if !v.is_finite() {
            return Err(Error::argument(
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
    camera.validate("--azimuth/--elevation/--zoom")?;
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
            assert!(e.contains("--size") && e.contains(bad), "{e}");
        }
    }
}
