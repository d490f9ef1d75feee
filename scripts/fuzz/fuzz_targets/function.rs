#![no_main]
//! cargo-fuzz target: `curvipeel fuzz --input function`'s path, coverage-guided.
use curvipeel_fuzz::{check, InputKind};
libfuzzer_sys::fuzz_target!(|bytes: &[u8]| check(InputKind::Function, bytes));
