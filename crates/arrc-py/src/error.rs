//! Rust errors turned into Python exceptions.
//!
//! The messages are the Rust ones as they are (they name the offending argument or field and
//! what is allowed); only the exception type is chosen here.

use std::io;

use arrc_sim::SimError;
use pyo3::exceptions::{
    PyFileNotFoundError, PyKeyboardInterrupt, PyMemoryError, PyOSError, PyPermissionError,
};
use pyo3::PyErr;

// The classes of `arrc.errors` (python/arrc/errors.py), imported when first raised.
pyo3::import_exception!(arrc.errors, ArrcError);
pyo3::import_exception!(arrc.errors, ParameterError);
pyo3::import_exception!(arrc.errors, ScenarioError);
pyo3::import_exception!(arrc.errors, LogError);
pyo3::import_exception!(arrc.errors, CorruptLogError);

/// A simulator error on its way to Python (foxglove-sdk style transparent newtype).
///
/// * `SimError::Io` → `OSError` (`FileNotFoundError` / `PermissionError` where the operating
///   system says so), never `ValueError`;
/// * `SimError::OutOfMemory` → `MemoryError`;
/// * `SimError::Interrupted` → `KeyboardInterrupt` (when the Python error that stopped the run
///   is not at hand; callers raise that one);
/// * `SimError::Log` (the MCAP crate's `arrc_mcap::Error`): a refused log target →
///   `arrc.LogError`; a corrupt, over-limit or undecodable log → `arrc.CorruptLogError` (both
///   `OSError`s and `ValueError`s); its I/O errors as `SimError::Io`; a cancelled read →
///   `KeyboardInterrupt`; a refused writer option (`compression`) → `arrc.ArrcError`;
/// * a refused controller parameter (a field under `controller.`) → `arrc.ParameterError`;
/// * a refused scenario, scenario field or sweep spec → `arrc.ScenarioError`;
/// * anything else → `arrc.ArrcError` (a `ValueError`).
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
        let mut cause = &e.0;
        // A failed sweep run is raised as what made it fail (the message keeps the run).
        while let SimError::SweepRun { source, .. } = cause {
            cause = source;
        }
        match cause {
            SimError::Io { source, .. } => io_error(source.kind(), msg),
            SimError::OutOfMemory { .. } => PyMemoryError::new_err(msg),
            SimError::Interrupted { .. } | SimError::SweepCancelled { .. } => {
                PyKeyboardInterrupt::new_err(msg)
            }
            SimError::Log(e) => log_error(e, msg),
            SimError::InvalidParameter { field, .. }
            | SimError::OutOfRange { field, .. }
            | SimError::Inconsistent { field, .. } => {
                if is_controller_field(field) {
                    ParameterError::new_err(msg)
                } else {
                    ScenarioError::new_err(msg)
                }
            }
            SimError::UnknownPreset { .. }
            | SimError::ScenarioParse { .. }
            | SimError::ScenarioSerialize(_)
            | SimError::SweepSpec { .. } => ScenarioError::new_err(msg),
            _ => ArrcError::new_err(msg),
        }
    }
}

/// The Python exception of an error of the MCAP writer or reader.
fn log_error(e: &arrc_mcap::Error, msg: String) -> PyErr {
    use arrc_mcap::Error as L;
    match e {
        L::Io { source, .. } => io_error(source.kind(), msg),
        L::UnsafeTarget { .. } => LogError::new_err(msg),
        L::Corrupt { .. } | L::Limit { .. } | L::UnsupportedEncoding { .. } => {
            CorruptLogError::new_err(msg)
        }
        L::Cancelled { .. } => PyKeyboardInterrupt::new_err(msg),
        L::OutOfMemory { .. } => PyMemoryError::new_err(msg),
        _ => ArrcError::new_err(msg),
    }
}

/// Whether an error's field path is a controller parameter (`controller`, `controller.arc.k`,
/// on an X-Y scenario `x.controller.arc.k`) rather than a scenario field.
fn is_controller_field(field: &str) -> bool {
    let field = field
        .strip_prefix("x.")
        .or_else(|| field.strip_prefix("y."))
        .unwrap_or(field);
    field == "controller" || field.starts_with("controller.")
}

/// A refused controller parameter, as `arrc.ParameterError`.
pub fn parameter_error(msg: String) -> PyErr {
    ParameterError::new_err(msg)
}

/// The Python exception for an I/O failure of kind `kind`.
pub fn io_error(kind: io::ErrorKind, msg: String) -> PyErr {
    match kind {
        io::ErrorKind::NotFound => PyFileNotFoundError::new_err(msg),
        io::ErrorKind::PermissionDenied => PyPermissionError::new_err(msg),
        _ => PyOSError::new_err(msg),
    }
}
