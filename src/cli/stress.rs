//! `curvipeel stress`: the table of stiff and extreme cases of
//! reference/stability.md (GL against the exact reference), the same code
//! as tests/stress_suite.rs. `--check` compares each case's iterations and
//! rendered cells with the bounds recorded in reference/stress_recorded.json
//! (`harness::check`).
use curvipeel::harness::{check, stress};
use curvipeel::{Error, Result};

#[derive(clap::Args)]
pub struct StressArgs {
    /// Image width and height in pixels.
    #[arg(long, default_value_t = 96)]
    size: usize,
    /// Only the cases of this section of reference/stability.md: 1 non-convex cells (§3.3, Figure 8), 2 seams, 3 more than one re-entry (§3.2), 4 tiny and degenerate cells (§4.2), 5 stuck rays and cycles, 6 far from the origin, 7 extreme views and sizes.
    #[arg(long)]
    item: Option<u8>,
    /// Turn every case's camera about its view-up vector by this many degrees (vtkCamera::Azimuth): how the counts move with the view, which the --check bounds are measured from.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    azimuth: f64,
    /// Turn every case's camera up or down about its focal point by this many degrees (vtkCamera::Elevation).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    elevation: f64,
    /// Regression mode: exit 1 when a case's iterations or rendered cells leave the bound recorded around its value in reference/stress_recorded.json (at the recorded size, 96, with the cases' own cameras), naming the case, the value and the bound.
    #[arg(long)]
    check: bool,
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
    let recorded = match args.check {
        true => {
            Some(check::stress_recorded()?.for_frame(args.size, args.azimuth, args.elevation)?)
        }
        false => None,
    };
    let mut cases = stress::cases_with_seams(args.size, args.seams.mode()?);
    for c in &mut cases {
        c.config.camera = c
            .config
            .camera
            .azimuth(args.azimuth)
            .elevation(args.elevation);
    }
    let rows: Vec<_> = cases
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
    if let Some(recorded) = recorded {
        let lines = rows
            .iter()
            .map(|r| recorded.check(&r.name, r.iterations, r.rendered_cells, None))
            .collect::<Result<Vec<_>>>()?
            .concat();
        for line in &lines {
            println!("{line}");
        }
        check::outcome(&lines)?;
    }
    if failed > 0 {
        return Err(Error::Other(format!("{failed} stress case(s) failed")));
    }
    Ok(())
}
