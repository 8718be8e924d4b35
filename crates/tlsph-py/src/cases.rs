//! Cases: a case file read (`tlsph.Case.load`), a case text loaded with the `--set` overrides
//! (`Case.from_toml`, `case.with_set`) and checked as `tlsph check` does (`case.check()`).

use crate::errors;
use crate::json::object;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use tlsph::case;
use tlsph::memory::Limit;
use tlsph_cli::workers;

/// The text of the case file `path`.
#[pyfunction]
pub fn read(py: Python<'_>, path: std::path::PathBuf) -> PyResult<String> {
    std::fs::read_to_string(&path).map_err(|e| errors::tlsph(py, tlsph::Error::io(path, e)))
}

/// The case `text` (`origin` names it in messages) with the overrides `overrides`
/// (`KEY=VALUE`, as `tlsph run --set` takes them), loaded and validated: its title, dimension,
/// overrides, warnings and the table as run.
#[pyfunction]
pub fn load<'py>(
    py: Python<'py>,
    text: &str,
    origin: &str,
    overrides: Vec<String>,
) -> PyResult<Bound<'py, PyDict>> {
    let loaded = case::load_str(text, origin, &overrides).map_err(|e| errors::tlsph(py, e))?;
    let dict = PyDict::new(py);
    dict.set_item("title", &loaded.case.title)?;
    dict.set_item("dimension", loaded.case.dimension)?;
    dict.set_item("overrides", &loaded.overrides)?;
    dict.set_item("warnings", &loaded.warnings)?;
    dict.set_item("table", object(py, &loaded.table)?)?;
    Ok(dict)
}

/// The case built as `tlsph check` builds it, on `threads` worker threads (default: all
/// cores), refused above `memory_limit` bytes (default: what the machine has): what it prints,
/// as a dict (`tlsph::case::Overview`) with the case's warnings and the printed text.
#[pyfunction]
#[pyo3(signature = (text, origin, overrides, memory_limit=None, threads=None))]
pub fn check<'py>(
    py: Python<'py>,
    text: &str,
    origin: &str,
    overrides: Vec<String>,
    memory_limit: Option<u64>,
    threads: Option<usize>,
) -> PyResult<Bound<'py, PyDict>> {
    let loaded = case::load_str(text, origin, &overrides).map_err(|e| errors::tlsph(py, e))?;
    let limit = memory_limit.map_or(Limit::Machine, Limit::Bytes);
    let pool = workers::pool(threads.unwrap_or_else(cores))
        .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))?;
    let built = py.detach(|| {
        pool.install(|| {
            case::build_within(&loaded, limit, &mut |_| {}).map(|p| (p.overview(), p.describe()))
        })
    });
    let (overview, text) = built.map_err(|e| errors::tlsph(py, e))?;
    let dict = object(py, &overview)?.cast_into::<PyDict>()?;
    dict.set_item("warnings", &loaded.warnings)?;
    dict.set_item("text", text)?;
    Ok(dict)
}

/// The cores of the machine (the default worker threads of a build).
pub fn cores() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}
