//! # arrc-py
//!
//! The extension module `arrc._arrc` behind the Python package `arrc` (see `python/arrc`):
//! the controllers of arrc-core as classes (`controllers.rs`), the simulator of arrc-sim
//! (`simulate`, `sim.rs`) and a generic MCAP reader (`mcap_read.rs`).
//!
//! The logic is plain Rust in the other crates (and in `mcap_read::read`); the functions here
//! only convert arguments, arrays and errors (rust-numpy style). Long work (a simulation, a
//! `step_array`, reading a log) runs with the GIL released, so Python threads can run
//! simulations in parallel. Bad arguments raise `TypeError`/`ValueError` naming the argument;
//! nothing here unwraps user input.

mod controllers;
mod convert;
mod error;
mod mcap_read;
mod sim;

use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Reads the JSON channels of any MCAP file into numpy arrays:
/// `{topic: {field: array, "log_time": int64 ns}}`.
///
/// Nested objects are flattened with "."; numbers become float64 arrays (NaN where null or
/// absent), booleans bool arrays, arrays of numbers 2-D float64 arrays (samples x length; a
/// length that changes raises ValueError naming the field), strings lists of str, anything else
/// lists of Python objects. Messages are in log-time order. `topics` keeps only those topics. A
/// channel that is not JSON raises ValueError naming its topic and encoding, unless
/// `skip_unsupported=True`; a file that is not MCAP (or is truncated) raises ValueError; a
/// missing one FileNotFoundError.
#[pyfunction]
#[pyo3(signature = (path, *, topics=None, skip_unsupported=None))]
fn read_mcap<'py>(
    py: Python<'py>,
    path: &Bound<'py, PyAny>,
    topics: Option<&Bound<'py, PyAny>>,
    skip_unsupported: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let path = convert::path_arg(path, "path")?;
    let topics: Option<Vec<String>> = match topics {
        Some(t) if !t.is_none() => Some(convert::arg(t, "topics", "a sequence of str")?),
        _ => None,
    };
    let skip_unsupported: bool = match skip_unsupported {
        Some(s) => convert::arg(s, "skip_unsupported", "a bool")?,
        None => false,
    };
    // Decompressing and parsing is pure Rust: release the GIL meanwhile.
    let result = py.detach(|| mcap_read::read(&path, topics.as_deref(), skip_unsupported));
    let topics = result.map_err(|e| mcap_read::py::err(&path, e))?;
    mcap_read::py::topics(py, topics)
}

/// The metadata records of an MCAP file: `{name: {key: value}}` (this project's logs have
/// "arrc": scenario, controller, controller_params, seed, sample_rate_hz, version).
#[pyfunction]
fn read_metadata<'py>(py: Python<'py>, path: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyDict>> {
    let path = convert::path_arg(path, "path")?;
    let records = py
        .detach(|| mcap_read::metadata(&path))
        .map_err(|e| mcap_read::py::err(&path, e))?;
    let out = PyDict::new(py);
    for (name, map) in records {
        let d = PyDict::new(py);
        for (k, v) in map {
            d.set_item(k, v)?;
        }
        out.set_item(name, d)?;
    }
    Ok(out)
}

/// The extension module `arrc._arrc`.
#[pymodule]
fn _arrc(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<controllers::PyArc>()?;
    m.add_class::<controllers::PyArrc>()?;
    m.add_class::<controllers::PyDtrc>()?;
    m.add_function(wrap_pyfunction!(read_mcap, m)?)?;
    m.add_function(wrap_pyfunction!(read_metadata, m)?)?;
    sim::register(m)?;
    Ok(())
}
