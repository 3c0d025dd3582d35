//! A generic reader of MCAP files with JSON-encoded channels, as columns (`arrc.read_mcap`).
//!
//! The decoding is plain Rust ([`read`], no Python involved, so it runs with the GIL
//! released); [`to_python`] turns the result into `dict[topic, dict[field, array]]`.
//!
//! Rules (documented for users in `arrc.read_mcap` and the stubs):
//! * Messages are grouped by topic (channels sharing a topic are merged) and kept in log-time
//!   order (stable: equal times keep file order), like the official readers' default.
//! * Each message is a JSON value; objects are flattened, nested keys joined with `.`
//!   (`{"pose": {"x": 1}}` gives the field `pose.x`); a message that is not an object is the
//!   field `value`.
//! * A field whose values are numbers is a float64 array (`null` and absent → NaN); booleans a
//!   bool array (float64 with NaN if some message lacks it); arrays of numbers (or `null`) a
//!   2-D float64 array, samples × length (every message must give the same length: otherwise a
//!   `ValueError` naming the field); strings a `list[str | None]`; anything else (arrays of
//!   strings or objects, fields whose type changes between messages) a list of Python objects
//!   as `json.loads` gives them (`None` where absent).
//! * Every topic also has `log_time`: int64 nanoseconds. A message field literally called
//!   `log_time` is returned as `log_time_`.
//! * A channel whose `message_encoding` is not `json` is an error naming the topic and the
//!   encoding, or is left out with `skip_unsupported=True`.

use std::collections::{BTreeMap, HashMap};
use std::path::Path;

use serde_json::Value;

/// Why a file could not be read.
#[derive(Debug)]
pub enum ReadError {
    /// The file could not be read at all.
    Io(std::io::Error),
    /// The file is not a (complete) MCAP file, or a message is not valid JSON; the message.
    Invalid(String),
}

/// One column of a topic.
#[derive(Debug)]
pub enum Column {
    /// Numbers (NaN where missing).
    Float(Vec<f64>),
    /// Booleans.
    Bool(Vec<Option<bool>>),
    /// Arrays of numbers of one length, row-major.
    Matrix {
        /// The length of every array, once one was seen.
        width: Option<usize>,
        /// Rows missing before the width was known.
        leading_missing: usize,
        /// Row-major values.
        data: Vec<f64>,
        /// Rows so far (including missing ones).
        rows: usize,
    },
    /// Strings.
    Str(Vec<Option<String>>),
    /// Anything else, as JSON values (`Null` where missing).
    Any(Vec<Value>),
}

impl Column {
    fn len(&self) -> usize {
        match self {
            Column::Float(v) => v.len(),
            Column::Bool(v) => v.len(),
            Column::Matrix { rows, .. } => *rows,
            Column::Str(v) => v.len(),
            Column::Any(v) => v.len(),
        }
    }

    /// A new column for the first value `v` of a field, after `n` messages without it.
    fn new(v: &Value, n: usize) -> Column {
        let mut c = match v {
            Value::Number(_) | Value::Null => Column::Float(Vec::new()),
            Value::Bool(_) => Column::Bool(Vec::new()),
            Value::String(_) => Column::Str(Vec::new()),
            Value::Array(items) if items.iter().all(|i| i.is_number() || i.is_null()) => {
                Column::Matrix {
                    width: None,
                    leading_missing: 0,
                    data: Vec::new(),
                    rows: 0,
                }
            }
            _ => Column::Any(Vec::new()),
        };
        for _ in 0..n {
            c.push_missing();
        }
        c
    }

    fn push_missing(&mut self) {
        match self {
            Column::Float(v) => v.push(f64::NAN),
            Column::Bool(v) => v.push(None),
            Column::Matrix {
                width,
                leading_missing,
                data,
                rows,
            } => {
                match width {
                    Some(w) => data.extend(std::iter::repeat_n(f64::NAN, *w)),
                    None => *leading_missing += 1,
                }
                *rows += 1;
            }
            Column::Str(v) => v.push(None),
            Column::Any(v) => v.push(Value::Null),
        }
    }

