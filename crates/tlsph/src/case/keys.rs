//! Every key a case file may hold, read from the schema itself (for docs/case-format.md and
//! its test, so the reference cannot drift from the code).
//!
//! The schema is explored by asking serde: a probe value is put at a place in an otherwise
//! empty case and deserialized, and the error says what the place is. A table with the key
//! `__probe__` gives `unknown field `__probe__`, expected one of ...` (a struct: its keys);
//! `missing field `model`` marks a table tagged by `model`, whose variants come from
//! `model = "__probe__"`; the string `"__probe__"` gives `unknown variant` (a value from a
//! list), `expected a map` (a table of named tables), `expected a sequence` (an array, whose
//! element is probed in turn), `expected f64` and the like (a number), or no error at that
//! place (a string). Nothing here names a key: a key added to any schema type is found.

use super::schema::CaseFile;
use crate::error::{Error, Result};
use crate::suggest::{closest, parse_unknown};
use serde::Deserialize;
use std::sync::OnceLock;
use toml::{Table, Value};

/// What a key holds.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum KeyKind {
    /// A floating-point number.
    Float,
    /// A non-negative integer.
    Integer,
    /// Free text (or a name).
    Text,
    /// One of the listed strings.
    Choice(Vec<String>),
    /// An array of the given kind.
    Array(Box<KeyKind>),
    /// Something else, as serde describes it (e.g. `an array of length 2`).
    Other(String),
}

/// One key of the case format.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct KeyInfo {
    /// Dotted key as `--set` and error messages write it: `NAME` for a key of a table of
    /// named tables (`material.NAME.density`, `body.NAME.box.min`), `N` for an element of an
    /// array of tables without a name (`interface.N.kind`).
    pub key: String,
    /// What it holds.
    pub kind: KeyKind,
    /// For a key inside a table tagged by `model`: the models that have it.
    pub models: Vec<String>,
}

const PROBE: &str = "__probe__";

#[derive(Debug, Clone)]
enum Step {
    Field(String),
    Named,
    Element { named: bool },
    Tag(String),
}

/// The root table with `leaf` at the place `steps` lead to.
fn embed(steps: &[Step], leaf: Value) -> Value {
    steps.iter().rev().fold(leaf, |inner, step| match step {
        Step::Field(k) => Value::Table(Table::from_iter([(k.clone(), inner)])),
        Step::Named => Value::Table(Table::from_iter([("NAME".to_string(), inner)])),
        Step::Element { .. } => Value::Array(vec![inner]),
        Step::Tag(model) => {
            let mut t = match inner {
                Value::Table(t) => t,
                _ => Table::new(),
            };
            t.insert("model".into(), Value::String(model.clone()));
            Value::Table(t)
        }
    })
}

/// serde's message for the case with `leaf` at `steps`, if it fails.
fn ask(steps: &[Step], leaf: Value) -> Option<String> {
    CaseFile::deserialize(embed(steps, leaf))
        .err()
        .map(|e| e.message().to_string())
}

fn dotted(steps: &[Step]) -> String {
    steps
        .iter()
        .filter_map(|s| match s {
            Step::Field(k) => Some(k.clone()),
            Step::Named => Some("NAME".into()),
            Step::Element { named: true } => Some("NAME".into()),
            Step::Element { named: false } => Some("N".into()),
            Step::Tag(_) => None,
        })
        .collect::<Vec<_>>()
        .join(".")
}

fn models(steps: &[Step]) -> Vec<String> {
    steps
        .iter()
        .rev()
        .find_map(|s| match s {
            Step::Tag(m) => Some(vec![m.clone()]),
            _ => None,
        })
        .unwrap_or_default()
}

/// The keys of the struct at `steps`, if it is one.
fn struct_keys(steps: &[Step]) -> Option<Vec<String>> {
    let probe = Value::Table(Table::from_iter([(PROBE.to_string(), Value::Integer(0))]));
    let message = ask(steps, probe)?;
    parse_unknown(&message)
        .filter(|u| u.is_key && u.given == PROBE)
        .map(|u| u.allowed)
}

/// The kind of a scalar or array place, from serde's answer to the string probe.
fn scalar_kind(message: Option<&str>) -> KeyKind {
    let Some(m) = message.filter(|m| m.contains(PROBE)) else {
        return KeyKind::Text;
    };
    if let Some(u) = parse_unknown(m).filter(|u| !u.is_key) {
        return KeyKind::Choice(u.allowed);
    }
    let expected = m.rsplit("expected ").next().unwrap_or(m).trim();
    match expected {
        "f64" | "f32" => KeyKind::Float,
        "usize" | "u64" | "u32" | "u16" | "u8" => KeyKind::Integer,
        other => KeyKind::Other(other.to_string()),
    }
}

