//! `curvipeel error-vs-time`: error against the exact reference and run
//! time over the knobs that change the error (the paper's sampling over Δs,
//! the closed form, value and depth formats, image size, the paper's
//! pipeline) and those that change only the time.
use super::sweep::parse_sizes;
use curvipeel::grid::datasets;
use curvipeel::harness::error_vs_time::{self, Study};
use curvipeel::harness::report::Index;
use curvipeel::harness::views::{view_of_dataset, ViewSetup};
use curvipeel::{Error, Result};
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct ErrorVsTimeArgs {
    /// Datasets (each with its Table 1 view), comma-separated: bluntfin, post, deltawing (stand-in), neghip. With more than one, each goes to its own sub-folder of --out.
    #[arg(long, value_name = "LIST", default_value = "bluntfin")]
    dataset: String,
    /// Image sizes, comma-separated.
    #[arg(long, value_name = "LIST", default_value = "128,256")]
    sizes: String,
    /// Sample distances of the sampled integration as factors of the view's own, comma-separated.
    #[arg(long, value_name = "LIST", default_value = "4,2,1,0.5,0.25")]
    factors: String,
    /// Frames per configuration in one process: the time is the median of those after the first (at least 2).
    #[arg(long, value_name = "N", default_value_t = 4)]
    frames: usize,
    #[arg(long, value_name = "DIR", help = datasets::DATA_DIR_HELP)]
    data_dir: Option<PathBuf>,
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
    let keys: Vec<&str> = args.dataset.split(',').map(str::trim).collect();
    let data = datasets::DataLookup::from_flag(args.data_dir.as_deref());
    let mut index = Index::new("Error against run time");
    for key in &keys {
        let view = view_of_dataset(key, "--dataset")?;
        let setup = ViewSetup::load(view, &data)?.with_seams(args.seams.mode()?);
        let (dir, prefix) = if keys.len() > 1 {
            (args.out.join(key), format!("{key}/"))
        } else {
            (args.out.clone(), String::new())
        };
        run_one(&args, &study, &setup, &dir, &prefix, &mut index)?;
    }
    index.write(&args.out)?;
    Ok(())
}

/// One dataset into `dir`, its section of the index with links under `prefix`.
fn run_one(
    args: &ErrorVsTimeArgs,
    study: &Study,
    setup: &ViewSetup,
    dir: &std::path::Path,
    prefix: &str,
    index: &mut Index,
) -> Result<()> {
    let label = setup.label();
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
    let outcome = error_vs_time::sweep(setup, study, vtk.as_ref(), &mut |p| {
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
