//! `curvipeel error-vs-time`: error against the exact reference and run
//! time over the knobs that change the error (the paper's sampling over Δs,
//! the closed form, value and depth formats, image size, the paper's
//! pipeline), the fast previews, and those that change only the time.
//!
//! What it looks at: Table 1's views of `--dataset LIST` (bluntfin, post,
//! deltawing, neghip; Blunt Fin without any input flag), or any scene
//! `render` reads (`--xyz/--q`, `--vts`, `--raw`, …, a named dataset with
//! `--camera` and `--tf`), one at a time.
use super::common::InputArgs;
use super::sweep::parse_sizes;
use curvipeel::grid::datasets;
use curvipeel::harness::error_vs_time::{self, Study, StudyScene};
use curvipeel::harness::report::Index;
use curvipeel::harness::views::{view_of_dataset, ViewSetup};
use curvipeel::scene::input::{load_scene, ViewInput};
use curvipeel::{Error, Result};
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct ErrorVsTimeArgs {
    /// The grid, as `render` takes it. Without --camera, --tf, --azimuth, --elevation, --zoom or an input file, --dataset is a comma-separated list of Table 1 views (bluntfin, post, deltawing, neghip; default bluntfin), each in its own sub-folder of --out when there are several.
    #[command(flatten)]
    input: InputArgs,
    /// Camera JSON in VTK's terms (as `render --camera`).
    #[arg(long, value_name = "FILE")]
    camera: Option<PathBuf>,
    /// Rotate the camera about the view-up vector (degrees).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    azimuth: f64,
    /// Rotate the camera up or down about the focal point (degrees).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    elevation: f64,
    /// Zoom factor (> 1 magnifies).
    #[arg(long, default_value_t = 1.0)]
    zoom: f64,
    /// Transfer function: a ParaView colormap preset JSON (as `render --tf`).
    #[arg(long, value_name = "FILE")]
    tf: Option<PathBuf>,
    /// Global sample distance Δs in world units of the view (default: the preset's); the factors scale it.
    #[arg(long, value_name = "D")]
    sample_distance: Option<f64>,
    /// Image sizes, comma-separated.
    #[arg(long, value_name = "LIST", default_value = "128,256")]
    sizes: String,
    /// Sample distances of the sampled integration as factors of the view's own, comma-separated.
    #[arg(long, value_name = "LIST", default_value = "4,2,1,0.5,0.25")]
    factors: String,
    /// Frames per configuration in one process: the time is the median of those after the first (at least 2).
    #[arg(long, value_name = "N", default_value_t = 4)]
    frames: usize,
    /// A Python with `vtk` and `numpy`: also render VTK's Bunyk ray caster and projected tetrahedra on the same axes, and the reference of VTK's model at 256² (scripts/vtk_error_vs_time.py).
    #[arg(long, value_name = "PY")]
    vtk_python: Option<PathBuf>,
    /// The VTK script (default: the one in the crate's scripts/).
    #[arg(long, value_name = "F.py", requires = "vtk_python")]
    vtk_script: Option<PathBuf>,
    /// Output folder.
    #[arg(long, value_name = "DIR", default_value = "out/error_vs_time")]
    out: PathBuf,
    #[command(flatten)]
    seams: super::common::SeamArgs,
    #[command(flatten)]
    gl: super::common::GlArgs,
}

fn parse_factors(list: &str) -> Result<Vec<f64>> {
    list.split(',')
        .map(|f| {
            f.trim()
                .parse::<f64>()
                .ok()
                .filter(|v| *v > 0.0 && v.is_finite())
                .ok_or_else(|| Error::argument("--factors", "factors > 0, comma-separated", f))
        })
        .collect()
}

pub fn run(args: ErrorVsTimeArgs) -> Result<()> {
    args.gl.apply()?;
    let study = Study {
        sizes: parse_sizes(&args.sizes)?,
        factors: parse_factors(&args.factors)?,
        frames: args.frames,
    };
    let mut index = Index::new("Error against run time");
    if let Some(scene) = any_scene(&args)? {
        run_one(&args, &study, &scene, &args.out, "", &mut index)?;
        index.write(&args.out)?;
        return Ok(());
    }
    let list = args.input.0.dataset.as_deref().unwrap_or("bluntfin");
    let keys: Vec<&str> = list.split(',').map(str::trim).collect();
    let data = datasets::DataLookup::from_flag(args.input.0.data_dir.as_deref());
    for key in &keys {
        let view = view_of_dataset(key, "--dataset")?;
        let setup = ViewSetup::load(view, &data)?.with_seams(args.seams.mode()?);
        let mut scene = StudyScene::from(&setup);
        if let Some(d) = args.sample_distance {
            scene.sample_distance = checked_sample_distance(d)?;
        }
        let (dir, prefix) = if keys.len() > 1 {
            (args.out.join(key), format!("{key}/"))
        } else {
            (args.out.clone(), String::new())
        };
        run_one(&args, &study, &scene, &dir, &prefix, &mut index)?;
    }
    index.write(&args.out)?;
    Ok(())
}

