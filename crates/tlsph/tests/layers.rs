//! The crate's modules stand in the layers that ARCHITECTURE.md lists ("Layers"), and none
//! imports another in a circle: every `crate::` path in the library's source (outside its
//! `#[cfg(test)]` modules, which may use the whole crate as the integration tests do) names a
//! module of its own layer or of a layer below, and the files' imports form no cycle.
//!
//! The layers are read from ARCHITECTURE.md itself, so the document and the check cannot
//! drift apart: a module missing from the table, or a table row naming no module, fails.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

fn src() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("src")
}

/// The layers of ARCHITECTURE.md: the rows `| n | name | `module`, `module`, ... |` of the
/// table under "## Layers", as module -> layer.
fn layers() -> BTreeMap<String, usize> {
    let doc = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../ARCHITECTURE.md");
    let text = std::fs::read_to_string(&doc).expect("ARCHITECTURE.md");
    let section = text
        .split("\n## Layers")
        .nth(1)
        .expect("ARCHITECTURE.md has a section `## Layers`");
    let section = section.split("\n## ").next().unwrap_or(section);
    let mut out = BTreeMap::new();
    for line in section.lines().filter(|l| l.starts_with('|')) {
        let cells: Vec<&str> = line.split('|').map(str::trim).collect();
        let Some(layer) = cells.get(1).and_then(|c| c.parse::<usize>().ok()) else {
            continue;
        };
        let modules = cells.get(3).copied().unwrap_or("");
        for m in modules.split(',') {
            let m = m.trim().trim_matches('`');
            if !m.is_empty() {
                assert!(
                    out.insert(m.to_string(), layer).is_none(),
                    "`{m}` stands in two layers of ARCHITECTURE.md"
                );
            }
        }
    }
    assert!(!out.is_empty(), "no layer rows in ARCHITECTURE.md");
    out
}

