//! MCAP logs of protobuf messages, written safely and read back into columns with bounded
//! memory.
//!
//! This is the one MCAP writer and reader of the project (for Rust, arrc-sim's runs and,
//! through arrc-py, Python). The caller describes its topics ([`TopicSpec`]: topic, message
//! name, fields with unit, description and shape) and writes flat `f64` rows; the reader
//! returns columns.
//!
//! The interface: [`TopicSpec`] / [`FieldSpec`] / [`FieldShape`] describe the topics;
//! [`LogWriter::create`] (path, topics, metadata, [`WriteOptions`]), [`LogWriter::write`]
//! (topic index, log time in ns, the values flattened in field order),
//! [`LogWriter::finish`]; [`read_log`] / [`read_log_with`] (a path), [`read_log_bytes`] (a
//! byte slice) and [`read_log_from`] (any `Read + Seek` stream, with a cancellation hook
//! [`Cancel`]), all with [`ReadOptions`] (limits, `skip_unsupported`, topic filter), give
//! [`LogData`] (per topic [`TopicData`]: log times and [`Column`]s, row-major with a width);
//! [`read_metadata`] / [`read_metadata_bytes`] / [`read_metadata_from`] the metadata records
//! only. Every error is an [`Error`].
//!
//! ```no_run
//! use std::collections::BTreeMap;
//! use std::path::Path;
//! use arrc_mcap::*;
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
//! # Ok::<(), arrc_mcap::Error>(())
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
//!   encoded here rather than by the `mcap` crate's writer (see "Why not the mcap crate's
//!   writer and readers" below). The files are checked by the official readers: Python
//!   (`mcap` 1.6 + `mcap-protobuf-support` 0.6, `validate_crcs=True`, indexed and linear, in
//!   arrc-py's tests) and Rust (`mcap` 0.26's `Summary::read`, `sans_io::IndexedReader`,
//!   `MessageStream` and `io::MessageReader` with chunk CRC prevalidation, in
//!   `tests/mcap_crate.rs`).
//!
//! # Size and speed (measured, default chosen from this)
//!
//! `LEVELS=-3,-2,-1,1,3 cargo run --release -p arrc-sim --example mcap_log_measure -- 5`
//! (2-core machine shared with other builds, quiet at the time, load average 1.4; medians of
//! 5 wall times, mean CPU time of the process from `/proc/self/stat`): the `tracking` preset, ARC, 10 s at 10 kHz (100 000
//! samples), one `/loop` message a sample (y_d, v_d, a_d, y, v, x1, x2, e1, d, u_applied, u,
//! u_a, u_s1, u_s2, xi, `theta_hat[4]`: 19 values, 170 B of protobuf, 31 B of record header,
//! 16 B of message index), 128 KiB chunks. B/sample = file size / samples.
//!
//! | compression | precision | B/sample | logged / unlogged, wall | logged / unlogged, CPU | read ms |
//! |---|---|---:|---:|---:|---:|
//! | zstd −3 | f64 | 160.2 | 2.05 | 2.77 | 29.8 |
//! | **zstd −2 (default)** | **f64** | **155.7** | **1.93** | **2.92** | 32.2 |
//! | zstd −2 | f32 | 101.1 | 1.76 | 2.38 | 35.1 |
//! | zstd −1 | f64 | 153.4 | 2.12 | 3.31 | 34.1 |
//! | zstd 1 | f64 | 149.5 | 2.83 | 4.31 | 43.9 |
//! | zstd 3 | f64 | 148.5 | 3.11 | 5.15 | 45.1 |
//! | lz4 | f64 | 172.0 | 2.37 | 3.77 | 34.4 |
//! | none | f64 | 208.2 | 2.08 | 1.92 | 23.0 |
//! | none | f32 | 136.2 | 1.87 | 1.77 | 28.7 |
//!
//! (Unlogged run 25.7 ms wall, 26.0 ms CPU; CPU times are counted in 10 ms ticks, so the CPU
//! ratios are rough; the wall ratios move by ±0.5 with the other builds on the machine, the
//! sizes do not.) The zstd rows are with [`ZSTD_MIN_MATCH`] = 4: zstd's fast levels look for
//! matches of 5-7 bytes, and 4 finds the repeated halves of the 8-byte values and the one-byte
//! tags before them: −1.8 B/sample at level −3 (161.6 → 159.8, 1 MiB chunks) and −6.1 B at
//! level −1 (159.1 → 153.0). Level −2 is the default: the fastest level under the issue's
//! 160 B/sample at f64 with a margin (level −3 is at 160), and cheap enough for the
//! compression, shared by the background thread and the loop's thread, to keep up with the
//! loop. On 1 s runs like the criterion case (`DURATION=1 LEVELS=-3,-2,1,3` and 41 runs,
//! quiet machine) the logged run took 2.31× the unlogged one (wall) at level −2, 2.24× at −3,
//! 2.74× at level 1 and 3.59× at level 3. 128 KiB chunks instead of 1 MiB cost +0.6 B/sample and shorten what
//! [`LogWriter::finish`] waits for (the last chunks, compressed after the run).
//!
//! Of the 155.7 B, 16 are the message-index entry (uncompressed, needed by indexed readers
//! such as Foxglove's) and ≈ 140 the compressed record: the 152 B of the 19 doubles are
//! nearly incompressible. Writing `/loop` and `/control` as two messages a sample cost
//! 178.5 B (two headers and two index entries); f32 gives 101 B.
//!
//! Compression runs on a second thread ([`WriteOptions::background`], default) and, when
//! that thread is two chunks behind or at [`LogWriter::finish`], on the caller's thread with
//! a compressor of the same parameters; each chunk is compressed alone, so the bytes are the
//! same as with one thread (tested).
//!
//! # Safe writes
//!
//! See [`LogWriter::create`] / [`LogWriter::finish`]: the log is written to a temporary file
//! created exclusively (never a followed symlink) in the target's directory and renamed over
//! the target only when complete. Only a missing path or a regular file is replaced; a
//! symlink, directory, FIFO, socket or device is refused with [`Error::UnsafeTarget`], and
//! so is any path in [`WriteOptions::protect`] (compared by device and inode). Two writers of
//! one path leave one complete log of one of them. An I/O error (disk full: the message
//! starts with `no space left on device`) is [`Error::Io`] with the target path and the
//! `io::Error` as its source, and the temporary is removed.
//!
//! # Reading
//!
//! [`read_log_from`] (and the path and byte-slice forms over it) parses the MCAP record
//! stream itself, in one buffered pass from the stream's position to its end:
//!
//! * The log must end with a Footer record and the magic (else it is truncated), start with
//!   the magic and a Header; every record's length is checked against the bytes left in the
//!   log before it is read; records that are not needed (attachments, indexes, statistics,
//!   the summary section) are streamed past, never loaded.
//! * A chunk's declared uncompressed size is checked against [`ReadLimits`] (per chunk, ratio
//!   to its compressed size, total) before anything is allocated; zstd and lz4 decompress into
//!   a buffer of exactly that size, so a bomb that lies about its size stops there; the chunk
//!   CRC is checked before its records are parsed. The data-section CRC (in DataEnd) and the
//!   summary CRC (in the Footer) are checked too, so a byte flipped anywhere in a log written
//!   with CRCs is an error, never a silently wrong value.
//! * Protobuf schemas are decoded by prost as a typed `FileDescriptorSet` (prost-types), once
//!   per schema, within [`ReadLimits::max_schema_bytes`].
//! * The cancellation hook is called every [`POLL_BYTES`] (256 KiB) of input and every
//!   [`POLL_RECORDS`] records of a chunk; when it returns `true` the read stops with
//!   [`Error::Cancelled`] (arrc-py runs Python's signal handlers in it, so Ctrl-C stops a
//!   read on the caller's thread). Not interruptible: one chunk's decompression (at most
//!   [`ReadLimits::max_chunk_bytes`]).
//! * Errors: [`Error::Corrupt`] (with the byte offset), [`Error::Limit`],
//!   [`Error::UnsupportedEncoding`], [`Error::Io`], [`Error::Cancelled`]; never a panic or an
//!   abort (allocations that depend on the log are fallible).
//!
//! # Why not the mcap crate's writer and readers
//!
//! The `mcap` crate (0.26, the version in Cargo.lock) reads these logs (tested), and its
//! linear readers can be made strict: `sans_io::LinearReaderOptions` (behind `io::MessageReader`
//! and `sans_io::MessageReader`) has `with_prevalidate_chunk_crcs`, which decompresses a chunk
//! and checks its CRC before any of its records is parsed, and `with_record_length_limit`,
//! which bounds every record and, with prevalidation, a chunk's compressed and declared
//! uncompressed size (`read::LinearReader::new` sets it to the buffer's length). What it does
//! not have, and this reader needs for files from anywhere:
//!
//! * a limit on a chunk's ratio of declared uncompressed to compressed size (with one length
//!   limit, a 1 KiB chunk may declare and allocate up to that limit);
//! * output budgets (decompressed bytes in total, bytes of the returned columns);
//! * fallible allocation: its decompressor makes room with `Vec::resize` and
//!   `reserve_exact`, which abort the process when the memory is not there (and without a
//!   record length limit, its default, a declared size of 2^62 does);
//! * attachment skipping: an attachment is a record, loaded whole (up to the length limit).
//!
//! The writer and the reader are this crate's own; what measurement says of each
//! (criterion, `cargo bench --bench mcap`, 10 000 `/loop` messages of 19 doubles per
//! iteration, one thread, 128 KiB chunks, both files synced at the end; medians, 2-core
//! machine of `benches/README.md` shared with other builds):
//!
//! * Writing (`mcap_write`, 14:43, load average 4.5-4.7): each message is encoded straight
//!   into the open chunk buffer, with its index entry, and the chunk is compressed and CRC'd
//!   in one call when full; `mcap::Writer` takes each payload through its chunk's CRC and
//!   compressor layers, one write per message. Uncompressed `LogWriter` took 24.7 ms and
//!   `mcap::Writer` 29.2 ms (0.85×); at zstd level 1 34.5 ms and 41.1 ms (0.84×). Besides
//!   those 15 %, the writer is kept for its compression: zstd level −2 with a minimum match of
//!   4 (the size/speed table above, 155.7 B a sample), which `mcap::WriteOptions` cannot
//!   express (its level is a `u32`, no match parameter), and byte-identical output on any
//!   machine (each chunk compressed alone, single-threaded, on a background thread helped by
//!   the caller's).
//! * Reading (`mcap_read`, one zstd log from memory, 14:39, load average 5.7-6.8):
//!   `read_log_bytes`, which checks every CRC and decodes the messages into columns (a fast
//!   path for `double` fields in field order, [`Column`] vectors grown in place), took
//!   14.9 ms; `mcap::MessageStream`, which only yields the messages undecoded, 11.3 ms. The
//!   columns cost 1.3× an undecoded pass, with the limits above, which the mcap crate's
//!   readers do not have.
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

mod error;
mod limits;
mod reader;
mod records;
mod safe_file;
mod schema;
mod wire;
mod writer;

pub use error::{Error, Result};
pub use limits::{ReadLimits, OUTPUT_FREE_BYTES, RATIO_FREE_BYTES};
pub use reader::{
    open_log, read_log, read_log_bytes, read_log_from, read_log_with, read_metadata,
    read_metadata_bytes, read_metadata_from, Cancel, Column, LogData, Metadata, ReadOptions,
    TopicData, BYTES_NAME, POLL_BYTES, POLL_RECORDS,
};
pub use safe_file::{check_target, remove_temporaries, ReplacingFile};
pub use schema::{FieldShape, FieldSpec, TopicSpec};
pub use writer::{
    Compression, LogWriter, Precision, WriteOptions, DEFAULT_CHUNK_SIZE, ZSTD_LEVEL,
    ZSTD_MIN_MATCH, ZSTD_MIN_MATCH_UP_TO_LEVEL,
};

/// Name of the metadata record written by [`LogWriter`].
pub const METADATA_NAME: &str = "arrc";
