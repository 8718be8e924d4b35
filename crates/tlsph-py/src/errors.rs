//! tlsph's errors as Python exceptions (`tlsph.Error`, `tlsph.CaseError`,
//! `tlsph.UnstableError`, defined in `tlsph/_errors.py` so that a case error is also a
//! `ValueError`), with the message the `tlsph` command prints after `tlsph: `.

use pyo3::exceptions::PyKeyboardInterrupt;
use pyo3::prelude::*;
use tlsph_cli::message::one_line;

/// The Python exception of a kind of tlsph error.
enum Kind {
    /// `tlsph.CaseError`, with the dotted key it names where it names one.
    Case(Option<String>),
    /// `tlsph.UnstableError`.
    Unstable,
    /// `KeyboardInterrupt`.
    Interrupted,
    /// `tlsph.Error`.
    Other,
}

fn kind(e: &tlsph::Error) -> Kind {
    use tlsph::Error;
    match e {
        Error::Invalid { key, .. } | Error::Override { key, .. } | Error::Memory { key, .. } => {
            Kind::Case(Some(key.clone()))
        }
        Error::Syntax { .. } => Kind::Case(None),
        Error::Unstable { .. } => Kind::Unstable,
        Error::Interrupted { .. } => Kind::Interrupted,
        _ => Kind::Other,
    }
}

/// The Python exception of the tlsph error `e`, with the `tlsph` command's message.
pub fn tlsph(py: Python<'_>, e: tlsph::Error) -> PyErr {
    tlsph_after(py, e, None)
}

/// [`tlsph`], with `context` before the error as `tlsph run` writes it (where the outputs so
/// far are, `tlsph_cli::message::stopped_run`).
pub fn tlsph_after(py: Python<'_>, e: tlsph::Error, context: Option<String>) -> PyErr {
    let kind = kind(&e);
    let mut chain = anyhow::Error::from(e);
    if let Some(context) = context {
        chain = chain.context(context);
    }
    let message = one_line(&chain);
    match kind {
        Kind::Case(key) => raise(py, "CaseError", message, key),
        Kind::Unstable => raise(py, "UnstableError", message, None),
        Kind::Interrupted => PyKeyboardInterrupt::new_err(message),
        Kind::Other => raise(py, "Error", message, None),
    }
}

/// The exception `class` of `tlsph._errors` with `message`, and the dotted case key it names
/// (the `key` attribute of a `CaseError`).
pub fn raise(py: Python<'_>, class: &str, message: String, key: Option<String>) -> PyErr {
    let made = || -> PyResult<PyErr> {
        let class = py.import("tlsph._errors")?.getattr(class)?;
        let value = class.call1((message.clone(),))?;
        if let Some(key) = &key {
            value.setattr("key", key)?;
        }
        Ok(PyErr::from_value(value))
    };
    made().unwrap_or_else(|e| e)
}
