//! The top-level modules of the library import one another one way: no
//! module's code names (`crate::NAME`) a module that names it back, directly
//! or through others. Read from the sources (outside comments and
//! `#[cfg(test)]` code), so a new cycle fails here with the files that
//! close it.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The library's source folder.
fn src() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("src")
}

/// Every .rs file under `dir` (a unit-test file `tests.rs` left out).
fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs")
            && path.file_name().is_some_and(|n| n != "tests.rs")
        {
            out.push(path);
        }
    }
}

/// `text` without its `#[cfg(test)]` items (a `mod tests;` line or a
/// braced block).
fn without_tests(text: &str) -> String {
    let mut out = String::new();
    let mut rest = text;
    while let Some(at) = rest.find("#[cfg(test)]") {
        out.push_str(&rest[..at]);
        let item = &rest[at..];
        let brace = item.find('{');
        let semi = item.find(';');
        let end = match (brace, semi) {
            (_, Some(s)) if brace.is_none_or(|b| s < b) => s + 1,
            (Some(b), _) => {
                let mut depth = 0usize;
                let mut end = item.len();
                for (i, c) in item[b..].char_indices() {
                    match c {
                        '{' => depth += 1,
                        '}' => {
                            depth -= 1;
                            if depth == 0 {
                                end = b + i + 1;
                                break;
                            }
                        }
                        _ => {}
                    }
                }
                end
            }
            _ => item.len(),
        };
        rest = &item[end..];
    }
    out.push_str(rest);
    out
}

/// The top-level modules each top-level module's code names, with the
/// files that name them.
fn module_graph() -> BTreeMap<String, BTreeMap<String, BTreeSet<String>>> {
    let src = src();
    let mut tops = BTreeSet::new();
    for entry in std::fs::read_dir(&src).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_stem().unwrap().to_string_lossy().into_owned();
        if name != "lib"
            && name != "main"
            && (path.is_dir() || path.extension().is_some_and(|e| e == "rs"))
        {
            tops.insert(name);
        }
    }
    let mut graph: BTreeMap<String, BTreeMap<String, BTreeSet<String>>> = BTreeMap::new();
    for top in &tops {
        let mut files = Vec::new();
        let dir = src.join(top);
        if dir.is_dir() {
            rust_files(&dir, &mut files);
        }
        let file = src.join(format!("{top}.rs"));
        if file.exists() {
            files.push(file);
        }
        let names = graph.entry(top.clone()).or_default();
        for path in files {
            let text = without_tests(&std::fs::read_to_string(&path).unwrap());
            for line in text.lines() {
                let code = line.split("//").next().unwrap_or("");
                for (at, _) in code.match_indices("crate::") {
                    let name: String = code[at + 7..]
                        .chars()
                        .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                        .collect();
                    if &name != top && tops.contains(&name) {
                        let shown = path.strip_prefix(&src).unwrap().display().to_string();
                        names.entry(name).or_default().insert(shown);
                    }
                }
            }
        }
    }
    graph
}

#[test]
fn top_level_modules_import_one_another_one_way() {
    let graph = module_graph();
    // The graph must hold the arrows this test is about, or it read nothing.
    assert!(
        graph["render"].contains_key("peel") && graph["scene"].contains_key("published"),
        "the module graph was not read: {graph:?}"
    );
    // Depth-first search; a back edge closes a cycle.
    fn visit(
        node: &str,
        graph: &BTreeMap<String, BTreeMap<String, BTreeSet<String>>>,
        path: &mut Vec<String>,
        done: &mut BTreeSet<String>,
        cycles: &mut Vec<String>,
    ) {
        if done.contains(node) {
            return;
        }
        if let Some(at) = path.iter().position(|n| n == node) {
            let mut cycle = path[at..].to_vec();
            cycle.push(node.to_string());
            let files: Vec<String> = cycle
                .windows(2)
                .map(|w| format!("{} -> {} in {:?}", w[0], w[1], graph[&w[0]][&w[1]]))
                .collect();
            cycles.push(files.join("; "));
            return;
        }
        path.push(node.to_string());
        for next in graph[node].keys() {
            visit(next, graph, path, done, cycles);
        }
        path.pop();
        done.insert(node.to_string());
    }
    let mut cycles = Vec::new();
    let mut done = BTreeSet::new();
    for node in graph.keys() {
        visit(node, &graph, &mut Vec::new(), &mut done, &mut cycles);
    }
    assert!(
        cycles.is_empty(),
        "import cycles between top-level modules:\n{}",
        cycles.join("\n")
    );
}

