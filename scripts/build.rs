//! Cargo build script (`build = "scripts/build.rs"`): embeds the git commit
//! the crate is built from as `CURVIPEEL_COMMIT`, which `--version` and
//! every `--stats` JSON report (`render::record`), so that a run can be
//! traced to its source.
//!
//! - `CURVIPEEL_COMMIT` in the build's environment wins (a packager who
//!   builds from a tarball and knows the commit);
//! - else `git rev-parse HEAD`, but only when the repository's top level is
//!   this crate's own folder (a tarball unpacked inside some other
//!   repository must not report that repository's commit);
//! - else "unknown": no git, no repository, a failing git. The build never
//!   fails for want of git.
//!
//! The commit is HEAD's when the crate was built; uncommitted edits are not
//! seen (the build script is re-run when HEAD or the branch it names moves,
//! not on every edit). A new commit therefore rebuilds the crate's targets
//! once, as a source change does.

use std::path::{Path, PathBuf};
use std::process::Command;

fn git(dir: &Path, args: &[&str]) -> Option<String> {
    let out = Command::new("git")
        .args(args)
        .current_dir(dir)
        .output()
        .ok()?;
    if !out.status.success() {
        return None;
    }
    let text = String::from_utf8(out.stdout).ok()?.trim().to_string();
    (!text.is_empty()).then_some(text)
}

fn rerun_if_exists(path: PathBuf) {
    // A path that does not exist would make Cargo re-run the script on
    // every build.
    if path.exists() {
        println!("cargo:rerun-if-changed={}", path.display());
    }
}

fn commit(manifest_dir: &Path) -> String {
    let top = git(manifest_dir, &["rev-parse", "--show-toplevel"]).map(PathBuf::from);
    let ours = match (
        top.as_deref().map(Path::canonicalize),
        manifest_dir.canonicalize(),
    ) {
        (Some(Ok(top)), Ok(dir)) => top == dir,
        _ => false,
    };
    if !ours {
        return "unknown".into();
    }
    let resolve = |p: String| {
        let p = PathBuf::from(p);
        if p.is_absolute() {
            p
        } else {
            manifest_dir.join(p)
        }
    };
    if let Some(git_dir) = git(manifest_dir, &["rev-parse", "--git-dir"]).map(resolve) {
        rerun_if_exists(git_dir.join("HEAD"));
        let common = git(manifest_dir, &["rev-parse", "--git-common-dir"])
            .map(resolve)
            .unwrap_or(git_dir);
        if let Some(branch) = git(manifest_dir, &["symbolic-ref", "-q", "HEAD"]) {
            rerun_if_exists(common.join(branch));
        }
        rerun_if_exists(common.join("packed-refs"));
    }
    git(manifest_dir, &["rev-parse", "HEAD"])
        .filter(|c| c.len() == 40 && c.bytes().all(|b| b.is_ascii_hexdigit()))
        .unwrap_or_else(|| "unknown".into())
}

fn main() {
    println!("cargo:rerun-if-changed=scripts/build.rs");
    println!("cargo:rerun-if-env-changed=CURVIPEEL_COMMIT");
    let commit = match std::env::var("CURVIPEEL_COMMIT") {
        Ok(c) if !c.trim().is_empty() => c.trim().to_string(),
        _ => match std::env::var_os("CARGO_MANIFEST_DIR") {
            Some(dir) => commit(Path::new(&dir)),
            None => "unknown".into(),
        },
    };
    println!("cargo:rustc-env=CURVIPEEL_COMMIT={commit}");
}
