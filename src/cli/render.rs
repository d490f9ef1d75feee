//! `curvipeel render` (being written).
use curvipeel::{Error, Result};

#[derive(clap::Args)]
pub struct RenderArgs {}

pub fn run(_args: RenderArgs) -> Result<()> {
    Err(Error::Other("not implemented yet".into()))
}
