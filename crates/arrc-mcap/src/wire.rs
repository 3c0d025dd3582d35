//! Protobuf wire format of the messages: the few encoders the writer needs (straight into the
//! chunk) and a bounded decoder for the reader (into columns). Schemas are prost's (see
//! [`crate::schema`]).
//!
//! The decoder never reads past its slice and never allocates: every length is checked against
//! the bytes that are left before it is used.

/// Wire type of varints (int32, uint64, bool, enum, ...).
pub(crate) const VARINT: u8 = 0;
/// Wire type of 8-byte values (double, fixed64, sfixed64).
pub(crate) const FIXED64: u8 = 1;
/// Wire type of length-delimited values (strings, bytes, messages, packed repeated fields).
pub(crate) const LEN: u8 = 2;
/// Wire type of 4-byte values (float, fixed32, sfixed32).
pub(crate) const FIXED32: u8 = 5;

/// Appends `v` as a base-128 varint.
pub(crate) fn put_varint(buf: &mut Vec<u8>, mut v: u64) {
    while v >= 0x80 {
        buf.push((v as u8) | 0x80);
        v >>= 7;
    }
    buf.push(v as u8);
}

/// Appends the key of field `number` with wire type `wire`.
pub(crate) fn put_tag(buf: &mut Vec<u8>, number: u32, wire: u8) {
    put_varint(buf, (u64::from(number) << 3) | u64::from(wire));
}

/// One field value as found on the wire.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Value<'a> {
    /// Wire type 0.
    Varint(u64),
    /// Wire type 1.
    Fixed64(u64),
    /// Wire type 2.
    Bytes(&'a [u8]),
    /// Wire type 5.
    Fixed32(u32),
}

/// A bounded reader of protobuf fields over one message's bytes.
#[derive(Debug, Clone)]
pub(crate) struct Reader<'a> {
    data: &'a [u8],
    pos: usize,
}

impl<'a> Reader<'a> {
    /// A reader over `data`.
    pub(crate) fn new(data: &'a [u8]) -> Self {
        Self { data, pos: 0 }
    }

    /// True when every byte has been read.
    pub(crate) fn is_empty(&self) -> bool {
        self.pos >= self.data.len()
    }

    /// Reads a varint (at most 10 bytes).
    #[inline]
    pub(crate) fn varint(&mut self) -> Result<u64, String> {
        if let Some(&b) = self.data.get(self.pos) {
            if b < 0x80 {
                self.pos += 1;
                return Ok(u64::from(b));
            }
        }
        let mut v: u64 = 0;
        for i in 0..10u32 {
            let Some(&b) = self.data.get(self.pos) else {
                return Err("a protobuf varint runs past the end of its message".into());
            };
            self.pos += 1;
            v |= u64::from(b & 0x7f) << (7 * i);
            if b < 0x80 {
                return Ok(v);
            }
        }
        Err("a protobuf varint is longer than 10 bytes".into())
    }

    #[inline]
    fn take(&mut self, n: usize) -> Result<&'a [u8], String> {
        let end = self
            .pos
            .checked_add(n)
            .filter(|&e| e <= self.data.len())
            .ok_or_else(|| {
                format!(
                    "a protobuf field declares {n} bytes, only {} left in its message",
                    self.data.len().saturating_sub(self.pos)
                )
            })?;
        let out = self.data.get(self.pos..end).unwrap_or_default();
        self.pos = end;
        Ok(out)
    }

    /// Reads 8 little-endian bytes.
    #[inline]
    pub(crate) fn fixed64(&mut self) -> Result<u64, String> {
        let b = self.take(8)?;
        let mut a = [0u8; 8];
        a.copy_from_slice(b);
        Ok(u64::from_le_bytes(a))
    }

    /// Reads 4 little-endian bytes.
    #[inline]
    pub(crate) fn fixed32(&mut self) -> Result<u32, String> {
        let b = self.take(4)?;
        let mut a = [0u8; 4];
        a.copy_from_slice(b);
        Ok(u32::from_le_bytes(a))
    }

    /// The next field if it is an 8-byte value with a one-byte key (numbers 1-15, the common
    /// case of `double` fields): `(number, bits)`; otherwise `None` and nothing is consumed.
    #[inline]
    pub(crate) fn fixed64_fast(&mut self) -> Option<(u32, u64)> {
        let key = *self.data.get(self.pos)?;
        if key >= 0x80 || key & 7 != FIXED64 || key < 8 {
            return None;
        }
        let b = self.data.get(self.pos + 1..self.pos + 9)?;
        let mut a = [0u8; 8];
        a.copy_from_slice(b);
        self.pos += 9;
        Some((u32::from(key >> 3), u64::from_le_bytes(a)))
    }

    /// Reads the next field: `(number, value)`, or `None` at the end of the message.
    #[inline]
    pub(crate) fn field(&mut self) -> Result<Option<(u32, Value<'a>)>, String> {
        if self.is_empty() {
            return Ok(None);
        }
        let key = self.varint()?;
        let number = u32::try_from(key >> 3)
            .ok()
            .filter(|&n| n != 0)
            .ok_or_else(|| format!("invalid protobuf field number {}", key >> 3))?;
        let value = match (key & 7) as u8 {
            VARINT => Value::Varint(self.varint()?),
            FIXED64 => Value::Fixed64(self.fixed64()?),
            LEN => {
                let n = self.varint()?;
                let n = usize::try_from(n).unwrap_or(usize::MAX);
                Value::Bytes(self.take(n)?)
            }
            FIXED32 => Value::Fixed32(self.fixed32()?),
            w => {
                return Err(format!(
                "protobuf wire type {w} (field {number}) is not supported (groups are deprecated)"
            ))
            }
        };
        Ok(Some((number, value)))
    }
}
