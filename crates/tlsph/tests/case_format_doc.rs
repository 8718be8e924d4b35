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

/// The unit and example of every numeric key, which the messages of a value of the wrong type
/// give (`tlsph::case::expected`): every number and list of numbers of the schema has one, its
/// unit is the one docs/case-format.md gives, and its example is a value of that kind.
#[test]
fn every_numeric_key_has_the_unit_of_the_reference_and_an_example() {
    use tlsph::case::expected::{numeric_key, NUMERIC_KEYS};
    let doc = doc();
    let rows = rows(&doc);
    let keys = schema_keys();
    let numeric = |k: &KeyKind| match k {
        KeyKind::Float | KeyKind::Integer => true,
        KeyKind::Array(e) => matches!(**e, KeyKind::Float),
        _ => false,
    };
    for k in keys.iter().filter(|k| numeric(&k.kind)) {
        let n =
            numeric_key(&k.key).unwrap_or_else(|| panic!("`{}` has no unit and example", k.key));
        let row = &rows.iter().find(|(key, _)| *key == k.key).unwrap().1;
        let unit = row.split(" | ").nth(1).unwrap().trim();
        assert_eq!(n.unit, unit, "unit of `{}`", k.key);
        let parsed: toml::Value = format!("v = {}", n.example)
            .parse::<toml::Table>()
            .unwrap_or_else(|e| panic!("example of `{}`: {e}", k.key))["v"]
            .clone();
        let fits = match &k.kind {
            KeyKind::Float => parsed.is_float(),
            KeyKind::Integer => parsed.is_integer(),
            _ => parsed
                .as_array()
                .is_some_and(|a| a.iter().all(toml::Value::is_float)),
        };
        assert!(
            fits,
            "example `{}` of `{}` is not a {:?}",
            n.example, k.key, k.kind
        );
    }
    for n in NUMERIC_KEYS {
        assert!(
            keys.iter().any(|k| k.key == n.key && numeric(&k.kind)),
            "`{}` is no numeric key of the schema",
            n.key
        );
    }
}
