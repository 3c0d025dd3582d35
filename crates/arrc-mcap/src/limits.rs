//! [`ReadLimits`]: how much the reader may allocate and decompress.

use serde::{Deserialize, Serialize};

/// Bounds on the work and memory of [`crate::read_log`] and [`crate::read_metadata`].
///
/// Independently of these, no length is used before it is checked against the bytes left in
/// its file, record or message, so nothing is allocated that the file could not hold; and every
/// allocation that depends on the file is fallible (an error, never an abort). A limit
/// exceeded is [`crate::Error::Limit`], naming the limit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ReadLimits {
    /// Largest record loaded into memory (a compressed chunk, a schema, a metadata record),
    /// bytes. Attachments and indexes are never loaded, whatever their size. Default 256 MiB.
    pub max_record_bytes: u64,
    /// Largest declared uncompressed size of one chunk, bytes. Default 256 MiB.
    pub max_chunk_bytes: u64,
    /// Largest declared ratio uncompressed / compressed of one chunk (above the first 64 KiB).
    /// Default 1000 (the project's chunks compress about 1.5×; a zstd bomb of zeros reaches
    /// 3·10⁴).
    pub max_chunk_ratio: u64,
    /// Largest total of decompressed chunk bytes. Default 16 GiB.
    pub max_total_bytes: u64,
    /// Largest total of the returned columns and times, bytes (8 per value). Default 4 GiB.
    pub max_output_bytes: u64,
    /// Largest ratio of the returned columns' bytes to the log's size (above the first
    /// [`OUTPUT_FREE_BYTES`]): what a log can plausibly hold. Default 100: this project's logs
    /// give about 1× (160 bytes of columns a sample from 156 bytes of log; every message also
    /// has its 16-byte index entry, uncompressed, so even a log of constant values stays
    /// under 10×), while a bomb of many zstd chunks, each under
    /// [`max_chunk_ratio`](Self::max_chunk_ratio), read 4 MB as 5.7 GB of columns (1400×).
    pub max_output_ratio: u64,
    /// Largest protobuf schema (a `FileDescriptorSet`) decoded, bytes. prost's structs take
    /// more memory than their wire bytes: an empty `FileDescriptorProto` is 2 bytes on the
    /// wire and 552 in memory (prost-types 0.14, `cargo test -p arrc-mcap --test sources
    /// decoded -- --nocapture`), so decoding a schema of `n` bytes may allocate about 276 `n`
    /// (twice that while its vectors grow); this bounds it. Default 1 MiB (this project's
    /// schemas are under 2 KiB). Each schema is decoded once, and only for a wanted protobuf
    /// channel.
    pub max_schema_bytes: u64,
}

/// Columns up to this many bytes are not subject to [`ReadLimits::max_output_ratio`].
pub const OUTPUT_FREE_BYTES: u64 = 64 << 20;

/// Chunks up to this uncompressed size are not subject to [`ReadLimits::max_chunk_ratio`].
pub const RATIO_FREE_BYTES: u64 = 64 << 10;

impl Default for ReadLimits {
    fn default() -> Self {
        Self {
            max_record_bytes: 256 << 20,
            max_chunk_bytes: 256 << 20,
            max_chunk_ratio: 1000,
            max_total_bytes: 16 << 30,
            max_output_bytes: 4 << 30,
            max_output_ratio: 100,
            max_schema_bytes: 1 << 20,
        }
    }
}
