//! MCAP logs of protobuf messages, written safely and read back into columns with bounded
//! memory.
//!
//! This is the one MCAP writer and reader of the project (for Rust and, through arrc-py, for
//! Python). The caller describes its topics ([`TopicSpec`]: topic, message name, fields with
//! unit, description and shape) and writes flat `f64` rows; the reader returns columns.
//!
//! The interface: [`TopicSpec`] / [`FieldSpec`] / [`FieldShape`] describe the topics;
//! [`LogWriter::create`] (path, topics, metadata, [`WriteOptions`]), [`LogWriter::write`]
//! (topic index, log time in ns, the values flattened in field order),
//! [`LogWriter::finish`]; [`read_log`] / [`read_log_with`] ([`ReadOptions`]: limits,
//! `skip_unsupported`, topic filter) give [`LogData`] (per topic [`TopicData`]: log times and
//! [`Column`]s, row-major with a width); [`read_metadata`] the metadata records only.
//!
//! ```no_run
//! use std::collections::BTreeMap;
//! use std::path::Path;
//! use arrc_sim::mcap_log::*;
//!
//! let topics = [TopicSpec {
//!     topic: "/loop".into(),
//!     message: "arrc.Loop".into(),
//!     fields: vec![
//!         FieldSpec { name: "u".into(), unit: "V".into(), description: "control".into(), shape: FieldShape::Scalar },
//!         FieldSpec { name: "theta_hat".into(), unit: "".into(), description: "estimate".into(), shape: FieldShape::Vector(4) },
//!     ],
//! }];
//! let mut w = LogWriter::create(Path::new("run.mcap"), &topics, &BTreeMap::new(), &WriteOptions::default())?;
//! w.write(0, 0, &[1.0, 0.1, 0.2, 0.3, 0.4])?;
//! w.finish()?;
//! let log = read_log(Path::new("run.mcap"), &ReadLimits::default())?;
//! assert_eq!(log.field("/loop", "theta_hat").map(|c| c.width), Some(4));
//! # Ok::<(), arrc_sim::SimError>(())
//! ```
//!
//! # Format written
//!
//! * One schema and one channel per topic, in the given order. Schema encoding `protobuf`,
//!   schema name = the full message name (`arrc.Loop`), schema data = a serialized
//!   `google.protobuf.FileDescriptorSet` built at run time from the [`TopicSpec`]: one proto3
//!   file `arrc/Loop.proto`, package = the name before the last dot, field numbers 1, 2, ...
//!   in order, `double` (or `float` at [`Precision::F32`]) scalars and packed `repeated` fields
//!   for [`FieldShape::Vector`]; each field's description and `[unit]` as its leading comment.
//!   Message encoding `protobuf`: what Foxglove and the official readers
//!   (`mcap-protobuf-support`) decode natively.
//! * `log_time = publish_time =` the time given to [`LogWriter::write`]; no wall clock
//!   anywhere, and each chunk compressed alone by one single-threaded zstd call with fixed
//!   parameters (on a background thread or not), so equal input gives equal bytes.
//! * One metadata record named [`METADATA_NAME`] (`"arrc"`) with the caller's key/values.
//! * Chunks of [`WriteOptions::chunk_size`] bytes (uncompressed), compressed per
//!   [`Compression`] with one call per chunk; chunk, data-section and summary CRCs; a message
//!   index per channel after each chunk; a summary section with the schemas, channels,
//!   statistics, metadata index and chunk indexes, and summary offsets. The record stream is
//!   encoded here rather than by the `mcap` crate's writer: each message goes straight into
//!   the chunk buffer (no per-message writes through compressor and CRC layers), which made
//!   writing 2-3× cheaper. The files are checked by the official Python reader
//!   (`mcap` 1.6 + `mcap-protobuf-support` 0.6, `validate_crcs=True`, indexed and linear).
//!
//! # Size and speed (measured, default chosen from this)
//!
//! `cargo run --release -p arrc-sim --example mcap_log_measure` (2-core machine shared with
//! other builds, load average ≈ 4 while measuring; medians of 10 wall times, mean CPU time
//! of the process from `/proc/self/stat`): the `tracking` preset, ARC, 10 s at 10 kHz
//! (100 000 samples; unlogged run 28 ms wall, 30 ms CPU), written as `/plant` (y_d, v_d, a_d,
//! y, v, x1, x2, e1, d, u_applied) and `/control` (u, u_a, u_s1, u_s2, xi, `theta_hat[4]`).
//! B/sample = file size / samples (both topics).
//!
//! | compression | precision | B/sample | write ms wall | write ms CPU | (run + write) / run, CPU | read ms CPU |
//! |---|---|---|---|---|---|---|
//! | **zstd -3** (default) | f64 | **178.4** | 60 | 49 | **2.6** | 28 |
//! | zstd -3 | f32 | 123.2 | 44 | 36 | 2.2 | 32 |
//! | zstd 1 | f64 | 169.5 | 83 | 77 | 3.7 | 45-55 |
//! | zstd 3 | f64 | 166.1 | 119 | 106 | 4.7 | 45 |
//! | lz4 | f64 | 190.6 | 85 | 72 | 3.4 | 39 |
//! | lz4 | f32 | 133.2 | 60 | 51 | 2.7 | 35 |
//! | none | f64 | 254.0 | 48 | 25 | 1.8 | 27 |
//! | none | f32 | 182.0 | 34 | 22 | 1.7 | 35 |
//!
//! (Read CPU of the default: 28 ms after the reader's fast path for `double` fields, 34 ms
//! before it; the other rows were measured before it. zstd 1 and 3 rows: `LEVELS=1,3` run
//! of the same example; zstd −7/−5/−1 gave
//! 194/189/175 B at 43/44/58 ms CPU.) Chunk sizes of 256 KiB and 4 MiB change the size by
//! < 0.2 %. zstd −3 is the default: the logged run stays under 3× the unlogged one (CPU)
//! and reads back about as fast as the simulation that made it; level 1 is 5 % smaller but
//! 3.7× and slower to read. Of the 178 B, 32 are the two uncompressed 16-byte message-index
//! entries and about 60 the two record headers: the issue's ≤ 160 B at f64 is not reached
//! with two topics; one topic of all 19 values gives 161.6 B (zstd −3) / 153.2 B (zstd 1)
//! (`ONE_TOPIC=1` run), and f32 gives 123 B.
//!
//! A second thread ([`WriteOptions::background`]: chunks compressed and written there,
//! bytes identical, tested) did **not** shorten writes on this machine (zstd −3 f64: 88 ms
//! wall with it, 60 without; other engineers' builds keep both cores busy), so it is off by
//! default.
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
