//! [`LogWriter`]: protobuf messages in a chunked MCAP file, written safely (see
//! [`super::safe_file`]).

use std::collections::BTreeMap;
use std::fmt;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::str::FromStr;

use serde::{Deserialize, Serialize};
use tempfile::NamedTempFile;

use super::safe_file;
use super::schema::{self, FieldShape, TopicSpec};
use super::wire;
use super::METADATA_NAME;
use crate::error::{Result, SimError};

/// Chunk compression of a log.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
#[value(rename_all = "lowercase")]
pub enum Compression {
    /// zstd at level 1, single-threaded: the default, chosen by measurement (module docs).
    #[default]
    Zstd,
    /// LZ4 frames (faster to write, larger files).
    Lz4,
    /// Uncompressed chunks.
    None,
}

impl Compression {
    /// The name used by [`FromStr`] and serde (`zstd`, `lz4`, `none`).
    pub fn name(self) -> &'static str {
        match self {
            Compression::Zstd => "zstd",
            Compression::Lz4 => "lz4",
            Compression::None => "none",
        }
    }
}

impl fmt::Display for Compression {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Compression {
    type Err = SimError;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "zstd" => Ok(Compression::Zstd),
            "lz4" => Ok(Compression::Lz4),
            "none" => Ok(Compression::None),
            _ => Err(SimError::Inconsistent {
                field: "compression".into(),
                reason: format!("allowed `zstd`, `lz4`, `none`; got `{s}`"),
            }),
        }
    }
}

/// Precision of the logged numbers.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
#[value(rename_all = "lowercase")]
pub enum Precision {
    /// protobuf `double`: values read back bit-exact.
    #[default]
    F64,
    /// protobuf `float`: values rounded to the nearest `f32` (about 7 significant digits).
    F32,
}

impl Precision {
    /// The name used by [`FromStr`] and serde (`f64`, `f32`).
    pub fn name(self) -> &'static str {
        match self {
            Precision::F64 => "f64",
            Precision::F32 => "f32",
        }
    }
}

impl fmt::Display for Precision {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Precision {
    type Err = SimError;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "f64" => Ok(Precision::F64),
            "f32" => Ok(Precision::F32),
            _ => Err(SimError::Inconsistent {
                field: "precision".into(),
                reason: format!("allowed `f64`, `f32`; got `{s}`"),
            }),
        }
    }
}

/// Options of [`LogWriter::create`].
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct WriteOptions {
    /// Chunk compression.
    pub compression: Compression,
    /// Number precision.
    pub precision: Precision,
    /// Target uncompressed chunk size, bytes (≥ 1024 and ≤ 256 MiB; default 1 MiB).
    pub chunk_size: u64,
    /// Paths the log must never replace (e.g. the run's scenario file); compared by device and
    /// inode, so another spelling or a hard link of a protected file is refused too.
    pub protect: Vec<PathBuf>,
}

/// Default [`WriteOptions::chunk_size`].
pub const DEFAULT_CHUNK_SIZE: u64 = 1 << 20;
/// zstd level used for [`Compression::Zstd`] (1: the fastest; see the module docs).
pub const ZSTD_LEVEL: u32 = 1;

impl Default for WriteOptions {
    fn default() -> Self {
        Self {
            compression: Compression::default(),
            precision: Precision::default(),
            chunk_size: DEFAULT_CHUNK_SIZE,
            protect: Vec::new(),
        }
    }
}

type Sink = BufWriter<NamedTempFile>;

#[derive(Debug)]
struct Channel {
    id: u16,
    /// (field number, shape) in order.
    shapes: Vec<FieldShape>,
    width: usize,
    sequence: u32,
    topic: String,
}

/// Writes one MCAP log of protobuf messages (see the module docs for the format).
///
/// Created with [`LogWriter::create`], fed with [`LogWriter::write`], completed with
/// [`LogWriter::finish`]. Until `finish` returns, the target path is untouched; a writer
/// dropped without `finish` removes its temporary file.
pub struct LogWriter {
    path: PathBuf,
    protect: Vec<PathBuf>,
    writer: Option<mcap::Writer<Sink>>,
    channels: Vec<Channel>,
    f32: bool,
    buf: Vec<u8>,
    messages: u64,
}

