//! MCAP run logs: one file per run, viewable in Foxglove without plugins, readable from Rust
//! ([`read_log`]) and Python.
//!
//! * Every message is stamped with **simulated** time: `log_time = publish_time =` the sample's
//!   time in integer nanoseconds from 0, computed from the sample index (`round(k·1e9/fs)`, in
//!   integer arithmetic when the rate is a whole number of hertz), so there is no drift and no
//!   wall clock anywhere. The metadata holds no wall-clock time either: equal runs give equal
//!   bytes (zstd is run single-threaded so the bytes do not depend on the machine's core count).
//! * Chunks are zstd-compressed at level 1 (the fastest; float text compresses little better at
//!   higher levels); every channel has a `jsonschema` schema and `json` messages,
//!   which Foxglove decodes natively.
//! * Topics (fields): `/reference` (y_d, v_d, a_d), `/measurement` (y, v), `/state` (x1, x2),
//!   `/error` (e1, xi), `/control` (u, u_a, u_s1, u_s2, u_applied), `/estimate` (theta_hat: array
//!   of numbers), `/disturbance` (d). Non-finite numbers are written as JSON `null` and read back
//!   as NaN.
//! * A metadata record named `"arrc"` ([`METADATA_NAME`]) with: `scenario` (its TOML),
//!   `controller`, `controller_params`, `seed`, `sample_rate_hz` and `version` (this crate's).
//!
//! **Atomic completion.** [`LogWriter::create`] opens `PATH.partial` in the same directory (so it
//! fails before any simulation if the place is not writable) and [`LogWriter::finish`] renames it
//! to `PATH`. A `LogWriter` dropped without `finish` (an error or panic in the run) deletes its
//! `.partial` file; a process killed mid-run leaves only `PATH.partial`. Either way no file at
//! `PATH` ever looks complete without being complete.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use serde::Serialize;

use crate::error::{Result, SimError};

/// Name of the metadata record written by [`LogWriter`].
pub const METADATA_NAME: &str = "arrc";

/// The topics written by [`LogWriter`], in channel order.
pub const TOPICS: [&str; 7] = [
    "/reference",
    "/measurement",
    "/state",
    "/error",
    "/control",
    "/estimate",
    "/disturbance",
];

/// (schema name, field names) of each topic of [`TOPICS`]; `/estimate`'s field is an array.
const SCHEMAS: [(&str, &[&str]); 7] = [
    ("arrc.Reference", &["y_d", "v_d", "a_d"]),
    ("arrc.Measurement", &["y", "v"]),
    ("arrc.State", &["x1", "x2"]),
    ("arrc.Error", &["e1", "xi"]),
    ("arrc.Control", &["u", "u_a", "u_s1", "u_s2", "u_applied"]),
    ("arrc.Estimate", &["theta_hat"]),
    ("arrc.Disturbance", &["d"]),
];

/// Field descriptions used in the JSON schemas.
fn describe(field: &str) -> &'static str {
    match field {
        "y_d" => "desired position y_d, m",
        "v_d" => "desired velocity, m/s",
        "a_d" => "desired acceleration, m/s^2",
        "y" => "measured (quantised) position, m",
        "v" => "estimated velocity, m/s",
        "x1" => "true position x1, m",
        "x2" => "true velocity x2, m/s",
        "e1" => "tracking error e1 = x1 - y_d on the true position, m",
        "xi" => "the controller's error metric: xi = de1/dt + l1 e1 (44) in m/s for ARC and ARRC, z = x - x_d on system (1), e1 in m for DTRC and PID",
        "u" => "controller output u, V",
        "u_a" => "model compensation u_a, V",
        "u_s1" => "robust feedback u_s1, V",
        "u_s2" => "robust term u_s2, V",
        "u_applied" => "saturated input held over the sample, V",
        "theta_hat" => "parameter estimate theta_hat",
        "d" => "disturbance d, V",
        _ => "",
    }
}

/// The run's description stored in the `"arrc"` metadata record.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct LogMetadata {
    /// The scenario as TOML ([`crate::Scenario::to_toml_string`]).
    pub scenario_toml: String,
    /// The controller's name (`arc`, `arrc`, `dtrc`, ...).
    pub controller: String,
    /// The controller's parameters, as text chosen by the caller (e.g. TOML or JSON).
    pub controller_params: String,
    /// The noise seed.
    pub seed: u64,
    /// The sample rate, Hz (> 0): sets the log times.
    pub sample_rate_hz: f64,
}

