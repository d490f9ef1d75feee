//! The data lookup as a newcomer meets it, through the binary: an empty
//! user cache (`XDG_CACHE_HOME` in a scratch folder), no data folder, and
//! `CURVIPEEL_DATA_URL` at a loopback server (tests/common/http.rs)
//! serving the five files, wrong bytes, or nothing at all. Needs EGL + Mesa
//! (the renders) and the data (served from wherever the lookup finds it):
//! fails loudly when missing.

mod common;

use common::http::{Reply, TestServer};
use curvipeel::grid::datasets::Dataset;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The binary with an empty cache under `home` and downloads from `url`.
fn curvipeel(home: &Path, url: &str, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_curvipeel"))
        .args(args)
        .current_dir(home)
        .env_remove("CURVIPEEL_DATA_DIR")
        .env("XDG_CACHE_HOME", home.join("xdg-cache"))
        .env("CURVIPEEL_DATA_URL", url)
        .output()
        .expect("runs the binary")
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

fn cache_of(home: &Path) -> PathBuf {
    home.join("xdg-cache/curvipeel/data")
}

fn cached(home: &Path) -> Vec<String> {
    common::http::listing(&cache_of(home))
}

fn all_files_server() -> TestServer {
    let files: Vec<(&str, PathBuf)> = Dataset::all()
        .into_iter()
        .flat_map(|d| {
            d.files()
                .iter()
                .map(move |f| (f.flat, common::data_file(d, f.flat)))
        })
        .collect();
    TestServer::serving_files(files)
}

#[test]
fn render_downloads_blunt_fin_on_first_use_and_nothing_after() {
    let home = common::scratch_dir("data_cli_first_use");
    let server = all_files_server();
    // 64²: this test is about the data, not the frame.
    let args = ["render", "--size", "64", "--out", "a.png"];
    let first = curvipeel(&home, &server.url(), &args);
    assert!(first.status.success(), "{}", text(&first.stderr));
    assert!(
        text(&first.stdout).contains("grid             Blunt Fin"),
        "{}",
        text(&first.stdout)
    );
    // Only Blunt Fin's two files (1.3 MB), each once.
    let mut asked = server.requests();
    asked.sort();
    assert_eq!(asked, ["bluntfinq.bin", "bluntfinxyz.bin"]);
    assert_eq!(cached(&home), ["bluntfinq.bin", "bluntfinxyz.bin"]);
    let second = curvipeel(&home, &server.url(), &args);
    assert!(second.status.success(), "{}", text(&second.stderr));
    assert_eq!(
        server.requests().len(),
        2,
        "the second run downloads nothing"
    );
    assert!(home.join("a.png").is_file(), "the image was written");
}

#[test]
fn render_without_reachable_data_renders_the_stand_in_and_says_so_first() {
    let home = common::scratch_dir("data_cli_offline");
    let out = curvipeel(
        &home,
        &common::http::refusing_url(),
        &["render", "--size", "64", "--out", "c.png"],
    );
    assert!(
        out.status.success(),
        "exit 0 with the stand-in: {}",
        text(&out.stderr)
    );
    let stdout = text(&out.stdout);
    let first = stdout.lines().next().unwrap_or_default();
    for part in [
        "NOTICE: rendering the synthetic Delta Wing stand-in",
        "curvipeel data fetch bluntfin",
        "--data-dir DIR",
        "CURVIPEEL_DATA_DIR",
    ] {
        assert!(
            first.contains(part),
            "{part:?} missing from the first line: {first}"
        );
    }
    assert!(stdout.contains("Delta Wing"), "{stdout}");
    assert!(home.join("c.png").is_file());
    assert!(cached(&home).is_empty());
}

#[test]
fn a_download_that_fails_its_checksum_is_never_rendered_from() {
    let home = common::scratch_dir("data_cli_wrong");
    let mut wrong = std::fs::read(common::data_file(Dataset::BluntFin, "bluntfinxyz.bin")).unwrap();
    wrong[1000] ^= 0xff;
    let server = TestServer::start(HashMap::from([(
        "bluntfinxyz.bin".to_string(),
        Reply::Body(wrong),
    )]));
    let out = curvipeel(
        &home,
        &server.url(),
        &["render", "--size", "64", "--out", "x.png"],
    );
    assert_eq!(out.status.code(), Some(1), "{}", text(&out.stdout));
    let stderr = text(&out.stderr);
    for part in [
        "bluntfinxyz.bin",
        "expected 491532 bytes with sha256 b0748b06",
        "found 491532 bytes with sha256",
    ] {
        assert!(stderr.contains(part), "{part:?} missing from: {stderr}");
    }
    assert!(!home.join("x.png").exists(), "nothing rendered");
    assert!(
        cached(&home).is_empty(),
        "nothing cached: {:?}",
        cached(&home)
    );
}

#[test]
fn other_commands_stop_without_the_data_naming_the_three_ways() {
    let home = common::scratch_dir("data_cli_table2_offline");
    let out = curvipeel(&home, &common::http::refusing_url(), &["table2"]);
    assert_eq!(out.status.code(), Some(1));
    let stderr = text(&out.stderr);
    for part in [
        "bluntfinxyz.bin",
        "--data-dir DIR",
        "$CURVIPEEL_DATA_DIR",
        "~/.cache/curvipeel/data",
    ] {
        assert!(stderr.contains(part), "{part:?} missing from: {stderr}");
    }
}

#[test]
fn data_path_list_fetch_and_verify() {
    let home = common::scratch_dir("data_cli_subcommands");
    let server = all_files_server();
    let run = |args: &[&str]| curvipeel(&home, &server.url(), args);
    let path = run(&["data", "path"]);
    assert_eq!(text(&path.stdout).trim(), cache_of(&home).to_string_lossy());
    let list = text(&run(&["data", "list"]).stdout);
    assert_eq!(list.matches("not here").count(), 5, "{list}");
    assert!(
        list.contains(&format!("{}/postq.bin", server.url())),
        "{list}"
    );
    let fetch = run(&["data", "fetch", "post"]);
    assert!(fetch.status.success(), "{}", text(&fetch.stderr));
    assert_eq!(cached(&home), ["postq.bin", "postxyz.bin"]);
    let verify = run(&["data", "verify"]);
    assert!(verify.status.success());
    let report = text(&verify.stdout);
    assert_eq!(
        (
            report.matches(" ok").count(),
            report.matches("not here").count()
        ),
        (2, 3),
        "{report}"
    );
    // A cached file changed behind the tool's back: verify fails, naming it.
    let q = cache_of(&home).join("postq.bin");
    let mut bytes = std::fs::read(&q).unwrap();
    bytes[0] ^= 1;
    std::fs::write(&q, bytes).unwrap();
    let verify = run(&["data", "verify"]);
    assert_eq!(verify.status.code(), Some(1));
    assert!(
        text(&verify.stderr).contains("postq.bin"),
        "{}",
        text(&verify.stderr)
    );
    // A name the registry does not know.
    let bad = run(&["data", "fetch", "deltawing"]);
    assert_eq!(bad.status.code(), Some(1));
    assert!(text(&bad.stderr).contains("\"deltawing\""));
}
