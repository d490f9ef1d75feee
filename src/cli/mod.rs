//! Command-line interface: one file per subcommand, each only turning flags
//! into library calls.

mod common;
mod compare;
mod data;
mod error_vs_time;
mod figures;
mod fit_view;
mod flags;
mod fuzz;
mod info;
mod pipeline;
mod render;
mod repeat;
mod stress;
pub(crate) mod sweep;
mod tables;
mod trace;
mod view;

use clap::{CommandFactory, FromArgMatches, Parser, Subcommand};

#[derive(Parser)]
#[command(
    name = "curvipeel",
    version = curvipeel::render::record::VERSION_AND_COMMIT,
    about = "Parallel peeling of curvilinear grids (Grimm et al. 2004) on headless OpenGL"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Render a grid with the paper's parallel peeling (Table 1 row (a), Blunt Fin, without arguments).
    // Boxed: by far the largest set of flags.
    Render(Box<render::RenderArgs>),
    /// The paper's data files: list, fetch ahead of time, verify, print the cache folder.
    Data(data::DataArgs),
    /// Print GL_VENDOR, GL_RENDERER, GL_VERSION and the limits the renderer relies on.
    Info(info::InfoArgs),
    /// The paper's Table 2 (datasets, grid type, cells) from the files themselves.
    Table2(tables::Table2Args),
    /// The paper's Table 1 (statistics per view) beside the published values.
    Table1(tables::Table1Args),
    /// Error metrics between two PNG images.
    Compare(compare::CompareArgs),
    /// Figure 12: a 360° rotation, time and rendered cells per frame.
    Sweep(sweep::SweepArgs),
    /// Figure 9: remaining cells and accumulated image at chosen iterations.
    Steps(figures::StepsArgs),
    /// Figure 4: triangles in line mode, by ID, by data value, and the depth buffer.
    Figure4(figures::Figure4Args),
    /// Figure 3: LOX Post with and without re-entry.
    Figure3(figures::Figure3Args),
    /// Figure 10: the four final renderings.
    Figure10(figures::Figure10Args),
    /// Error against run time over sample distance, depth and value formats, image size.
    ErrorVsTime(error_vs_time::ErrorVsTimeArgs),
    /// Stitch the sections of a scripts/reproduce.sh run into DIR/index.md.
    Index(tables::IndexArgs),
    /// Stiff and extreme cases: error against the reference, iterations, time.
    Stress(stress::StressArgs),
    /// One frame iteration by iteration, for teaching: IDs, depth, cells, ray states, image (PNGs, JSON, APNG).
    Trace(Box<trace::TraceArgs>),
    /// A window to step through one frame's iterations (X11; under Xvfb without a display).
    View(Box<view::ViewArgs>),
    /// Seeded mutation fuzzing of every input format: inputs, clean errors, panics, slow inputs, peak memory per kind.
    Fuzz(fuzz::FuzzArgs),
    /// Which views give a Table 1 row's published iterations and rendered cells (schedule oracle).
    FitView(fit_view::FitViewArgs),
}

pub fn run() -> curvipeel::Result<()> {
    // The matches stay: `render --stats` records every option from them.
    let matches = Cli::command().get_matches();
    let cli = Cli::from_arg_matches(&matches).unwrap_or_else(|e| e.exit());
    // Before any thread or GL context: the pools' sizes where the
    // environment does not give them (`render --threads N` overrides).
    curvipeel::thread_pools::PoolSizes::from_environment().apply()?;
    let result = dispatch(cli.command, &matches);
    // The library's settings named by this command's flags.
    result.map_err(|e| {
        let root = Cli::command();
        let command = matches
            .subcommand_name()
            .and_then(|name| root.find_subcommand(name))
            .unwrap_or(&root);
        e.with_flags(|setting| flags::flag_of(command, setting))
    })
}

fn dispatch(command: Command, matches: &clap::ArgMatches) -> curvipeel::Result<()> {
    match command {
        Command::Render(a) => render::run(*a, matches.subcommand_matches("render")),
        Command::Data(a) => data::run(a),
        Command::Info(a) => info::run(a),
        Command::Table2(a) => tables::run_table2(a),
        Command::Table1(a) => tables::run_table1(a),
        Command::Compare(a) => compare::run(a),
        Command::Sweep(a) => sweep::run(a),
        Command::Steps(a) => figures::run_steps(a),
        Command::Figure4(a) => figures::run_figure4(a),
        Command::Figure3(a) => figures::run_figure3(a),
        Command::Figure10(a) => figures::run_figure10(a),
        Command::ErrorVsTime(a) => error_vs_time::run(a),
        Command::Stress(a) => stress::run(a),
        Command::Index(a) => tables::run_index(a),
        Command::Trace(a) => trace::run(*a),
        Command::View(a) => view::run(*a),
        Command::Fuzz(a) => fuzz::run(a),
        Command::FitView(a) => fit_view::run(a),
    }
}
