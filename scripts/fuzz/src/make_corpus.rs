//! `make_corpus DIR`: writes each kind's seed files (the valid files
//! `curvipeel fuzz` mutates) to DIR/KIND/seed-N, the corpus the cargo-fuzz
//! target starts from. `make_corpus --list`: the kinds' names, one a line
//! (what `scripts/cargo-fuzz.sh` fuzzes).

use curvipeel_fuzz::InputKind;
use std::path::PathBuf;

fn main() {
    let Some(arg) = std::env::args_os().nth(1) else {
        eprintln!("usage: make_corpus DIR (the corpus goes to DIR/KIND/) | make_corpus --list");
        std::process::exit(2);
    };
    if arg == "--list" {
        for kind in InputKind::all() {
            println!("{}", kind.as_str());
        }
        return;
    }
    let dir = PathBuf::from(arg);
    for kind in InputKind::all() {
        let sub = dir.join(kind.as_str());
        let written = std::fs::create_dir_all(&sub).and_then(|()| {
            let seeds = kind.seeds();
            for (i, seed) in seeds.iter().enumerate() {
                std::fs::write(sub.join(format!("seed-{i:02}")), seed)?;
            }
            Ok(seeds.len())
        });
        match written {
            Ok(n) => println!("{}: {n} seeds in {}", kind.as_str(), sub.display()),
            Err(e) => {
                eprintln!("make_corpus: cannot write {}: {e}", sub.display());
                std::process::exit(1);
            }
        }
    }
}
