//! Conversions of Python arguments (numbers, sequences, numpy arrays) into Rust values, with
//! errors that name the argument.

use numpy::{PyArrayDescrMethods, PyReadonlyArray1, PyUntypedArray, PyUntypedArrayMethods};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use serde_json::Value;

/// A 1-D array argument as a `Vec<f64>` (copied, so the GIL can be released while it is used
/// without Python code changing it underneath).
///
/// Accepts a 1-D numpy array of a real dtype (float, int, unsigned; converted to float64) or a
/// list/tuple of numbers. Anything else is a `TypeError`, another number of dimensions a
/// `ValueError`, both naming `name`.
pub fn vec_f64(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<f64>> {
    let py = obj.py();
    let type_err = |detail: String| {
        PyTypeError::new_err(format!(
            "argument `{name}` must be a 1-D float64 numpy array (or a sequence of numbers), {detail}"
        ))
    };
    let array = if let Ok(a) = obj.cast::<PyUntypedArray>() {
        let kind = a.dtype().kind();
        if !matches!(kind, b'f' | b'i' | b'u') {
            return Err(type_err(format!("got an array of dtype {}", a.dtype())));
        }
        a.clone().into_any()
    } else if obj.is_instance_of::<PyList>() || obj.is_instance_of::<PyTuple>() {
        obj.clone()
    } else {
        let ty = obj
            .get_type()
            .name()
            .map(|n| n.to_string())
            .unwrap_or_default();
        return Err(type_err(format!("got {ty}")));
    };
    let np = py.import("numpy")?;
    let kwargs = pyo3::types::PyDict::new(py);
    kwargs.set_item("dtype", np.getattr("float64")?)?;
    let converted = np
        .call_method("asarray", (array,), Some(&kwargs))
        .map_err(|e| type_err(format!("but it could not be converted: {e}")))?;
    let ndim = converted
        .cast::<PyUntypedArray>()
        .map(|a| a.ndim())
        .unwrap_or(0);
    if ndim != 1 {
        return Err(PyValueError::new_err(format!(
            "argument `{name}` must be 1-D, got an array with {ndim} dimensions"
        )));
    }
    let ro: PyReadonlyArray1<'_, f64> = converted
        .extract()
        .map_err(|e| type_err(format!("but it could not be read as float64: {e}")))?;
    Ok(ro.as_array().to_vec())
}

/// A Python value given as a controller keyword (`ARC(k=30)`) or a scenario/controller override
/// (`simulate(..., k=30)`) as TOML.
///
/// bool, int, float, str and (nested) lists/tuples/1-D arrays of these; anything else is a
/// `TypeError` naming the argument.
pub fn toml_value(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<toml::Value> {
    value(obj, name, false)
}

/// [`toml_value`] that also takes dicts with str keys, as TOML tables: a scenario field given
/// whole (`faults=[{"kind": "encoder-glitch", ...}]`).
pub fn toml_value_with_tables(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<toml::Value> {
    value(obj, name, true)
}

fn value(obj: &Bound<'_, PyAny>, name: &str, tables: bool) -> PyResult<toml::Value> {
    let type_err = || {
        let ty = obj
            .get_type()
            .name()
            .map(|n| n.to_string())
            .unwrap_or_default();
        PyTypeError::new_err(format!(
            "`{name}`: values may be bool, int, float, str or a list of numbers, got {ty}"
        ))
    };
    if obj.is_instance_of::<PyBool>() {
        return Ok(toml::Value::Boolean(obj.extract()?));
    }
    if obj.is_instance_of::<PyInt>() {
        let v: i64 = obj.extract().map_err(|_| {
            PyValueError::new_err(format!("`{name}`: integer out of the 64-bit range"))
        })?;
        return Ok(toml::Value::Integer(v));
    }
    if obj.is_instance_of::<PyFloat>() {
        return Ok(toml::Value::Float(obj.extract()?));
    }
    if obj.is_instance_of::<PyString>() {
        return Ok(toml::Value::String(obj.extract()?));
    }
    // numpy scalars (np.int64, np.float32, np.bool_) and 1-D arrays.
    if let Ok(a) = obj.cast::<PyUntypedArray>() {
        if a.ndim() != 1 {
            return Err(type_err());
        }
        let list = obj.call_method0("tolist")?;
        return value(&list, name, tables);
    }
    if obj.is_instance_of::<PyList>() || obj.is_instance_of::<PyTuple>() {
        let mut items = Vec::new();
        for item in obj.try_iter()? {
            items.push(value(&item?, name, tables)?);
        }
        return Ok(toml::Value::Array(items));
    }
    // A table (`faults=[{"kind": "encoder-glitch", "t_s": 1.5, ...}]`): str keys only.
    if let (true, Ok(d)) = (tables, obj.cast::<PyDict>()) {
        let mut table = toml::Table::new();
        for (k, v) in d.iter() {
            let key: String = k.extract().map_err(|_| {
                PyTypeError::new_err(format!(
                    "override `{name}`: dict keys must be str, got {}",
                    type_name(&k)
                ))
            })?;
            let item = value(&v, &format!("{name}.{key}"), tables)?;
            table.insert(key, item);
        }
        return Ok(toml::Value::Table(table));
    }
    if obj.hasattr("dtype")? && obj.hasattr("item")? {
        let item = obj.call_method0("item")?;
        if !item.is(obj) {
            return value(&item, name, tables);
        }
    }
    Err(type_err())
}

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
/// defaults and metrics.
pub fn json_to_py<'py>(py: Python<'py>, v: &Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match v {
        Value::Null => py.None().into_bound(py),
        Value::Bool(b) => PyBool::new(py, *b).to_owned().into_any(),
        Value::Number(n) => match (n.as_i64(), n.as_u64()) {
            (Some(i), _) => i.into_pyobject(py)?.into_any(),
            (None, Some(u)) => u.into_pyobject(py)?.into_any(),
            _ => n.as_f64().unwrap_or(f64::NAN).into_pyobject(py)?.into_any(),
        },
        Value::String(s) => PyString::new(py, s).into_any(),
        Value::Array(xs) => {
            let items = xs
                .iter()
                .map(|x| json_to_py(py, x))
                .collect::<PyResult<Vec<_>>>()?;
            PyList::new(py, items)?.into_any()
        }
        Value::Object(m) => {
            let d = PyDict::new(py);
            for (k, x) in m {
                d.set_item(k, json_to_py(py, x)?)?;
            }
            d.into_any()
        }
    })
}