/// Everything logged for one sample. `theta_hat` borrows the controller's estimate, so logging
/// allocates nothing per sample.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LogSample<'a> {
    /// Desired position, m.
    pub y_d: f64,
    /// Desired velocity, m/s.
    pub v_d: f64,
    /// Desired acceleration, m/s².
    pub a_d: f64,
    /// Measured position, m.
    pub y: f64,
    /// Estimated velocity, m/s.
    pub v: f64,
    /// True position, m.
    pub x1: f64,
    /// True velocity, m/s.
    pub x2: f64,
    /// Tracking error e1 = x1 − y_d on the true position, m.
    pub e1: f64,
    /// The controller's error metric: ξ (44) for ARC/ARRC (m/s), z on system (1), e1 for DTRC/PID (m).
    pub xi: f64,
    /// Controller output, V.
    pub u: f64,
    /// Model compensation u_a, V.
    pub u_a: f64,
    /// Robust feedback u_s1, V.
    pub u_s1: f64,
    /// Robust term u_s2, V.
    pub u_s2: f64,
    /// Saturated input applied to the plant, V.
    pub u_applied: f64,
    /// Parameter estimate θ̂ (any length, may be empty).
    pub theta_hat: &'a [f64],
    /// Disturbance, V.
    pub d: f64,
}

#[derive(Serialize)]
struct ReferenceMsg {
    y_d: f64,
    v_d: f64,
    a_d: f64,
}
#[derive(Serialize)]
struct MeasurementMsg {
    y: f64,
    v: f64,
}
#[derive(Serialize)]
struct StateMsg {
    x1: f64,
    x2: f64,
}
#[derive(Serialize)]
struct ErrorMsg {
    e1: f64,
    xi: f64,
}
#[derive(Serialize)]
struct ControlMsg {
    u: f64,
    u_a: f64,
    u_s1: f64,
    u_s2: f64,
    u_applied: f64,
}
#[derive(Serialize)]
struct EstimateMsg<'a> {
    theta_hat: &'a [f64],
}
#[derive(Serialize)]
struct DisturbanceMsg {
    d: f64,
}

/// The JSON schema of one topic.
fn json_schema(title: &str, fields: &[&str]) -> String {
    let mut props = serde_json::Map::new();
    for &f in fields {
        let value = if f == "theta_hat" {
            serde_json::json!({"type": "array", "items": {"type": "number"}, "description": describe(f)})
        } else {
            serde_json::json!({"type": "number", "description": describe(f)})
        };
        props.insert(f.to_string(), value);
    }
    serde_json::json!({
        "title": title,
        "type": "object",
        "properties": props,
        "required": fields,
    })
    .to_string()
}

/// Log time in ns of sample `k` at `rate` Hz (see the module docs).
fn sample_time_ns(k: u64, rate: f64) -> u64 {
    if rate.fract() == 0.0 && rate >= 1.0 && rate <= u64::MAX as f64 {
        let r = rate as u128;
        let ns = (u128::from(k) * 1_000_000_000 + r / 2) / r;
        u64::try_from(ns).unwrap_or(u64::MAX)
    } else {
        (k as f64 * 1e9 / rate).round() as u64
    }
}

type McapWriter = mcap::Writer<BufWriter<File>>;

/// Writes one run's MCAP log (see the module docs for topics, timing and atomic completion).
pub struct LogWriter {
    path: PathBuf,
    partial: PathBuf,
    writer: Option<McapWriter>,
    channels: [u16; 7],
    buf: Vec<u8>,
    sample_rate_hz: f64,
    messages: u64,
}

impl std::fmt::Debug for LogWriter {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LogWriter")
            .field("path", &self.path)
            .field("partial", &self.partial)
            .field("messages", &self.messages)
            .finish_non_exhaustive()
    }
}

/// `PATH.partial` beside `PATH`.
pub fn partial_path(path: &Path) -> PathBuf {
    let mut name = path.as_os_str().to_owned();
    name.push(".partial");
    PathBuf::from(name)
}

