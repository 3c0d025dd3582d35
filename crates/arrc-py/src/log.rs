//! `read_mcap`, `read_metadata` and `SimResult.to_mcap`: thin wrappers over the project's one
//! MCAP writer and reader (the crate `arrc-mcap`); arrc-py parses no MCAP itself.
//!
//! The reader runs on the caller's thread with the GIL released; its cancellation hook
//! ([`arrc_mcap::Cancel`]) takes the GIL every [`CHECK_EVERY`] at most to run Python's signal
//! handlers, so Ctrl-C stops the read where it is and nothing keeps running afterwards (no
//! thread of its own). A binary file object is read through its own `read`/`seek` (the GIL
//! taken for each 256 KiB read).

use std::io::{self, Cursor, Read, Seek, SeekFrom};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use arrc_mcap::{LogData, Metadata, ReadLimits, ReadOptions, WriteOptions};
use numpy::{IntoPyArray, PyArray1};
use pyo3::exceptions::{PyIsADirectoryError, PyTypeError};
use pyo3::prelude::*;
use pyo3::types::{PyByteArray, PyBytes, PyDict, PyMemoryView};

use crate::controllers::matrix;
use crate::convert;
use crate::error::PySimError;

/// How often at most the reader's hook runs Python's signal handlers.
pub const CHECK_EVERY: Duration = Duration::from_millis(2);

/// What `read_mcap` / `read_metadata` read: a path, bytes, or a binary file object.
pub enum Source {
    /// A file (str or os.PathLike).
    Path(PathBuf),
    /// A `bytes` object, read in place (immutable, so the GIL can be released meanwhile).
    Bytes(Py<PyBytes>),
    /// A `bytearray` or `memoryview`, copied first (Python code could change it meanwhile).
    Copied(Vec<u8>),
    /// An object with `read` and `seek` (a file opened with `"rb"`, `io.BytesIO`).
    File(Py<PyAny>),
}

/// The `log` argument as a [`Source`]; anything else is a `TypeError` naming what is allowed.
pub fn source_arg(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Source> {
    if let Ok(b) = obj.cast::<PyBytes>() {
        return Ok(Source::Bytes(b.clone().unbind()));
    }
    if obj.is_instance_of::<PyByteArray>() || obj.is_instance_of::<PyMemoryView>() {
        let copy = obj.py().get_type::<PyBytes>().call1((obj,))?;
        let copy = copy.cast::<PyBytes>()?;
        return Ok(Source::Copied(copy.as_bytes().to_vec()));
    }
    if obj.hasattr("read")? && obj.hasattr("seek")? {
        return Ok(Source::File(obj.clone().unbind()));
    }
    convert::arg(
        obj,
        name,
        "a path (str or os.PathLike), bytes, bytearray, memoryview or a binary file object",
    )
    .map(Source::Path)
}

/// A Python binary file object as `Read + Seek`; the first Python error is kept to be raised
/// as it is.
struct PyFile {
    obj: Py<PyAny>,
    error: Option<PyErr>,
}

impl PyFile {
    fn fail(&mut self, e: PyErr) -> io::Error {
        let msg = e.to_string();
        self.error.get_or_insert(e);
        io::Error::other(msg)
    }
}

impl Read for PyFile {
    fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
        let r = Python::attach(|py| -> PyResult<usize> {
            let data = self.obj.bind(py).call_method1("read", (buf.len(),))?;
            let data = data.cast::<PyBytes>().map_err(|_| {
                PyTypeError::new_err(format!(
                    "the file object's read() returned {}, not bytes: open the file with \"rb\"",
                    data.get_type()
                        .name()
                        .map(|n| n.to_string())
                        .unwrap_or_default()
                ))
            })?;
            let bytes = data.as_bytes();
            let n = bytes.len().min(buf.len());
            if let (Some(dst), Some(src)) = (buf.get_mut(..n), bytes.get(..n)) {
                dst.copy_from_slice(src);
            }
            Ok(n)
        });
        r.map_err(|e| self.fail(e))
    }
}

impl Seek for PyFile {
    fn seek(&mut self, pos: SeekFrom) -> io::Result<u64> {
        let (offset, whence) = match pos {
            SeekFrom::Start(n) => (i128::from(n), 0),
            SeekFrom::Current(n) => (i128::from(n), 1),
            SeekFrom::End(n) => (i128::from(n), 2),
        };
        let r = Python::attach(|py| -> PyResult<u64> {
            self.obj
                .bind(py)
                .call_method1("seek", (offset, whence))?
                .extract()
        });
        r.map_err(|e| self.fail(e))
    }
}

