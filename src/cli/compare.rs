//! `curvipeel compare A.png B.png [--diff D.png] [--threshold T] [--gain G]`:
//! prints the error between two PNG images, one line per metric (`name
//! value`; see `curvipeel::metrics` for the definitions).
use curvipeel::metrics::{self, DEFAULT_DIFF_GAIN, DEFAULT_THRESHOLDS};
use curvipeel::{Error, Result};
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct CompareArgs {
    /// First image (PNG).
    pub a: PathBuf,
    /// Second image (PNG), the same size.
    pub b: PathBuf,
    /// Write the difference image (grey, max |A−B| over RGBA times the gain) here.
    #[arg(long)]
    pub diff: Option<PathBuf>,
    /// Report the share of pixels differing by more than T (in [0, 1]; 1/255
    /// is one 8-bit level). Repeatable; default 1/255 and 8/255.
    #[arg(long)]
    pub threshold: Vec<f64>,
    /// Gain of the difference image.
    #[arg(long, default_value_t = DEFAULT_DIFF_GAIN)]
    pub gain: f64,
}

pub fn run(args: CompareArgs) -> Result<()> {
    for &t in &args.threshold {
        if !(t > 0.0 && t <= 1.0) {
            return Err(Error::argument(
                "--threshold",
                "a difference in (0, 1]",
                format!("{t}"),
            ));
        }
    }
    if !(args.gain > 0.0 && args.gain.is_finite()) {
        return Err(Error::argument(
            "--gain",
            "a finite gain > 0",
            format!("{}", args.gain),
        ));
    }
    let thresholds = if args.threshold.is_empty() {
        DEFAULT_THRESHOLDS.to_vec()
    } else {
        args.threshold.clone()
    };
    let (error, a, b) = metrics::compare_files(&args.a, &args.b, &thresholds)?;
    for line in error.lines() {
        println!("{line}");
    }
    if let Some(path) = &args.diff {
        metrics::save_difference_png(&a, &b, args.gain, path)?;
        println!("diff {}", path.display());
    }
    Ok(())
}
