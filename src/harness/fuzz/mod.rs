//! `curvipeel fuzz`: a seeded mutation fuzzer for every input the tool reads
//! (PLOT3D XYZ and Q in all layouts, raw volumes, SLC, `.vts`, camera and
//! transfer-function JSON), and the face matcher on blocks decoded from
//! the bytes ([`seams`]). Each input is a valid seed file ([`targets`]; the
//! grid formats' kinds and seeds are their entries in `grid::formats`)
//! with one to four stacked mutations ([`mutate`]), read in memory through
//! the same bytes entry points `render` uses. Per kind it counts inputs,
//! accepted files, clean errors, panics, inputs slower than
//! [`SLOW_INPUT_S`] and peak memory; a panic, a slow input or an accepted
//! but unusable result is a *finding*, written out (kind, seed, index,
//! bytes) so it becomes a regression test.
//!
//! Panics are caught with `catch_unwind` so that one is counted and reported
//! with its input instead of ending the run. A panic that a reader itself
//! contains (catches and turns into an error) is counted apart.

pub mod memory;
pub mod mutate;
pub mod seams;
pub mod targets;

use mutate::Rng;
use std::cell::RefCell;
use std::panic::{self, AssertUnwindSafe};
use std::path::{Path, PathBuf};
use std::time::Instant;
pub use targets::InputKind;

/// An input that takes longer than this to read is a finding: the largest
/// seed is a few kB, so even a pathological one should take milliseconds.
pub const SLOW_INPUT_S: f64 = 1.0;

/// How one input ended.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Outcome {
    Accepted,
    CleanError,
    /// Accepted, but what it gave is unusable (non-finite, out of range).
    Garbage(String),
    /// A panic that escaped the reader.
    Panic(String),
}

/// A finding: what happened, how to replay it and the input itself.
#[derive(Clone, Debug)]
pub struct Finding {
    pub kind: InputKind,
    pub seed: u64,
    pub index: u64,
    pub what: String,
    pub seconds: f64,
    pub input: Vec<u8>,
}

/// Per-kind counts of one run.
#[derive(Clone, Debug)]
pub struct KindStats {
    pub kind: InputKind,
    pub inputs: u64,
    pub accepted: u64,
    pub clean_errors: u64,
    pub panics: u64,
    /// Panics raised and caught inside a reader : the input
    /// was refused cleanly, but the dependency's bug is counted.
    pub contained_panics: u64,
    pub garbage: u64,
    pub slow: u64,
    pub slowest_s: f64,
    pub total_s: f64,
    /// VmHWM after this kind, the peak reset before it where Linux allows.
    pub peak_rss_bytes: Option<u64>,
    pub findings: Vec<Finding>,
}

/// What to fuzz, how much, and where findings go.
#[derive(Clone, Debug)]
pub struct FuzzConfig {
    pub kinds: Vec<InputKind>,
    pub count: u64,
    pub seed: u64,
    /// Findings are written here (created when there is one); `None`: kept in memory only.
    pub out_dir: Option<PathBuf>,
}

thread_local! {
    /// The message of the last panic on this thread, set by the fuzz hook.
    static LAST_PANIC: RefCell<Option<String>> = const { RefCell::new(None) };
    /// Set while [`run_one`] runs an input on this thread: only then does
    /// the fuzz hook keep a panic quiet; others go to the previous hook.
    static FUZZING: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// Runs one input; classifies the result and whether a panic was raised
/// (and contained) on the way.
pub fn run_one(kind: InputKind, input: &[u8]) -> (Outcome, Option<String>) {
    classify(|| kind.run(input))
}

/// Runs `target` under `catch_unwind` and classifies how it ended (what
/// [`run_one`] does with a reader).
pub fn classify(target: impl FnOnce() -> crate::Result<()>) -> (Outcome, Option<String>) {
    LAST_PANIC.with(|p| p.borrow_mut().take());
    FUZZING.with(|f| f.set(true));
    let result = panic::catch_unwind(AssertUnwindSafe(target));
    FUZZING.with(|f| f.set(false));
    let raised = LAST_PANIC.with(|p| p.borrow_mut().take());
    let outcome = match result {
        Ok(Ok(())) => Outcome::Accepted,
        Ok(Err(e)) => {
            let msg = e.to_string();
            if msg.starts_with(targets::GARBAGE) {
                Outcome::Garbage(msg)
            } else {
                Outcome::CleanError
            }
        }
        Err(payload) => Outcome::Panic(raised.clone().unwrap_or_else(|| {
            payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "a panic without a message".into())
        })),
    };
    let contained = match outcome {
        Outcome::Panic(_) => None,
        _ => raised,
    };
    (outcome, contained)
}

/// The `index`-th input of `kind` in a run seeded `seed`.
pub fn input(kind: InputKind, seeds: &[Vec<u8>], seed: u64, index: u64) -> Vec<u8> {
    let mut rng = Rng::for_input(seed, kind.index(), index);
    let base = rng.pick(seeds);
    mutate::mutate(base, kind.flavor(), &mut rng)
}

