//! `curvipeel fit-view`: which views give a Table 1 row's published
//! iterations and rendered cells (`harness::fit_view` does the search and
//! composes the report; this parses the flags, shows progress and prints).
use curvipeel::grid::datasets::{self, Dataset};
use curvipeel::harness::fit_view::{
    self, csv_path, parse_list, report, CellReading, FitScene, Plausibility, Refinement,
    SearchSpace, Target,
};
use curvipeel::preprocess::seams::SeamMode;
use curvipeel::preprocess::PeelingMesh;
use curvipeel::published::{self, View};
use curvipeel::scene::presets::{preset, PresetKind};
use curvipeel::scene::TransferFunction;
use curvipeel::{Error, Result};
use indicatif::{ProgressBar, ProgressStyle};
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct FitViewArgs {
    /// Table 1 row: a (Blunt Fin), b (LOX Post) or d (Neghip); (c) has no real data.
    #[arg(long, value_name = "a|b|d")]
    pub view: String,
    #[arg(long, value_name = "DIR", help = datasets::DATA_DIR_HELP)]
    pub data_dir: Option<PathBuf>,
    /// Transfer function (ParaView preset JSON) instead of the row's reference/tf file.
    #[arg(long, value_name = "FILE")]
    pub tf: Option<PathBuf>,
    /// Image size (Table 1: 256).
    #[arg(long, default_value_t = 256)]
    pub size: usize,
    /// Iterations to meet (default: the row's published count).
    #[arg(long)]
    pub iterations: Option<usize>,
    /// Rendered cells to meet within 5 % (default: the row's published count).
    #[arg(long)]
    pub cells: Option<usize>,
    /// Opacity factor of the transfer function searched with (1: as the file gives it; 0: transparent).
    #[arg(long, default_value_t = 1.0)]
    pub opacity: f64,
    /// Azimuth range in degrees, LO:HI:STEP (about +z, from +x toward +y).
    #[arg(
        long,
        value_name = "LO:HI:STEP",
        default_value = "0:345:15",
        allow_hyphen_values = true
    )]
    pub azimuth: String,
    /// Elevation range in degrees, LO:HI:STEP (toward +z).
    #[arg(
        long,
        value_name = "LO:HI:STEP",
        default_value = "-90:90:15",
        allow_hyphen_values = true
    )]
    pub elevation: String,
    /// Zoom factors, comma-separated (1: the bounding sphere fills the 30° view).
    #[arg(long, value_name = "LIST", default_value = "1")]
    pub zoom: String,
    /// Projections, comma-separated: persp, ortho.
    #[arg(long, value_name = "LIST", default_value = "persp,ortho")]
    pub projection: String,
    /// Refinement rounds around the closest views (each halves the angle step).
    #[arg(long, default_value_t = 2)]
    pub refine: usize,
    /// How many closest views (plausible ones, and any) each round refines around.
    #[arg(long, default_value_t = 2)]
    pub refine_best: usize,
    /// Opacity factors at which the closest views are re-counted (0: transparent, no early termination).
    #[arg(long, value_name = "LIST", default_value = "0,0.5,1,2,4")]
    pub opacity_scale: String,
    /// Views listed per table.
    #[arg(long, default_value_t = 5)]
    pub top: usize,
    /// Also render the closest plausible view and every match with the GL loop.
    #[arg(long)]
    pub gl: bool,
    /// Write every view tried as CSV (with --seams both: FILE's stem + _seams_on / _seams_off).
    #[arg(long, value_name = "FILE")]
    pub csv: Option<PathBuf>,
    /// The periodic seam: on (joined), off (its faces on the hull, as in the paper) or both (the two searches side by side).
    #[arg(long, value_enum, value_name = "on|off|both", default_value = "on")]
    pub seams: Seams,
    #[command(flatten)]
    pub rasterizer: super::common::GlArgs,
}

/// `--seams on|off|both`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Seams {
    On,
    Off,
    Both,
}

impl Seams {
    /// The searches it asks for.
    fn modes(self) -> Vec<SeamMode> {
        match self {
            Seams::On => vec![SeamMode::On],
            Seams::Off => vec![SeamMode::Off],
            Seams::Both => SeamMode::ALL.to_vec(),
        }
    }

    fn name(self) -> &'static str {
        match self {
            Seams::On => "on",
            Seams::Off => "off",
            Seams::Both => "both",
        }
    }
}

