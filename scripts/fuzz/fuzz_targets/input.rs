#![no_main]
//! The one cargo-fuzz target: `curvipeel fuzz --input KIND`'s path,
//! coverage-guided, for the kind named by `$CURVIPEEL_FUZZ_INPUT` (every
//! kind of `curvipeel::harness::fuzz::InputKind::all()`, made from the
//! input formats' table; `make_corpus --list` lists them).
use curvipeel_fuzz::{check, kind_from_env};
libfuzzer_sys::fuzz_target!(init: kind_from_env(), |bytes: &[u8]| check(kind_from_env(), bytes));
