//! The `index.md` of a whole run: every command of `scripts/reproduce.sh`
//! writes its own `index.md` (a [`report::Index`](super::report::Index),
//! links relative to its folder) into its sub-folder; [`stitch`] puts them
//! in one page, in the order given, moving each section's headings one
//! level down and its links into the sub-folder, and checks that every
//! link resolves.

use crate::error::{Error, Result};
use std::path::{Path, PathBuf};

/// Rewrites the relative link targets `](x)` of `markdown` to `](prefix/x)`.
pub fn prefix_links(markdown: &str, prefix: &str) -> String {
    let mut out = String::with_capacity(markdown.len());
    let mut rest = markdown;
    while let Some(i) = rest.find("](") {
        out.push_str(&rest[..i + 2]);
        rest = &rest[i + 2..];
        let external = rest.starts_with("http://") || rest.starts_with("https://");
        if !external {
            out.push_str(prefix);
            out.push('/');
        }
    }
    out.push_str(rest);
    out
}

/// The link targets of `markdown` (`](target)`).
pub fn links(markdown: &str) -> Vec<String> {
    markdown
        .split("](")
        .skip(1)
        .filter_map(|s| s.split_once(')').map(|(t, _)| t.to_string()))
        .collect()
}

/// Stitches `dir/<section>/index.md` for each section into `dir/index.md`.
pub fn stitch(dir: &Path, title: &str, preamble: &str, sections: &[&str]) -> Result<PathBuf> {
    let mut page = format!("# {title}\n\n{}\n", preamble.trim_end());
    for s in sections {
        let path = dir.join(s).join("index.md");
        let text = std::fs::read_to_string(&path).map_err(|e| Error::io(&path, e))?;
        let shifted: String = text
            .lines()
            .map(|l| {
                if l.starts_with('#') {
                    format!("#{l}\n")
                } else {
                    format!("{l}\n")
                }
            })
            .collect();
        page.push('\n');
        page.push_str(&prefix_links(&shifted, s));
    }
    for l in links(&page).into_iter().filter(|l| !l.starts_with("http")) {
        let target = dir.join(
            l.replace("%20", " ")
                .replace("%28", "(")
                .replace("%29", ")"),
        );
        if !target.is_file() {
            return Err(Error::format(
                target,
                "a file the index links to",
                "no such file",
            ));
        }
    }
    let out = dir.join("index.md");
    std::fs::write(&out, page).map_err(|e| Error::io(&out, e))?;
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn links_move_into_the_section_folder() {
        let md = "![a](x.png) and [CSV](t.csv) and [w](https://e.org)";
        let p = prefix_links(md, "fig");
        assert_eq!(
            p,
            "![a](fig/x.png) and [CSV](fig/t.csv) and [w](https://e.org)"
        );
        assert_eq!(links(&p), vec!["fig/x.png", "fig/t.csv", "https://e.org"]);
    }
}