/// Fuzzes every kind of `config`, one after the other, on this thread.
/// While it runs, a panic hook records the panics of inputs (counted, not
/// printed) and passes every other panic to the hook that was there before.
pub fn run(
    config: &FuzzConfig,
    mut progress: impl FnMut(&KindStats),
) -> std::io::Result<Vec<KindStats>> {
    let previous: std::sync::Arc<dyn Fn(&panic::PanicHookInfo<'_>) + Send + Sync> =
        panic::take_hook().into();
    let others = previous.clone();
    panic::set_hook(Box::new(move |info| {
        if !FUZZING.with(|f| f.get()) {
            // A panic outside an input (another thread, another test): as before.
            return others(info);
        }
        let msg = match (
            info.payload().downcast_ref::<&str>().map(|s| s.to_string()),
            info.payload().downcast_ref::<String>(),
        ) {
            (Some(s), _) => s,
            (None, Some(s)) => s.clone(),
            _ => "a panic without a message".into(),
        };
        let at = info
            .location()
            .map(|l| format!(" at {}:{}", l.file(), l.line()))
            .unwrap_or_default();
        LAST_PANIC.with(|p| *p.borrow_mut() = Some(format!("{msg}{at}")));
    }));
    let mut all = Vec::new();
    let mut io_result = Ok(());
    for &kind in &config.kinds {
        let stats = fuzz_kind(kind, config);
        if let Some(dir) = &config.out_dir {
            if let Err(e) = write_findings(dir, &stats.findings) {
                io_result = Err(e);
            }
        }
        progress(&stats);
        all.push(stats);
    }
    let _ = panic::take_hook();
    panic::set_hook(Box::new(move |info| previous(info)));
    io_result.map(|_| all)
}

fn fuzz_kind(kind: InputKind, config: &FuzzConfig) -> KindStats {
    memory::reset_peak();
    let seeds = kind.seeds();
    let mut s = KindStats {
        kind,
        inputs: 0,
        accepted: 0,
        clean_errors: 0,
        panics: 0,
        contained_panics: 0,
        garbage: 0,
        slow: 0,
        slowest_s: 0.0,
        total_s: 0.0,
        peak_rss_bytes: None,
        findings: Vec::new(),
    };
    let started = Instant::now();
    for index in 0..config.count {
        let bytes = input(kind, &seeds, config.seed, index);
        let t0 = Instant::now();
        let (outcome, contained) = run_one(kind, &bytes);
        let seconds = t0.elapsed().as_secs_f64();
        s.inputs += 1;
        s.slowest_s = s.slowest_s.max(seconds);
        let mut what = None;
        match outcome {
            Outcome::Accepted => s.accepted += 1,
            Outcome::CleanError => s.clean_errors += 1,
            Outcome::Garbage(m) => {
                s.garbage += 1;
                what = Some(m);
            }
            Outcome::Panic(m) => {
                s.panics += 1;
                what = Some(format!("panic: {m}"));
            }
        }
        if let Some(m) = contained {
            s.contained_panics += 1;
            what.get_or_insert(format!("panic contained in the reader: {m}"));
        }
        if seconds > SLOW_INPUT_S {
            s.slow += 1;
            what.get_or_insert(format!("slow: {seconds:.2} s"));
        }
        if let Some(what) = what {
            // Keep the first input of each distinct finding (its message
            // without numbers: the same panic at other offsets is one),
            // at most 20 per kind: enough to reproduce and fix.
            let signature = |m: &str| m.replace(|c: char| c.is_ascii_digit(), "");
            let new = !s
                .findings
                .iter()
                .any(|f| signature(&f.what) == signature(&what));
            if new && s.findings.len() < 20 {
                s.findings.push(Finding {
                    kind,
                    seed: config.seed,
                    index,
                    what,
                    seconds,
                    input: bytes,
                });
            }
        }
    }
    s.total_s = started.elapsed().as_secs_f64();
    s.peak_rss_bytes = memory::peak_rss_bytes();
    s
}

/// Writes each finding as `DIR/<kind>-seed<S>-<index>.bin` with a `.txt`
/// beside it saying what happened.
pub fn write_findings(dir: &Path, findings: &[Finding]) -> std::io::Result<()> {
    if findings.is_empty() {
        return Ok(());
    }
    std::fs::create_dir_all(dir)?;
    for f in findings {
        let stem = format!("{}-seed{}-{}", f.kind.as_str(), f.seed, f.index);
        std::fs::write(dir.join(format!("{stem}.bin")), &f.input)?;
        std::fs::write(
            dir.join(format!("{stem}.txt")),
            format!(
                "kind {}\nseed {}\nindex {}\nseconds {:.3}\n{}\n",
                f.kind.as_str(),
                f.seed,
                f.index,
                f.seconds,
                f.what
            ),
        )?;
    }
    Ok(())
}

/// The per-kind table `curvipeel fuzz` prints.
pub fn table(stats: &[KindStats]) -> String {
    let mut out = format!(
        "{:<7} {:>9} {:>9} {:>12} {:>7} {:>10} {:>8} {:>9} {:>11} {:>9} {:>10}\n",
        "kind",
        "inputs",
        "accepted",
        "clean errors",
        "panics",
        "contained",
        "garbage",
        "slow >1s",
        "slowest ms",
        "total s",
        "peak MiB"
    );
    for s in stats {
        let peak = s
            .peak_rss_bytes
            .map(|b| format!("{:.1}", b as f64 / (1024.0 * 1024.0)))
            .unwrap_or_else(|| "n/a".into());
        out += &format!(
            "{:<7} {:>9} {:>9} {:>12} {:>7} {:>10} {:>8} {:>9} {:>11.2} {:>9.1} {:>10}\n",
            s.kind.as_str(),
            s.inputs,
            s.accepted,
            s.clean_errors,
            s.panics,
            s.contained_panics,
            s.garbage,
            s.slow,
            1e3 * s.slowest_s,
            s.total_s,
            peak
        );
    }
    for s in stats {
        for f in &s.findings {
            out += &format!(
                "finding: {} seed {} index {}: {}\n",
                f.kind.as_str(),
                f.seed,
                f.index,
                f.what
            );
        }
    }
    out
}
