//! `read_mcap`, `read_metadata` and `SimResult.to_mcap`: thin wrappers over arrc-sim's one MCAP
//! module (`arrc_sim::mcap_log`); arrc-py parses no MCAP itself.

use std::path::PathBuf;

use arrc_sim::RunResult;
use pyo3::prelude::*;
use pyo3::types::PyDict;

mod imp {
    use super::*;
    use std::sync::mpsc;
    use std::time::Duration;

    use arrc_sim::mcap_log::{read_log_with, ReadLimits, ReadOptions, WriteOptions};
    use numpy::{IntoPyArray, PyArray1};
    use pyo3::exceptions::PyValueError;

    use crate::controllers::matrix;
    use crate::error::PySimError;

    /// A directory is an `OSError` (`IsADirectoryError`), as `open()` has it.
    fn refuse_directory(path: &std::path::Path) -> PyResult<()> {
        if path.is_dir() {
            return Err(pyo3::exceptions::PyIsADirectoryError::new_err(format!(
                "cannot read `{}`: it is a directory",
                path.display()
            )));
        }
        Ok(())
    }

    /// Runs `f` on a thread of its own while this one checks for Ctrl-C every 20 ms; on an
    /// interrupt the Python error is returned at once (the reader finishes in the background
    /// and its result is dropped).
    fn interruptible<T: Send + 'static>(
        py: Python<'_>,
        f: impl FnOnce() -> arrc_sim::Result<T> + Send + 'static,
    ) -> PyResult<T> {
        let (tx, rx) = mpsc::channel();
        std::thread::Builder::new()
            .name("arrc-read".into())
            .spawn(move || {
                let _ = tx.send(f());
            })
            .map_err(|e| {
                pyo3::exceptions::PyOSError::new_err(format!("cannot start a thread: {e}"))
            })?;
        let r = py.detach(move || loop {
            match rx.recv_timeout(Duration::from_millis(20)) {
                Ok(r) => return Ok(r),
                Err(mpsc::RecvTimeoutError::Timeout) => Python::attach(|py| py.check_signals())?,
                Err(mpsc::RecvTimeoutError::Disconnected) => {
                    return Err(PyValueError::new_err(
                        "the MCAP reader stopped unexpectedly",
                    ))
                }
            }
        })?;
        r.map_err(|e| PySimError(e).into())
    }

    pub fn read_mcap<'py>(
        py: Python<'py>,
        path: PathBuf,
        topics: Option<Vec<String>>,
        skip_unsupported: bool,
    ) -> PyResult<Bound<'py, PyDict>> {
        refuse_directory(&path)?;
        let options = ReadOptions {
            limits: ReadLimits::default(),
            skip_unsupported,
            topics,
        };
        let data = interruptible(py, move || read_log_with(&path, &options))?;
        let out = PyDict::new(py);
        for (topic, td) in data.topics {
            let d = PyDict::new(py);
            let times: Vec<i64> = td
                .log_time_ns
                .iter()
                .map(|&t| i64::try_from(t).unwrap_or(i64::MAX))
                .collect();
            d.set_item("log_time", times.into_pyarray(py))?;
            for (field, col) in td.fields {
                let rows = col.rows();
                if col.vector || col.width != 1 {
                    d.set_item(field, matrix(py, rows, col.width, col.values)?)?;
                } else {
                    d.set_item(field, PyArray1::from_vec(py, col.values))?;
                }
            }
            out.set_item(topic, d)?;
        }
        Ok(out)
    }

    pub fn read_metadata<'py>(py: Python<'py>, path: PathBuf) -> PyResult<Bound<'py, PyDict>> {
        refuse_directory(&path)?;
        let records = interruptible(py, move || {
            arrc_sim::mcap_log::read_metadata(&path, &ReadLimits::default())
        })?;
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

    pub fn write_mcap(
        py: Python<'_>,
        result: &RunResult,
        path: PathBuf,
        compression: Option<String>,
        precision: Option<String>,
    ) -> PyResult<()> {
        let mut options = WriteOptions::default();
        if let Some(c) = compression {
            options.compression = c.parse().map_err(PySimError)?;
        }
        if let Some(p) = precision {
            options.precision = p.parse().map_err(PySimError)?;
        }
        // Encoding and compressing is pure Rust: release the GIL meanwhile.
        py.detach(|| result.write_mcap(&path, &options))
            .map_err(PySimError)?;
        Ok(())
    }
}

pub use imp::{read_mcap, read_metadata, write_mcap};
