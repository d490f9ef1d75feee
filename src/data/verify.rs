//! Is a file on disk the registered one? Its size first (free), then its
//! sha256 (about 10 ms for the largest file): every file is checked before
//! it is read, wherever it was found.

use super::registry::DataFile;
use crate::error::{Error, Result};
use sha2::{Digest, Sha256};
use std::fmt;
use std::path::Path;

/// What a file that is not the registered one holds instead.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Mismatch {
    /// Its size and sha256.
    Content { bytes: u64, sha256: String },
    /// More bytes than the registered size arrived (the rest was not read).
    TooLong { received: u64 },
}

impl fmt::Display for Mismatch {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Mismatch::Content { bytes, sha256 } => {
                write!(f, "{bytes} bytes with sha256 {sha256}")
            }
            Mismatch::TooLong { received } => write!(f, "more than that ({received} bytes so far)"),
        }
    }
}

/// The registry's facts as an error message states them.
pub fn expected(file: &DataFile) -> String {
    format!("{} bytes with sha256 {}", file.bytes, file.sha256)
}

/// Lowercase hex of a digest.
pub fn hex(digest: &[u8]) -> String {
    digest.iter().map(|b| format!("{b:02x}")).collect()
}

/// `Ok(None)` when the file at `path` is `file`, else what it holds.
pub fn mismatch(file: &DataFile, path: &Path) -> Result<Option<Mismatch>> {
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    let sha256 = hex(&Sha256::digest(&bytes));
    if bytes.len() as u64 == file.bytes && sha256 == file.sha256 {
        return Ok(None);
    }
    Ok(Some(Mismatch::Content {
        bytes: bytes.len() as u64,
        sha256,
    }))
}

/// The file at `path`, if it is `file`; else [`Error::DataIntegrity`]
/// naming it, what was expected and what it holds.
pub fn check(file: &DataFile, path: &Path) -> Result<()> {
    match mismatch(file, path)? {
        None => Ok(()),
        Some(found) => Err(Error::DataIntegrity(format!(
            "{}: not the registered {}: expected {}, found {found}; nothing is rendered from it \
             (remove or replace it; `curvipeel data verify` checks the cache)",
            path.display(),
            file.flat,
            expected(file)
        ))),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hex_is_lowercase_two_digits_per_byte() {
        assert_eq!(hex(&[0x00, 0x0f, 0xab]), "000fab");
    }

    #[test]
    fn a_file_is_checked_by_size_and_by_sha256() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("f.bin");
        std::fs::write(&path, b"abc").unwrap();
        // sha256("abc") from FIPS 180-2, appendix B.1.
        let abc = "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad";
        let right = DataFile {
            flat: "f.bin",
            nested: "x/f.bin",
            bytes: 3,
            sha256: abc,
        };
        assert_eq!(mismatch(&right, &path).unwrap(), None);
        assert!(check(&right, &path).is_ok());
        let wrong_size = DataFile { bytes: 4, ..right };
        assert!(mismatch(&wrong_size, &path).unwrap().is_some());
        let wrong_hash = DataFile {
            sha256: "00".repeat(32).leak(),
            ..right
        };
        let e = check(&wrong_hash, &path).unwrap_err();
        assert!(matches!(e, Error::DataIntegrity(_)));
        let msg = e.to_string();
        for part in [
            "f.bin",
            "expected 3 bytes",
            &format!("found 3 bytes with sha256 {abc}"),
        ] {
            assert!(msg.contains(part), "{part:?} missing from: {msg}");
        }
    }
}