    /// Appends `v`; `Err(())` when `v` does not fit this column's type (the caller then turns
    /// the column into [`Column::Any`]); `Ok(Err(msg))` for a ragged array.
    fn push(&mut self, v: &Value) -> Result<Result<(), String>, ()> {
        if v.is_null() {
            self.push_missing();
            return Ok(Ok(()));
        }
        match (self, v) {
            (Column::Float(c), Value::Number(x)) => c.push(x.as_f64().unwrap_or(f64::NAN)),
            (Column::Bool(c), Value::Bool(b)) => c.push(Some(*b)),
            (Column::Str(c), Value::String(s)) => c.push(Some(s.clone())),
            (Column::Any(c), v) => c.push(v.clone()),
            (
                Column::Matrix {
                    width,
                    leading_missing,
                    data,
                    rows,
                },
                Value::Array(items),
            ) if items.iter().all(|i| i.is_number() || i.is_null()) => {
                match *width {
                    None => {
                        *width = Some(items.len());
                        data.extend(std::iter::repeat_n(
                            f64::NAN,
                            *leading_missing * items.len(),
                        ));
                    }
                    Some(w) if w != items.len() => {
                        return Ok(Err(format!(
                            "arrays of different lengths ({w} before, {} in message {})",
                            items.len(),
                            *rows
                        )));
                    }
                    Some(_) => {}
                }
                data.extend(items.iter().map(|i| i.as_f64().unwrap_or(f64::NAN)));
                *rows += 1;
            }
            _ => return Err(()),
        }
        Ok(Ok(()))
    }

    /// The column as JSON values (for a change to [`Column::Any`]).
    fn to_any(&self) -> Vec<Value> {
        let num = |x: f64| serde_json::Number::from_f64(x).map_or(Value::Null, Value::Number);
        match self {
            Column::Float(v) => v.iter().map(|&x| num(x)).collect(),
            Column::Bool(v) => v
                .iter()
                .map(|b| b.map_or(Value::Null, Value::Bool))
                .collect(),
            Column::Str(v) => v
                .iter()
                .map(|s| s.clone().map_or(Value::Null, Value::String))
                .collect(),
            Column::Any(v) => v.clone(),
            Column::Matrix {
                width,
                leading_missing,
                data,
                rows,
            } => {
                let _ = leading_missing; // already in `data` (as NaN rows) once the width is known
                match *width {
                    None => vec![Value::Null; *rows],
                    Some(0) => vec![Value::Array(Vec::new()); *rows],
                    Some(w) => data
                        .chunks(w)
                        .map(|row| Value::Array(row.iter().map(|&x| num(x)).collect()))
                        .collect(),
                }
            }
        }
    }

    /// Reorders the rows by `order` (a permutation of `0..len`).
    fn permute(&mut self, order: &[usize]) {
        fn pick<T: Clone>(v: &[T], order: &[usize]) -> Vec<T> {
            order.iter().filter_map(|&i| v.get(i).cloned()).collect()
        }
        match self {
            Column::Float(v) => *v = pick(v, order),
            Column::Bool(v) => *v = pick(v, order),
            Column::Str(v) => *v = pick(v, order),
            Column::Any(v) => *v = pick(v, order),
            Column::Matrix {
                width: Some(w),
                data,
                ..
            } if *w > 0 => {
                let w = *w;
                let mut out = Vec::with_capacity(data.len());
                for &i in order {
                    if let Some(row) = data.get(i * w..(i + 1) * w) {
                        out.extend_from_slice(row);
                    }
                }
                *data = out;
            }
            Column::Matrix { .. } => {}
        }
    }
}

/// One topic: its message times and columns (in order of first appearance).
#[derive(Debug, Default)]
pub struct Topic {
    /// Log time of every message, ns.
    pub log_time: Vec<u64>,
    /// (field name, column).
    pub columns: Vec<(String, Column)>,
    index: HashMap<String, usize>,
    /// The message encoding of the topic's channel(s).
    pub encoding: String,
}

impl Topic {
    fn push(&mut self, log_time: u64, value: &Value) -> Result<(), String> {
        let n = self.log_time.len();
        let mut leaves: Vec<(String, &Value)> = Vec::new();
        flatten(String::new(), value, &mut leaves);
        for (name, v) in leaves {
            let name = match name.as_str() {
                "" => "value".to_string(),
                "log_time" => "log_time_".to_string(),
                _ => name,
            };
            let i = match self.index.get(&name) {
                Some(&i) => i,
                None => {
                    self.columns.push((name.clone(), Column::new(v, n)));
                    self.index.insert(name.clone(), self.columns.len() - 1);
                    self.columns.len() - 1
                }
            };
            let Some((_, col)) = self.columns.get_mut(i) else {
                continue;
            };
            if col.len() > n {
                // The same flattened name twice in one message (`{"a.b": 1, "a": {"b": 2}}`):
                // the first one wins.
                continue;
            }
            match col.push(v) {
                Ok(Ok(())) => {}
                Ok(Err(msg)) => return Err(format!("field `{name}`: {msg}")),
                Err(()) => {
                    let mut any = col.to_any();
                    any.push(v.clone());
                    *col = Column::Any(any);
                }
            }
        }
        self.log_time.push(log_time);
        for (_, col) in &mut self.columns {
            if col.len() < n + 1 {
                col.push_missing();
            }
        }
        Ok(())
    }

