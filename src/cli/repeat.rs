//! `render --repeat STATS.json [--out FILE] [--stats FILE]`: the run a
//! `--stats` JSON records, rendered again. Its options (every flag of the
//! recorded run, defaults included) become the command line again; its
//! inputs must still be the files it read (sha256); the frame is rendered
//! and its image bits and counts compared with the record
//! (`render::record`). Exit status 1 when they differ, and a clear error
//! naming the file when the stats file is not one, or an input changed.
//!
//! Also here: the record's `options` from clap's matches ([`options_of`]),
//! which a repeat turns back into flags ([`argv_of`]).

use super::render::{job_of, report, RenderArgs};
use clap::parser::ValueSource;
use clap::{ArgAction, ArgMatches, Args, FromArgMatches};
use curvipeel::render::record::{self, required};
use curvipeel::render::{self as job_runner};
use curvipeel::{Error, Result};
use serde_json::{Map, Value};
use std::collections::BTreeMap;
use std::path::Path;

/// Every option's value by its long name, and the names given on the
/// command line.
pub type Options = (BTreeMap<String, Value>, Vec<String>);

/// Flags that name where the run writes, not what it renders: a repeat
/// takes its own.
const OUTPUTS: [&str; 4] = ["out", "stats", "diff", "repeat"];

/// `render`'s arguments as clap defines them (for their long names and
/// kinds).
fn render_command() -> clap::Command {
    RenderArgs::augment_args(clap::Command::new("render")).no_binary_name(true)
}

/// Every `render` option in `matches` by its long name: a flag as true or
/// false, a value as its text (a path made absolute, so a repeat from
/// another folder reads the same file), several values as a list, null
/// where unset.
pub fn options_of(matches: Option<&ArgMatches>) -> Options {
    let Some(m) = matches else {
        return Default::default();
    };
    let (mut options, mut given) = (BTreeMap::new(), Vec::new());
    let command = render_command();
    for arg in command.get_arguments() {
        let (id, Some(long)) = (arg.get_id().as_str(), arg.get_long()) else {
            continue;
        };
        if id == "help" {
            continue;
        }
        let value = match arg.get_action() {
            ArgAction::SetTrue => Value::Bool(m.get_flag(id)),
            _ => {
                let is_path = arg.get_value_parser().type_id()
                    == std::any::TypeId::of::<std::path::PathBuf>();
                let texts: Vec<String> = m
                    .get_raw(id)
                    .into_iter()
                    .flatten()
                    .map(|raw| match is_path {
                        true => std::path::absolute(raw)
                            .map_or_else(
                                |_| raw.to_string_lossy(),
                                |p| p.to_string_lossy().into_owned().into(),
                            )
                            .into_owned(),
                        false => raw.to_string_lossy().into_owned(),
                    })
                    .collect();
                match texts.len() {
                    0 => Value::Null,
                    1 => Value::String(texts[0].clone()),
                    _ => Value::Array(texts.into_iter().map(Value::String).collect()),
                }
            }
        };
        if m.value_source(id) == Some(ValueSource::CommandLine) {
            given.push(long.to_string());
        }
        options.insert(long.to_string(), value);
    }
    (options, given)
}

/// The command line a record's `options` stand for (outputs left out,
/// each value as `--flag=value`, so that negative numbers stay values).
pub fn argv_of(options: &Map<String, Value>, path: &Path) -> Result<Vec<String>> {
    let mut argv = Vec::new();
    for (long, value) in options {
        if OUTPUTS.contains(&long.replace('-', "_").as_str()) {
            continue;
        }
        match value {
            Value::Null | Value::Bool(false) => {}
            Value::Bool(true) => argv.push(format!("--{long}")),
            Value::String(s) => argv.push(format!("--{long}={s}")),
            Value::Array(values) => {
                for v in values {
                    let s = v.as_str().ok_or_else(|| bad_option(path, long, value))?;
                    argv.push(format!("--{long}={s}"));
                }
            }
            other => return Err(bad_option(path, long, other)),
        }
    }
    Ok(argv)
}

fn bad_option(path: &Path, long: &str, value: &Value) -> Error {
    Error::format(
        path,
        format!("`options.{long}`: true, false, null, a string or a list of strings"),
        value.to_string(),
    )
}

