//! `curvipeel fuzz`: the seeded mutation fuzzer of `harness::fuzz` over the
//! chosen input kinds; prints the per-kind table and exits non-zero on any
//! finding (panic, slow input, accepted garbage).
use curvipeel::harness::fuzz::{self, FuzzConfig, InputKind};
use curvipeel::{Error, Result};
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct FuzzArgs {
    /// Input kind: all, or one kind of file of the input formats, the camera and transfer-function JSON, or seams (the face matcher).
    #[arg(long, default_value = "all", value_parser = kinds())]
    input: String,
    /// Mutated inputs per kind.
    #[arg(long, default_value_t = 10_000)]
    count: u64,
    /// Seed of the mutations (input i of a kind depends only on seed, kind and i).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Where findings are written (KIND-seedS-INDEX.bin and .txt).
    #[arg(long, default_value = "fuzz-findings")]
    out: PathBuf,
}

/// `all` and every kind's name (`harness::fuzz::InputKind::all`).
fn kinds() -> clap::builder::PossibleValuesParser {
    let names = InputKind::all().into_iter().map(InputKind::as_str);
    clap::builder::PossibleValuesParser::new(std::iter::once("all").chain(names))
}

pub fn run(args: FuzzArgs) -> Result<()> {
    let kinds = if args.input == "all" {
        InputKind::all()
    } else {
        vec![args.input.parse::<InputKind>().map_err(|e| {
            Error::argument(
                "--input",
                format!("all or one of {}", InputKind::names()),
                e,
            )
        })?]
    };
    if args.count == 0 {
        return Err(Error::argument("--count", "at least 1 input per kind", "0"));
    }
    let config = FuzzConfig {
        kinds,
        count: args.count,
        seed: args.seed,
        out_dir: Some(args.out.clone()),
    };
    eprintln!(
        "fuzzing {} input(s) per kind, seed {} (peak MiB: VmHWM of this process during the kind)",
        args.count, args.seed
    );
    let stats = fuzz::run(&config, |s| {
        eprintln!(
            "  {}: {} inputs in {:.1} s",
            s.kind.as_str(),
            s.inputs,
            s.total_s
        )
    })
    .map_err(|e| Error::io(&args.out, e))?;
    print!("{}", fuzz::table(&stats));
    let findings: usize = stats.iter().map(|s| s.findings.len()).sum();
    let bad: u64 = stats.iter().map(|s| s.panics + s.slow + s.garbage).sum();
    if bad > 0 {
        return Err(Error::Other(format!(
            "{bad} input(s) panicked, were slower than {} s or gave unusable results; {findings} written to {}",
            fuzz::SLOW_INPUT_S,
            args.out.display()
        )));
    }
    Ok(())
}
