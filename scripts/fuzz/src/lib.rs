//! What each cargo-fuzz target does with an input: exactly what the seeded
//! driver (`curvipeel fuzz`, `harness::fuzz`) does, through the same
//! [`InputKind::run`] (the reader's bytes entry point, then what `render`
//! derives first). A clean refusal and an accepted file are both fine; a
//! panic reaches libFuzzer (a crash, minimised and saved by it), and an
//! accepted but unusable result is turned into a panic so libFuzzer saves it
//! too.

pub use curvipeel::harness::fuzz::InputKind;
use curvipeel::harness::fuzz::targets::GARBAGE;

/// Runs `bytes` as a file of `kind`; panics on an accepted but unusable result.
pub fn check(kind: InputKind, bytes: &[u8]) {
    if let Err(e) = kind.run(bytes) {
        let message = e.to_string();
        if message.starts_with(GARBAGE) {
            panic!("{}: {message}", kind.as_str());
        }
    }
}