/// Every `.rs` file under `dir`, recursively.
fn files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).expect("a source directory") {
        let path = entry.expect("an entry").path();
        if path.is_dir() {
            files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// The source without its `#[cfg(test)]` items (a brace-matched block after the attribute),
/// its comments and its string literals.
fn code(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut chars = text.char_indices().peekable();
    while let Some((at, c)) = chars.next() {
        if c == '/' && text[at..].starts_with("//") {
            while chars.peek().is_some_and(|&(_, c)| c != '\n') {
                chars.next();
            }
        } else if c == '\'' && text[at..].starts_with("'\"'") {
            // The character literal of a double quote.
            chars.next();
            chars.next();
        } else if c == 'r' && (text[at..].starts_with("r#\"") || text[at..].starts_with("r\"")) {
            // A raw string: to the quote and as many hashes as opened it.
            let hashes = text[at + 1..].chars().take_while(|&c| c == '#').count();
            let close = format!("\"{}", "#".repeat(hashes));
            let open = at + 1 + hashes + 1;
            let end = text[open..]
                .find(&close)
                .map_or(text.len(), |e| open + e + close.len());
            while chars.peek().is_some_and(|&(i, _)| i < end) {
                chars.next();
            }
            out.push_str("\"\"");
        } else if c == '"' {
            while let Some((_, c)) = chars.next() {
                match c {
                    '\\' => {
                        chars.next();
                    }
                    '"' => break,
                    _ => {}
                }
            }
            out.push_str("\"\"");
        } else if c == '#' && text[at..].starts_with("#[cfg(test)]") {
            // Skip to the item's opening brace, then to its matching close.
            let mut depth = 0usize;
            for (_, c) in chars.by_ref() {
                match c {
                    '{' => depth += 1,
                    '}' => {
                        depth -= 1;
                        if depth == 0 {
                            break;
                        }
                    }
                    ';' if depth == 0 => break,
                    _ => {}
                }
            }
        } else {
            out.push(c);
        }
    }
    out
}

/// The module file a path `crate::a::b::...` names: the longest prefix that is a file of the
/// source (`a/b.rs`, `a/b/mod.rs`, `a.rs`, `a/mod.rs`), or the crate root for a name the root
/// re-exports.
fn file_of(root: &Path, segments: &[&str]) -> Option<PathBuf> {
    for n in (1..=segments.len()).rev() {
        let rel: PathBuf = segments[..n].iter().collect();
        for candidate in [rel.with_extension("rs"), rel.join("mod.rs")] {
            let path = root.join(&candidate);
            if path.is_file() {
                return Some(path);
            }
        }
    }
    None
}

/// The top-level module of a source file (`cracks` for `cracks/band.rs`, `lib` for the root).
fn top_module(root: &Path, file: &Path) -> String {
    let rel = file.strip_prefix(root).expect("a file of the source");
    let first = rel.components().next().expect("a path");
    first
        .as_os_str()
        .to_string_lossy()
        .trim_end_matches(".rs")
        .to_string()
}

/// The names the crate root re-exports (`pub use a::{B, C}`), as name -> module.
fn root_exports(root: &Path) -> BTreeMap<String, String> {
    let lib = std::fs::read_to_string(root.join("lib.rs")).expect("lib.rs");
    let mut out = BTreeMap::new();
    for line in code(&lib).lines() {
        let Some(rest) = line.trim().strip_prefix("pub use ") else {
            continue;
        };
        let rest = rest.trim_end_matches(';');
        let (module, names) = match rest.split_once("::{") {
            Some((m, n)) => (m, n.trim_end_matches('}')),
            None => match rest.rsplit_once("::") {
                Some((m, n)) => (m, n),
                None => continue,
            },
        };
        let module = module.split("::").next().unwrap_or(module);
        for name in names.split(',') {
            out.insert(name.trim().to_string(), module.to_string());
        }
    }
    out
}

/// Every `crate::` path of `text`, as its segments.
fn crate_paths(text: &str) -> Vec<Vec<String>> {
    let mut out = Vec::new();
    let mut rest = text;
    while let Some(at) = rest.find("crate::") {
        let before = rest[..at].chars().last();
        rest = &rest[at + "crate::".len()..];
        if before.is_some_and(|c| c.is_alphanumeric() || c == '_') {
            continue;
        }
        // `crate::{a, b::c}` names several paths.
        if let Some(group) = rest.strip_prefix('{') {
            let end = group.find('}').unwrap_or(group.len());
            for p in group[..end].split(',') {
                out.push(p.trim().split("::").map(str::to_string).collect());
            }
            continue;
        }
        let end = rest
            .find(|c: char| !(c.is_alphanumeric() || c == '_' || c == ':'))
            .unwrap_or(rest.len());
        out.push(
            rest[..end]
                .split("::")
                .filter(|s| !s.is_empty())
                .map(str::to_string)
                .collect(),
        );
    }
    out
}

/// The imports of every source file: file -> the files its `crate::` paths name.
fn imports() -> BTreeMap<PathBuf, BTreeSet<PathBuf>> {
    let root = src();
    let exports = root_exports(&root);
    let mut all = Vec::new();
    files(&root, &mut all);
    let mut out = BTreeMap::new();
    for file in all {
        let text = code(&std::fs::read_to_string(&file).expect("a source file"));
        let mut to = BTreeSet::new();
        for path in crate_paths(&text) {
            let Some(first) = path.first() else { continue };
            let segments: Vec<&str> = match exports.get(first) {
                Some(module) => vec![module.as_str()],
                None => path.iter().map(String::as_str).collect(),
            };
            if let Some(target) = file_of(&root, &segments) {
                if target != file {
                    to.insert(target);
                }
            }
        }
        out.insert(file, to);
    }
    out
}

#[test]
fn every_module_imports_only_its_own_layer_and_the_layers_below() {
    let root = src();
    let layers = layers();
    let graph = imports();
    let modules: BTreeSet<String> = graph
        .keys()
        .map(|f| top_module(&root, f))
        .filter(|m| m != "lib")
        .collect();
    for m in &modules {
        assert!(
            layers.contains_key(m),
            "module `{m}` is in no layer of ARCHITECTURE.md (## Layers)"
        );
    }
    for m in layers.keys() {
        assert!(
            modules.contains(m),
            "ARCHITECTURE.md lists `{m}`, which is no module of the crate"
        );
    }
    let mut wrong = Vec::new();
    for (file, to) in &graph {
        let from = top_module(&root, file);
        let Some(&a) = layers.get(&from) else {
            continue;
        };
        for target in to {
            let into = top_module(&root, target);
            let Some(&b) = layers.get(&into) else {
                continue;
            };
            if b > a {
                wrong.push(format!(
                    "{} (layer {a}) imports {} (layer {b})",
                    file.strip_prefix(&root).unwrap_or(file).display(),
                    target.strip_prefix(&root).unwrap_or(target).display()
                ));
            }
        }
    }
    assert!(
        wrong.is_empty(),
        "imports up the layers:\n{}",
        wrong.join("\n")
    );
}

/// A cycle among the imports of `graph`, if there is one (depth-first search).
fn cycle<T: Ord + Clone>(graph: &BTreeMap<T, BTreeSet<T>>) -> Option<Vec<T>> {
    #[derive(Clone, Copy, PartialEq)]
    enum Mark {
        New,
        Open,
        Done,
    }
    fn visit<T: Ord + Clone>(
        n: &T,
        graph: &BTreeMap<T, BTreeSet<T>>,
        marks: &mut BTreeMap<T, Mark>,
        stack: &mut Vec<T>,
    ) -> Option<Vec<T>> {
        marks.insert(n.clone(), Mark::Open);
        stack.push(n.clone());
        for m in graph.get(n).into_iter().flatten() {
            match marks.get(m).copied().unwrap_or(Mark::New) {
                Mark::Open => {
                    let from = stack.iter().position(|s| s == m).unwrap_or(0);
                    let mut c = stack[from..].to_vec();
                    c.push(m.clone());
                    return Some(c);
                }
                Mark::New => {
                    if let Some(c) = visit(m, graph, marks, stack) {
                        return Some(c);
                    }
                }
                Mark::Done => {}
            }
        }
        stack.pop();
        marks.insert(n.clone(), Mark::Done);
        None
    }
    let mut marks = BTreeMap::new();
    for n in graph.keys() {
        if marks.get(n).copied().unwrap_or(Mark::New) == Mark::New {
            if let Some(c) = visit(n, graph, &mut marks, &mut Vec::new()) {
                return Some(c);
            }
        }
    }
    None
}

#[test]
fn no_files_and_no_top_level_modules_import_each_other_in_a_circle() {
    let root = src();
    let graph = imports();
    if let Some(c) = cycle(&graph) {
        let names: Vec<String> = c
            .iter()
            .map(|f| f.strip_prefix(&root).unwrap_or(f).display().to_string())
            .collect();
        panic!(
            "the files import each other in a circle: {}",
            names.join(" -> ")
        );
    }
    let mut modules: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for (file, to) in &graph {
        let from = top_module(&root, file);
        let entry = modules.entry(from.clone()).or_default();
        for t in to {
            let into = top_module(&root, t);
            if into != from {
                entry.insert(into);
            }
        }
    }
    if let Some(c) = cycle(&modules) {
        panic!(
            "the modules import each other in a circle: {}",
            c.join(" -> ")
        );
    }
}

/// The check itself finds a circle and an upward import (so that it cannot pass for want of
/// reading anything).
#[test]
fn the_check_sees_circles_and_the_paths_it_reads() {
    let mut g: BTreeMap<u32, BTreeSet<u32>> = BTreeMap::new();
    g.insert(1, [2].into());
    g.insert(2, [3].into());
    g.insert(3, [1].into());
    assert_eq!(cycle(&g), Some(vec![1, 2, 3, 1]));
    g.insert(3, BTreeSet::new());
    assert_eq!(cycle(&g), None);
    let text = code(
        "use crate::dim::{Tensor, Vector};\n// crate::not::this\nfn f() { crate::a::b(); \
         \"crate::nor::this\"; }\n#[cfg(test)]\nmod tests { use crate::case; }\n",
    );
    let expected: Vec<Vec<String>> = vec![vec!["dim".into()], vec!["a".into(), "b".into()]];
    assert_eq!(crate_paths(&text), expected);
    let graph = imports();
    let root = src();
    let simulation = graph
        .get(&root.join("simulation.rs"))
        .expect("simulation.rs is read");
    assert!(simulation.contains(&root.join("damage/mod.rs")));
    assert!(simulation.contains(&root.join("stress.rs")));
}
