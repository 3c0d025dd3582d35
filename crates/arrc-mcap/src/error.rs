//! The one error type of the writer and the reader.

use std::path::PathBuf;

/// Errors of [`LogWriter`](crate::LogWriter) and of the reader.
///
/// `log` in the reader's variants names what was read: the file's path, `<bytes>` for a byte
/// slice, or the name given to [`read_log_from`](crate::read_log_from).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A file could not be created, read, renamed or removed.
    #[error("{action} `{}`: {source}", path.display())]
    Io {
        /// What was being done (`cannot read the log`).
        action: &'static str,
        /// The file concerned (for a stream, its name).
        path: PathBuf,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// A log may not be written at this path (not a regular file, or a protected file).
    #[error("refusing to write `{}`: {reason}", path.display())]
    UnsafeTarget {
        /// The path that was refused.
        path: PathBuf,
        /// Why (`it is a FIFO; only a regular file or a new path is replaced`).
        reason: String,
    },
    /// A writer option, topic or value is refused (`compression`, `topics[0].fields[2].name`).
    #[error("invalid `{field}`: {reason}")]
    Invalid {
        /// The option or argument concerned.
        field: String,
        /// What is wrong and what is allowed.
        reason: String,
    },
    /// An MCAP log is not well formed (truncated, a CRC mismatch, a length beyond its record).
    #[error("MCAP log `{log}` is corrupt or truncated (at byte {offset}): {reason}")]
    Corrupt {
        /// The log concerned (a path, `<bytes>`, a stream's name).
        log: String,
        /// Byte offset in the log of the record concerned.
        offset: u64,
        /// What is wrong.
        reason: String,
    },
    /// Reading an MCAP log would exceed one of the reader's limits
    /// ([`ReadLimits`](crate::ReadLimits)).
    #[error("MCAP log `{log}` (at byte {offset}): {reason}")]
    Limit {
        /// The log concerned.
        log: String,
        /// Byte offset in the log of the record concerned.
        offset: u64,
        /// The limit and the size asked for.
        reason: String,
    },
    /// The memory for what an MCAP log declares could not be allocated (the allocation is
    /// fallible: the process goes on). Python raises `MemoryError`.
    #[error("MCAP log `{log}` (at byte {offset}): out of memory: {reason}")]
    OutOfMemory {
        /// The log concerned.
        log: String,
        /// Byte offset in the log of the record concerned.
        offset: u64,
        /// What could not be allocated.
        reason: String,
    },
    /// A topic of an MCAP log has a message encoding the reader does not decode (and
    /// `skip_unsupported` is off).
    #[error("MCAP log `{log}`: topic `{topic}` has message encoding `{encoding}` (schema encoding `{schema_encoding}`); only `protobuf` and `json` are decoded (skip_unsupported leaves such topics out)")]
    UnsupportedEncoding {
        /// The log concerned.
        log: String,
        /// The topic.
        topic: String,
        /// Its message encoding.
        encoding: String,
        /// Its schema encoding.
        schema_encoding: String,
    },
    /// The reader's cancellation hook asked it to stop ([`Cancel`](crate::Cancel)).
    #[error("reading MCAP log `{log}` was cancelled at byte {offset}")]
    Cancelled {
        /// The log concerned.
        log: String,
        /// How far the reader had got, bytes.
        offset: u64,
    },
}

/// `Result` with [`Error`].
pub type Result<T> = std::result::Result<T, Error>;
