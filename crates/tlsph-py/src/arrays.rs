//! A run's tables (`tlsph::output::Table`) as dicts of numpy arrays: a column of real numbers
//! as `float64`, of whole numbers as `int64`, of names as an array of `str`; the x-t histories
//! as the time, the positions of their columns and one two-dimensional array.

use numpy::ndarray::Array2;
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use tlsph::output::{Column, Table};

/// The table as a dict, one numpy array per column, in the table's order.
pub fn columns<'py>(py: Python<'py>, table: Table) -> PyResult<Bound<'py, PyDict>> {
    let dict = PyDict::new(py);
    let array = py.import("numpy")?.getattr("array")?;
    let text = PyDict::new(py);
    text.set_item("dtype", "U")?;
    for (name, column) in table.header.into_iter().zip(table.columns) {
        match column {
            Column::Real(v) => dict.set_item(name, PyArray1::from_vec(py, v))?,
            Column::Integer(v) => dict.set_item(name, PyArray1::from_vec(py, v))?,
            Column::Text(v) => dict.set_item(name, array.call((v,), Some(&text))?)?,
        }
    }
    Ok(dict)
}

/// An x-t history (`xt_stress.csv`, `xt_damage.csv`: the time, then one column per x-t column
/// named by its reference position) as `{"time": (n,), "x": (m,), values: (n, m)}`.
pub fn xt<'py>(py: Python<'py>, table: Table, values: &str) -> PyResult<Bound<'py, PyDict>> {
    let rows = table.rows();
    let x: Vec<f64> = table.header[1..]
        .iter()
        .map(|h| h.parse().unwrap_or(f64::NAN))
        .collect();
    let mut columns = table.columns.into_iter().map(|c| match c {
        Column::Real(v) => v,
        _ => Vec::new(),
    });
    let time = columns.next().unwrap_or_default();
    let mut grid = Array2::<f64>::from_elem((rows, x.len()), f64::NAN);
    for (k, column) in columns.enumerate() {
        for (row, v) in column.into_iter().enumerate().take(rows) {
            grid[(row, k)] = v;
        }
    }
    let dict = PyDict::new(py);
    dict.set_item("time", PyArray1::from_vec(py, time))?;
    dict.set_item("x", PyArray1::from_vec(py, x))?;
    dict.set_item(values, PyArray2::from_owned_array(py, grid))?;
    Ok(dict)
}
