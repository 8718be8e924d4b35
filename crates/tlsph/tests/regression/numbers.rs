//! The numbers the documents quote from the canonical 1D runs (README.md, cases/README.md,
//! docs/spall-analysis.md, marked `<!--n KEY-->`) are the runs' own: the three cases run as
//! their files are, and every marked number must read as the run gives it
//! (`tlsph::validation::numbers`; `tlsph numbers` writes them anew after a change that moves
//! them). Every number measured is quoted somewhere, and no mark names an unknown number.

use std::path::Path;
use tlsph::validation::numbers::{differences, marks, measure, DOCUMENTS};

#[test]
fn the_documents_quote_the_canonical_runs_numbers() {
    let dir = std::env::temp_dir().join(format!("tlsph-numbers-{}", std::process::id()));
    let numbers = measure(&dir, &mut |case| eprintln!("numbers: {case}")).expect("the runs");
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let mut stale = Vec::new();
    let mut quoted = std::collections::BTreeSet::new();
    for doc in DOCUMENTS {
        let text = std::fs::read_to_string(root.join(doc)).unwrap();
        stale.extend(
            differences(&text, &numbers)
                .into_iter()
                .map(|d| format!("{doc}: {d}")),
        );
        quoted.extend(marks(&text).into_iter().map(|m| m.key));
    }
    let _ = std::fs::remove_dir_all(&dir);
    assert!(
        stale.is_empty(),
        "numbers out of step with the runs (`tlsph numbers` writes them):\n  {}",
        stale.join("\n  ")
    );
    let unquoted: Vec<&str> = numbers
        .iter()
        .map(|n| n.key)
        .filter(|k| !quoted.contains(*k))
        .collect();
    assert!(
        unquoted.is_empty(),
        "measured but quoted nowhere: {unquoted:?}"
    );
}
