#![no_main]
//! cargo-fuzz target: `curvipeel fuzz --input seams`'s path (the face
//! matcher on two blocks decoded from the bytes), coverage-guided.
use curvipeel_fuzz::{check, InputKind};
libfuzzer_sys::fuzz_target!(|bytes: &[u8]| check(InputKind::Seams, bytes));
