//! docs/case-format.md lists exactly the keys the schema accepts (read from the schema by
//! [`tlsph::case::keys`]), names the models of every model-specific key, and shows every
//! allowed value of every choice. A key added to the code without a row in the reference, or
//! a row left behind by a removed key, fails here.

use std::collections::BTreeSet;
use std::path::Path;
use tlsph::case::keys::{schema_keys, KeyKind};

fn doc() -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/case-format.md");
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The rows of the key tables: `| `key` | ...` -> (key, whole row).
fn rows(doc: &str) -> Vec<(String, String)> {
    doc.lines()
        .filter_map(|l| {
            let rest = l.strip_prefix("| `")?;
            let (key, _) = rest.split_once('`')?;
            Some((key.to_string(), l.to_string()))
        })
        .collect()
}

#[test]
fn the_reference_lists_every_key_of_the_schema_and_no_other() {
    let doc = doc();
    let rows = rows(&doc);
    let documented: BTreeSet<&str> = rows.iter().map(|(k, _)| k.as_str()).collect();
    assert_eq!(documented.len(), rows.len(), "a key has two rows");
    let keys = schema_keys();
    let accepted: BTreeSet<&str> = keys.iter().map(|k| k.key.as_str()).collect();
    let missing: Vec<_> = accepted.difference(&documented).collect();
    let stale: Vec<_> = documented.difference(&accepted).collect();
    assert!(
        missing.is_empty() && stale.is_empty(),
        "docs/case-format.md is out of step with the schema:\n  keys the code accepts that \
         have no row: {missing:?}\n  rows for keys the code does not accept: {stale:?}"
    );
    for k in &keys {
        let row = &rows.iter().find(|(key, _)| *key == k.key).unwrap().1;
        assert_eq!(
            row.matches(" | ").count(),
            4,
            "row of `{}` needs key | unit | default | allowed | meaning",
            k.key
        );
        for m in &k.models {
            assert!(
                row.contains(&format!("`{m}`")),
                "row of `{}` does not name its model `{m}`",
                k.key
            );
        }
        if let KeyKind::Choice(values) = &k.kind {
            for v in values {
                assert!(
                    row.contains(&format!("`{v}`")),
                    "row of `{}` does not list the value `{v}`",
                    k.key
                );
            }
        }
    }
    println!(
        "docs/case-format.md: {} keys, all in the schema",
        keys.len()
    );
}
