//! `curvipeel sweep`: Figure 12, a 360° rotation per dataset (time and
//! rendered cells per frame) → sweep.csv, time.png, cells.png, index.md.
use curvipeel::grid::datasets;
use curvipeel::harness::report::Index;
use curvipeel::harness::views::{view_of_dataset, ViewSetup};
use curvipeel::harness::{seam_cost, sweep};
use curvipeel::scene::{CameraSpec, TransferFunction};
use curvipeel::{Error, Result};
use indicatif::{ProgressBar, ProgressStyle};
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct SweepArgs {
    /// Datasets, comma-separated: bluntfin, post, deltawing (synthetic stand-in), neghip.
    #[arg(long, value_name = "LIST", default_value = "bluntfin,post,deltawing")]
    pub dataset: String,
    /// Rotation step in degrees (the paper: 2).
    #[arg(long, default_value_t = 2.0)]
    pub step: f64,
    /// Image sizes, comma-separated (the paper: 256,512).
    #[arg(long, value_name = "LIST", default_value = "256,512")]
    pub sizes: String,
    #[arg(long, value_name = "DIR", help = datasets::DATA_DIR_HELP)]
    pub data_dir: Option<PathBuf>,
    /// Camera JSON (VTK's terms) to rotate instead of the view's own (one dataset only).
    #[arg(long, value_name = "FILE")]
    pub camera: Option<PathBuf>,
    /// Transfer function (ParaView preset JSON) instead of the view's own (one dataset only).
    #[arg(long, value_name = "FILE")]
    pub tf: Option<PathBuf>,
    /// Output folder (one sub-folder per dataset when several are given).
    #[arg(long, value_name = "DIR", default_value = "out/sweep")]
    pub out: PathBuf,
    #[command(flatten)]
    pub seams: super::common::SeamArgs,
    /// Instead of Figure 12's panels: what leaving the seam open costs, per frame at the first size (GL seams on and off, each against the exact reference with the seam; rays ending at the seam) → seam_cost.csv.
    #[arg(long)]
    pub seam_cost: bool,
    #[command(flatten)]
    pub gl: super::common::GlArgs,
}

pub fn parse_sizes(s: &str) -> Result<Vec<usize>> {
    s.split(',')
        .map(|p| {
            p.trim()
                .parse::<usize>()
                .ok()
                .filter(|&n| n >= 1)
                .ok_or_else(|| Error::argument("--sizes", "image sizes ≥ 1, comma-separated", s))
        })
        .collect()
}

