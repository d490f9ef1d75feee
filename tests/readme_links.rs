//! The README and docs/ stay honest: every relative link in `README.md` and
//! `docs/*.md` points to a file that exists (and, with `#anchor`, to a
//! heading of that file), and the README stays short enough for a newcomer.
//!
//! Only links are checked, not code spans: a path written as `code` is
//! prose, a link is a promise that a click lands somewhere. Links to the web
//! (http, https, mailto) are not followed (tests never use the network).
//!
//! Plain std, no GL and no data: it runs in milliseconds.

use std::collections::BTreeSet;
use std::fs;
use std::path::{Path, PathBuf};

/// The README's bound: a newcomer reads it in about ten minutes. At some
/// 25 lines a minute of prose, tables and commands, ten minutes is 250
/// lines; past that, details belong in docs/ with a link.
const README_MAX_LINES: usize = 250;

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// A markdown line with its inline code spans blanked out, so that a
/// `[x](y)` written as code is not taken for a link.
fn without_code_spans(line: &str) -> String {
    let mut out = String::with_capacity(line.len());
    let mut in_code = false;
    for c in line.chars() {
        if c == '`' {
            in_code = !in_code;
            out.push(' ');
        } else if in_code {
            out.push(' ');
        } else {
            out.push(c);
        }
    }
    out
}

/// Every link target `[text](target)` / `![alt](target)` of a markdown
/// text, with its 1-based line, outside fenced code blocks and code spans.
fn link_targets(markdown: &str) -> Vec<(usize, String)> {
    let mut found = Vec::new();
    let mut in_fence = false;
    for (n, line) in markdown.lines().enumerate() {
        if line.trim_start().starts_with("```") {
            in_fence = !in_fence;
            continue;
        }
        if in_fence {
            continue;
        }
        let line = without_code_spans(line);
        let mut rest = line.as_str();
        while let Some(at) = rest.find("](") {
            let after = &rest[at + 2..];
            let Some(end) = after.find(')') else { break };
            // `[t](target "title")`: the title is not part of the target.
            let target = after[..end].split_whitespace().next().unwrap_or("");
            if !target.is_empty() {
                found.push((n + 1, target.to_string()));
            }
            rest = &after[end..];
        }
    }
    found
}

/// GitHub's anchor of a heading: lower case, punctuation dropped (letters,
/// digits, `-`, `_` and spaces kept, any script), spaces as `-`.
fn slug(heading: &str) -> String {
    heading
        .trim()
        .to_lowercase()
        .chars()
        .filter(|c| c.is_alphanumeric() || *c == '-' || *c == '_' || *c == ' ')
        .map(|c| if c == ' ' { '-' } else { c })
        .collect()
}

/// The anchors of a markdown file's headings (outside code fences).
fn anchors(markdown: &str) -> BTreeSet<String> {
    let mut set = BTreeSet::new();
    let mut in_fence = false;
    for line in markdown.lines() {
        if line.trim_start().starts_with("```") {
            in_fence = !in_fence;
            continue;
        }
        if !in_fence && line.starts_with('#') {
            set.insert(slug(line.trim_start_matches('#')));
        }
    }
    set
}

/// What is wrong with the links of the markdown file `file` (its text
/// `markdown`): one line per link that leads nowhere.
fn broken_links(file: &Path, markdown: &str) -> Vec<String> {
    let dir = file.parent().unwrap_or(Path::new("."));
    let mut broken = Vec::new();
    for (line, target) in link_targets(markdown) {
        if target.starts_with("http://")
            || target.starts_with("https://")
            || target.starts_with("mailto:")
        {
            continue;
        }
        let (path, anchor) = match target.split_once('#') {
            Some((p, a)) => (p, Some(a)),
            None => (target.as_str(), None),
        };
        let resolved = if path.is_empty() {
            file.to_path_buf()
        } else {
            dir.join(path)
        };
        if !resolved.exists() {
            broken.push(format!(
                "{}:{line}: link to {target}: expected a file at {}, found none",
                file.display(),
                resolved.display()
            ));
            continue;
        }
        if let Some(anchor) = anchor {
            let is_markdown = resolved.extension().is_some_and(|e| e == "md");
            if is_markdown {
                let text = fs::read_to_string(&resolved).unwrap_or_default();
                if !anchors(&text).contains(anchor) {
                    broken.push(format!(
                        "{}:{line}: link to {target}: no heading of {} has the anchor #{anchor}",
                        file.display(),
                        resolved.display()
                    ));
                }
            }
        }
    }
    broken
}

