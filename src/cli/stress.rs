//! `curvipeel stress`: the table of stiff and extreme cases of
//! reference/stability.md (GL against the exact reference), the same code
//! as tests/stress_suite.rs.
use curvipeel::harness::stress;
use curvipeel::{Error, Result};

#[derive(clap::Args)]
pub struct StressArgs {
    /// Image width and height in pixels.
    #[arg(long, default_value_t = 96)]
    size: usize,
    /// Only the cases of this section of reference/stability.md: 1 non-convex cells (§3.3, Figure 8), 2 seams, 3 more than one re-entry (§3.2), 4 tiny and degenerate cells (§4.2), 5 stuck rays and cycles, 6 far from the origin, 7 extreme views and sizes.
    #[arg(long)]
    item: Option<u8>,
    #[command(flatten)]
    seams: super::common::SeamArgs,
    #[command(flatten)]
    gl: super::common::GlArgs,
}

pub fn run(args: StressArgs) -> Result<()> {
    args.gl.apply()?;
    if args.size == 0 || args.size > 4096 {
        return Err(Error::argument(
            "--size",
            "an image size in 1..=4096",
            args.size.to_string(),
        ));
    }
    if let Some(i) = args.item {
        if !(1..=7).contains(&i) {
            return Err(Error::argument(
                "--item",
                "a section of reference/stability.md in 1..=7",
                i.to_string(),
            ));
        }
    }
    let rows: Vec<_> = stress::cases_with_seams(args.size, args.seams.mode()?)
        .iter()
        .filter(|c| args.item.is_none_or(|i| c.item == i))
        .map(stress::run_case)
        .collect();
    print!("{}", stress::table(&rows));
    if args.item.is_none_or(|i| i == 6) {
        let d = stress::offset_pair(args.size)?;
        println!("offset 1e6 vs the same grid at the origin (GL): max |d| = {d:.3e}");
    }
    let failed = rows.iter().filter(|r| !r.passed()).count();
    if failed > 0 {
        return Err(Error::Other(format!("{failed} stress case(s) failed")));
    }
    Ok(())
}
