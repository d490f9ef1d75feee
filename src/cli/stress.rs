//! `curvipeel stress` (being written).
use curvipeel::{Error, Result};

#[derive(clap::Args)]
pub struct StressArgs {}

pub fn run(_args: StressArgs) -> Result<()> {
    Err(Error::Other("not implemented yet".into()))
}
