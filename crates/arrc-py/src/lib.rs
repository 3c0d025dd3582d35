//! # arrc-py
//!
//! The extension module `arrc._arrc` behind the Python package `arrc` (see `python/arrc`):
//! the controllers of arrc-sim's [`FORMS`](arrc_sim::FORMS) as classes (`controllers.rs`), the
//! simulator (`simulate`, `sim.rs`), arrc-sim's sweep planner and one-point runs (`SweepPlan`,
//! `SweepPoint`, `sweep.rs`) and thin wrappers of the MCAP crate arrc-mcap (`log.rs`).
//!
//! The logic is plain Rust in the other crates; the functions here only convert arguments,
//! arrays and errors (rust-numpy style). Long work (a simulation, a `step_array`, reading a
//! log) runs with the GIL released and checks for Ctrl-C every few milliseconds, so Python
//! threads run meanwhile and an interrupt raises `KeyboardInterrupt` at once. Bad arguments
//! raise `TypeError`/`ValueError` naming the argument; I/O errors `OSError`; nothing here
//! unwraps user input.

mod controllers;
mod convert;
mod custom;
mod design;
mod error;
mod log;
mod plant;
mod sim;
mod sweep;
mod xy;

use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Reads an MCAP log into numpy arrays: `{topic: {field: array, "log_time": int64 ns}}`, by
/// the project's one reader (the crate `arrc-mcap`): columnar, in log-time order, every CRC
/// checked, every allocation bounded by the file. `path` is a path, `bytes` / `bytearray` /
/// `memoryview`, or a binary file object (read from its current position). Scalar fields are
/// 1-D float64 arrays, vector fields (protobuf repeated fields, JSON arrays) 2-D (samples ×
/// length). `topics` keeps only those topics; a channel of an encoding other than protobuf or
/// JSON raises `arrc.CorruptLogError` naming its topic unless `skip_unsupported=True`. A
/// corrupt or truncated log raises `arrc.CorruptLogError`, a missing file FileNotFoundError;
/// Ctrl-C raises KeyboardInterrupt and stops the reader.
#[pyfunction]
#[pyo3(signature = (path, *, topics=None, skip_unsupported=None, max_output_bytes=None))]
fn read_mcap<'py>(
    py: Python<'py>,
    path: &Bound<'py, PyAny>,
    topics: Option<&Bound<'py, PyAny>>,
    skip_unsupported: Option<&Bound<'py, PyAny>>,
    max_output_bytes: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let source = log::source_arg(path, "path")?;
    let topics: Option<Vec<String>> = match topics {
        Some(t) if !t.is_none() => Some(convert::arg(t, "topics", "a sequence of str")?),
        _ => None,
    };
    let skip_unsupported: bool = match skip_unsupported {
        Some(s) if !s.is_none() => convert::arg(s, "skip_unsupported", "a bool")?,
        _ => false,
    };
    let mut limits = arrc_mcap::ReadLimits::default();
    if let Some(m) = max_output_bytes.filter(|m| !m.is_none()) {
        let what = "an int >= 1 (bytes of columns at most; default 4 GiB, and 100x the log)";
        let n: u64 = convert::arg(m, "max_output_bytes", what)?;
        if n == 0 {
            return Err(pyo3::exceptions::PyValueError::new_err(format!(
                "argument `max_output_bytes` must be {what}, got 0"
            )));
        }
        limits.max_output_bytes = n;
    }
    log::read_mcap(py, source, topics, skip_unsupported, limits)
}

/// The metadata records of an MCAP log (a path, bytes or a binary file object, as for
/// `read_mcap`): `{name: {key: value}}` (this project's logs have "arrc": scenario,
/// controller, controller_params, seed, sample_rate_hz, version).
#[pyfunction]
fn read_metadata<'py>(py: Python<'py>, path: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyDict>> {
    let source = log::source_arg(path, "path")?;
    log::read_metadata(py, source)
}

/// The extension module `arrc._arrc`.
#[pymodule]
fn _arrc(m: &Bound<'_, PyModule>) -> PyResult<()> {
    // Import numpy's C API now, with the GIL held and no work released yet: a first import
    // inside a GIL-released call (or while a KeyboardInterrupt is pending) would fail and
    // panic ("Failed to access NumPy array API capsule").
    numpy::PyArray1::<f64>::zeros(m.py(), 0, false);
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    controllers::register(m)?;
    m.add_function(wrap_pyfunction!(read_mcap, m)?)?;
    m.add_function(wrap_pyfunction!(read_metadata, m)?)?;
    sim::register(m)?;
    plant::register(m)?;
    design::register(m)?;
    sweep::register(m)?;
    Ok(())
}