pub fn run(args: FitViewArgs) -> Result<()> {
    args.rasterizer.apply()?;
    let view = View::parse(&args.view)?;
    if view.is_stand_in() {
        return Err(Error::argument(
            "--view",
            "a, b or d: row (c)'s Delta Wing is a synthetic stand-in, so the paper's counts say \
             nothing about its views",
            &args.view,
        ));
    }
    let space = SearchSpace::parse(&args.azimuth, &args.elevation, &args.zoom, &args.projection)?;
    let factors = parse_list::<f64>(
        &args.opacity_scale,
        "--opacity-scale",
        "opacity factors ≥ 0, comma-separated",
    )?;
    if factors.iter().any(|&f| !(f >= 0.0 && f.is_finite())) {
        return Err(Error::argument(
            "--opacity-scale",
            "opacity factors ≥ 0",
            &args.opacity_scale,
        ));
    }
    if args.size == 0 || args.size > 4096 {
        return Err(Error::argument(
            "--size",
            "an image size 1…4096",
            args.size.to_string(),
        ));
    }
    let modes = args.seams.modes();
    let row = published::table1()?.row(view)?.clone();
    let target = Target {
        iterations: args.iterations.unwrap_or(row.iterations as usize),
        rendered_cells: args.cells.unwrap_or(row.rendered_cells as usize),
    };
    let dataset: Dataset = view
        .dataset_key()
        .parse()
        .expect("views (a), (b), (d) are data files");
    let grid = datasets::load(
        dataset,
        &datasets::DataLookup::from_flag(args.data_dir.as_deref()),
    )?;
    let defaults = preset(PresetKind::from_dataset_name(view.dataset_key()), &grid);
    let (file_transfer, tf_source) = match &args.tf {
        Some(path) => (TransferFunction::load(path)?, path.display().to_string()),
        None => (
            defaults.transfer.clone(),
            format!("reference/tf/{}.json", view.dataset_key()),
        ),
    };
    if !(args.opacity >= 0.0 && args.opacity.is_finite()) {
        return Err(Error::argument(
            "--opacity",
            "an opacity factor ≥ 0",
            args.opacity.to_string(),
        ));
    }
    let transfer = fit_view::scale_opacity(&file_transfer, args.opacity);
    let tf_source = format!("{tf_source} with opacity × {}", args.opacity);
    let plausibility = Plausibility::of_view(view.letter());
    println!(
        "fit-view ({}) {}: target {} iterations, {} rendered cells (±{:.0} %), {}², transfer \
         function {tf_source}, sample distance {}, seams {}",
        view.letter(),
        view.dataset_name(),
        target.iterations,
        target.rendered_cells,
        100.0 * fit_view::CELLS_TOLERANCE,
        args.size,
        defaults.sample_distance,
        args.seams.name()
    );
    println!(
        "space: azimuth {}, elevation {}, zoom {}, projection {}; {} refinement rounds around the \
         {} closest\nplausible: {}\n",
        args.azimuth,
        args.elevation,
        args.zoom,
        args.projection,
        args.refine,
        args.refine_best,
        plausibility.describe()
    );
    let mut results = Vec::new();
    for &mode in &modes {
        let mesh = PeelingMesh::with_seam_mode(&grid, mode);
        let scene = FitScene {
            grid: &grid,
            mesh: &mesh,
            transfer: &transfer,
            size: args.size,
            sample_distance: defaults.sample_distance,
        };
        if modes.len() > 1 {
            println!("# seams {mode}\n");
        }
        let bar = ProgressBar::new(space.views().len() as u64);
        bar.set_style(
            ProgressStyle::with_template("{elapsed_precise} [{bar:40}] {pos} views tried")
                .expect("a fixed template"),
        );
        let result = fit_view::fit(
            &scene,
            &space,
            target,
            plausibility,
            Refinement {
                rounds: args.refine,
                best: args.refine_best,
            },
            &|n| bar.set_position(n as u64),
        )?;
        bar.finish_and_clear();
        println!(
            "{} views tried in {:.1} s ({:.2} s per view), seams {mode}\n",
            result.tried.len(),
            result.seconds,
            result.seconds / result.tried.len().max(1) as f64
        );
        for r in CellReading::ALL {
            print!("{}", report::reading_section(&result, r, args.top));
        }
        let probes = report::probes(&result);
        let sensitivity = report::sensitivity(&scene, &file_transfer, &probes, &factors)?;
        print!("{}", report::sensitivity_table(&sensitivity, &target));
        let readings = report::readings(&result, &probes);
        print!("{}", report::readings_table(&readings, &scene, &target));
        if args.gl {
            let views = report::gl_check_views(&result, &probes, args.top);
            let rows = report::gl_check(&scene, &result, &views)?;
            print!("{}", report::gl_check_table(&rows));
        }
        if let Some(path) = &args.csv {
            let path = csv_path(path, mode, modes.len());
            std::fs::write(&path, report::tried_csv(&result)).map_err(|e| Error::io(&path, e))?;
            println!("\nwrote {}", path.display());
        }
        results.push((mode, result));
    }
    if results.len() > 1 {
        print!("{}", report::seams_side_by_side(&results));
    }
    Ok(())
}
