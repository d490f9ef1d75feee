//! `curvipeel error-vs-time`: error against the exact reference and run
//! time over sample distance, depth and value formats, and image size.
use super::sweep::parse_sizes;
use curvipeel::grid::datasets;
use curvipeel::harness::error_vs_time;
use curvipeel::harness::report::Index;
use curvipeel::harness::views::{view_of_dataset, ViewSetup};
use curvipeel::{Error, Result};
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct ErrorVsTimeArgs {
    /// Dataset (its Table 1 view): bluntfin, post, deltawing (stand-in), neghip.
    #[arg(long, default_value = "bluntfin")]
    dataset: String,
    /// Image sizes, comma-separated.
    #[arg(long, value_name = "LIST", default_value = "128,256,512")]
    sizes: String,
    /// Sample distances as factors of the view's own, comma-separated.
    #[arg(long, value_name = "LIST", default_value = "4,2,1,0.5,0.25")]
    factors: String,
    #[arg(long, value_name = "DIR", help = datasets::DATA_DIR_HELP)]
    data_dir: Option<PathBuf>,
    /// Output folder.
    #[arg(long, value_name = "DIR", default_value = "out/error_vs_time")]
    out: PathBuf,
    #[command(flatten)]
    seams: super::common::SeamArgs,
}

pub fn run(args: ErrorVsTimeArgs) -> Result<()> {
    let sizes = parse_sizes(&args.sizes)?;
    let factors = args
        .factors
        .split(',')
        .map(|f| {
            f.trim()
                .parse::<f64>()
                .ok()
                .filter(|v| *v > 0.0 && v.is_finite())
                .ok_or_else(|| Error::argument("--factors", "factors > 0, comma-separated", f))
        })
        .collect::<Result<Vec<_>>>()?;
    let view = view_of_dataset(&args.dataset, "--dataset")?;
    let setup = ViewSetup::load(
        view,
        &datasets::DataLookup::from_flag(args.data_dir.as_deref()),
    )?
    .with_seams(args.seams.mode()?);
    let label = setup.label();
    let points = error_vs_time::sweep(&setup, &sizes, &factors, &mut |p| {
        eprintln!(
            "{}² Δs {} {}: {:.3} s, rmse {:.3e}",
            p.size,
            p.sample_distance,
            error_vs_time::format_name(p.depth, p.values),
            p.time_s,
            p.rmse
        )
    })?;
    let t = error_vs_time::write(&args.out, &label, &points)?;
    print!("{}", t.to_markdown());
    let mut index = Index::new(format!("Error against run time: {label}"));
    index.image("RMSE against time per frame (log-log)", "error_vs_time.png");
    index.table(&t, Some("error_vs_time.csv"));
    index.write(&args.out)?;
    Ok(())
}
