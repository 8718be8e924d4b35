//! The native part of the Python module `tlsph` (docs/python.md): cases loaded, overridden
//! and checked as the `tlsph` command does, runs whose outputs come back as numpy arrays, the
//! materials library, the spall analysis of a measured trace and the features of a gauge trace. The Python package around it
//! (`python/tlsph`) gives them their classes: `Case`, `Run`, `ensemble`.

use pyo3::prelude::*;

mod analysis;
mod arrays;
mod cases;
mod errors;
mod json;
mod running;

/// The native part of `tlsph`; use the package `tlsph` itself (docs/python.md).
#[pymodule]
mod _tlsph {
    #[pymodule_export]
    use super::analysis::{gauge_features, materials, spall};
    #[pymodule_export]
    use super::cases::{check, load, read};
    #[pymodule_export]
    use super::running::{run, StopFlag};

    use pyo3::prelude::*;

    /// Bytes of a size as `--memory-limit` takes it (`64GB`, `48GiB`, bytes).
    #[pyfunction]
    fn parse_size(text: &str) -> PyResult<u64> {
        tlsph::memory::parse_size(text).map_err(pyo3::exceptions::PyValueError::new_err)
    }
}
