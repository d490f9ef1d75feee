//! Fetching one registered file into the cache: streamed into a temporary
//! file beside its final place, hashed on the way, and renamed into place
//! only when its size and sha256 are the registry's. Whatever goes wrong
//! (an HTTP error, a stall, a cut connection, a short or wrong file), the
//! temporary file is removed and nothing is left in the cache.
//!
//! Two processes (parallel tests) that want the same file at once each
//! write their own uniquely named temporary file; the rename is atomic, and
//! both renames put the same verified bytes in place.

use super::registry::DataFile;
use super::remote::Remote;
use super::verify::{hex, Mismatch};
use crate::error::{Error, Result};
use indicatif::{ProgressBar, ProgressStyle};
use sha2::{Digest, Sha256};
use std::io::{Read, Write};
use std::path::{Path, PathBuf};

/// Downloads `file` from `remote` into `cache_dir` (created if needed) and
/// returns its path there.
///
/// Errors: [`Error::DataUnavailable`] when the file could not be had (no
/// connection, an HTTP status other than 200, a timeout, a connection cut
/// before the announced length), [`Error::DataIntegrity`] when a complete
/// response is not the registered file (size or sha256).
pub fn fetch_into(file: &DataFile, remote: &Remote, cache_dir: &Path) -> Result<PathBuf> {
    let url = file.url(&remote.base_url);
    let unavailable = |why: String| {
        Error::DataUnavailable(format!(
            "{}: could not download it from {url}: {why}; nothing was written to the cache {}",
            file.flat,
            cache_dir.display()
        ))
    };
    let agent = ureq::AgentBuilder::new()
        .timeout_connect(remote.timeout)
        .timeout_read(remote.timeout)
        .build();
    let response = agent.get(&url).call().map_err(|e| match e {
        ureq::Error::Status(code, r) => unavailable(format!("HTTP {code} {}", r.status_text())),
        ureq::Error::Transport(t) => unavailable(t.to_string()),
    })?;

    std::fs::create_dir_all(cache_dir).map_err(|e| Error::io(cache_dir, e))?;
    // A unique name in the cache folder itself, so that the rename below
    // stays on one file system and is atomic; removed on drop if not kept.
    let mut part = tempfile::Builder::new()
        .prefix(&format!(".{}.", file.flat))
        .suffix(".part")
        .tempfile_in(cache_dir)
        .map_err(|e| Error::io(cache_dir, e))?;

    let progress = progress_bar(file);
    let mut body = response.into_reader();
    let mut hasher = Sha256::new();
    let mut received: u64 = 0;
    let mut chunk = vec![0u8; 64 * 1024];
    loop {
        let n = match body.read(&mut chunk) {
            Ok(0) => break,
            Ok(n) => n,
            Err(e) => {
                progress.abandon();
                return Err(unavailable(format!(
                    "the transfer broke off after {received} of {} bytes ({e})",
                    file.bytes
                )));
            }
        };
        received += n as u64;
        // Never store more than the registered size: a server sending more
        // is sending another file.
        if received > file.bytes {
            progress.abandon();
            return Err(integrity(
                file,
                &url,
                cache_dir,
                Mismatch::TooLong { received },
            ));
        }
        hasher.update(&chunk[..n]);
        part.write_all(&chunk[..n])
            .map_err(|e| Error::io(part.path(), e))?;
        progress.set_position(received);
    }
    progress.finish_and_clear();
    let sha256 = hex(&hasher.finalize());
    if received != file.bytes || sha256 != file.sha256 {
        return Err(integrity(
            file,
            &url,
            cache_dir,
            Mismatch::Content {
                bytes: received,
                sha256,
            },
        ));
    }
    part.as_file()
        .sync_all()
        .map_err(|e| Error::io(part.path(), e))?;
    let dest = cache_dir.join(file.flat);
    part.persist(&dest).map_err(|e| Error::io(&dest, e.error))?;
    Ok(dest)
}

fn integrity(file: &DataFile, url: &str, cache_dir: &Path, found: Mismatch) -> Error {
    Error::DataIntegrity(format!(
        "{}: the file downloaded from {url} is not the registered one: expected {}, found {}; \
         it was not kept (nothing was written to the cache {}), and nothing is rendered from it",
        file.flat,
        super::verify::expected(file),
        found,
        cache_dir.display()
    ))
}

/// A progress bar in bytes on standard error (indicatif draws nothing when
/// standard error is not a terminal), after one line that says what comes.
fn progress_bar(file: &DataFile) -> ProgressBar {
    eprintln!(
        "curvipeel: downloading {} ({} bytes, first use)",
        file.flat, file.bytes
    );
    let bar = ProgressBar::new(file.bytes);
    bar.set_style(
        ProgressStyle::with_template("  {msg} [{bar:30}] {bytes}/{total_bytes} {bytes_per_sec}")
            .expect("a valid progress template")
            .progress_chars("=> "),
    );
    bar.set_message(file.flat);
    bar
}
