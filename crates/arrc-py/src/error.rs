//! Rust errors turned into Python exceptions.
//!
//! The messages are the Rust ones as they are (they name the offending argument or field and
//! what is allowed); only the exception type is chosen here.

use std::io;

use arrc_sim::SimError;
use pyo3::exceptions::{
    PyFileNotFoundError, PyKeyboardInterrupt, PyMemoryError, PyOSError, PyPermissionError,
    PyValueError,
};
use pyo3::PyErr;

/// A simulator error on its way to Python (foxglove-sdk style transparent newtype).
///
/// * `SimError::Io` (and a refused log target) → `OSError` (`FileNotFoundError` /
///   `PermissionError` where the operating system says so), never `ValueError`;
/// * `SimError::OutOfMemory` → `MemoryError`;
/// * `SimError::Interrupted` → `KeyboardInterrupt` (when the Python error that stopped the run
///   is not at hand; callers raise that one);
/// * every other variant is a bad argument or a bad file: `ValueError`.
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
            SimError::UnsafeLogTarget { .. } => PyOSError::new_err(msg),
            SimError::OutOfMemory { .. } => PyMemoryError::new_err(msg),
            SimError::Interrupted { .. } => PyKeyboardInterrupt::new_err(msg),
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
