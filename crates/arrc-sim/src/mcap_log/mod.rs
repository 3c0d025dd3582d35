//! MCAP logs of protobuf messages, written safely and read back into columns with bounded
//! memory.
//!
//! This is the one MCAP writer and reader of the project (for Rust and, through arrc-py, for
//! Python). The caller describes its topics ([`TopicSpec`]: topic, message name, fields with
//! unit, description and shape) and writes flat `f64` rows; the reader returns columns.
//!
//! ```no_run
//! use std::collections::BTreeMap;
//! use std::path::Path;
//! use arrc_sim::mcap_log::*;
//!
//! let topics = [TopicSpec {
//!     topic: "/control".into(),
//!     message: "arrc.Control".into(),
//!     fields: vec![
//!         FieldSpec { name: "u".into(), unit: "V".into(), description: "control".into(), shape: FieldShape::Scalar },
//!         FieldSpec { name: "theta_hat".into(), unit: "".into(), description: "estimate".into(), shape: FieldShape::Vector(4) },
//!     ],
//! }];
//! let mut w = LogWriter::create(Path::new("run.mcap"), &topics, &BTreeMap::new(), &WriteOptions::default())?;
//! w.write(0, 0, &[1.0, 0.1, 0.2, 0.3, 0.4])?;
//! w.finish()?;
//! let log = read_log(Path::new("run.mcap"), &ReadLimits::default())?;
//! assert_eq!(log.field("/control", "theta_hat").map(|c| c.width), Some(4));
//! # Ok::<(), arrc_sim::SimError>(())
//! ```
//!
//! # Format written
//!
//! * One schema and one channel per topic, in the given order. Schema encoding `protobuf`,
//!   schema name = the full message name (`arrc.Control`), schema data = a serialized
//!   `google.protobuf.FileDescriptorSet` built at run time from the [`TopicSpec`]: one proto3
//!   file `arrc/Control.proto`, package = the name before the last dot, field numbers 1, 2, ...
//!   in order, `double` (or `float` at [`Precision::F32`]) scalars and packed `repeated` fields
//!   for [`FieldShape::Vector`]; each field's description and `[unit]` as its leading comment.
//!   Message encoding `protobuf`: what Foxglove and the official readers
//!   (`mcap-protobuf-support`) decode natively.
//! * `log_time = publish_time =` the time given to [`LogWriter::write`]; no wall clock
//!   anywhere, single-threaded compression, so equal input gives equal bytes.
//! * One metadata record named [`METADATA_NAME`] (`"arrc"`) with the caller's key/values.
//! * Chunks of [`WriteOptions::chunk_size`] bytes (uncompressed), compressed per
//!   [`Compression`]; chunk, data-section and summary CRCs; message and chunk indexes and the
//!   summary section (schemas, channels, statistics) as the `mcap` crate writes them.
//!
//! # Safe writes
//!
//! See [`LogWriter::create`] / [`LogWriter::finish`]: the log is written to a temporary file
//! created exclusively (never a followed symlink) in the target's directory and renamed over
//! the target only when complete. Only a missing path or a regular file is replaced; a
//! symlink, directory, FIFO, socket or device is refused with
//! [`SimError::UnsafeLogTarget`](crate::SimError::UnsafeLogTarget), and so is any path in
//! [`WriteOptions::protect`] (compared by device and inode). Two writers of one path leave one
//! complete log of one of them. An I/O error (disk full: the message starts with `no space
//! left on device`) is [`SimError::Io`](crate::SimError::Io) with the target path and the
//! `io::Error` as its source, and the temporary is removed.
//!
//! # Reading
//!
//! [`read_log`] / [`read_log_with`] / [`read_metadata`] parse the MCAP record stream
//! themselves, in one buffered pass, rather than with the `mcap` crate's readers: those trust
//! declared sizes (mcap 0.26's linear reader reserves a chunk's declared uncompressed size
//! before decompressing, and aborts the process on a size of 2^62), do not check chunk CRCs
//! before parsing records, and load attachments. Here:
//!
//! * The file must end with a Footer record and the magic (else it is truncated), start with
//!   the magic and a Header; every record's length is checked against the bytes left in the
//!   file before it is read; records that are not needed (attachments, indexes, statistics,
//!   the summary section) are streamed past, never loaded.
//! * A chunk's declared uncompressed size is checked against [`ReadLimits`] (per chunk, ratio
//!   to its compressed size, total) before anything is allocated; zstd and lz4 decompress into
//!   a buffer of exactly that size, so a bomb that lies about its size stops there; the chunk
//!   CRC is checked before its records are parsed. The data-section CRC (in DataEnd) and the
//!   summary CRC (in the Footer) are checked too, so a byte flipped anywhere in a file written
//!   with CRCs is an error, never a silently wrong value.
//! * Errors: [`SimError::CorruptLog`](crate::SimError::CorruptLog) (with the byte offset),
//!   [`SimError::LogLimit`](crate::SimError::LogLimit), `SimError::Io`; never a panic or an
//!   abort (allocations that depend on the file are fallible).
//!
//! Decoding rules (the same for every caller):
//!
//! * Channels sharing a topic are merged; each topic's messages are sorted by log time
//!   (stable: equal times keep file order).
//! * `protobuf` channels are decoded with their `FileDescriptorSet` straight into columns:
//!   `double`, `float`, the integer types, `bool` and `enum` scalars (absent → 0, the proto3
//!   default) and repeated fields of those, packed or not (a vector column: every message must
//!   have the same length, else an error naming the field). Strings, bytes and nested messages
//!   are left out.
//! * `json` channels: objects flattened with dotted names (`{"pose": {"x": 1}}` → `pose.x`),
//!   a message that is not an object is the field `value`; numbers and booleans (0/1) are
//!   scalar columns, arrays of numbers vector columns (fixed length, as above), `null` or a
//!   missing field NaN; strings and other arrays are not columns, and a field whose kind
//!   changes between messages (number, array, string) is left out.
//! * Other encodings are left out ([`ReadOptions::skip_unsupported`], the default) or an error
//!   naming the topic. Topics can be restricted with [`ReadOptions::topics`].

mod limits;
mod reader;
mod safe_file;
mod schema;
mod wire;
mod writer;

pub use limits::{ReadLimits, RATIO_FREE_BYTES};
pub use reader::{read_log, read_log_with, read_metadata, Column, LogData, ReadOptions, TopicData};
pub use schema::{FieldShape, FieldSpec, TopicSpec};
pub use writer::{Compression, LogWriter, Precision, WriteOptions, DEFAULT_CHUNK_SIZE, ZSTD_LEVEL};

/// Name of the metadata record written by [`LogWriter`].
pub const METADATA_NAME: &str = "arrc";
