//! What the cargo-fuzz target does with an input: exactly what the seeded
//! driver (`curvipeel fuzz`, `harness::fuzz`) does, through the same
//! [`InputKind::run`] (the reader's bytes entry point, then what `render`
//! derives first). A clean refusal and an accepted file are both fine; a
//! panic reaches libFuzzer (a crash, minimised and saved by it), and an
//! accepted but unusable result is turned into a panic so libFuzzer saves it
//! too. One target serves every kind: `$CURVIPEEL_FUZZ_INPUT` names it.

pub use curvipeel::harness::fuzz::InputKind;
use curvipeel::harness::fuzz::targets::GARBAGE;
use std::sync::OnceLock;

/// The environment variable naming the kind the target fuzzes.
pub const KIND_ENV: &str = "CURVIPEEL_FUZZ_INPUT";

/// The kind `$CURVIPEEL_FUZZ_INPUT` names; exits with a message naming the
/// kinds when it names none.
pub fn kind_from_env() -> InputKind {
    static KIND: OnceLock<InputKind> = OnceLock::new();
    *KIND.get_or_init(|| {
        let name = std::env::var(KIND_ENV).unwrap_or_default();
        InputKind::named(&name).unwrap_or_else(|| {
            eprintln!(
                "curvipeel-fuzz: ${KIND_ENV} must name one input kind ({}), found {name:?}",
                InputKind::names()
            );
            std::process::exit(2)
        })
    })
}

/// Runs `bytes` as a file of `kind`; panics on an accepted but unusable result.
pub fn check(kind: InputKind, bytes: &[u8]) {
    if let Err(e) = kind.run(bytes) {
        let message = e.to_string();
        if message.starts_with(GARBAGE) {
            panic!("{}: {message}", kind.as_str());
        }
    }
}