impl LogWriter {
    /// Opens `PATH.partial` for writing and writes the header, schemas, channels and the
    /// `"arrc"` metadata record. Fails (before any simulation) if the file cannot be created,
    /// if `PATH` is a directory, or if `metadata.sample_rate_hz` is not finite and positive.
    pub fn create(path: impl AsRef<Path>, metadata: &LogMetadata) -> Result<LogWriter> {
        let path = path.as_ref().to_path_buf();
        crate::error::positive("sample_rate_hz", metadata.sample_rate_hz)?;
        if path.is_dir() {
            return Err(SimError::Io {
                action: "cannot write log file over the directory",
                path,
                source: std::io::Error::from(std::io::ErrorKind::IsADirectory),
            });
        }
        let partial = partial_path(&path);
        let file = File::create(&partial).map_err(|source| SimError::Io {
            action: "cannot create log file",
            path: partial.clone(),
            source,
        })?;
        // An older log at PATH would look like this run's if the run were interrupted: remove it
        // now that the new file could be created.
        if path.exists() {
            std::fs::remove_file(&path).map_err(|source| SimError::Io {
                action: "cannot replace the old log file",
                path: path.clone(),
                source,
            })?;
        }
        let mcap_err = |source| SimError::Mcap {
            path: partial.clone(),
            source,
        };
        let mut writer = mcap::WriteOptions::new()
            .compression(Some(mcap::Compression::Zstd))
            .compression_threads(0)
            .compression_level(1)
            .create(BufWriter::new(file))
            .map_err(mcap_err)?;
        let mut channels = [0u16; 7];
        for ((slot, topic), (name, fields)) in channels.iter_mut().zip(TOPICS).zip(SCHEMAS) {
            let schema = json_schema(name, fields);
            let schema_id = writer
                .add_schema(name, "jsonschema", schema.as_bytes())
                .map_err(mcap_err)?;
            *slot = writer
                .add_channel(schema_id, topic, "json", &BTreeMap::new())
                .map_err(mcap_err)?;
        }
        let mut map = BTreeMap::new();
        map.insert("scenario".to_string(), metadata.scenario_toml.clone());
        map.insert("controller".to_string(), metadata.controller.clone());
        map.insert(
            "controller_params".to_string(),
            metadata.controller_params.clone(),
        );
        map.insert("seed".to_string(), metadata.seed.to_string());
        map.insert(
            "sample_rate_hz".to_string(),
            metadata.sample_rate_hz.to_string(),
        );
        map.insert("version".to_string(), env!("CARGO_PKG_VERSION").to_string());
        writer
            .write_metadata(&mcap::records::Metadata {
                name: METADATA_NAME.to_string(),
                metadata: map,
            })
            .map_err(mcap_err)?;
        Ok(LogWriter {
            path,
            partial,
            writer: Some(writer),
            channels,
            buf: Vec::with_capacity(256),
            sample_rate_hz: metadata.sample_rate_hz,
            messages: 0,
        })
    }

    /// The final path (valid after [`LogWriter::finish`]).
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The `.partial` path being written.
    pub fn partial_path(&self) -> &Path {
        &self.partial
    }

    /// Number of samples written so far.
    pub fn samples(&self) -> u64 {
        self.messages
    }

    fn put<T: Serialize>(&mut self, channel: usize, topic: &str, k: u64, msg: &T) -> Result<()> {
        self.buf.clear();
        serde_json::to_writer(&mut self.buf, msg).map_err(|source| SimError::Json {
            topic: topic.to_string(),
            source,
        })?;
        let time = sample_time_ns(k, self.sample_rate_hz);
        let header = mcap::records::MessageHeader {
            channel_id: self.channels.get(channel).copied().unwrap_or(0),
            sequence: k as u32,
            log_time: time,
            publish_time: time,
        };
        match self.writer.as_mut() {
            Some(w) => w
                .write_to_known_channel(&header, &self.buf)
                .map_err(|source| SimError::Mcap {
                    path: self.partial.clone(),
                    source,
                }),
            None => Ok(()),
        }
    }

