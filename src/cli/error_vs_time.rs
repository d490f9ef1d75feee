//! `curvipeel error_vs_time` (being written).
use curvipeel::{Error, Result};

#[derive(clap::Args)]
pub struct ErrorVsTimeArgs {}

pub fn run(_args: ErrorVsTimeArgs) -> Result<()> {
    Err(Error::Other("not implemented yet".into()))
}
