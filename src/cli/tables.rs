//! `curvipeel table2` (and the `table1` placeholder).
use curvipeel::grid::datasets;
use curvipeel::harness::table2;
use curvipeel::{Error, Result};
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Table2Args {
    /// Directory holding bluntfin/, post/ and neghip/ (default: $CURVIPEEL_DATA_DIR, else ../shared/data).
    #[arg(long, value_name = "DIR")]
    pub data_dir: Option<PathBuf>,
}

/// Prints the paper's Table 2 computed from the data files beside the published values.
pub fn run_table2(args: Table2Args) -> Result<()> {
    let dir = datasets::data_dir(args.data_dir.as_deref());
    let rows = table2::table2(&dir)?;
    println!("Table 2 (data directory {}):\n", dir.display());
    print!("{}", table2::format_table2(&rows));
    Ok(())
}

#[derive(clap::Args)]
pub struct Table1Args {}

pub fn run_table1(_args: Table1Args) -> Result<()> {
    Err(Error::Other("not implemented yet".into()))
}
