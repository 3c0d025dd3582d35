//! Rust errors turned into Python exceptions.
//!
//! The messages are the Rust ones as they are (they name the offending argument or field and
//! what is allowed); only the exception type is chosen here.

use std::io;

use arrc_core::ParamError;
use arrc_sim::SimError;
use pyo3::exceptions::{PyFileNotFoundError, PyOSError, PyPermissionError, PyValueError};
use pyo3::PyErr;

/// A simulator error on its way to Python (foxglove-sdk style transparent newtype).
///
/// `SimError::Io` becomes an `OSError` (`FileNotFoundError` / `PermissionError` where the
/// operating system says so); every other variant is a bad argument or a bad file, so a
/// `ValueError`.
#[derive(Debug)]
pub struct PySimError(pub SimError);

impl From<SimError> for PySimError {
    fn from(e: SimError) -> Self {
        Self(e)
    }
}

impl From<PySimError> for PyErr {
    fn from(e: PySimError) -> Self {
        let msg = e.0.to_string();
        match &e.0 {
            SimError::Io { source, .. } => io_error(source.kind(), msg),
            _ => PyValueError::new_err(msg),
        }
    }
}

/// The Python exception for an I/O failure of kind `kind`.
pub fn io_error(kind: io::ErrorKind, msg: String) -> PyErr {
    match kind {
        io::ErrorKind::NotFound => PyFileNotFoundError::new_err(msg),
        io::ErrorKind::PermissionDenied => PyPermissionError::new_err(msg),
        _ => PyOSError::new_err(msg),
    }
}

/// A controller parameter refused by arrc-core, as `ValueError("ARC: parameter `k` must be > 0")`.
pub fn param_error(class: &str, e: ParamError) -> PyErr {
    PyValueError::new_err(format!("{class}: {e}"))
}
