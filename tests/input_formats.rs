//! The input formats' table (`grid::formats::FORMATS`) is what the CLI
//! and the library read by: every format's file flag is a `render` flag,
//! two inputs at once are refused by the one group, an option the named
//! input does not take is refused naming the flag and the inputs that
//! take it, a file is recognised by its name's ending, and a format the
//! table holds is read by `render` through its entry (SLC, whose only
//! other way in is Neghip). Needs EGL + Mesa for the render: fails loudly
//! when missing.

mod common;

use curvipeel::grid::formats::{self, FORMATS};
use curvipeel::scene::input::{read_grid, GridInput, InputValue};
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_curvipeel");

fn render(args: &[&str]) -> (bool, String) {
    let out = Command::new(BIN)
        .arg("render")
        .args(args)
        .output()
        .expect("runs the binary");
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn every_format_is_a_render_flag_and_one_input_at_most() {
    let help = Command::new(BIN)
        .args(["render", "--help"])
        .output()
        .expect("runs the binary");
    let help = String::from_utf8_lossy(&help.stdout);
    for format in &FORMATS {
        assert!(
            help.contains(&format!("--{} <", format.file.name)),
            "render --help lacks --{}",
            format.file.name
        );
    }
    for option in formats::all_options() {
        assert!(
            help.contains(&format!("--{} <", option.name)),
            "{}",
            option.name
        );
    }
    // Two inputs: clap's group refuses them before anything is read.
    let (ok, err) = render(&["--vts", "a.vts", "--raw", "b.raw", "--dims", "2,2,2"]);
    assert!(!ok && err.contains("cannot be used with"), "{err}");
}

#[test]
fn an_option_the_input_does_not_take_names_the_flag_and_its_takers() {
    let (ok, err) = render(&["--vts", "missing.vts", "--function", "100"]);
    assert!(!ok, "{err}");
    assert!(
        err.contains("--function") && err.contains("xyz, p3d or a dataset"),
        "{err}"
    );
    // The library says the same by the setting's name.
    let input = GridInput::file("vts", "missing.vts")
        .unwrap()
        .with("function", InputValue::Number(100));
    let Err(e) = read_grid(&input) else {
        panic!("an option vts does not take was read")
    };
    let e = e.to_string();
    assert!(
        e.starts_with("function:") && !e.contains("--function"),
        "{e}"
    );
}

#[test]
fn files_are_recognised_by_their_name() {
    for (name, flag) in [
        ("grid.VTS", "vts"),
        ("dir/pieces.pvts", "pvts"),
        ("a.vtk", "vtk"),
        ("set.p3d", "p3d"),
        ("bluntfinxyz.bin", "xyz"),
        ("neghip.slc", "slc"),
    ] {
        let input = GridInput::detect(name).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(input.file.map(|(f, _)| f.file.name), Some(flag), "{name}");
    }
    let Err(e) = GridInput::detect("notes.txt") else {
        panic!("notes.txt taken for a grid")
    };
    assert!(e.to_string().contains(".vts"), "{e}");
}

/// An SLC volume (the table's seed: 5³ voxels, a zero border, RLE) read
/// through `--slc`, its entry's reader: all 5³ voxels, none stripped (the
/// one-voxel border is Neghip's, not the format's).
#[test]
fn a_format_of_the_table_renders_through_its_entry() {
    let slc = formats::by_flag("slc").expect("the SLC entry");
    let seed = (slc.fuzz[0].seeds)().remove(0);
    let dir = common::scratch_dir("input_formats_slc");
    let path = dir.join("cube.slc");
    std::fs::write(&path, seed).unwrap();
    let input = GridInput::detect(&path).unwrap();
    let (grid, _) = read_grid(&input).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(grid.node_dims(), [5, 5, 5]);
    let out = dir.join("cube.png");
    let (ok, err) = render(&[
        "--slc",
        path.to_str().unwrap(),
        "--size",
        "16",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    assert!(out.is_file());
}
