//! `curvipeel table2` and `curvipeel table1`.
use curvipeel::grid::datasets;
use curvipeel::harness::report::{Index, Table};
use curvipeel::harness::{check, table1, table2};
use curvipeel::preprocess::seams::SeamMode;
use curvipeel::published::View;
use curvipeel::Result;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Table2Args {
    #[arg(long, value_name = "DIR", help = datasets::DATA_DIR_HELP)]
    pub data_dir: Option<PathBuf>,
    /// Also write table2.csv, table2.md and index.md into this folder.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
}

/// Prints the paper's Table 2 computed from the data files beside the published values.
pub fn run_table2(args: Table2Args) -> Result<()> {
    let data = datasets::DataLookup::from_flag(args.data_dir.as_deref());
    let rows = table2::table2(&data)?;
    println!("Table 2 (data folder {}):\n", data.folder_path().display());
    print!("{}", table2::format_table2(&rows));
    if let Some(out) = &args.out {
        let t = Table::from_records("Table 2: datasets", &rows)?
            .with_note("Delta Wing could not be obtained: its row carries no computed number.");
        write_table(out, "table2", &t, "Table 2: the datasets")?;
    }
    Ok(())
}

/// Writes `<name>.csv`, `<name>.md` and an `index.md` showing the table.
fn write_table(out: &std::path::Path, name: &str, t: &Table, title: &str) -> Result<()> {
    let csv = format!("{name}.csv");
    t.write_csv(&out.join(&csv))?;
    let md = out.join(format!("{name}.md"));
    std::fs::write(&md, t.to_markdown()).map_err(|e| curvipeel::Error::io(&md, e))?;
    let mut index = Index::new(title);
    index.table(t, Some(&csv));
    index.write(out)?;
    Ok(())
}

#[derive(clap::Args)]
pub struct Table1Args {
    #[arg(long, value_name = "DIR", help = datasets::DATA_DIR_HELP)]
    pub data_dir: Option<PathBuf>,
    /// Rows to measure, comma-separated letters (default: a,b,c,d).
    #[arg(long, value_name = "LIST", default_value = "a,b,c,d")]
    pub views: String,
    /// Image size (Table 1: 256).
    #[arg(long, default_value_t = table1::SIZE)]
    pub size: usize,
    /// Also write table1.csv, table1.md, the frames and index.md into this folder.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Regression mode: exit 1 when a row's iterations or rendered cells leave the bound recorded around this project's value for its view (reference/table1_recorded.json: the spread over llvmpipe and softpipe and views 1–2° away), naming the row, the value and the bound; the paper's value is shown beside. Needs --size 256 and the seams on.
    #[arg(long)]
    pub check: bool,
    /// Also write the table as JSON, every count of every row, the published row and the check beside it.
    #[arg(long, value_name = "FILE")]
    pub json: Option<PathBuf>,
    #[command(flatten)]
    pub seams: super::common::SeamArgs,
    #[command(flatten)]
    pub gl: super::common::GlArgs,
}

/// Measures Table 1 (GL frame and exact reference per row) and prints it
/// as Markdown beside the published values.
pub fn run_table1(args: Table1Args) -> Result<()> {
    args.gl.apply()?;
    let views = args
        .views
        .split(',')
        .map(View::parse)
        .collect::<Result<Vec<_>>>()?;
    let data = datasets::DataLookup::from_flag(args.data_dir.as_deref());
    let recorded = match args.check {
        true if args.seams.mode()? == SeamMode::Off => {
            return Err(curvipeel::Error::argument(
                "--check",
                "the seams on (the counts were recorded with the periodic seam joined)",
                "--seams off",
            ))
        }
        true => Some(check::table1_recorded()?.for_frame(args.size, 0.0, 0.0)?),
        false => None,
    };
    let mut rows = Vec::new();
    for &v in &views {
        let setup =
            curvipeel::harness::views::ViewSetup::load(v, &data)?.with_seams(args.seams.mode()?);
        eprintln!("table1: measuring {} …", setup.label());
        rows.push(table1::measure(&setup, args.size)?);
    }
    // Under its row, each row whose fitted view needs the seam off (fitted.json).
    if args.seams.mode()? == SeamMode::On {
        table1::insert_seams_off_rows(&mut rows, &views, &data, args.size)?;
    }
    let t = table1::table(&rows)?;
    print!("{}", t.to_markdown());
    // The regression mode: each row of the recorded views (seams on).
    let lines = match &recorded {
        Some(recorded) => table1::check_rows(recorded, &rows)?,
        None => Vec::new(),
    };
    if recorded.is_some() {
        println!();
        for line in &lines {
            println!("{line}");
        }
    }
    if let Some(path) = &args.json {
        let json = table1::to_json(&rows, args.size, &lines)?;
        let text = serde_json::to_string_pretty(&json).expect("the table serialises");
        std::fs::write(path, text + "\n").map_err(|e| curvipeel::Error::io(path, e))?;
    }
    if let Some(out) = &args.out {
        write_table(out, "table1", &t, "Table 1: statistics per view")?;
        let mut index = Index::new("Table 1: statistics per view");
        index.table(&t, Some("table1.csv"));
        for m in &rows {
            let f = format!("{}_{}.png", m.view.letter(), m.view.dataset_key());
            m.image.save_png(&out.join(&f))?;
            index.image(format!("{} at {}²", m.label, args.size), &f);
        }
        index.write(out)?;
    }
    check::outcome(&lines)
}

#[derive(clap::Args)]
pub struct IndexArgs {
    /// The output folder of scripts/reproduce.sh (holds one sub-folder per artefact).
    pub dir: PathBuf,
    /// Extra text under the title (e.g. the settings of the run).
    #[arg(long, default_value = "")]
    pub note: String,
}

/// The sections of a reproduce run, in order.
pub const SECTIONS: [&str; 8] = [
    "table2",
    "table1",
    "figure10",
    "figure3",
    "figure4",
    "figure9",
    "figure12",
    "error_vs_time",
];

/// Stitches the sections' index.md files into DIR/index.md.
pub fn run_index(args: IndexArgs) -> Result<()> {
    let present: Vec<&str> = SECTIONS
        .iter()
        .copied()
        .filter(|s| args.dir.join(s).join("index.md").is_file())
        .collect();
    let preamble = format!(
        "Grimm, Meissner, Kanitsar, Gröller, *Parallel Peeling of Curvilinear Grids* (2004), \
         reproduced with curvipeel on Mesa llvmpipe (software OpenGL). Columns marked † are \
         measured times and change from run to run; everything else is deterministic. View (c) \
         is rendered on a SYNTHETIC STAND-IN of the Delta Wing, not the real dataset.\n\n{}",
        args.note
    );
    let path = curvipeel::harness::index::stitch(
        &args.dir,
        "curvipeel: Tables 1–2 and Figures 3, 4, 9, 10, 12 of the paper",
        &preamble,
        &present,
    )?;
    println!("{}", path.display());
    Ok(())
}