impl fmt::Debug for LogWriter {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("LogWriter")
            .field("path", &self.path)
            .field("channels", &self.channels)
            .field("messages", &self.messages)
            .finish_non_exhaustive()
    }
}

/// An MCAP library error while writing `path`, with I/O errors kept as [`SimError::Io`] (so the
/// `io::ErrorKind` stays reachable, e.g. for Python's `OSError`).
fn write_error(path: &Path, e: mcap::McapError) -> SimError {
    match e {
        mcap::McapError::Io(source) => SimError::Io {
            action: safe_file::storage_action(&source, "cannot write the log"),
            path: path.to_path_buf(),
            source,
        },
        source => SimError::Mcap {
            path: path.to_path_buf(),
            source,
        },
    }
}

impl LogWriter {
    /// Checks the target and the topics, creates the temporary file beside `path`, and writes
    /// the header, one schema and channel per topic (channel ids 0, 1, ... in order) and the
    /// metadata record `"arrc"` holding `metadata`.
    ///
    /// Refused: a target that is a symlink, directory, FIFO, device or socket, or one of
    /// `options.protect` ([`SimError::UnsafeLogTarget`]); invalid topic or field names, or
    /// duplicates ([`SimError::Inconsistent`]); a `chunk_size` out of range.
    pub fn create(
        path: &Path,
        topics: &[TopicSpec],
        metadata: &BTreeMap<String, String>,
        options: &WriteOptions,
    ) -> Result<LogWriter> {
        schema::validate(topics)?;
        if !(1024..=(256 << 20)).contains(&options.chunk_size) {
            return Err(SimError::Inconsistent {
                field: "chunk_size".into(),
                reason: format!(
                    "allowed 1024 ..= 268435456 bytes, got {}",
                    options.chunk_size
                ),
            });
        }
        let tmp = safe_file::create_temp(path, &options.protect)?;
        let compression = match options.compression {
            Compression::Zstd => Some(mcap::Compression::Zstd),
            Compression::Lz4 => Some(mcap::Compression::Lz4),
            Compression::None => None,
        };
        let level = match options.compression {
            Compression::Zstd => ZSTD_LEVEL,
            _ => 0,
        };
        let err = |e| write_error(path, e);
        let mut writer = mcap::WriteOptions::new()
            .compression(compression)
            .compression_level(level)
            // Single-threaded: equal runs give equal bytes whatever the machine.
            .compression_threads(0)
            .chunk_size(Some(options.chunk_size))
            .profile("")
            .library(concat!("arrc-sim/", env!("CARGO_PKG_VERSION")))
            .create(BufWriter::with_capacity(1 << 16, tmp))
            .map_err(err)?;
        let f32 = options.precision == Precision::F32;
        let mut channels = Vec::with_capacity(topics.len());
        for t in topics {
            let set = schema::file_descriptor_set(t, f32);
            let schema_id = writer
                .add_schema(&t.message, "protobuf", &set)
                .map_err(err)?;
            let id = writer
                .add_channel(schema_id, &t.topic, "protobuf", &BTreeMap::new())
                .map_err(err)?;
            channels.push(Channel {
                id,
                shapes: t.fields.iter().map(|f| f.shape).collect(),
                width: t.width(),
                sequence: 0,
                topic: t.topic.clone(),
            });
        }
        writer
            .write_metadata(&mcap::records::Metadata {
                name: METADATA_NAME.to_string(),
                metadata: metadata.clone(),
            })
            .map_err(err)?;
        Ok(LogWriter {
            path: path.to_path_buf(),
            protect: options.protect.clone(),
            writer: Some(writer),
            channels,
            f32,
            buf: Vec::with_capacity(256),
            messages: 0,
        })
    }

