//! `curvipeel info` (being written).
use curvipeel::{Error, Result};

#[derive(clap::Args)]
pub struct InfoArgs {}

pub fn run(_args: InfoArgs) -> Result<()> {
    Err(Error::Other("not implemented yet".into()))
}