fn walk(steps: &mut Vec<Step>, out: &mut Vec<KeyInfo>) {
    if steps.len() > 12 {
        return;
    }
    if let Some(keys) = struct_keys(steps) {
        if let Some(Step::Element { named }) = steps.last_mut() {
            *named = keys.iter().any(|k| k == "name");
        }
        for k in keys {
            steps.push(Step::Field(k));
            walk(steps, out);
            steps.pop();
        }
        return;
    }
    if matches!(steps.last(), Some(Step::Tag(_))) {
        // A model without keys of its own (`strength = { model = "hydrodynamic" }`).
        return;
    }
    let tagged =
        ask(steps, Value::Table(Table::new())).is_some_and(|m| m == "missing field `model`");
    if tagged {
        let variants = ask(
            steps,
            Value::Table(Table::from_iter([(
                "model".to_string(),
                Value::String(PROBE.into()),
            )])),
        )
        .and_then(|m| parse_unknown(&m))
        .map(|u| u.allowed)
        .unwrap_or_default();
        out.push(KeyInfo {
            key: format!("{}.model", dotted(steps)),
            kind: KeyKind::Choice(variants.clone()),
            models: Vec::new(),
        });
        for v in variants {
            steps.push(Step::Tag(v));
            walk(steps, out);
            steps.pop();
        }
        return;
    }
    let message = ask(steps, Value::String(PROBE.into()));
    let m = message.as_deref().unwrap_or("");
    if m.contains(PROBE) && m.ends_with("expected a map") {
        steps.push(Step::Named);
        walk(steps, out);
        steps.pop();
        return;
    }
    let kind = if m.contains(PROBE) && m.ends_with("expected a sequence") {
        steps.push(Step::Element { named: false });
        if struct_keys(steps).is_some() {
            walk(steps, out);
            steps.pop();
            return;
        }
        let element = scalar_kind(ask(steps, Value::String(PROBE.into())).as_deref());
        steps.pop();
        KeyKind::Array(Box::new(element))
    } else {
        scalar_kind(message.as_deref())
    };
    out.push(KeyInfo {
        key: dotted(steps),
        kind,
        models: models(steps),
    });
}

/// Every key of the case format, one entry per key and model; a key of several models of a
/// tagged table (`material.NAME.strength.shear_modulus`) is merged into one entry.
pub fn schema_keys() -> Vec<KeyInfo> {
    let mut raw = Vec::new();
    walk(&mut Vec::new(), &mut raw);
    let mut out: Vec<KeyInfo> = Vec::new();
    for k in raw {
        match out.iter_mut().find(|o| o.key == k.key && o.kind == k.kind) {
            Some(o) => o.models.extend(k.models),
            None => out.push(k),
        }
    }
    out
}

/// [`schema_keys`], computed once.
pub(crate) fn cached_keys() -> &'static [KeyInfo] {
    static KEYS: OnceLock<Vec<KeyInfo>> = OnceLock::new();
    KEYS.get_or_init(schema_keys)
}

/// Whether the schema key `pattern` (`NAME` and `N` match any segment) matches `key`.
pub(crate) fn matches(pattern: &str, key: &[String]) -> bool {
    let p: Vec<&str> = pattern.split('.').collect();
    p.len() == key.len()
        && p.iter()
            .zip(key)
            .all(|(p, k)| *p == "NAME" || *p == "N" || p == k)
}

fn check_table(table: &Table, at: &mut Vec<String>, shown: &mut Vec<String>) -> Result<()> {
    let model = table.get("model").and_then(Value::as_str);
    for (k, v) in table {
        at.push(k.clone());
        shown.push(k.clone());
        match v {
            Value::Table(t) => check_table(t, at, shown)?,
            Value::Array(items) if items.iter().all(Value::is_table) && !items.is_empty() => {
                for (i, item) in items.iter().enumerate() {
                    let name = item.get("name").and_then(Value::as_str);
                    at.push(i.to_string());
                    shown.push(name.map_or_else(|| i.to_string(), String::from));
                    if let Value::Table(t) = item {
                        check_table(t, at, shown)?;
                    }
                    at.pop();
                    shown.pop();
                }
            }
            Value::Array(items) if items.is_empty() => {}
            _ => check_leaf(model, at, shown)?,
        }
        at.pop();
        shown.pop();
    }
    Ok(())
}