fn checked_sample_distance(d: f64) -> Result<f64> {
    if d > 0.0 && d.is_finite() {
        Ok(d)
    } else {
        Err(Error::argument(
            "--sample-distance",
            "a sample distance > 0 in world units",
            d.to_string(),
        ))
    }
}

/// The scene `render` would read from these flags, when they name one
/// other than Table 1's views: an input file, or a camera, transfer
/// function or turn of the view.
fn any_scene(args: &ErrorVsTimeArgs) -> Result<Option<StudyScene>> {
    let i = &args.input.0;
    let own_view = args.camera.is_some()
        || args.tf.is_some()
        || args.azimuth != 0.0
        || args.elevation != 0.0
        || args.zoom != 1.0;
    if !own_view && i.file.is_none() {
        return Ok(None);
    }
    if i.dataset.as_deref().is_some_and(|d| d.contains(',')) {
        return Err(Error::argument(
            "--dataset",
            "one dataset with --camera, --tf, --azimuth, --elevation or --zoom",
            i.dataset.clone().unwrap_or_default(),
        ));
    }
    let view = ViewInput {
        camera: args.camera.clone(),
        azimuth: args.azimuth,
        elevation: args.elevation,
        zoom: args.zoom,
        tf: args.tf.clone(),
        // The study's sizes are --sizes; the scene's own is not used.
        size: "256".into(),
    };
    let scene = load_scene(i, &view)?;
    let sample_distance = match args.sample_distance {
        Some(d) => checked_sample_distance(d)?,
        None => scene.sample_distance,
    };
    Ok(Some(StudyScene {
        label: scene.grid.name().to_string(),
        grid: scene.grid,
        camera: scene.camera,
        transfer: scene.transfer,
        sample_distance,
        seams: args.seams.mode()?,
    }))
}

/// One dataset into `dir`, its section of the index with links under `prefix`.
fn run_one(
    args: &ErrorVsTimeArgs,
    study: &Study,
    setup: &StudyScene,
    dir: &std::path::Path,
    prefix: &str,
    index: &mut Index,
) -> Result<()> {
    let label = setup.label.clone();
    let vtk = args
        .vtk_python
        .as_ref()
        .map(|python| error_vs_time::VtkSetup {
            python: python.clone(),
            script: args
                .vtk_script
                .clone()
                .unwrap_or_else(|| PathBuf::from(error_vs_time::vtk::SCRIPT)),
            work: dir.join("vtk"),
        });
    let outcome = error_vs_time::sweep(setup.clone(), study, vtk.as_ref(), &mut |p| {
        eprintln!(
            "{label} {}² {} {} {}: {:.3} s ({:.3}–{:.3}), rgb rmse {:.3e}",
            p.size,
            p.renderer,
            p.curve,
            p.label,
            p.time_median_s,
            p.time_min_s,
            p.time_max_s,
            p.rmse
        )
    })?;
    let points = outcome.points;
    let t = error_vs_time::write(dir, &label, &points)?;
    print!("{}", t.to_markdown());
    let findings = error_vs_time::findings(&label, &points);
    index.heading(2, label.clone());
    for f in findings.iter().chain(&outcome.notes) {
        println!("{f}");
        index.text(f.clone());
    }
    for (file, panel, size) in error_vs_time::output::plot_files(&points) {
        let against = match panel {
            error_vs_time::output::Panel::Exact => "the exact reference",
            error_vs_time::output::Panel::VtkModel => "the reference of VTK's model",
        };
        index.image(
            format!(
                "{label}: RGB RMSE against {against} over time per frame at {size}² (log–log), \
                 with the Pareto front"
            ),
            &format!("{prefix}{file}"),
        );
    }
    index.table(&t, Some(&format!("{prefix}error_vs_time.csv")));

    Ok(())
}
