//! `curvipeel data list | fetch [NAME…] | verify | path`: the paper's data
//! files, where the lookup finds them, and fetching them ahead of time.
use curvipeel::data::catalogue::{self, FileState};
use curvipeel::data::verify;
use curvipeel::data::{DataLookup, DataSource};
use curvipeel::grid::datasets::DATA_DIR_HELP;
use curvipeel::{Error, Result};
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct DataArgs {
    #[command(subcommand)]
    action: DataAction,
    #[arg(long, value_name = "DIR", global = true, help = DATA_DIR_HELP)]
    data_dir: Option<PathBuf>,
}

#[derive(clap::Subcommand)]
enum DataAction {
    /// Every registered file: dataset, size, sha256, source URL and where it is now.
    List,
    /// Download what is missing from the cache now (dataset keys bluntfin|post|neghip or file names; none: all).
    Fetch { names: Vec<String> },
    /// Check every file present against its registered size and sha256 (exit status 1 on a mismatch).
    Verify,
    /// Print the folder the data is read from: the user cache, unless --data-dir or $CURVIPEEL_DATA_DIR names one.
    Path,
}

pub fn run(args: DataArgs) -> Result<()> {
    let lookup = DataLookup::from_flag(args.data_dir.as_deref());
    match args.action {
        DataAction::Path => println!("{}", lookup.folder_path().display()),
        DataAction::List => list(&lookup)?,
        DataAction::Fetch { names } => {
            for path in catalogue::fetch(&lookup, &names)? {
                println!("{}", path.display());
            }
        }
        DataAction::Verify => verify(&lookup)?,
    }
    Ok(())
}

fn describe(lookup: &DataLookup) -> String {
    match lookup.source() {
        DataSource::Folder { path, named_by } => {
            format!(
                "data folder {} (named by {named_by}; only read)",
                path.display()
            )
        }
        DataSource::Cache { path, remote } => format!(
            "user cache {} (missing files are downloaded from {})",
            path.display(),
            remote.base_url
        ),
    }
}

fn list(lookup: &DataLookup) -> Result<()> {
    println!("{}", describe(lookup));
    let base = match lookup.source() {
        DataSource::Cache { remote, .. } => remote.base_url.clone(),
        DataSource::Folder { .. } => curvipeel::data::registry::DEFAULT_BASE_URL.to_string(),
    };
    for row in catalogue::status(lookup)? {
        let state = match &row.state {
            FileState::Missing => "not here".to_string(),
            FileState::Verified(p) => format!("ok  {}", p.display()),
            FileState::Mismatch(p, m) => format!("MISMATCH  {} ({m})", p.display()),
        };
        println!(
            "{:<8} {:<16} {:>9} B  sha256 {}  {}\n         from {}",
            row.dataset.key,
            row.file.flat,
            row.file.bytes,
            row.file.sha256,
            state,
            row.file.url(&base)
        );
    }
    Ok(())
}

fn verify(lookup: &DataLookup) -> Result<()> {
    println!("{}", describe(lookup));
    let mut bad = Vec::new();
    for row in catalogue::status(lookup)? {
        match &row.state {
            FileState::Missing => println!("{:<16} not here", row.file.flat),
            FileState::Verified(_) => println!("{:<16} ok", row.file.flat),
            FileState::Mismatch(p, m) => {
                println!("{:<16} MISMATCH: {m}", row.file.flat);
                bad.push(format!(
                    "{}: expected {}, found {m}",
                    p.display(),
                    verify::expected(row.file)
                ));
            }
        }
    }
    if bad.is_empty() {
        Ok(())
    } else {
        Err(Error::DataIntegrity(format!(
            "{} file(s) are not the registered ones (remove them; the cache downloads them again): {}",
            bad.len(),
            bad.join("; ")
        )))
    }
}
