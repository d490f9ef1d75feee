//! Runs that can be repeated: every `render --stats` JSON holds what repeats
//! the run (`render::record`: inputs with their sha256, camera, transfer
//! function, size, every option, the GL driver, the crate's version and
//! commit, the image's sha256), and `render --repeat STATS.json` renders it
//! again and says whether the image bits and counts are the same, exiting
//! 1 when they are not, or when the stats file is not one or an input
//! changed.
//!
//! Needs EGL + Mesa and the data (tests/common): fails loudly without.

mod common;

use serde_json::Value;
use sha2::{Digest, Sha256};
use std::path::Path;
use std::process::{Command, Output};

fn curvipeel(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_curvipeel"))
        .args(args)
        .env("CURVIPEEL_DATA_DIR", common::data_dir())
        .output()
        .expect("run curvipeel")
}

fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

fn json(path: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn sha256_of(path: &Path) -> String {
    Sha256::digest(std::fs::read(path).unwrap())
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// The keys a script finds, their values checked against independent
/// truth where there is one: the data files' sha256 against the registry
/// (`curvipeel::data`, the checksums of reference/data/PROVENANCE.md), the
/// PNG's against the file written, the camera file's against its bytes.
#[test]
fn stats_hold_what_repeats_the_run() {
    let dir = common::scratch_dir("render_repeat_keys");
    let (png, stats) = (dir.join("a.png"), dir.join("a.json"));
    let camera = Path::new(env!("CARGO_MANIFEST_DIR")).join("reference/views/a_bluntfin.json");
    let o = curvipeel(&[
        "render",
        "--dataset",
        "bluntfin",
        "--camera",
        camera.to_str().unwrap(),
        "--azimuth",
        "-3",
        "--size",
        "64x48",
        "--out",
        png.to_str().unwrap(),
        "--stats",
        stats.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let s = json(&stats);
    // The old keys stay.
    for key in [
        "iterations",
        "rendered_cells",
        "rays",
        "total_s",
        "loop_end",
        "width",
    ] {
        assert!(s.get(key).is_some(), "{key} missing");
    }
    let inputs = s["inputs"].as_array().unwrap();
    let registry = curvipeel::grid::datasets::Dataset::BluntFin.files();
    for f in registry {
        let found = inputs
            .iter()
            .find(|i| i["path"].as_str().unwrap().ends_with(f.flat))
            .unwrap_or_else(|| panic!("{} not in {inputs:?}", f.flat));
        assert_eq!(found["sha256"], f.sha256);
        assert_eq!(found["bytes"], f.bytes);
    }
    let cam = inputs.iter().find(|i| i["role"] == "--camera").unwrap();
    assert_eq!(cam["sha256"], sha256_of(&camera));
    assert_eq!(s["image"]["png_sha256"], sha256_of(&png));
    assert_eq!(s["image"]["sha256"].as_str().unwrap().len(), 64);
    assert_eq!(s["size"], serde_json::json!([64, 48]));
    assert_eq!(s["options"]["azimuth"], "-3");
    assert_eq!(s["options"]["depth"], "24", "defaults are recorded too");
    assert!(s["options_given"]
        .as_array()
        .unwrap()
        .contains(&Value::from("azimuth")));
    // The camera after the turn: not the file's position any more.
    let file: Value = serde_json::from_str(&std::fs::read_to_string(&camera).unwrap()).unwrap();
    assert_ne!(s["camera"]["position"], file["position"]);
    assert!(
        s["transfer_function"]["rgb_points"]
            .as_array()
            .unwrap()
            .len()
            >= 2
    );
    for key in ["vendor", "renderer", "version"] {
        assert!(!s["gl"][key].as_str().unwrap().is_empty(), "gl.{key}");
    }
    assert_eq!(s["curvipeel"]["version"], env!("CARGO_PKG_VERSION"));
    let commit = s["curvipeel"]["commit"].as_str().unwrap();
    assert!(commit == "unknown" || commit.len() == 40, "{commit}");
}

/// A repeat of a recorded run gives the same bits and counts (exit 0);
/// one whose record says otherwise exits 1 naming what differs; a changed
/// input, a file that is not a stats file, and a flag beside --repeat are
/// errors that name the file or the flag.
#[test]
fn a_repeat_says_whether_bits_and_counts_are_the_same() {
    let dir = common::scratch_dir("render_repeat_again");
    let (png, stats) = (dir.join("r.png"), dir.join("r.json"));
    // A transfer function file of the user's, so that changing it can be seen.
    let tf = dir.join("tf.json");
    std::fs::copy(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("reference/tf/bluntfin.json"),
        &tf,
    )
    .unwrap();
    let o = curvipeel(&[
        "render",
        "--tf",
        tf.to_str().unwrap(),
        "--size",
        "96",
        "--out",
        png.to_str().unwrap(),
        "--stats",
        stats.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));

    let again = dir.join("again.png");
    let o = curvipeel(&[
        "render",
        "--repeat",
        stats.to_str().unwrap(),
        "--out",
        again.to_str().unwrap(),
    ]);
    let t = text(&o);
    assert!(o.status.success(), "{t}");
    assert!(t.contains("image bits       the same"), "{t}");
    assert!(t.contains("counts           the same"), "{t}");
    assert_eq!(sha256_of(&png), sha256_of(&again));

    // A record whose count and image differ from what is rendered now.
    let mut s = json(&stats);
    s["iterations"] = (s["iterations"].as_u64().unwrap() + 1).into();
    let edited = dir.join("edited.json");
    std::fs::write(&edited, s.to_string()).unwrap();
    let o = curvipeel(&["render", "--repeat", edited.to_str().unwrap()]);
    let t = text(&o);
    assert!(!o.status.success(), "{t}");
    assert!(t.contains("DIFFER: iterations"), "{t}");
    assert!(t.contains("edited.json"), "{t}");

    // An input that changed since.
    std::fs::write(&tf, std::fs::read_to_string(&tf).unwrap() + "\n").unwrap();
    let o = curvipeel(&["render", "--repeat", stats.to_str().unwrap()]);
    let t = text(&o);
    assert!(!o.status.success(), "{t}");
    assert!(
        t.contains("tf.json") && t.contains("the file changed"),
        "{t}"
    );

    // Not a stats file, not JSON, a flag beside --repeat.
    let bad = dir.join("bad.json");
    std::fs::write(&bad, "{\"iterations\": 3}").unwrap();
    let o = curvipeel(&["render", "--repeat", bad.to_str().unwrap()]);
    assert!(!o.status.success());
    assert!(
        text(&o).contains("bad.json") && text(&o).contains("options"),
        "{}",
        text(&o)
    );
    std::fs::write(&bad, "not json").unwrap();
    let o = curvipeel(&["render", "--repeat", bad.to_str().unwrap()]);
    assert!(!o.status.success() && text(&o).contains("bad.json"));
    let o = curvipeel(&[
        "render",
        "--repeat",
        stats.to_str().unwrap(),
        "--size",
        "64",
    ]);
    assert!(
        !o.status.success() && text(&o).contains("--size"),
        "{}",
        text(&o)
    );
}
