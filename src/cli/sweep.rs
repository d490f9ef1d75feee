//! `curvipeel sweep` (being written).
use curvipeel::{Error, Result};

#[derive(clap::Args)]
pub struct SweepArgs {}

pub fn run(_args: SweepArgs) -> Result<()> {
    Err(Error::Other("not implemented yet".into()))
}