/// README.md and every docs/*.md.
fn documents() -> Vec<PathBuf> {
    let root = repo();
    let mut files = vec![root.join("README.md")];
    let docs = root.join("docs");
    let entries = fs::read_dir(&docs)
        .unwrap_or_else(|e| panic!("{}: cannot list the docs folder: {e}", docs.display()));
    let mut md: Vec<PathBuf> = entries
        .map(|e| e.expect("a docs/ entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "md"))
        .collect();
    md.sort();
    assert!(
        !md.is_empty(),
        "{}: expected markdown files, found none",
        docs.display()
    );
    files.extend(md);
    files
}

#[test]
fn every_relative_link_in_readme_and_docs_resolves() {
    let mut broken = Vec::new();
    let mut checked = 0;
    for file in documents() {
        let text = fs::read_to_string(&file)
            .unwrap_or_else(|e| panic!("{}: cannot read: {e}", file.display()));
        checked += link_targets(&text).len();
        broken.extend(broken_links(&file, &text));
    }
    // The README alone links docs/ a dozen times: finding almost no link
    // means the parser broke, not that the docs are clean.
    assert!(
        checked >= 20,
        "expected at least 20 links in README.md and docs/, found {checked}"
    );
    assert!(
        broken.is_empty(),
        "links that lead nowhere:\n{}",
        broken.join("\n")
    );
}

#[test]
fn readme_is_short_enough_for_a_newcomer() {
    let path = repo().join("README.md");
    let text = fs::read_to_string(&path).expect("README.md");
    let lines = text.lines().count();
    assert!(
        lines < README_MAX_LINES,
        "{}: {lines} lines, expected under {README_MAX_LINES}; move details to docs/ and link them",
        path.display()
    );
}

/// The checker itself can fail: a page with a broken file link, a broken
/// anchor, a good link and links that are not links (code, fences, web).
#[test]
fn the_checker_reports_broken_links_and_only_those() {
    let dir = std::env::temp_dir().join(format!("readme_links_{}", std::process::id()));
    fs::create_dir_all(dir.join("docs")).unwrap();
    fs::write(
        dir.join("docs/there.md"),
        "# Title\n\n## A section, with punctuation: §3.1\n",
    )
    .unwrap();
    let page = dir.join("README.md");
    let text = "\
[good](docs/there.md) and [good anchor](docs/there.md#a-section-with-punctuation-31)
[missing](docs/not_there.md) and ![missing image](docs/none.png)
[bad anchor](docs/there.md#no-such-heading) [self](#top)
`[code](docs/code_only.md)` [web](https://example.org/x)
```
[fenced](docs/fenced.md)
```
# Top
";
    fs::write(&page, text).unwrap();
    let broken = broken_links(&page, text);
    fs::remove_dir_all(&dir).unwrap();
    let joined = broken.join("\n");
    assert_eq!(broken.len(), 3, "expected 3 broken links, found:\n{joined}");
    assert!(joined.contains("docs/not_there.md"), "{joined}");
    assert!(joined.contains("docs/none.png"), "{joined}");
    assert!(joined.contains("#no-such-heading"), "{joined}");
    assert!(
        !joined.contains("code_only") && !joined.contains("fenced"),
        "{joined}"
    );
}