    /// The target path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Messages written so far (all topics).
    pub fn messages(&self) -> u64 {
        self.messages
    }

    /// Writes one message on topic number `topic` (its index in `create`'s `topics`) at
    /// `log_time_ns` (also the publish time). `values` holds the fields in order, vectors
    /// flattened, so its length must be the topic's [`TopicSpec::width`].
    ///
    /// Proto3 encoding: a scalar whose bits are all zero (`+0.0`) is left out (it reads back as
    /// 0); a vector of length > 0 is always written, packed.
    pub fn write(&mut self, topic: usize, log_time_ns: u64, values: &[f64]) -> Result<()> {
        let Some(ch) = self.channels.get_mut(topic) else {
            return Err(SimError::Inconsistent {
                field: "topic".into(),
                reason: format!("topic index must be < {}, got {topic}", self.channels.len()),
            });
        };
        if values.len() != ch.width {
            return Err(SimError::Inconsistent {
                field: "values".into(),
                reason: format!(
                    "topic `{}` takes {} values, got {}",
                    ch.topic,
                    ch.width,
                    values.len()
                ),
            });
        }
        let buf = &mut self.buf;
        buf.clear();
        let mut rest = values;
        for (j, shape) in ch.shapes.iter().enumerate() {
            let number = j as u32 + 1;
            let w = shape.width();
            let (these, tail) = rest.split_at(w.min(rest.len()));
            rest = tail;
            match shape {
                FieldShape::Scalar => {
                    let x = these.first().copied().unwrap_or(0.0);
                    if self.f32 {
                        let y = x as f32;
                        if y.to_bits() != 0 {
                            wire::put_tag(buf, number, wire::FIXED32);
                            buf.extend_from_slice(&y.to_le_bytes());
                        }
                    } else if x.to_bits() != 0 {
                        wire::put_tag(buf, number, wire::FIXED64);
                        buf.extend_from_slice(&x.to_le_bytes());
                    }
                }
                FieldShape::Vector(0) => {}
                FieldShape::Vector(n) => {
                    wire::put_tag(buf, number, wire::LEN);
                    if self.f32 {
                        wire::put_varint(buf, *n as u64 * 4);
                        for &x in these {
                            buf.extend_from_slice(&(x as f32).to_le_bytes());
                        }
                    } else {
                        wire::put_varint(buf, *n as u64 * 8);
                        for &x in these {
                            buf.extend_from_slice(&x.to_le_bytes());
                        }
                    }
                }
            }
        }
        let header = mcap::records::MessageHeader {
            channel_id: ch.id,
            sequence: ch.sequence,
            log_time: log_time_ns,
            publish_time: log_time_ns,
        };
        ch.sequence = ch.sequence.wrapping_add(1);
        let Some(writer) = self.writer.as_mut() else {
            return Ok(());
        };
        writer
            .write_to_known_channel(&header, &self.buf)
            .map_err(|e| write_error(&self.path, e))?;
        self.messages += 1;
        Ok(())
    }

    /// Writes the summary and footer, syncs the file, checks the target again and renames the
    /// temporary over it (atomically). Returns the path. On error the temporary is removed and
    /// the target is untouched.
    pub fn finish(mut self) -> Result<PathBuf> {
        let path = self.path.clone();
        let Some(mut writer) = self.writer.take() else {
            return Ok(path);
        };
        writer.finish().map_err(|e| write_error(&path, e))?;
        let tmp = writer.into_inner().into_inner().map_err(|e| SimError::Io {
            action: safe_file::storage_action(e.error(), "cannot write the log"),
            path: path.clone(),
            source: e.into_error(),
        })?;
        safe_file::persist(tmp, &path, &self.protect)?;
        Ok(path)
    }
}

impl Drop for LogWriter {
    /// An unfinished log's temporary is removed (the MCAP writer is taken apart without writing
    /// its summary).
    fn drop(&mut self) {
        if let Some(writer) = self.writer.take() {
            drop(writer.into_inner());
        }
    }
}
