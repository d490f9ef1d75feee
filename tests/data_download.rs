//! The downloader against an HTTP server on 127.0.0.1 that each test starts
//! (tests/common/http.rs), serving small files the test writes: the right
//! bytes, wrong bytes, a body cut short, a short file, 404, a stall. Every
//! failure must leave nothing in the cache and say which file, what was
//! expected and what came; parallel fetches of one file must all succeed.

mod common;

use common::http::{Reply, TestServer};
use curvipeel::data::{DataFile, DataLookup, Remote};
use curvipeel::Error;
use sha2::{Digest, Sha256};
use std::collections::HashMap;
use std::path::Path;
use std::time::{Duration, Instant};

/// A registered file of `content`, leaked to get the registry's `'static`.
fn registered(name: &str, content: &[u8]) -> &'static DataFile {
    Box::leak(Box::new(DataFile {
        flat: Box::leak(name.to_string().into_boxed_str()),
        nested: Box::leak(format!("test/{name}").into_boxed_str()),
        bytes: content.len() as u64,
        sha256: Box::leak(format!("{:x}", Sha256::digest(content)).into_boxed_str()),
    }))
}

/// A cache lookup in a fresh folder, fetching from `server`; a read timeout
/// of 1 s (the stall test's bound: long enough for a loopback transfer of a
/// few kilobytes on a loaded machine, short enough to keep the test quick).
fn cache(test: &str, server: &TestServer) -> (DataLookup, std::path::PathBuf) {
    let dir = common::scratch_dir(test).join("cache");
    let remote = Remote {
        base_url: format!("{}/mirror", server.url()),
        timeout: Duration::from_secs(1),
    };
    (DataLookup::cache(&dir, remote), dir)
}

/// Everything in the cache folder (none when it was never made).
fn cache_contents(dir: &Path) -> Vec<String> {
    common::http::listing(dir)
}

fn content(n: usize) -> Vec<u8> {
    (0..n).map(|i| (i * 7 + i / 256) as u8).collect()
}

fn serve(name: &str, reply: Reply) -> TestServer {
    TestServer::start(HashMap::from([(format!("mirror/{name}"), reply)]))
}

#[test]
fn the_right_bytes_are_cached_once_and_read_from_the_cache_after() {
    let bytes = content(70_000);
    let file = registered("right.bin", &bytes);
    let server = serve("right.bin", Reply::Body(bytes.clone()));
    let (lookup, dir) = cache("download_right", &server);
    let path = lookup.path_of("Test", file).unwrap();
    assert_eq!(path, dir.join("right.bin"));
    assert_eq!(std::fs::read(&path).unwrap(), bytes);
    // The second lookup finds it: no request.
    assert_eq!(lookup.path_of("Test", file).unwrap(), path);
    assert_eq!(server.requests(), ["mirror/right.bin"]);
    // Nothing but the file (no temporary left behind).
    assert_eq!(cache_contents(&dir), ["right.bin"]);
}

/// The error of a failed fetch, checked to name the file and to leave the
/// cache empty.
fn failed(test: &str, name: &str, file: &'static DataFile, reply: Reply) -> Error {
    let server = serve(name, reply);
    let (lookup, dir) = cache(test, &server);
    let e = lookup.path_of("Test", file).unwrap_err();
    assert!(e.to_string().contains(name), "names the file: {e}");
    assert!(
        cache_contents(&dir).is_empty(),
        "left in the cache: {:?}",
        cache_contents(&dir)
    );
    e
}

#[test]
fn wrong_bytes_are_refused_saying_what_was_expected_and_what_came() {
    let bytes = content(5_000);
    let file = registered("wrong.bin", &bytes);
    let mut other = bytes.clone();
    other[4_000] ^= 1;
    let e = failed(
        "download_wrong",
        "wrong.bin",
        file,
        Reply::Body(other.clone()),
    );
    assert!(matches!(e, Error::DataIntegrity(_)), "{e}");
    let msg = e.to_string();
    let expected = format!("expected 5000 bytes with sha256 {}", file.sha256);
    let found = format!("found 5000 bytes with sha256 {:x}", Sha256::digest(&other));
    for part in [
        expected.as_str(),
        found.as_str(),
        "nothing is rendered from it",
    ] {
        assert!(msg.contains(part), "{part:?} missing from: {msg}");
    }
}