/// Renders the run recorded in `path` again and compares.
pub fn run(path: &Path, args: &RenderArgs, matches: Option<&ArgMatches>) -> Result<()> {
    // Only the outputs go beside --repeat: everything else is the record's.
    if let Some(m) = matches {
        let command = render_command();
        for arg in command.get_arguments() {
            let id = arg.get_id().as_str();
            if !OUTPUTS.contains(&id) && m.value_source(id) == Some(ValueSource::CommandLine) {
                return Err(Error::argument(
                    "--repeat",
                    "only --out and --stats beside it (the options come from the stats file)",
                    format!("--{}", arg.get_long().unwrap_or(id)),
                ));
            }
        }
    }
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    let recorded: Value = serde_json::from_str(&text).map_err(|e| {
        Error::format(
            path,
            "a `curvipeel render --stats` JSON",
            format!("not JSON: {e}"),
        )
    })?;
    let options = required(&recorded, "options", path)?
        .as_object()
        .ok_or_else(|| Error::format(path, "`options`: an object", "another value"))?;
    let mut argv = argv_of(options, path)?;
    // The rasteriser that drew, where the run did not name one (the driver
    // EGL gave it): the repeat asks for that one.
    let drew = recorded
        .get("gl")
        .and_then(|gl| gl.get("rasterizer"))
        .and_then(Value::as_str);
    if let (Value::Null, Some(r)) = (&options.get("rasterizer").unwrap_or(&Value::Null), drew) {
        argv.push(format!("--rasterizer={r}"));
    }
    let again = render_command().try_get_matches_from(&argv).map_err(|e| {
        Error::format(
            path,
            "options that `curvipeel render` accepts",
            format!("{argv:?}: {}", e.render()),
        )
    })?;
    let repeat_args = RenderArgs::from_arg_matches(&again)
        .map_err(|e| Error::format(path, "options of `render`", e.to_string()))?;
    let (job, row) = job_of(&repeat_args)?;
    record::check_inputs(
        &recorded,
        &record::input_files(&job.input, &job.view)?,
        path,
    )?;
    let outcome = job_runner::run(&job)?;
    let now = report(
        &repeat_args,
        &job,
        &outcome,
        row,
        args.out_given(matches),
        args.stats_path(),
        options_of(Some(&again)),
    )?;
    let c = record::compare(&recorded, &now, path)?;
    let gl = |v: &Value| {
        v.get("gl")
            .and_then(|g| {
                Some(format!(
                    "{}, {}",
                    g.get("renderer")?.as_str()?,
                    g.get("version")?.as_str()?
                ))
            })
            .unwrap_or_else(|| "no GL (the CPU reference)".into())
    };
    let commit = |v: &Value| {
        v.get("curvipeel")
            .and_then(|c| c.get("commit"))
            .and_then(Value::as_str)
            .unwrap_or("?")
            .to_string()
    };
    println!("\nrepeat of        {}", path.display());
    println!(
        "recorded         commit {}, {}",
        commit(&recorded),
        gl(&recorded)
    );
    println!("repeated         commit {}, {}", commit(&now), gl(&now));
    match c.recorded_sha256 == c.sha256 {
        true => println!("image bits       the same (sha256 {})", c.sha256),
        false => println!(
            "image bits       DIFFER: sha256 {} recorded, {} now",
            c.recorded_sha256, c.sha256
        ),
    }
    match c.differing.is_empty() {
        true => println!(
            "counts           the same ({} counts: {})",
            record::COUNTS.len(),
            record::COUNTS.join(", ")
        ),
        false => {
            for (k, r, n) in &c.differing {
                println!("counts           DIFFER: {k} {r} recorded, {n} now");
            }
        }
    }
    if c.same() {
        return Ok(());
    }
    let mut what: Vec<String> = Vec::new();
    if c.recorded_sha256 != c.sha256 {
        what.push("the image bits".into());
    }
    what.extend(
        c.differing
            .iter()
            .map(|(k, r, n)| format!("{k} {r} recorded, {n} now")),
    );
    Err(Error::Other(format!(
        "the repeat of {} differs from its record: {}",
        path.display(),
        what.join("; ")
    )))
}