    /// Stable sort of the messages by log time (a no-op for files written in order).
    fn sort(&mut self) {
        if self.log_time.windows(2).all(|w| w[0] <= w[1]) {
            return;
        }
        let mut order: Vec<usize> = (0..self.log_time.len()).collect();
        order.sort_by_key(|&i| self.log_time.get(i).copied().unwrap_or(0));
        self.log_time = order
            .iter()
            .filter_map(|&i| self.log_time.get(i).copied())
            .collect();
        for (_, c) in &mut self.columns {
            c.permute(&order);
        }
    }
}

fn flatten<'a>(prefix: String, v: &'a Value, out: &mut Vec<(String, &'a Value)>) {
    match v {
        // An empty nested object is a value of its own (a leaf); the top level is always split.
        Value::Object(map) if !map.is_empty() || prefix.is_empty() => {
            for (k, child) in map {
                let key = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                flatten(key, child, out);
            }
        }
        _ => out.push((prefix, v)),
    }
}

fn invalid(path: &Path, e: impl std::fmt::Display) -> ReadError {
    ReadError::Invalid(format!(
        "`{}` is not a readable MCAP file (not MCAP, truncated or corrupt): {e}",
        path.display()
    ))
}

/// Reads every JSON channel of the MCAP file at `path` (see the module docs). `topics`
/// restricts the result to those topics.
pub fn read(
    path: &Path,
    topics: Option<&[String]>,
    skip_unsupported: bool,
) -> Result<BTreeMap<String, Topic>, ReadError> {
    let bytes = std::fs::read(path).map_err(ReadError::Io)?;
    let wanted = |t: &str| topics.is_none_or(|ts| ts.iter().any(|x| x == t));
    let mut out: BTreeMap<String, Topic> = BTreeMap::new();
    let check = |topic: &str, encoding: &str, out: &mut BTreeMap<String, Topic>| {
        if encoding == "json" {
            let t = out.entry(topic.to_string()).or_default();
            t.encoding = encoding.to_string();
            Ok(true)
        } else if skip_unsupported {
            Ok(false)
        } else {
            Err(ReadError::Invalid(format!(
                "`{}`: topic `{topic}` has message encoding `{encoding}`; read_mcap decodes \
                 only `json` channels (pass skip_unsupported=True to leave such topics out)",
                path.display()
            )))
        }
    };
    // Channels declared in the summary (also those without messages).
    if let Ok(Some(summary)) = mcap::Summary::read(&bytes) {
        let mut channels: Vec<_> = summary.channels.values().collect();
        channels.sort_by_key(|c| c.id);
        for c in channels {
            if wanted(&c.topic) {
                check(&c.topic, &c.message_encoding, &mut out)?;
            }
        }
    }
    let mut decodable: HashMap<u16, bool> = HashMap::new();
    for message in mcap::MessageStream::new(&bytes).map_err(|e| invalid(path, e))? {
        let message = message.map_err(|e| invalid(path, e))?;
        let ch = &message.channel;
        if !wanted(&ch.topic) {
            continue;
        }
        let ok = match decodable.get(&ch.id) {
            Some(&ok) => ok,
            None => {
                let ok = check(&ch.topic, &ch.message_encoding, &mut out)?;
                decodable.insert(ch.id, ok);
                ok
            }
        };
        if !ok {
            continue;
        }
        let topic = out.entry(ch.topic.clone()).or_default();
        let value: Value = serde_json::from_slice(&message.data).map_err(|e| {
            ReadError::Invalid(format!(
                "`{}`: topic `{}` message {} is not valid JSON: {e}",
                path.display(),
                ch.topic,
                topic.log_time.len()
            ))
        })?;
        topic.push(message.log_time, &value).map_err(|e| {
            ReadError::Invalid(format!("`{}`: topic `{}`: {e}", path.display(), ch.topic))
        })?;
    }
    for t in out.values_mut() {
        t.sort();
    }
    Ok(out)
}