pub fn run(args: SweepArgs) -> Result<()> {
    args.gl.apply()?;
    let sizes = parse_sizes(&args.sizes)?;
    let angles = sweep::angles(args.step)?;
    let keys: Vec<&str> = args.dataset.split(',').map(str::trim).collect();
    let views = keys
        .iter()
        .map(|k| view_of_dataset(k, "--dataset"))
        .collect::<Result<Vec<_>>>()?;
    if keys.len() > 1 && (args.camera.is_some() || args.tf.is_some()) {
        return Err(Error::argument(
            if args.camera.is_some() {
                "--camera"
            } else {
                "--tf"
            },
            "one dataset in --dataset (a camera or transfer function fits one grid)",
            format!("{} datasets: {}", keys.len(), args.dataset),
        ));
    }
    let camera = args.camera.as_deref().map(CameraSpec::load).transpose()?;
    let tf = args.tf.as_deref().map(TransferFunction::load).transpose()?;
    let dir = datasets::DataLookup::from_flag(args.data_dir.as_deref());
    let mut index = Index::new(format!(
        "Figure 12: 360° rotation in {}° steps at {}",
        args.step,
        sizes
            .iter()
            .map(|s| format!("{s}²"))
            .collect::<Vec<_>>()
            .join(" and ")
    ));
    if args.step != 2.0 {
        index.text(format!(
            "The paper rotates in 2° steps; this run used {}° steps ({} frames per size).",
            args.step,
            angles.len()
        ));
    }
    for (key, view) in keys.iter().zip(views) {
        let mut setup = ViewSetup::load(view, &dir)?.with_seams(args.seams.mode()?);
        if let Some(c) = camera {
            setup.camera = c;
        }
        if let Some(t) = &tf {
            setup.transfer = t.clone();
        }
        let label = setup.label();
        let sub = if keys.len() > 1 {
            PathBuf::from(key)
        } else {
            PathBuf::new()
        };
        if args.seam_cost {
            let size = sizes[0];
            let bar = ProgressBar::new(angles.len() as u64);
            let frames = seam_cost::seam_cost(&setup, size, &angles, &mut |_| bar.inc(1))?;
            bar.finish_and_clear();
            let t = seam_cost::table(&label, size, &frames)?;
            let dir = args.out.join(&sub);
            std::fs::create_dir_all(&dir).map_err(|e| Error::io(&dir, e))?;
            let path = dir.join("seam_cost.csv");
            t.write_csv(&path)?;
            println!(
                "{label}: {}\nwrote {}",
                seam_cost::summary(&frames),
                path.display()
            );
            continue;
        }
        let bar = ProgressBar::new((angles.len() * sizes.len()) as u64);
        bar.set_style(
            ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} frames, eta {eta}")
                .expect("valid template"),
        );
        bar.set_message(label.clone());
        let frames = sweep::sweep(&setup, &sizes, args.step, &mut |_| bar.inc(1))?;
        bar.finish_and_clear();
        sweep::write(&args.out.join(&sub), &label, &frames)?;
        let rel = |f: &str| sub.join(f).to_string_lossy().into_owned();
        index.heading(2, label.clone());
        if view.is_stand_in() {
            index.text("Synthetic stand-in of the Delta Wing, not the real dataset.");
        }
        index.image(format!("{label}: time per frame"), &rel("time.png"));
        index.image(
            format!("{label}: rendered cells per frame"),
            &rel("cells.png"),
        );
        index.image(
            format!("{label}: iterations per frame, GL loop and oracle"),
            &rel("iterations.png"),
        );
        let summary = summary_line(&frames);
        index.text(format!("{summary} ([CSV]({}))", rel("sweep.csv")));
        let against = oracle_line(&frames);
        index.text(against.clone());
        eprintln!("{label}: {summary}\n{label}: {against}");
    }
    index.write(&args.out)?;
    println!("{}", args.out.join("index.md").display());
    Ok(())
}

/// On how many views the GL loop's count differs from the schedule
/// oracle's, per size, and how those beyond the tolerance stand.
fn oracle_line(frames: &[sweep::SweepFrame]) -> String {
    let t = sweep::ORACLE_TOLERANCE;
    let parts: Vec<String> = sweep::oracle_gaps(frames)
        .iter()
        .map(|g| {
            let beyond = match (g.beyond, g.within_snapping) {
                (0, _) => format!("none by more than {t}"),
                (b, w) => format!(
                    "{b} by more than {t}, {w} of them within the oracle's own counts with the \
                     rays moved by the rasteriser's 1/256-px snapping (± {t})"
                ),
            };
            format!(
                "{}²: {} of {} views differ, {beyond}",
                g.size, g.differ, g.views
            )
        })
        .collect();
    format!(
        "GL loop's iterations against the schedule oracle's (`render --reference`, the \
         `oracle_iterations` column): {} (docs/results.md, \"The GL loop against the oracle\").",
        parts.join("; ")
    )
}

/// Per size: mean and range of the frame time and of the rendered cells.
fn summary_line(frames: &[sweep::SweepFrame]) -> String {
    let mut sizes: Vec<usize> = frames.iter().map(|f| f.size).collect();
    sizes.dedup();
    sizes
        .iter()
        .map(|&s| {
            let f: Vec<&sweep::SweepFrame> = frames.iter().filter(|f| f.size == s).collect();
            let mean = f.iter().map(|f| f.time_s).sum::<f64>() / f.len() as f64;
            let (cmin, cmax) = f.iter().fold((usize::MAX, 0), |(a, b), f| {
                (a.min(f.rendered_cells), b.max(f.rendered_cells))
            });
            let (imin, imax) = f.iter().fold((usize::MAX, 0), |(a, b), f| {
                (a.min(f.iterations), b.max(f.iterations))
            });
            format!(
                "{s}²: {} frames, mean {mean:.3} s/frame †, rendered cells {cmin}–{cmax}, iterations {imin}–{imax}",
                f.len()
            )
        })
        .collect::<Vec<_>>()
        .join("; ")
}