/// Runs `read` with the GIL released and a cancellation hook that runs Python's signal
/// handlers every [`CHECK_EVERY`]; the Python error that stopped it (KeyboardInterrupt, or an
/// error of a file object) is raised as it is.
fn interruptible<T>(
    py: Python<'_>,
    source: Source,
    read: impl FnOnce(&mut dyn ReadSeek, &str, arrc_mcap::Cancel<'_>) -> arrc_mcap::Result<T> + Send,
) -> PyResult<T>
where
    T: Send,
{
    let mut pending: Option<PyErr> = None;
    let mut last = Instant::now();
    let (result, file_error) = {
        let mut hook = || {
            if last.elapsed() < CHECK_EVERY {
                return false;
            }
            last = Instant::now();
            match Python::attach(|py| py.check_signals()) {
                Ok(()) => false,
                Err(e) => {
                    pending = Some(e);
                    true
                }
            }
        };
        match &source {
            Source::Path(path) => {
                let name = path.display().to_string();
                if path.is_dir() {
                    return Err(PyIsADirectoryError::new_err(format!(
                        "cannot read `{name}`: it is a directory"
                    )));
                }
                let mut file = arrc_mcap::open_log(path).map_err(|e| PySimError(e.into()))?;
                let r = py.detach(|| read(&mut file, &name, &mut hook));
                (r, None)
            }
            Source::Bytes(b) => {
                let bytes = b.as_bytes(py);
                let r =
                    py.detach(|| read(&mut Cursor::new(bytes), arrc_mcap::BYTES_NAME, &mut hook));
                (r, None)
            }
            Source::Copied(v) => {
                let r = py.detach(|| {
                    read(
                        &mut Cursor::new(v.as_slice()),
                        arrc_mcap::BYTES_NAME,
                        &mut hook,
                    )
                });
                (r, None)
            }
            Source::File(obj) => {
                let mut file = PyFile {
                    obj: obj.clone_ref(py),
                    error: None,
                };
                let r = py.detach(|| read(&mut file, "<file object>", &mut hook));
                (r, file.error)
            }
        }
    };
    match result {
        Ok(v) => Ok(v),
        Err(e) => Err(match (pending, file_error) {
            (Some(p), _) => p,
            (None, Some(f)) => f,
            (None, None) => PySimError(e.into()).into(),
        }),
    }
}

/// `Read + Seek` as one trait object.
pub trait ReadSeek: Read + Seek {}
impl<T: Read + Seek> ReadSeek for T {}

fn columns<'py>(py: Python<'py>, data: LogData) -> PyResult<Bound<'py, PyDict>> {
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

/// `arrc.read_mcap`: every topic as numpy columns.
pub fn read_mcap<'py>(
    py: Python<'py>,
    source: Source,
    topics: Option<Vec<String>>,
    skip_unsupported: bool,
    limits: ReadLimits,
) -> PyResult<Bound<'py, PyDict>> {
    let options = ReadOptions {
        limits,
        skip_unsupported,
        topics,
    };
    let data = interruptible(py, source, |r, name, cancel| {
        arrc_mcap::read_log_from(r, name, &options, cancel)
    })?;
    columns(py, data)
}

/// `arrc.read_metadata`: the metadata records by name.
pub fn read_metadata<'py>(py: Python<'py>, source: Source) -> PyResult<Bound<'py, PyDict>> {
    let records: Metadata = interruptible(py, source, |r, name, cancel| {
        arrc_mcap::read_metadata_from(r, name, &ReadLimits::default(), cancel)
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

/// The options of `to_mcap(path, *, compression=None, precision=None)` (a single-axis
/// `SimResult` or an X-Y result): `compression` "zstd" (default), "lz4" or "none",
/// `precision` "f64" (default) or "f32"; the log never replaces a path of `protect` (the
/// run's scenario file).
pub fn write_options(
    compression: Option<&Bound<'_, PyAny>>,
    precision: Option<&Bound<'_, PyAny>>,
    protect: Vec<PathBuf>,
) -> PyResult<WriteOptions> {
    let text = |o: Option<&Bound<'_, PyAny>>, name: &str, what: &str| -> PyResult<_> {
        match o {
            Some(o) if !o.is_none() => convert::arg::<String>(o, name, what).map(Some),
            _ => Ok(None),
        }
    };
    let mut options = WriteOptions {
        protect,
        ..WriteOptions::default()
    };
    let names = "a str (\"zstd\", \"lz4\", \"none\")";
    if let Some(c) = text(compression, "compression", names)? {
        options.compression = c
            .parse()
            .map_err(|e: arrc_mcap::Error| PySimError(e.into()))?;
    }
    if let Some(p) = text(precision, "precision", "a str (\"f64\", \"f32\")")? {
        options.precision = p
            .parse()
            .map_err(|e: arrc_mcap::Error| PySimError(e.into()))?;
    }
    Ok(options)
}

/// `to_mcap` of a run (single-axis or X-Y): the Python arguments read into a path and
/// [`WriteOptions`] (the scenario file the run came from, `origin`, protected from being
/// replaced), then `write` (the Rust writer of the run's log, pure Rust) with the GIL
/// released meanwhile.
pub fn to_mcap<F>(
    py: Python<'_>,
    path: &Bound<'_, PyAny>,
    compression: Option<&Bound<'_, PyAny>>,
    precision: Option<&Bound<'_, PyAny>>,
    origin: Option<&PathBuf>,
    write: F,
) -> PyResult<()>
where
    F: FnOnce(&Path, &WriteOptions) -> arrc_sim::Result<PathBuf> + Send,
{
    let path = convert::path_arg(path, "path")?;
    let options = write_options(
        compression,
        precision,
        origin.into_iter().cloned().collect(),
    )?;
    py.detach(|| write(&path, &options)).map_err(PySimError)?;
    Ok(())
}
