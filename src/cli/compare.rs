//! `curvipeel compare` (being written).
use curvipeel::{Error, Result};

#[derive(clap::Args)]
pub struct CompareArgs {}

pub fn run(_args: CompareArgs) -> Result<()> {
    Err(Error::Other("not implemented yet".into()))
}