/// The stripping of test code works on the forms the sources use (else the
/// graph above would count test-only imports).
#[test]
fn test_code_is_left_out_of_the_graph() {
    let text = "use crate::a;\n#[cfg(test)]\nmod tests {\n    use crate::b;\n    fn f() { }\n}\n#[cfg(test)]\nmod more;\nuse crate::c;\n";
    let kept = without_tests(text);
    assert!(
        kept.contains("crate::a") && kept.contains("crate::c"),
        "{kept}"
    );
    assert!(
        !kept.contains("crate::b") && !kept.contains("mod more"),
        "{kept}"
    );
}

/// `text` with its `//` comments (doc comments too) removed, line by line.
fn without_comments(text: &str) -> String {
    text.lines()
        .map(|l| l.split("//").next().unwrap_or(""))
        .collect::<Vec<_>>()
        .join("\n")
}

/// The first path segments named after each `prefix` in `code`: `a` of
/// `prefix a::b`, and `a`, `b` of `prefix {a::x, b}` (a use tree's group).
fn names_after(code: &str, prefix: &str) -> Vec<String> {
    let ident = |s: &str| -> String {
        s.chars()
            .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
            .collect()
    };
    let mut out = Vec::new();
    for (at, _) in code.match_indices(prefix) {
        // `super::super::x` seen from `super::`: not this prefix's name.
        if code[..at].ends_with("super::") {
            continue;
        }
        let rest = code[at + prefix.len()..].trim_start();
        if let Some(group) = rest.strip_prefix('{') {
            // Top-level items of the group: split at commas of depth 0.
            let mut depth = 0usize;
            let mut item_start = 0;
            for (i, c) in group.char_indices() {
                match c {
                    '{' => depth += 1,
                    '}' if depth == 0 => {
                        out.push(ident(group[item_start..i].trim_start()));
                        break;
                    }
                    '}' => depth -= 1,
                    ',' if depth == 0 => {
                        out.push(ident(group[item_start..i].trim_start()));
                        item_start = i + 1;
                    }
                    _ => {}
                }
            }
        } else {
            out.push(ident(rest));
        }
    }
    out.retain(|n| !n.is_empty() && n != "super");
    out
}

/// The files of `src/peel` (and `repairs/` as one) import one another one
/// way, as `peel/mod.rs`'s module doc lists the layers: a file names a
/// sibling through `super::` or `crate::peel::`; a name that is no sibling
/// (a re-export) is an arrow to `peel/mod.rs`.
#[test]
fn the_files_of_peel_import_one_another_one_way() {
    let peel = src().join("peel");
    let mut nodes = BTreeSet::new();
    for entry in std::fs::read_dir(&peel).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_stem().unwrap().to_string_lossy().into_owned();
        if path.is_dir() || path.extension().is_some_and(|e| e == "rs") {
            nodes.insert(name);
        }
    }
    let mut graph: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    let mut files = Vec::new();
    rust_files(&peel, &mut files);
    for path in files {
        let in_repairs = path.parent().unwrap().ends_with("repairs");
        let node = if in_repairs {
            "repairs".to_string()
        } else {
            path.file_stem().unwrap().to_string_lossy().into_owned()
        };
        let code = without_comments(&without_tests(&std::fs::read_to_string(&path).unwrap()));
        let mut named = names_after(&code, "crate::peel::");
        named.extend(names_after(
            &code,
            if in_repairs {
                "super::super::"
            } else {
                "super::"
            },
        ));
        let arrows = graph.entry(node.clone()).or_default();
        for name in named {
            let target = if nodes.contains(&name) {
                name
            } else {
                "mod".to_string()
            };
            if target != node {
                arrows.insert(target);
            }
        }
    }
    // It read the arrows it is about: the core uses the rule and the repairs.
    assert!(
        graph["core"].contains("rule") && graph["core"].contains("repairs"),
        "the peel graph was not read: {graph:?}"
    );
    // Kahn's algorithm: whatever is left after peeling off the files that
    // import nothing left is on a cycle.
    let mut left: BTreeMap<String, BTreeSet<String>> = graph.clone();
    loop {
        let free: Vec<String> = left
            .iter()
            .filter(|(_, to)| to.iter().all(|t| !left.contains_key(t)))
            .map(|(n, _)| n.clone())
            .collect();
        if free.is_empty() {
            break;
        }
        for n in free {
            left.remove(&n);
        }
    }
    assert!(
        left.is_empty(),
        "files of src/peel on an import cycle (file -> files it names): {left:?}"
    );
}

/// The use-tree reading finds names in groups and paths, not in `super::super`.
#[test]
fn use_trees_are_read_by_their_first_segments() {
    let code = "use super::{geometry::{A, B}, rays::Rays, state};\nuse super::rule;\nlet x = super::super::core::f();";
    assert_eq!(
        names_after(code, "super::"),
        vec!["geometry", "rays", "state", "rule"]
    );
    assert_eq!(names_after(code, "super::super::"), vec!["core"]);
}