fn check_leaf(model: Option<&str>, at: &[String], shown: &[String]) -> Result<()> {
    let keys = cached_keys();
    let found: Vec<&KeyInfo> = keys.iter().filter(|k| matches(&k.key, at)).collect();
    let key = shown.join(".");
    if found.is_empty() {
        // A key of no model at this place (serde lets some through, e.g. next to a model
        // without keys of its own).
        let parent = &at[..at.len() - 1];
        let siblings: Vec<String> = keys
            .iter()
            .filter(|k| {
                let segments: Vec<String> = k.key.split('.').map(String::from).collect();
                segments.len() == at.len()
                    && matches(&k.key, &[parent, &segments[parent.len()..]].concat())
            })
            .filter_map(|k| k.key.rsplit('.').next().map(String::from))
            .collect();
        let given = at.last().map_or("", String::as_str);
        let hint = closest(given, &siblings)
            .map_or_else(String::new, |c| format!("; did you mean `{c}`?"));
        return Err(Error::invalid(key, format!("unknown key `{given}`{hint}")));
    }
    let fits = |k: &&KeyInfo| {
        k.models.is_empty() || model.is_some_and(|m| k.models.iter().any(|x| x == m))
    };
    if !found.iter().any(fits) {
        let owners: Vec<String> = found
            .iter()
            .flat_map(|k| k.models.iter())
            .map(|m| format!("`{m}`"))
            .collect();
        return Err(Error::invalid(
            key,
            format!(
                "is not a key of model `{}` (it belongs to {})",
                model.unwrap_or("(none)"),
                owners.join(", ")
            ),
        ));
    }
    Ok(())
}

/// Rejects a key the schema has no place for, including keys serde itself lets through:
/// a key of another model next to a model without keys of its own
/// (`strength = { model = "hydrodynamic", yield_stress = 1e8 }`).
pub fn check_keys(table: &Table) -> Result<()> {
    check_table(table, &mut Vec::new(), &mut Vec::new())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_keys_of_every_kind_of_place() {
        let keys = schema_keys();
        let find = |k: &str| {
            keys.iter()
                .find(|i| i.key == k)
                .unwrap_or_else(|| panic!("`{k}` not found in {keys:#?}"))
        };
        assert_eq!(find("time.end").kind, KeyKind::Float);
        assert_eq!(find("title").kind, KeyKind::Text);
        assert_eq!(find("numerics.opening_iterations").kind, KeyKind::Integer);
        assert!(matches!(&find("discretisation.kernel").kind,
            KeyKind::Choice(v) if v.iter().any(|x| x == "wendland_c2")));
        assert!(matches!(&find("material.NAME.eos.model").kind,
            KeyKind::Choice(v) if v.iter().any(|x| x == "mie_gruneisen")));
        assert_eq!(find("material.NAME.eos.c0").models, ["mie_gruneisen"]);
        assert!(find("material.NAME.strength.shear_modulus").models.len() >= 2);
        assert_eq!(
            find("body.NAME.box.min").kind,
            KeyKind::Array(Box::new(KeyKind::Float))
        );
        find("gauge.NAME.quantity");
        find("interface.N.kind");
        find("output.snapshot_interval");
        assert!(keys.iter().all(|k| k.key != "material.NAME.strength"));
    }

    #[test]
    fn keys_of_another_model_are_rejected() {
        let t: Table =
            "[material.pmma]\nstrength = { model = \"hydrodynamic\", shear_modulus = 1.0 }"
                .parse()
                .unwrap();
        let e = check_keys(&t).unwrap_err().to_string();
        assert!(
            e.contains("`material.pmma.strength.shear_modulus`") && e.contains("`elastic`"),
            "{e}"
        );
        let t: Table =
            "[material.pmma]\nstrength = { model = \"hydrodynamic\", yeld_stress = 1.0 }"
                .parse()
                .unwrap();
        let e = check_keys(&t).unwrap_err().to_string();
        assert!(e.contains("did you mean `yield_stress`?"), "{e}");
        let t: Table =
            "[[body]]\nname = \"flyer\"\nvelocity = [1.0]\nbox = { min = [0.0], max = [1.0] }"
                .parse()
                .unwrap();
        check_keys(&t).unwrap();
    }
}
