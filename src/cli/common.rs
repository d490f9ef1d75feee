//! Flags shared by the subcommands that render: which grid (input), how it
//! is looked at (camera, transfer function, image size), the seam and the
//! repairs. `scene::input` loads what they name.

use curvipeel::grid::datasets;
use curvipeel::peel::RepairSet;
use curvipeel::preprocess::seams::SeamMode;
use curvipeel::scene::input::{GridInput, ViewInput};
use curvipeel::Result;
use std::path::PathBuf;

/// Input selection: Blunt Fin (Table 1 row (a)) when none is given.
#[derive(clap::Args, Clone, Debug, Default)]
pub struct InputArgs {
    /// A named scene: bluntfin (the default when no input flag is given), post or neghip (the paper's data files, from the data directory), deltawing (the synthetic Delta Wing stand-in) or shell (the synthetic curved shell).
    #[arg(long, value_name = "NAME")]
    pub dataset: Option<String>,
    #[arg(long, value_name = "DIR", help = datasets::DATA_DIR_HELP)]
    pub data_dir: Option<PathBuf>,
    /// A PLOT3D grid (XYZ) file; every block of a multi-block file is rendered, as one scene.
    #[arg(long, value_name = "FILE", conflicts_with_all = ["dataset", "raw"])]
    pub xyz: Option<PathBuf>,
    /// The PLOT3D solution (Q) file of --xyz.
    #[arg(long, value_name = "FILE", requires = "xyz")]
    pub q: Option<PathBuf>,
    /// PLOT3D function number of the scalar (VTK's numbering, e.g. 100 density).
    #[arg(long, value_name = "N")]
    pub function: Option<u32>,
    /// A PLOT3D function file (.f) of --xyz: its variable --variable N (default 1) is the scalar.
    #[arg(long, value_name = "FILE", requires = "xyz", conflicts_with_all = ["q", "function"])]
    pub function_file: Option<PathBuf>,
    /// Which variable of --function-file (or of a .p3d's function file): 1 is the first.
    #[arg(long, value_name = "N")]
    pub variable: Option<usize>,
    /// VTK's .p3d JSON naming a PLOT3D set: its xyz, q and function files and their layout.
    #[arg(long, value_name = "F.p3d", conflicts_with_all = ["dataset", "xyz", "raw", "vts", "vtk", "pvts"])]
    pub p3d: Option<PathBuf>,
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
    /// A VTK XML structured grid (.vts: every encoding VTK writes: ASCII, binary, appended raw or base64, uncompressed, zlib, LZ4 or LZMA).
    #[arg(long, value_name = "F.vts", conflicts_with_all = ["dataset", "xyz", "raw", "vtk", "pvts"])]
    pub vts: Option<PathBuf>,
    /// A VTK legacy structured grid (.vtk: DATASET STRUCTURED_GRID, ASCII or binary, versions up to 5.1).
    #[arg(long, value_name = "F.vtk", conflicts_with_all = ["dataset", "xyz", "raw", "pvts"])]
    pub vtk: Option<PathBuf>,
    /// A ParaView parallel structured grid (.pvts): its .vts pieces rendered as one scene.
    #[arg(long, value_name = "F.pvts", conflicts_with_all = ["dataset", "xyz", "raw"])]
    pub pvts: Option<PathBuf>,
    /// The point-data scalar array of --vts, --vtk or --pvts (default: the only one-component point-data array).
    #[arg(long, value_name = "NAME")]
    pub array: Option<String>,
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

/// `--rasterizer llvmpipe|softpipe` on every command that renders: which
/// of Mesa's software rasterisers draws (`gl::Rasterizer`), chosen before
/// the first GL context, as `--threads` is.
#[derive(clap::Args, Clone, Debug, Default)]
pub struct GlArgs {
    /// Mesa's software rasteriser: llvmpipe, or softpipe (Mesa's reference rasteriser: its own triangle setup, one thread, several times slower). Default: the driver EGL gives (llvmpipe without a GPU). Sets GALLIUM_DRIVER and LIBGL_ALWAYS_SOFTWARE=1 before the first GL context.
    #[arg(long, value_enum, value_name = "NAME")]
    pub rasterizer: Option<curvipeel::gl::Rasterizer>,
}

impl GlArgs {
    /// Selects the rasteriser asked for (before any GL context).
    pub fn apply(&self) -> Result<()> {
        match self.rasterizer {
            Some(r) => r.select(),
            None => Ok(()),
        }
    }
}

/// `--seams on|off`: whether a block's coincident boundary faces (LOX
/// Post's periodic j = 0 / 75 seam) are joined. A model choice, not a
/// repair: `--literal` and `--repairs` leave it as it is.
#[derive(clap::Args, Clone, Debug)]
pub struct SeamArgs {
    /// The periodic seam: on (joined, rays cross it) or off (its faces are hull faces, as in the paper: rays end there and re-enter); interfaces between blocks stay joined either way.
    #[arg(long, value_name = "on|off", default_value = "on")]
    pub seams: String,
}

impl SeamArgs {
    pub fn mode(&self) -> Result<SeamMode> {
        SeamMode::parse(&self.seams, "--seams")
    }
}

/// The repairs of `--literal` / `--repairs LIST` (render, trace): none with
/// --literal (Figure 6's rules alone), else the list, else the default set.
pub fn repair_set(literal: bool, list: Option<&str>) -> Result<RepairSet> {
    match (literal, list) {
        (true, _) => Ok(RepairSet::NONE),
        (false, Some(list)) => RepairSet::parse(list),
        (false, None) => Ok(RepairSet::default()),
    }
}

impl InputArgs {
    /// The grid these flags name, for `scene::input`.
    pub fn to_input(&self) -> GridInput {
        GridInput {
            dataset: self.dataset.clone(),
            data_dir: self.data_dir.clone(),
            xyz: self.xyz.clone(),
            q: self.q.clone(),
            function: self.function,
            function_file: self.function_file.clone(),
            variable: self.variable,
            p3d: self.p3d.clone(),
            raw: self.raw.clone(),
            dims: self.dims.clone(),
            raw_type: self.raw_type.clone(),
            vts: self.vts.clone(),
            vtk: self.vtk.clone(),
            pvts: self.pvts.clone(),
            array: self.array.clone(),
        }
    }
}

impl ViewArgs {
    /// How these flags look at the grid, for `scene::input`.
    pub fn to_input(&self) -> ViewInput {
        ViewInput {
            camera: self.camera.clone(),
            azimuth: self.azimuth,
            elevation: self.elevation,
            zoom: self.zoom,
            tf: self.tf.clone(),
            size: self.size.clone(),
        }
    }
}
