//! The native half of the Python package `slipsearch` (`slipsearch._native`):
//! thin calls into the crate, each returning what the command line prints
//! (its JSON, from the same report structs) or plain lists; the Python half
//! (`python/slipsearch/__init__.py`) turns them into objects and numpy
//! arrays. Bad input raises `ValueError`, a failed model
//! `slipsearch.ModelError`, as [`ErrorClass`] sorts the crate's errors.
//! Every call that solves releases the GIL.

use pyo3::create_exception;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use slipsearch::ErrorClass;

mod branch;
mod calls;
mod gains;
mod params;
mod robust;
mod run;
mod values;

create_exception!(
    slipsearch,
    ModelError,
    PyRuntimeError,
    "A model, solve or run that failed on valid input (the command line's exit code 1)."
);

/// The crate's error as a Python exception: `ValueError` for bad input,
/// [`ModelError`] for a failed computation, the message the crate gives.
pub(crate) fn error<E: ErrorClass + std::fmt::Display>(e: E) -> PyErr {
    if e.is_input() {
        PyValueError::new_err(e.to_string())
    } else {
        ModelError::new_err(e.to_string())
    }
}

/// A `ValueError` with `message`.
pub(crate) fn bad(message: impl Into<String>) -> PyErr {
    PyValueError::new_err(message.into())
}

/// A JSON text of `value`, as the command line prints it (less the
/// indentation).
pub(crate) fn json<T: serde::Serialize>(value: &T) -> PyResult<String> {
    serde_json::to_string(value).map_err(|e| ModelError::new_err(format!("cannot write JSON: {e}")))
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("ModelError", m.py().get_type::<ModelError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<params::PyParams>()?;
    m.add_class::<gains::PyGainTable>()?;
    m.add_function(wrap_pyfunction!(params::param_keys, m)?)?;
    m.add_function(wrap_pyfunction!(calls::orbit, m)?)?;
    m.add_function(wrap_pyfunction!(calls::step, m)?)?;
    m.add_function(wrap_pyfunction!(calls::table, m)?)?;
    m.add_function(wrap_pyfunction!(run::sim, m)?)?;
    m.add_function(wrap_pyfunction!(branch::branch, m)?)?;
    m.add_function(wrap_pyfunction!(robust::basin, m)?)?;
    m.add_function(wrap_pyfunction!(robust::push_limit, m)?)?;
    m.add_function(wrap_pyfunction!(robust::viability, m)?)?;
    Ok(())
}