/// The metadata records of the MCAP file at `path`: name → key → value.
pub fn metadata(path: &Path) -> Result<BTreeMap<String, BTreeMap<String, String>>, ReadError> {
    let bytes = std::fs::read(path).map_err(ReadError::Io)?;
    let mut out = BTreeMap::new();
    for record in mcap::read::LinearReader::new(&bytes).map_err(|e| invalid(path, e))? {
        if let mcap::records::Record::Metadata(m) = record.map_err(|e| invalid(path, e))? {
            out.insert(m.name, m.metadata);
        }
    }
    Ok(out)
}

pub mod py {
    //! The Python side: columns into numpy arrays, lists and dicts.

    use std::collections::BTreeMap;

    use numpy::IntoPyArray;
    use pyo3::exceptions::PyValueError;
    use pyo3::prelude::*;
    use pyo3::types::{PyDict, PyList};
    use serde_json::Value;

    use super::{Column, ReadError, Topic};
    use crate::controllers::matrix;
    use crate::error::io_error;

    /// `ReadError` as a Python exception for `path`.
    pub fn err(path: &std::path::Path, e: ReadError) -> PyErr {
        match e {
            ReadError::Io(e) => {
                io_error(e.kind(), format!("cannot read `{}`: {e}", path.display()))
            }
            ReadError::Invalid(msg) => PyValueError::new_err(msg),
        }
    }

    /// A JSON value as the Python object `json.loads` would give.
    pub fn json<'py>(py: Python<'py>, v: &Value) -> PyResult<Bound<'py, PyAny>> {
        Ok(match v {
            Value::Null => py.None().into_bound(py),
            Value::Bool(b) => b.into_pyobject(py)?.to_owned().into_any(),
            Value::Number(n) => {
                if let Some(i) = n.as_i64() {
                    i.into_pyobject(py)?.into_any()
                } else if let Some(u) = n.as_u64() {
                    u.into_pyobject(py)?.into_any()
                } else {
                    n.as_f64().unwrap_or(f64::NAN).into_pyobject(py)?.into_any()
                }
            }
            Value::String(s) => s.into_pyobject(py)?.into_any(),
            Value::Array(items) => {
                let l = PyList::empty(py);
                for i in items {
                    l.append(json(py, i)?)?;
                }
                l.into_any()
            }
            Value::Object(map) => {
                let d = PyDict::new(py);
                for (k, v) in map {
                    d.set_item(k, json(py, v)?)?;
                }
                d.into_any()
            }
        })
    }

    fn column<'py>(py: Python<'py>, c: Column) -> PyResult<Bound<'py, PyAny>> {
        Ok(match c {
            Column::Float(v) => v.into_pyarray(py).into_any(),
            Column::Bool(v) => {
                if v.iter().all(Option::is_some) {
                    v.into_iter()
                        .map(|b| b.unwrap_or(false))
                        .collect::<Vec<bool>>()
                        .into_pyarray(py)
                        .into_any()
                } else {
                    v.into_iter()
                        .map(|b| b.map_or(f64::NAN, f64::from))
                        .collect::<Vec<f64>>()
                        .into_pyarray(py)
                        .into_any()
                }
            }
            Column::Matrix {
                width,
                leading_missing,
                data,
                rows,
            } => {
                // All rows missing: width unknown, 0 columns.
                let w = width.unwrap_or(0);
                let data = if width.is_none() {
                    debug_assert_eq!(leading_missing, rows);
                    Vec::new()
                } else {
                    data
                };
                matrix(py, rows, w, data)?.into_any()
            }
            Column::Str(v) => PyList::new(py, v)?.into_any(),
            Column::Any(v) => {
                let l = PyList::empty(py);
                for x in &v {
                    l.append(json(py, x)?)?;
                }
                l.into_any()
            }
        })
    }

    /// `dict[topic, dict[field, array]]` with `log_time` (int64 ns) per topic.
    pub fn topics(py: Python<'_>, topics: BTreeMap<String, Topic>) -> PyResult<Bound<'_, PyDict>> {
        let out = PyDict::new(py);
        for (name, t) in topics {
            let d = PyDict::new(py);
            let times: Vec<i64> = t
                .log_time
                .iter()
                .map(|&x| i64::try_from(x).unwrap_or(i64::MAX))
                .collect();
            d.set_item("log_time", times.into_pyarray(py))?;
            for (field, c) in t.columns {
                d.set_item(field, column(py, c)?)?;
            }
            out.set_item(name, d)?;
        }
        Ok(out)
    }
}
