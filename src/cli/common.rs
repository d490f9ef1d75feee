//! Flags shared by the subcommands that render: which grid (input), how it
//! is looked at (camera, transfer function, image size), the seam and the
//! repairs. `scene::input` loads what they name.

use clap::{Arg, ArgGroup, ArgMatches, Command};
use curvipeel::grid::datasets;
use curvipeel::grid::formats::{self, InputFlag, Takes};
use curvipeel::peel::RepairSet;
use curvipeel::preprocess::seams::SeamMode;
use curvipeel::scene::input::{GridInput, InputValue, ViewInput, DATASET_NAMES, DEFAULT_DATASET};
use curvipeel::Result;
use std::path::PathBuf;

/// Input selection: Blunt Fin (Table 1 row (a)) when none is given. The
/// flags are made from the input formats' table (`grid::formats`): each
/// format's file flag joins `--dataset` in the group `input` (one of them
/// at most), and each option it takes is a flag of its own.
#[derive(Clone, Debug, Default)]
pub struct InputArgs(pub GridInput);

/// The id of the group of input flags (for `conflicts_with`).
pub const INPUT_GROUP: &str = "input";

impl InputArgs {
    /// The grid these flags name, for `scene::input`.
    pub fn to_input(&self) -> GridInput {
        self.0.clone()
    }
}

fn input_arg(flag: &InputFlag) -> Arg {
    let arg = Arg::new(flag.name)
        .long(flag.name)
        .value_name(flag.value_name)
        .help(flag.help);
    match flag.takes {
        Takes::File => arg.value_parser(clap::value_parser!(PathBuf)),
        Takes::Number => arg.value_parser(clap::value_parser!(u64)),
        Takes::Text => arg.value_parser(clap::value_parser!(String)),
    }
}

impl clap::Args for InputArgs {
    fn augment_args(cmd: Command) -> Command {
        let mut cmd = cmd
            .arg(
                Arg::new("dataset")
                    .long("dataset")
                    .value_name("NAME")
                    .help(format!(
                        "A named scene: {DATASET_NAMES}; the default, {DEFAULT_DATASET}, when no \
                         input flag is given."
                    )),
            )
            .arg(
                Arg::new("data_dir")
                    .long("data-dir")
                    .value_name("DIR")
                    .value_parser(clap::value_parser!(PathBuf))
                    .help(datasets::DATA_DIR_HELP),
            );
        let mut group = ArgGroup::new(INPUT_GROUP).arg("dataset").multiple(false);
        for format in &formats::FORMATS {
            cmd = cmd.arg(input_arg(&format.file));
            group = group.arg(format.file.name);
        }
        for option in formats::all_options() {
            let mut arg = input_arg(option);
            // An option of one format only needs that format's file.
            let owners: Vec<&str> = formats::FORMATS
                .iter()
                .filter(|f| f.options.contains(&option))
                .map(|f| f.file.name)
                .collect();
            if let ([only], false) = (&owners[..], formats::DATASET_OPTIONS.contains(&option)) {
                arg = arg.requires(*only);
            }
            cmd = cmd.arg(arg);
        }
        cmd.group(group)
    }

    fn augment_args_for_update(cmd: Command) -> Command {
        Self::augment_args(cmd)
    }
}

impl clap::FromArgMatches for InputArgs {
    fn from_arg_matches(m: &ArgMatches) -> std::result::Result<Self, clap::Error> {
        let file = formats::FORMATS.iter().find_map(|format| {
            m.get_one::<PathBuf>(format.file.name)
                .map(|path| (format, path.clone()))
        });
        let mut options = std::collections::BTreeMap::new();
        for option in formats::all_options() {
            let value = match option.takes {
                Takes::File => m
                    .get_one::<PathBuf>(option.name)
                    .cloned()
                    .map(InputValue::File),
                Takes::Number => m
                    .get_one::<u64>(option.name)
                    .copied()
                    .map(InputValue::Number),
                Takes::Text => m
                    .get_one::<String>(option.name)
                    .cloned()
                    .map(InputValue::Text),
            };
            if let Some(value) = value {
                options.insert(option.name.to_string(), value);
            }
        }
        Ok(InputArgs(GridInput {
            dataset: m.get_one::<String>("dataset").cloned(),
            data_dir: m.get_one::<PathBuf>("data_dir").cloned(),
            file,
            options,
        }))
    }

    fn update_from_arg_matches(&mut self, m: &ArgMatches) -> std::result::Result<(), clap::Error> {
        *self = Self::from_arg_matches(m)?;
        Ok(())
    }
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
    #[arg(long, value_enum, value_name = "on|off", default_value = "on")]
    pub seams: super::pipeline::OnOff,
}

impl SeamArgs {
    /// The mode (a `Result` still, as the commands call it: the flag's
    /// values are typed, so it is always `Ok`).
    pub fn mode(&self) -> Result<SeamMode> {
        Ok(match self.seams.on() {
            true => SeamMode::On,
            false => SeamMode::Off,
        })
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
