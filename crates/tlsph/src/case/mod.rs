//! Case files: TOML schema, `--set` overrides, validation and the build of a simulation.
//!
//! Loading is three steps, each of which can only return an [`Error`]:
//! 1. parse the TOML text (syntax errors carry line and column);
//! 2. apply the `--set` overrides to the raw table;
//! 3. deserialize into [`CaseFile`] (unknown keys, missing keys and wrong types are reported
//!    with their dotted path, array elements by their `name`) and [`validate`] the values.
//!
//! [`build`] then makes the simulation; it holds the one `match dimension` of the code base.

mod build;
mod overrides;
mod schema;
mod validate;

pub use build::{build, Prepared, PreparedCase};
pub use overrides::{apply as apply_override, parse_assignment};
pub use schema::*;
pub use validate::validate;

use crate::error::{Error, Result};
use std::path::Path;
use toml::{Table, Value};

/// A loaded, validated case and the raw table it came from (with overrides applied).
#[derive(Debug, Clone)]
pub struct LoadedCase {
    /// The typed case.
    pub case: CaseFile,
    /// The raw table, as run (overrides applied); written to the output directory.
    pub table: Table,
}

/// Reads, overrides, deserializes and validates a case file.
pub fn load(path: &Path, overrides: &[String]) -> Result<LoadedCase> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    load_str(&text, &path.display().to_string(), overrides)
}

/// As [`load`], from a string; `origin` names the source in messages.
pub fn load_str(text: &str, origin: &str, overrides: &[String]) -> Result<LoadedCase> {
    let mut table: Table = text.parse().map_err(|e: toml::de::Error| {
        let (line, column) = e
            .span()
            .map(|s| line_column(text, s.start))
            .unwrap_or((1, 1));
        Error::Syntax {
            path: origin.to_string(),
            line,
            column,
            message: e.message().to_string(),
        }
    })?;
    for o in overrides {
        let (key, value) = parse_assignment(o)?;
        apply_override(&mut table, &key, value)?;
    }
    let case = deserialize(&table)?;
    validate(&case)?;
    Ok(LoadedCase { case, table })
}

fn deserialize(table: &Table) -> Result<CaseFile> {
    let value = Value::Table(table.clone());
    serde_path_to_error::deserialize::<_, CaseFile>(value).map_err(|e| {
        let key = named_path(table, &e.path().to_string());
        let inner = e.into_inner().to_string();
        let reason = inner.lines().next().unwrap_or("invalid value").to_string();
        Error::invalid(
            if key == "." {
                String::from("(top level)")
            } else {
                key
            },
            reason,
        )
    })
}

/// Rewrites `body(1).box` as `body.target.box` where the element has a `name`.
fn named_path(table: &Table, path: &str) -> String {
    let mut out = Vec::new();
    for segment in path.split('.') {
        if let Some((array, rest)) = segment.split_once('[') {
            let index: Option<usize> = rest.trim_end_matches(']').parse().ok();
            let name = index.and_then(|i| {
                table
                    .get(array)?
                    .as_array()?
                    .get(i)?
                    .get("name")?
                    .as_str()
                    .map(String::from)
            });
            out.push(array.to_string());
            out.push(name.unwrap_or_else(|| index.map_or_else(String::new, |i| i.to_string())));
        } else {
            out.push(segment.to_string());
        }
    }
    out.join(".")
}

fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, column)
}
