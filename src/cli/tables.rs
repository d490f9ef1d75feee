//! `curvipeel tables` (being written).
use curvipeel::{Error, Result};

#[derive(clap::Args)]
pub struct Table2Args {}

pub fn run_table2(_args: Table2Args) -> Result<()> {
    Err(Error::Other("not implemented yet".into()))
}

#[derive(clap::Args)]
pub struct Table1Args {}

pub fn run_table1(_args: Table1Args) -> Result<()> {
    Err(Error::Other("not implemented yet".into()))
}
