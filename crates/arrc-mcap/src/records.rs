//! The MCAP format's constants that the writer and the reader share: the magic and the record
//! opcodes (MCAP specification, "Records").

/// The 8 bytes that open and close every MCAP file (version 0).
pub(crate) const MAGIC: [u8; 8] = [0x89, b'M', b'C', b'A', b'P', 0x30, b'\r', b'\n'];

/// Header record.
pub(crate) const OP_HEADER: u8 = 0x01;
/// Footer record.
pub(crate) const OP_FOOTER: u8 = 0x02;
/// Schema record.
pub(crate) const OP_SCHEMA: u8 = 0x03;
/// Channel record.
pub(crate) const OP_CHANNEL: u8 = 0x04;
/// Message record.
pub(crate) const OP_MESSAGE: u8 = 0x05;
/// Chunk record.
pub(crate) const OP_CHUNK: u8 = 0x06;
/// Message index record.
pub(crate) const OP_MESSAGE_INDEX: u8 = 0x07;
/// Chunk index record.
pub(crate) const OP_CHUNK_INDEX: u8 = 0x08;
/// Statistics record.
pub(crate) const OP_STATISTICS: u8 = 0x0B;
/// Metadata record.
pub(crate) const OP_METADATA: u8 = 0x0C;
/// Metadata index record.
pub(crate) const OP_METADATA_INDEX: u8 = 0x0D;
/// Summary offset record.
pub(crate) const OP_SUMMARY_OFFSET: u8 = 0x0E;
/// Data end record.
pub(crate) const OP_DATA_END: u8 = 0x0F;
