//! The `curvipeel` command: parses flags and calls the library (nothing else).

mod cli;

fn main() {
    if let Err(e) = cli::run() {
        eprintln!("curvipeel: error: {e}");
        std::process::exit(1);
    }
}
