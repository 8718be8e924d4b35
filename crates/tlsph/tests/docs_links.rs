//! The repository stands alone: every Markdown file that a file of the repository cites by name
//! (in a comment, a message, a case file or a document) is a file of the repository, so that a
//! user who has only the repository can follow every citation.
//!
//! A citation is a word ending in `.md` made of letters, digits and `_ . / -` (a path such as
//! `docs/physics.md`, or a plain file name). It resolves when it names an existing file
//! relative to the directory of the citing file or one of the directories above it, up to the
//! repository root (a path from the root, a Markdown link between two documents of `docs/`, a
//! path from a crate's manifest directory). URLs (`https://...`) are not citations of the
//! repository, and neither is the Markdown file that `tlsph validate` writes
//! (`report.md`, [`tlsph::validation::report::REPORT_MD`]), with or without a directory.

use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The repository's files: `git ls-files` where the tree is a git checkout, else every file
/// under the root outside build outputs, run outputs and hidden directories.
fn files(root: &Path) -> Vec<PathBuf> {
    let listed = Command::new("git")
        .args(["ls-files", "-z"])
        .current_dir(root)
        .output()
        .ok()
        .filter(|o| o.status.success() && !o.stdout.is_empty());
    if let Some(o) = listed {
        return String::from_utf8_lossy(&o.stdout)
            .split('\0')
            .filter(|p| !p.is_empty())
            .map(PathBuf::from)
            .collect();
    }
    let mut out = Vec::new();
    let mut stack = vec![PathBuf::new()];
    while let Some(dir) = stack.pop() {
        for entry in std::fs::read_dir(root.join(&dir)).unwrap() {
            let entry = entry.unwrap();
            let name = entry.file_name().to_string_lossy().into_owned();
            let rel = dir.join(&name);
            if entry.file_type().unwrap().is_dir() {
                if !(name.starts_with('.') && name != ".ci") && name != "target" && name != "out" {
                    stack.push(rel);
                }
            } else {
                out.push(rel);
            }
        }
    }
    out
}

/// The `.md` citations in `text`, with their line numbers.
fn citations(text: &str) -> Vec<(usize, String)> {
    let word = |c: char| c.is_ascii_alphanumeric() || matches!(c, '_' | '.' | '/' | '-');
    let mut out = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let bytes = line.as_bytes();
        let mut from = 0;
        while let Some(at) = line[from..].find(".md") {
            let end = from + at + 3;
            from = end;
            if line[end..]
                .chars()
                .next()
                .is_some_and(|c| c.is_ascii_alphanumeric())
            {
                continue;
            }
            let start = line[..end - 3]
                .char_indices()
                .rev()
                .take_while(|&(_, c)| word(c))
                .last()
                .map_or(end - 3, |(i, _)| i);
            let name = &line[start..end];
            let url = start > 0 && bytes[start - 1] == b':' && name.starts_with("//");
            if name.len() > 3 && !name[..name.len() - 3].ends_with('/') && !url {
                out.push((n + 1, name.to_string()));
            }
        }
    }
    out
}

#[test]
fn every_cited_document_is_in_the_repository() {
    let root = root();
    let mut checked = 0;
    let mut missing = Vec::new();
    for file in files(&root) {
        // This file's own examples of citations (below) are not citations.
        if file.ends_with("tests/docs_links.rs") {
            continue;
        }
        let Ok(text) = std::fs::read_to_string(root.join(&file)) else {
            continue;
        };
        let dir = file.parent().unwrap_or(Path::new(""));
        for (line, name) in citations(&text) {
            checked += 1;
            let written = Path::new(&name)
                .file_name()
                .is_some_and(|f| f == tlsph::validation::report::REPORT_MD);
            if written {
                continue;
            }
            let found = dir.ancestors().any(|d| root.join(d).join(&name).is_file());
            if !found {
                missing.push(format!("{}:{line}: {name}", file.display()));
            }
        }
    }
    assert!(checked > 0, "no citation found: the scan is broken");
    assert!(
        missing.is_empty(),
        "citations of Markdown files that are not in the repository (cite docs/physics.md, \
         docs/validation.md, ... by their path from the repository root):\n  {}",
        missing.join("\n  ")
    );
    eprintln!("{checked} citations of Markdown files, all in the repository");
}

#[test]
fn the_scan_finds_paths_names_and_links_and_skips_urls() {
    let text = "see docs/physics.md 3.7 and (case-format.md)\n\
                [x](../docs/a-b_c.md), https://example.org/README.md, *.md, foo.mdx";
    let got: Vec<(usize, String)> = citations(text);
    let want = [
        (1, "docs/physics.md"),
        (1, "case-format.md"),
        (2, "../docs/a-b_c.md"),
    ];
    assert_eq!(
        got,
        want.map(|(n, s)| (n, s.to_string())),
        "the citations of {text:?}"
    );
}