    /// Writes sample `k` (time `k / sample_rate_hz`) on every topic.
    pub fn write(&mut self, k: u64, s: &LogSample<'_>) -> Result<()> {
        self.put(
            0,
            "/reference",
            k,
            &ReferenceMsg {
                y_d: s.y_d,
                v_d: s.v_d,
                a_d: s.a_d,
            },
        )?;
        self.put(1, "/measurement", k, &MeasurementMsg { y: s.y, v: s.v })?;
        self.put(2, "/state", k, &StateMsg { x1: s.x1, x2: s.x2 })?;
        self.put(3, "/error", k, &ErrorMsg { e1: s.e1, xi: s.xi })?;
        self.put(
            4,
            "/control",
            k,
            &ControlMsg {
                u: s.u,
                u_a: s.u_a,
                u_s1: s.u_s1,
                u_s2: s.u_s2,
                u_applied: s.u_applied,
            },
        )?;
        self.put(
            5,
            "/estimate",
            k,
            &EstimateMsg {
                theta_hat: s.theta_hat,
            },
        )?;
        self.put(6, "/disturbance", k, &DisturbanceMsg { d: s.d })?;
        self.messages += 1;
        Ok(())
    }

    /// Writes the summary and footer, flushes, and renames `PATH.partial` to `PATH`.
    /// Returns `PATH`.
    pub fn finish(mut self) -> Result<PathBuf> {
        let partial = self.partial.clone();
        let mcap_err = |source| SimError::Mcap {
            path: partial.clone(),
            source,
        };
        let io_err = |source| SimError::Io {
            action: "cannot flush log file",
            path: partial.clone(),
            source,
        };
        if let Some(mut writer) = self.writer.take() {
            writer.finish().map_err(mcap_err)?;
            let file = writer
                .into_inner()
                .into_inner()
                .map_err(|e| io_err(e.into_error()))?;
            file.sync_all().map_err(io_err)?;
        }
        std::fs::rename(&self.partial, &self.path).map_err(|source| SimError::Io {
            action: "cannot rename the finished log to its final path",
            path: self.path.clone(),
            source,
        })?;
        // Mark as done: Drop must not delete anything now.
        self.partial = PathBuf::new();
        Ok(self.path.clone())
    }
}

impl Drop for LogWriter {
    /// An unfinished log is deleted (see the module docs).
    fn drop(&mut self) {
        if self.partial.as_os_str().is_empty() {
            return;
        }
        // The MCAP writer's own Drop completes the file; close it before deleting.
        drop(self.writer.take());
        let _ = std::fs::remove_file(&self.partial);
    }
}

/// One topic's series read back from a log.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TopicSeries {
    /// Log time of each message, ns.
    pub log_time_ns: Vec<u64>,
    /// Numeric fields (nested objects flattened as `a.b`): one value per message, NaN where a
    /// message lacks the field or has `null`.
    pub fields: BTreeMap<String, Vec<f64>>,
    /// Array-of-number fields: one vector per message (empty where a message lacks it).
    pub arrays: BTreeMap<String, Vec<Vec<f64>>>,
}

impl TopicSeries {
    /// Number of messages.
    pub fn len(&self) -> usize {
        self.log_time_ns.len()
    }

    /// True when the topic has no message.
    pub fn is_empty(&self) -> bool {
        self.log_time_ns.is_empty()
    }

    /// Log times in seconds.
    pub fn times_s(&self) -> Vec<f64> {
        self.log_time_ns.iter().map(|&t| t as f64 * 1e-9).collect()
    }

    fn push(&mut self, log_time: u64, value: &serde_json::Value) {
        let n = self.log_time_ns.len();
        self.log_time_ns.push(log_time);
        let mut stack: Vec<(String, &serde_json::Value)> = vec![(String::new(), value)];
        while let Some((prefix, v)) = stack.pop() {
            match v {
                serde_json::Value::Object(map) => {
                    for (k, child) in map {
                        let key = if prefix.is_empty() {
                            k.clone()
                        } else {
                            format!("{prefix}.{k}")
                        };
                        stack.push((key, child));
                    }
                }
                serde_json::Value::Number(x) => {
                    let s = self
                        .fields
                        .entry(prefix)
                        .or_insert_with(|| vec![f64::NAN; n]);
                    s.push(x.as_f64().unwrap_or(f64::NAN));
                }
                serde_json::Value::Null
                    if !prefix.is_empty() && !self.arrays.contains_key(&prefix) =>
                {
                    let s = self
                        .fields
                        .entry(prefix)
                        .or_insert_with(|| vec![f64::NAN; n]);
                    s.push(f64::NAN);
                }
                serde_json::Value::Array(items)
                    if !prefix.is_empty() && items.iter().all(|i| i.is_number() || i.is_null()) =>
                {
                    let s = self
                        .arrays
                        .entry(prefix)
                        .or_insert_with(|| vec![Vec::new(); n]);
                    s.push(
                        items
                            .iter()
                            .map(|i| i.as_f64().unwrap_or(f64::NAN))
                            .collect(),
                    );
                }
                _ => {}
            }
        }
        // Pad fields this message lacked.
        for s in self.fields.values_mut() {
            if s.len() < n + 1 {
                s.push(f64::NAN);
            }
        }
        for s in self.arrays.values_mut() {
            if s.len() < n + 1 {
                s.push(Vec::new());
            }
        }
    }
}