#[test]
fn a_short_file_is_refused() {
    let bytes = content(5_000);
    let file = registered("short.bin", &bytes);
    // A complete response, but of 3,000 bytes.
    let e = failed(
        "download_short",
        "short.bin",
        file,
        Reply::Body(bytes[..3_000].to_vec()),
    );
    assert!(matches!(e, Error::DataIntegrity(_)), "{e}");
    assert!(e.to_string().contains("found 3000 bytes"), "{e}");
}

#[test]
fn a_longer_file_is_refused_without_storing_the_rest() {
    let bytes = content(5_000);
    let file = registered("long.bin", &bytes);
    let mut longer = bytes.clone();
    longer.extend_from_slice(&content(200_000));
    let e = failed("download_long", "long.bin", file, Reply::Body(longer));
    assert!(matches!(e, Error::DataIntegrity(_)), "{e}");
    assert!(e.to_string().contains("more than that"), "{e}");
}

#[test]
fn a_cut_connection_is_reported_and_leaves_nothing() {
    let bytes = content(50_000);
    let file = registered("cut.bin", &bytes);
    let reply = Reply::Cut {
        body: bytes[..20_000].to_vec(),
        announced: bytes.len(),
    };
    let e = failed("download_cut", "cut.bin", file, reply);
    assert!(matches!(e, Error::DataUnavailable(_)), "{e}");
    assert!(e.to_string().contains("of 50000 bytes"), "{e}");
}

#[test]
fn an_http_error_is_reported_with_its_status() {
    let file = registered("missing.bin", b"x");
    let e = failed("download_404", "missing.bin", file, Reply::Status(404));
    assert!(matches!(e, Error::DataUnavailable(_)), "{e}");
    let msg = e.to_string();
    for part in [
        "HTTP 404",
        "/mirror/missing.bin",
        "--data-dir DIR",
        "$CURVIPEEL_DATA_DIR",
    ] {
        assert!(msg.contains(part), "{part:?} missing from: {msg}");
    }
}

#[test]
fn a_stalled_response_times_out() {
    let file = registered("stall.bin", &content(1_000));
    let started = Instant::now();
    let e = failed(
        "download_stall",
        "stall.bin",
        file,
        Reply::Stall { announced: 1_000 },
    );
    assert!(matches!(e, Error::DataUnavailable(_)), "{e}");
    // The read timeout is 1 s; the stall lasts 10 s. Well under the stall
    // (8 s: room for a loaded machine) shows the timeout ended it.
    assert!(
        started.elapsed() < Duration::from_secs(8),
        "the stall was not cut by the timeout: {:?}",
        started.elapsed()
    );
}

#[test]
fn no_server_is_reported_as_unavailable() {
    let file = registered("none.bin", b"x");
    let dir = common::scratch_dir("download_refused").join("cache");
    let remote = Remote {
        base_url: common::http::refusing_url(),
        timeout: Duration::from_secs(1),
    };
    let e = DataLookup::cache(&dir, remote)
        .path_of("Test", file)
        .unwrap_err();
    assert!(matches!(e, Error::DataUnavailable(_)), "{e}");
    assert!(cache_contents(&dir).is_empty());
}

#[test]
fn parallel_fetches_of_one_file_all_get_it_whole() {
    let bytes = content(300_000);
    let file = registered("parallel.bin", &bytes);
    let server = serve("parallel.bin", Reply::Body(bytes.clone()));
    let (lookup, dir) = cache("download_parallel", &server);
    let paths: Vec<_> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..8)
            .map(|_| s.spawn(|| lookup.path_of("Test", file)))
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().unwrap().unwrap())
            .collect()
    });
    assert!(paths.iter().all(|p| *p == dir.join("parallel.bin")));
    assert_eq!(std::fs::read(dir.join("parallel.bin")).unwrap(), bytes);
    assert_eq!(
        cache_contents(&dir),
        ["parallel.bin"],
        "no temporary file left"
    );
}
