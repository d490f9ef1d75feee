//! `curvipeel figures` (being written).
use curvipeel::{Error, Result};

#[derive(clap::Args)]
pub struct StepsArgs {}

pub fn run_steps(_args: StepsArgs) -> Result<()> {
    Err(Error::Other("not implemented yet".into()))
}

#[derive(clap::Args)]
pub struct Figure4Args {}

pub fn run_figure4(_args: Figure4Args) -> Result<()> {
    Err(Error::Other("not implemented yet".into()))
}

#[derive(clap::Args)]
pub struct Figure3Args {}

pub fn run_figure3(_args: Figure3Args) -> Result<()> {
    Err(Error::Other("not implemented yet".into()))
}

#[derive(clap::Args)]
pub struct Figure10Args {}

pub fn run_figure10(_args: Figure10Args) -> Result<()> {
    Err(Error::Other("not implemented yet".into()))
}
