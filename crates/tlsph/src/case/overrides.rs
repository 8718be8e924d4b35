//! `--set KEY=VALUE`: override a scalar or array of the case by its dotted TOML path.
//!
//! Arrays of tables (`body`, `gauge`, `interface`) are addressed by the element's `name`
//! (`body.flyer.velocity`) or by index (`interface.0.kind`). The value is read as TOML
//! (`5e-6`, `(250.0)`, `"wendland_c2"`); a bare word that is not valid TOML is taken as a
//! string, so `--set discretisation.kernel=wendland_c2` works.

use crate::error::{Error, Result};
use toml::{Table, Value};

/// Parses `KEY=VALUE`.
pub fn parse_assignment(text: &str) -> Result<(String, Value)> {
    let Some((key, value)) = text.split_once('=') else {
        return Err(Error::Override {
            key: text.into(),
            reason: "expected KEY=VALUE".into(),
        });
    };
    let key = key.trim().to_string();
    if key.is_empty() {
        return Err(Error::Override {
            key,
            reason: "empty key".into(),
        });
    }
    let value = value.trim();
    let parsed = format!("v = {value}")
        .parse::<Table>()
        .ok()
        .and_then(|mut t| t.remove("v"))
        .unwrap_or_else(|| Value::String(value.to_string()));
    Ok((key, parsed))
}

/// Applies one override to the raw case table.
pub fn apply(root: &mut Table, key: &str, value: Value) -> Result<()> {
    let err = |reason: String| Error::Override {
        key: key.to_string(),
        reason,
    };
    if matches!(value, Value::Table(_)) {
        return Err(err("only scalars and arrays can be set".into()));
    }
    let parts: Vec<&str> = key.split('.').collect();
    let (last, path) = parts.split_last().ok_or_else(|| err("empty key".into()))?;
    let mut current: &mut Table = root;
    let mut walked = String::new();
    let mut idx = 0;
    while idx < path.len() {
        let part = path[idx];
        if !walked.is_empty() {
            walked.push('.');
        }
        walked.push_str(part);
        let entry = current
            .entry(part.to_string())
            .or_insert_with(|| Value::Table(Table::new()));
        current = match entry {
            Value::Table(t) => t,
            Value::Array(items) => {
                let Some(&selector) = path.get(idx + 1) else {
                    return Err(err(format!(
                        "`{walked}` is an array of tables: name an element and a key, e.g. \
                         `{walked}.NAME.KEY`"
                    )));
                };
                idx += 1;
                walked.push('.');
                walked.push_str(selector);
                let position = items
                    .iter()
                    .position(|v| v.get("name").and_then(Value::as_str) == Some(selector))
                    .or_else(|| selector.parse::<usize>().ok().filter(|&n| n < items.len()));
                let Some(pos) = position else {
                    return Err(err(format!("no element `{selector}` in `{part}`")));
                };
                match &mut items[pos] {
                    Value::Table(t) => t,
                    _ => return Err(err(format!("`{walked}` is not a table"))),
                }
            }
            _ => return Err(err(format!("`{walked}` is a value, not a table"))),
        };
        idx += 1;
    }
    current.insert(last.to_string(), value);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sets_nested_and_named_elements() {
        let mut t: Table = r#"
            [discretisation]
            spacing = 1e-5
            [[body]]
            name = "flyer"
            velocity = [304.0]
            [[body]]
            name = "target"
        "#
        .parse()
        .unwrap();
        let (k, v) = parse_assignment("discretisation.spacing=5e-6").unwrap();
        apply(&mut t, &k, v).unwrap();
        let (k, v) = parse_assignment("body.flyer.velocity=[250.0]").unwrap();
        apply(&mut t, &k, v).unwrap();
        let (k, v) = parse_assignment("discretisation.kernel=wendland_c2").unwrap();
        apply(&mut t, &k, v).unwrap();
        assert_eq!(t["discretisation"]["spacing"].as_float(), Some(5e-6));
        assert_eq!(t["discretisation"]["kernel"].as_str(), Some("wendland_c2"));
        assert_eq!(t["body"][0]["velocity"][0].as_float(), Some(250.0));
        let (k, v) = parse_assignment("body.nobody.velocity=[1.0]").unwrap();
        assert!(apply(&mut t, &k, v).is_err());
        assert!(parse_assignment("novalue").is_err());
    }
}