/// Everything read back from a log: per topic, per field series, and the metadata records.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct LogSeries {
    /// Per topic. Topics whose message encoding is not `json` are listed with their log times
    /// but no fields.
    pub topics: BTreeMap<String, TopicSeries>,
    /// Metadata records by name (e.g. `"arrc"`).
    pub metadata: BTreeMap<String, BTreeMap<String, String>>,
}

impl LogSeries {
    /// The numeric series `field` of `topic`.
    pub fn field(&self, topic: &str, field: &str) -> Option<&[f64]> {
        self.topics
            .get(topic)
            .and_then(|t| t.fields.get(field))
            .map(Vec::as_slice)
    }

    /// The array series `field` of `topic` (e.g. `("/estimate", "theta_hat")`).
    pub fn array(&self, topic: &str, field: &str) -> Option<&[Vec<f64>]> {
        self.topics
            .get(topic)
            .and_then(|t| t.arrays.get(field))
            .map(Vec::as_slice)
    }
}

fn read_bytes(path: &Path) -> Result<Vec<u8>> {
    std::fs::read(path).map_err(|source| SimError::Io {
        action: "cannot read log file",
        path: path.to_path_buf(),
        source,
    })
}

fn metadata_records(
    path: &Path,
    bytes: &[u8],
) -> Result<BTreeMap<String, BTreeMap<String, String>>> {
    let mcap_err = |source| SimError::Mcap {
        path: path.to_path_buf(),
        source,
    };
    let mut out = BTreeMap::new();
    for record in mcap::read::LinearReader::new(bytes).map_err(mcap_err)? {
        if let mcap::records::Record::Metadata(m) = record.map_err(mcap_err)? {
            out.insert(m.name, m.metadata);
        }
    }
    Ok(out)
}

/// Reads every message of an MCAP log (written by this crate or not: any `json`-encoded
/// channel is decoded) and its metadata records.
pub fn read_log(path: impl AsRef<Path>) -> Result<LogSeries> {
    let path = path.as_ref();
    let bytes = read_bytes(path)?;
    let mcap_err = |source| SimError::Mcap {
        path: path.to_path_buf(),
        source,
    };
    let mut topics: BTreeMap<String, TopicSeries> = BTreeMap::new();
    for message in mcap::MessageStream::new(&bytes).map_err(mcap_err)? {
        let message = message.map_err(mcap_err)?;
        let topic = &message.channel.topic;
        let series = topics.entry(topic.clone()).or_default();
        if message.channel.message_encoding == "json" {
            let value: serde_json::Value =
                serde_json::from_slice(&message.data).map_err(|source| SimError::Json {
                    topic: topic.clone(),
                    source,
                })?;
            series.push(message.log_time, &value);
        } else {
            series.log_time_ns.push(message.log_time);
        }
    }
    let metadata = metadata_records(path, &bytes)?;
    Ok(LogSeries { topics, metadata })
}

/// Reads the `"arrc"` metadata record of a log (scenario, controller, controller_params, seed,
/// sample_rate_hz, version).
pub fn read_metadata(path: impl AsRef<Path>) -> Result<BTreeMap<String, String>> {
    let path = path.as_ref();
    let bytes = read_bytes(path)?;
    metadata_records(path, &bytes)?
        .remove(METADATA_NAME)
        .ok_or_else(|| SimError::MissingMetadata {
            path: path.to_path_buf(),
            name: METADATA_NAME.to_string(),
        })
}
