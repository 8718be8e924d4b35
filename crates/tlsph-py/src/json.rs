//! A value of the library that serde writes (a summary, a spall analysis, the overview of a
//! case, a case table) as the Python object of its JSON: dicts, lists, numbers, strings and
//! `None`.

use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use serde::Serialize;

/// `value` as a Python object, through `json.loads`.
pub fn object<'py>(py: Python<'py>, value: &impl Serialize) -> PyResult<Bound<'py, PyAny>> {
    let text = serde_json::to_string(value).map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    py.import("json")?.call_method1("loads", (text,))
}
