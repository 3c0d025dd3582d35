//! Conversions of Python arguments (numbers, sequences, numpy arrays) into Rust values, with
//! errors that name the argument.

use numpy::{
    AllowTypeChange, PyArrayDescrMethods, PyArrayLike1, PyUntypedArray, PyUntypedArrayMethods,
};
use pyo3::exceptions::{PyMemoryError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyInt, PyList, PyString, PyTuple};
use serde_json::Value;

/// A 1-D array argument as a `Vec<f64>` (copied, so the GIL can be released while it is used
/// without Python code changing it underneath).
///
/// Accepts a 1-D numpy array of a real dtype (float, int, unsigned; converted to float64 by
/// rust-numpy's [`PyArrayLike1`]) or a list/tuple of numbers. Anything else is a `TypeError`,
/// another number of dimensions a `ValueError`, both naming `name`; an array too large to copy
/// is a `MemoryError`.
pub fn vec_f64(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<f64>> {
    let type_err = |detail: String| {
        PyTypeError::new_err(format!(
            "argument `{name}` must be a 1-D float64 numpy array (or a sequence of numbers), {detail}"
        ))
    };
    if let Ok(a) = obj.cast::<PyUntypedArray>() {
        if !matches!(a.dtype().kind(), b'f' | b'i' | b'u') {
            return Err(type_err(format!("got an array of dtype {}", a.dtype())));
        }
        if a.ndim() != 1 {
            return Err(PyValueError::new_err(format!(
                "argument `{name}` must be 1-D, got an array with {} dimensions",
                a.ndim()
            )));
        }
    } else if !(obj.is_instance_of::<PyList>() || obj.is_instance_of::<PyTuple>()) {
        return Err(type_err(format!("got {}", type_name(obj))));
    }
    let array: PyArrayLike1<'_, f64, AllowTypeChange> = obj
        .extract()
        .map_err(|e| type_err(format!("but it could not be converted: {e}")))?;
    let view = array.as_array();
    let mut out = Vec::new();
    out.try_reserve_exact(view.len()).map_err(|_| {
        PyMemoryError::new_err(format!(
            "argument `{name}`: cannot copy {} values",
            view.len()
        ))
    })?;
    out.extend(view.iter());
    Ok(out)
}

/// A Python value given as a controller keyword (`ARC(k=30)`), a scenario/controller override
/// (`simulate(..., k=30)`, `faults=[{"kind": "encoder-glitch", ...}]`) or a grid value, as the
/// TOML value the settings are read from, by pythonize (serde): bool, int, float, str, lists,
/// tuples and dicts with str keys; a numpy array or scalar as its `tolist()`. Anything else is
/// a `TypeError` naming the argument.
pub fn toml_value(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<toml::Value> {
    value(obj, name, true)
}

/// [`toml_value`] for a controller parameter, which is never a table: a dict anywhere in it is
/// a `TypeError` naming the argument.
pub fn parameter_value(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<toml::Value> {
    value(obj, name, false)
}

fn has_table(v: &toml::Value) -> bool {
    match v {
        toml::Value::Table(_) => true,
        toml::Value::Array(xs) => xs.iter().any(has_table),
        _ => false,
    }
}

fn value(obj: &Bound<'_, PyAny>, name: &str, tables: bool) -> PyResult<toml::Value> {
    let py = obj.py();
    let np = py.import("numpy")?;
    let plain =
        if obj.is_instance(&np.getattr("ndarray")?)? || obj.is_instance(&np.getattr("generic")?)? {
            obj.call_method0("tolist")?
        } else {
            obj.clone()
        };
    if obj.is_instance_of::<PyInt>() && obj.extract::<i64>().is_err() {
        return Err(PyValueError::new_err(format!(
            "`{name}`: integer out of the 64-bit range, got {obj}"
        )));
    }
    let what = if tables {
        "bool, int (64-bit), float, str, or lists and dicts of these"
    } else {
        "bool, int (64-bit), float, str or a list of numbers"
    };
    let refused = |detail: String| {
        PyTypeError::new_err(format!(
            "`{name}`: values may be {what}, got {}{detail}",
            type_name(obj)
        ))
    };
    let v =
        pythonize::depythonize::<toml::Value>(&plain).map_err(|e| refused(format!(" ({e})")))?;
    if !tables && has_table(&v) {
        return Err(refused(String::new()));
    }
    Ok(v)
}

/// The type name of `obj`, for messages.
pub fn type_name(obj: &Bound<'_, PyAny>) -> String {
    obj.get_type()
        .name()
        .map(|n| n.to_string())
        .unwrap_or_default()
}

/// Extracts `T` from a keyword or positional argument, with a `TypeError` that names it
/// (PyO3 only attaches the name as a note, which `str(e)` does not show).
pub fn arg<'py, T>(obj: &Bound<'py, PyAny>, name: &str, what: &str) -> PyResult<T>
where
    T: pyo3::conversion::FromPyObjectOwned<'py>,
{
    obj.extract::<T>().map_err(|_| {
        PyTypeError::new_err(format!(
            "argument `{name}` must be {what}, got {}",
            type_name(obj)
        ))
    })
}

/// A real-number argument (float or int; not bool, not str).
pub fn f64_arg(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<f64> {
    if obj.is_instance_of::<PyBool>() || obj.is_instance_of::<PyString>() {
        return Err(PyTypeError::new_err(format!(
            "argument `{name}` must be a real number, got {}",
            type_name(obj)
        )));
    }
    arg(obj, name, "a real number")
}

/// An optional real-number argument (`None` or absent → `None`).
pub fn opt_f64(obj: Option<&Bound<'_, PyAny>>, name: &str) -> PyResult<Option<f64>> {
    match obj {
        Some(o) if !o.is_none() => f64_arg(o, name).map(Some),
        _ => Ok(None),
    }
}

/// A filesystem path argument (str or os.PathLike).
pub fn path_arg(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<std::path::PathBuf> {
    arg(obj, name, "a path (str or os.PathLike)")
}

/// A JSON value as a Python object (dict, list, float, int, str, bool, None): settings,
/// defaults and metrics, by pythonize.
pub fn json_to_py<'py>(py: Python<'py>, v: &Value) -> PyResult<Bound<'py, PyAny>> {
    pythonize::pythonize(py, v).map_err(|e| PyValueError::new_err(format!("conversion: {e}")))
}

/// The `profile` argument: `None` or absent → `Profile::Ideal`, else `"ideal"` or `"paper"`.
pub fn profile_arg(obj: Option<&Bound<'_, PyAny>>) -> PyResult<arrc_sim::Profile> {
    let Some(p) = obj.filter(|p| !p.is_none()) else {
        return Ok(arrc_sim::Profile::Ideal);
    };
    let name: String = arg(p, "profile", "a str (\"ideal\" or \"paper\")")?;
    arrc_sim::Profile::from_name(&name).ok_or_else(|| {
        PyValueError::new_err(format!(
            "argument `profile` must be \"ideal\" or \"paper\", got {name:?}"
        ))
    })
}
