//! The MCAP reader: one bounded pass over the record stream, messages decoded into columns.
//!
//! The log (a file, a byte slice or any `Read + Seek` stream) is read front to back once
//! through a buffered reader (never loaded whole). Every record's declared length is checked
//! against the bytes left in the log before anything is read or allocated; records that are
//! not needed (attachments, indexes, statistics, the summary section) are streamed past in
//! 64 KiB pieces, never loaded, but still go through the CRC of their section. The caller's
//! cancellation hook is polled every [`POLL_BYTES`] of input and every [`POLL_RECORDS`]
//! records of a chunk. See the crate docs for the rules.

use std::collections::{BTreeMap, HashMap};
use std::fs::File;
use std::io::{self, BufReader, Cursor, Read, Seek, SeekFrom};
use std::path::{Path, PathBuf};

use prost_types::field_descriptor_proto::Type;
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::limits::{ReadLimits, RATIO_FREE_BYTES};
use crate::schema::{self, DescribedField};
use crate::wire::{self, Value};

use crate::records::{
    MAGIC, OP_CHANNEL, OP_CHUNK, OP_DATA_END, OP_FOOTER, OP_HEADER, OP_MESSAGE, OP_METADATA,
    OP_SCHEMA,
};
/// Footer record (opcode, length, 8 + 8 + 4 bytes) plus the closing magic.
const TAIL: u64 = 1 + 8 + 20 + 8;
/// Magic, an empty Header, a DataEnd, the Footer and the closing magic.
const MIN_FILE: u64 = 8 + (9 + 8) + (9 + 4) + TAIL;
/// The cancellation hook is polled each time this many more bytes of the log have been read
/// (256 KiB: well under a millisecond of reading).
pub const POLL_BYTES: u64 = 256 << 10;
/// ... and every this many records inside a decompressed chunk (about 800 KiB of this
/// project's messages).
pub const POLL_RECORDS: usize = 4096;
/// The name of a log read from a byte slice, in errors.
pub const BYTES_NAME: &str = "<bytes>";

/// One field's values, row-major: `values.len() == rows × width`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Column {
    /// The values, row after row (NaN where a message lacked the field, for JSON).
    pub values: Vec<f64>,
    /// Values per row (1 for a scalar; a vector's length, possibly 0 or 1).
    pub width: usize,
    /// True for a vector field (a repeated protobuf field, a JSON array), even of width 1:
    /// Python gives it as a 2-D array.
    pub vector: bool,
}

impl Column {
    /// Number of rows.
    pub fn rows(&self) -> usize {
        self.values.len().checked_div(self.width).unwrap_or(0)
    }

    /// Row `i`.
    pub fn row(&self, i: usize) -> Option<&[f64]> {
        let start = i.checked_mul(self.width)?;
        self.values.get(start..start.checked_add(self.width)?)
    }
}

/// One topic's messages as columns.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct TopicData {
    /// Log time of each message, ns, non-decreasing.
    pub log_time_ns: Vec<u64>,
    /// Columns by field name (nested JSON objects as dotted names `a.b`).
    pub fields: BTreeMap<String, Column>,
}

impl TopicData {
    /// Number of messages.
    pub fn len(&self) -> usize {
        self.log_time_ns.len()
    }

    /// True when the topic has no message.
    pub fn is_empty(&self) -> bool {
        self.log_time_ns.is_empty()
    }
}

/// Everything read from a log.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct LogData {
    /// Decoded topics by name (a topic whose channels were all skipped is absent).
    pub topics: BTreeMap<String, TopicData>,
    /// Metadata records by name (`"arrc"`): key → value.
    pub metadata: BTreeMap<String, BTreeMap<String, String>>,
}

impl LogData {
    /// Column `field` of `topic`.
    pub fn field(&self, topic: &str, field: &str) -> Option<&Column> {
        self.topics.get(topic)?.fields.get(field)
    }
}

/// Options of [`read_log_with`].
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ReadOptions {
    /// Work and memory bounds.
    pub limits: ReadLimits,
    /// Leave out channels whose encoding is neither `protobuf` nor `json` (default); when
    /// false such a channel is [`Error::UnsupportedEncoding`].
    pub skip_unsupported: bool,
    /// Only these topics (all when `None`).
    pub topics: Option<Vec<String>>,
}

impl Default for ReadOptions {
    fn default() -> Self {
        Self {
            limits: ReadLimits::default(),
            skip_unsupported: true,
            topics: None,
        }
    }
}

/// A cancellation hook of the reader: called every [`POLL_BYTES`] of input and every
/// [`POLL_RECORDS`] records of a chunk; returning `true` stops the read with
/// [`Error::Cancelled`]. (An `AtomicBool` set by another thread: `&mut || flag.load(Relaxed)`.)
pub type Cancel<'a> = &'a mut dyn FnMut() -> bool;

/// Reads every message of the MCAP log at `path` into columns, with `limits` and the default
/// [`ReadOptions`] otherwise (unsupported encodings skipped, all topics).
pub fn read_log(path: &Path, limits: &ReadLimits) -> Result<LogData> {
    read_log_with(
        path,
        &ReadOptions {
            limits: *limits,
            ..ReadOptions::default()
        },
    )
}

/// Reads the MCAP log at `path` into columns (see the crate docs for the rules).
pub fn read_log_with(path: &Path, options: &ReadOptions) -> Result<LogData> {
    let file = open_log(path)?;
    read_log_from(file, &path.display().to_string(), options, &mut || false)
}

/// Reads the MCAP log held in `bytes` into columns (errors name it [`BYTES_NAME`]).
pub fn read_log_bytes(bytes: &[u8], options: &ReadOptions) -> Result<LogData> {
    read_log_from(Cursor::new(bytes), BYTES_NAME, options, &mut || false)
}

/// Reads the MCAP log of `source` into columns: from its current position to its end (byte
/// offsets in errors count from that position). `log` names it in errors; `cancel` is polled
/// (see [`Cancel`]).
pub fn read_log_from<S: Read + Seek>(
    source: S,
    log: &str,
    options: &ReadOptions,
    cancel: Cancel<'_>,
) -> Result<LogData> {
    let mut state = State::new(log, options);
    scan(&mut state, source, true, cancel)?;
    state.into_data()
}

/// Metadata records by name: key → value.
pub type Metadata = BTreeMap<String, BTreeMap<String, String>>;

/// Reads only the metadata records of the MCAP log at `path` (chunks are not decompressed, but
/// every CRC of the file is checked).
pub fn read_metadata(path: &Path, limits: &ReadLimits) -> Result<Metadata> {
    let file = open_log(path)?;
    read_metadata_from(file, &path.display().to_string(), limits, &mut || false)
}

/// [`read_metadata`] of a log held in `bytes`.
pub fn read_metadata_bytes(bytes: &[u8], limits: &ReadLimits) -> Result<Metadata> {
    read_metadata_from(Cursor::new(bytes), BYTES_NAME, limits, &mut || false)
}

/// [`read_metadata`] of the log of `source` (as in [`read_log_from`]).
pub fn read_metadata_from<S: Read + Seek>(
    source: S,
    log: &str,
    limits: &ReadLimits,
    cancel: Cancel<'_>,
) -> Result<Metadata> {
    let options = ReadOptions {
        limits: *limits,
        ..ReadOptions::default()
    };
    let mut state = State::new(log, &options);
    scan(&mut state, source, false, cancel)?;
    Ok(state.metadata)
}

/// `path` opened for reading as a log: a regular file (a directory is an `IsADirectory` I/O
/// error, a FIFO or device is refused as not a log).
pub fn open_log(path: &Path) -> Result<File> {
    let io_err = |action, source| Error::Io {
        action,
        path: path.to_path_buf(),
        source,
    };
    // Checked before the open too: opening a FIFO blocks until a writer comes.
    let before = std::fs::metadata(path).map_err(|e| io_err("cannot open the log", e))?;
    if !before.is_file() && !before.is_dir() {
        return Err(Error::Corrupt {
            log: path.display().to_string(),
            offset: 0,
            reason: reason("not a regular file (a FIFO, socket or device)".into()),
        });
    }
    let file = File::open(path).map_err(|e| io_err("cannot open the log", e))?;
    let meta = file
        .metadata()
        .map_err(|e| io_err("cannot inspect the log", e))?;
    if meta.is_dir() {
        return Err(io_err(
            "cannot read the log",
            io::Error::from(io::ErrorKind::IsADirectory),
        ));
    }
    if !meta.is_file() {
        return Err(Error::Corrupt {
            log: path.display().to_string(),
            offset: 0,
            reason: reason("not a regular file".into()),
        });
    }
    Ok(file)
}

/// An error found while decoding, before the file offset is attached.
#[derive(Debug)]
enum E {
    Corrupt(String),
    Limit(String),
    /// The memory for what the log declares is not there (a fallible allocation failed).
    Alloc(String),
    /// (topic, message encoding, schema encoding).
    Unsupported(String, String, String),
}

impl From<String> for E {
    fn from(s: String) -> Self {
        E::Corrupt(s)
    }
}

type R<T> = std::result::Result<T, E>;

/// A name read from a log, as an error shows it: [`one_line`], at most 100 characters (the
/// fuzzer found a compression name with a line break in it).
fn shown(name: &str) -> String {
    one_line(name, 100)
}

/// The reason of an error, as the error shows it: [`one_line`], at most 600 characters,
/// whatever names from the log it quotes (the fuzzer found a topic name with a line break in
/// a schema's error). Every `Error::Corrupt`, `Error::Limit` and `Error::OutOfMemory` reason
/// goes through it.
fn reason(text: String) -> String {
    one_line(&text, 600)
}

/// Whether [`one_line`] escapes `c`: control characters and the line and paragraph
/// separators (U+2028, U+2029). Not the backslash: a reason quotes names already [`shown`],
/// and escaping them twice would double their escapes.
fn needs_escape(c: char) -> bool {
    c.is_control() || matches!(c, '\u{2028}' | '\u{2029}')
}

/// `text` on one line, the characters of [`needs_escape`] escaped (`\n`, `\u{1}`), in
/// at most `max` characters counting the escapes, plus a `…` when something was cut.
fn one_line(text: &str, max: usize) -> String {
    let mut out = String::new();
    let mut used = 0;
    for c in text.chars() {
        let escape = needs_escape(c);
        let width = if escape { c.escape_default().len() } else { 1 };
        if used + width > max {
            out.push('…');
            break;
        }
        used += width;
        if escape {
            out.extend(c.escape_default());
        } else {
            out.push(c);
        }
    }
    out
}

fn at(log: &str, offset: u64, e: E) -> Error {
    let log = log.to_string();
    match e {
        E::Corrupt(why) => Error::Corrupt {
            log,
            offset,
            reason: reason(why),
        },
        E::Limit(why) => Error::Limit {
            log,
            offset,
            reason: reason(why),
        },
        E::Alloc(why) => Error::OutOfMemory {
            log,
            offset,
            reason: reason(why),
        },
        E::Unsupported(topic, encoding, schema_encoding) => Error::UnsupportedEncoding {
            log,
            topic: shown(&topic),
            encoding: shown(&encoding),
            schema_encoding: shown(&schema_encoding),
        },
    }
}

/// Bytes of output allowed and used.
#[derive(Debug)]
struct Budget {
    used: u64,
    max: u64,
    /// Which limit `max` is, in words.
    why: String,
}

impl Budget {
    fn take(&mut self, values: usize) -> R<()> {
        self.used = self.used.saturating_add((values as u64).saturating_mul(8));
        if self.used > self.max {
            return Err(E::Limit(format!(
                "the columns would exceed {} bytes ({})",
                self.max, self.why
            )));
        }
        Ok(())
    }

    /// Bounds the output by what a log of `len` bytes can plausibly hold too
    /// ([`ReadLimits::max_output_ratio`]).
    fn plausible_for(&mut self, len: u64, limits: &ReadLimits) {
        let by_size = len
            .saturating_mul(limits.max_output_ratio)
            .saturating_add(crate::limits::OUTPUT_FREE_BYTES);
        if by_size < self.max {
            self.max = by_size;
            self.why = format!(
                "ReadLimits::max_output_ratio = {} times the log's {len} bytes, plus {} bytes",
                limits.max_output_ratio,
                crate::limits::OUTPUT_FREE_BYTES
            );
        }
    }
}

fn reserve<T>(v: &mut Vec<T>, n: usize) -> R<()> {
    v.try_reserve(n).map_err(|_| {
        E::Alloc(format!(
            "cannot allocate memory for {} more values",
            v.len().saturating_add(n)
        ))
    })
}

/// A column being filled.
#[derive(Debug)]
struct ColAcc {
    name: String,
    vector: bool,
    /// Known once a vector had a value; `Some(1)` for scalars.
    width: Option<usize>,
    values: Vec<f64>,
    rows: usize,
    /// Rows missing before a vector's width was known.
    pending: usize,
    /// Values of different kinds (scalar / vector) were seen: left out of the result.
    dropped: bool,
}

impl ColAcc {
    fn new(name: String, vector: bool, rows_before: usize, budget: &mut Budget) -> R<Self> {
        let mut c = ColAcc {
            name,
            vector,
            width: if vector { None } else { Some(1) },
            values: Vec::new(),
            rows: 0,
            pending: 0,
            dropped: false,
        };
        if !vector {
            budget.take(rows_before)?;
        }
        for _ in 0..rows_before {
            c.push_missing()?;
        }
        Ok(c)
    }

    fn drop_values(&mut self) {
        self.dropped = true;
        self.values = Vec::new();
    }

    /// Appends a scalar (the output budget is taken per row, in [`TopicAcc::end_row`]).
    #[inline]
    fn push_scalar(&mut self, x: f64) -> R<()> {
        self.rows += 1;
        if self.dropped || self.vector {
            if !self.dropped {
                self.drop_values();
            }
            return Ok(());
        }
        if self.values.len() == self.values.capacity() {
            let extra = self.values.len().max(256);
            reserve(&mut self.values, extra)?;
        }
        self.values.push(x);
        Ok(())
    }

    fn push_row(&mut self, row: &[f64], budget: &mut Budget) -> R<()> {
        self.rows += 1;
        if self.dropped {
            return Ok(());
        }
        if !self.vector {
            self.drop_values();
            return Ok(());
        }
        match self.width {
            None => {
                let fill = self.pending.saturating_mul(row.len());
                budget.take(fill)?;
                reserve(&mut self.values, fill.saturating_add(row.len()))?;
                self.values.resize(fill, f64::NAN);
                self.width = Some(row.len());
            }
            Some(w) if w != row.len() => {
                return Err(E::Corrupt(format!(
                    "field `{}` has {} values in message {}, {w} in the messages before; only \
                     fixed-length vectors are read",
                    self.name,
                    row.len(),
                    self.rows - 1
                )))
            }
            Some(_) => {}
        }
        if self.values.capacity() - self.values.len() < row.len() {
            let extra = self.values.len().max(row.len()).max(256);
            reserve(&mut self.values, extra)?;
        }
        self.values.extend_from_slice(row);
        Ok(())
    }

    fn push_missing(&mut self) -> R<()> {
        self.rows += 1;
        if self.dropped {
            return Ok(());
        }
        match self.width {
            None => self.pending += 1,
            Some(w) => {
                reserve(&mut self.values, w)?;
                self.values.extend(std::iter::repeat_n(f64::NAN, w));
            }
        }
        Ok(())
    }
}

/// A topic being filled.
#[derive(Debug, Default)]
struct TopicAcc {
    log_time: Vec<u64>,
    cols: Vec<ColAcc>,
    index: HashMap<String, usize>,
}

impl TopicAcc {
    /// The column `name` (created with the rows so far missing).
    fn column(&mut self, name: &str, vector: bool, budget: &mut Budget) -> R<usize> {
        if let Some(&i) = self.index.get(name) {
            return Ok(i);
        }
        let c = ColAcc::new(name.to_string(), vector, self.log_time.len(), budget)?;
        self.cols.push(c);
        let i = self.cols.len() - 1;
        self.index.insert(name.to_string(), i);
        Ok(i)
    }

    /// Completes message `log_time`: pads the columns it did not fill, and takes the row's
    /// values from the output budget.
    #[inline]
    fn end_row(&mut self, log_time: u64, budget: &mut Budget) -> R<()> {
        let n = self.log_time.len() + 1;
        let mut values = 1;
        for c in &mut self.cols {
            if c.rows < n {
                c.push_missing()?;
            }
            values += c.width.unwrap_or(0);
        }
        budget.take(values)?;
        if self.log_time.len() == self.log_time.capacity() {
            let extra = self.log_time.len().max(256);
            reserve(&mut self.log_time, extra)?;
        }
        self.log_time.push(log_time);
        Ok(())
    }

    fn into_data(self) -> R<TopicData> {
        let TopicAcc {
            mut log_time, cols, ..
        } = self;
        let n = log_time.len();
        let order: Option<Vec<usize>> = if log_time.windows(2).all(|w| w[0] <= w[1]) {
            None
        } else {
            let mut order = Vec::new();
            reserve(&mut order, n)?;
            order.extend(0..n);
            order.sort_by_key(|&i| log_time.get(i).copied().unwrap_or(0));
            let sorted = order
                .iter()
                .map(|&i| log_time.get(i).copied().unwrap_or(0))
                .collect();
            log_time = sorted;
            Some(order)
        };
        let mut fields = BTreeMap::new();
        for c in cols {
            if c.dropped {
                continue;
            }
            let width = c.width.unwrap_or(0);
            let values = match &order {
                None => c.values,
                Some(order) => {
                    let mut out = Vec::new();
                    reserve(&mut out, c.values.len())?;
                    for &i in order {
                        if let Some(row) = c.values.get(i * width..(i + 1) * width) {
                            out.extend_from_slice(row);
                        }
                    }
                    out
                }
            };
            fields.insert(
                c.name,
                Column {
                    values,
                    width,
                    vector: c.vector,
                },
            );
        }
        Ok(TopicData {
            log_time_ns: log_time,
            fields,
        })
    }
}

/// How a protobuf field's wire values become numbers.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kind {
    Double,
    Float,
    Int,
    UInt,
    Bool,
    SInt,
    Fixed64,
    SFixed64,
    Fixed32,
    SFixed32,
}

impl Kind {
    fn of(ty: Type) -> Option<Kind> {
        Some(match ty {
            Type::Double => Kind::Double,
            Type::Float => Kind::Float,
            Type::Int64 | Type::Int32 | Type::Enum => Kind::Int,
            Type::Uint64 | Type::Uint32 => Kind::UInt,
            Type::Bool => Kind::Bool,
            Type::Sint32 | Type::Sint64 => Kind::SInt,
            Type::Fixed64 => Kind::Fixed64,
            Type::Sfixed64 => Kind::SFixed64,
            Type::Fixed32 => Kind::Fixed32,
            Type::Sfixed32 => Kind::SFixed32,
            Type::String | Type::Group | Type::Message | Type::Bytes => return None,
        })
    }

    #[inline]
    fn value(self, v: Value<'_>) -> std::result::Result<f64, String> {
        Ok(match (self, v) {
            (Kind::Double, Value::Fixed64(b)) => f64::from_bits(b),
            (Kind::Fixed64, Value::Fixed64(b)) => b as f64,
            (Kind::SFixed64, Value::Fixed64(b)) => b as i64 as f64,
            (Kind::Float, Value::Fixed32(b)) => f64::from(f32::from_bits(b)),
            (Kind::Fixed32, Value::Fixed32(b)) => f64::from(b),
            (Kind::SFixed32, Value::Fixed32(b)) => f64::from(b as i32),
            (Kind::Int, Value::Varint(x)) => x as i64 as f64,
            (Kind::UInt, Value::Varint(x)) => x as f64,
            (Kind::Bool, Value::Varint(x)) => f64::from(u8::from(x != 0)),
            (Kind::SInt, Value::Varint(x)) => ((x >> 1) as i64 ^ -((x & 1) as i64)) as f64,
            (k, v) => return Err(format!("a {k:?} field has the wrong wire type ({v:?})")),
        })
    }

    /// Appends the values of a packed repeated field.
    fn packed(self, b: &[u8], out: &mut Vec<f64>) -> R<()> {
        match self {
            Kind::Double | Kind::Fixed64 | Kind::SFixed64 => {
                if b.len() % 8 != 0 {
                    return Err(E::Corrupt(format!(
                        "a packed 8-byte field has {} bytes",
                        b.len()
                    )));
                }
                reserve(out, b.len() / 8)?;
                for c in b.chunks_exact(8) {
                    let mut a = [0u8; 8];
                    a.copy_from_slice(c);
                    out.push(self.value(Value::Fixed64(u64::from_le_bytes(a)))?);
                }
            }
            Kind::Float | Kind::Fixed32 | Kind::SFixed32 => {
                if b.len() % 4 != 0 {
                    return Err(E::Corrupt(format!(
                        "a packed 4-byte field has {} bytes",
                        b.len()
                    )));
                }
                reserve(out, b.len() / 4)?;
                for c in b.chunks_exact(4) {
                    let mut a = [0u8; 4];
                    a.copy_from_slice(c);
                    out.push(self.value(Value::Fixed32(u32::from_le_bytes(a)))?);
                }
            }
            _ => {
                let mut r = wire::Reader::new(b);
                while !r.is_empty() {
                    let x = r.varint()?;
                    reserve(out, 1)?;
                    out.push(self.value(Value::Varint(x))?);
                }
            }
        }
        Ok(())
    }
}

#[derive(Debug)]
struct ProtoField {
    number: u32,
    kind: Kind,
    repeated: bool,
    /// Column index in the topic.
    col: usize,
}

/// Decodes one protobuf message type into its topic's columns.
#[derive(Debug)]
struct ProtoDecoder {
    /// Sorted by number.
    fields: Vec<ProtoField>,
    /// Per field: the scalar's value, or the repeated field's values.
    scalar: Vec<f64>,
    repeated: Vec<Vec<f64>>,
}

impl ProtoDecoder {
    fn new(described: Vec<DescribedField>, topic: &mut TopicAcc, budget: &mut Budget) -> R<Self> {
        let mut fields = Vec::new();
        for f in described {
            let Some(kind) = Kind::of(f.ty) else {
                continue;
            };
            let col = topic.column(&f.name, f.repeated, budget)?;
            fields.push(ProtoField {
                number: f.number,
                kind,
                repeated: f.repeated,
                col,
            });
        }
        fields.sort_by_key(|f| f.number);
        fields.dedup_by_key(|f| f.number);
        let n = fields.len();
        Ok(ProtoDecoder {
            fields,
            scalar: vec![0.0; n],
            repeated: std::iter::repeat_with(Vec::new).take(n).collect(),
        })
    }

    #[inline]
    fn decode(&mut self, data: &[u8], topic: &mut TopicAcc, budget: &mut Budget) -> R<()> {
        for x in &mut self.scalar {
            *x = 0.0;
        }
        for r in &mut self.repeated {
            r.clear();
        }
        let mut r = wire::Reader::new(data);
        let mut next = 0;
        loop {
            let (number, v) = match r.fixed64_fast() {
                Some((number, bits)) => {
                    // Fast path: a `double` scalar in field order.
                    if let Some(f) = self.fields.get(next) {
                        if f.number == number && f.kind == Kind::Double && !f.repeated {
                            if let Some(s) = self.scalar.get_mut(next) {
                                *s = f64::from_bits(bits);
                            }
                            next += 1;
                            continue;
                        }
                    }
                    (number, Value::Fixed64(bits))
                }
                None => match r.field()? {
                    Some(field) => field,
                    None => break,
                },
            };
            // Fields usually come in number order: try the one after the last first.
            let i = if self.fields.get(next).is_some_and(|f| f.number == number) {
                next
            } else {
                match self.fields.binary_search_by_key(&number, |f| f.number) {
                    Ok(i) => i,
                    Err(_) => continue,
                }
            };
            next = i + 1;
            let Some(f) = self.fields.get(i) else {
                continue;
            };
            match (f.repeated, v) {
                (true, Value::Bytes(b)) => {
                    if let Some(out) = self.repeated.get_mut(i) {
                        f.kind.packed(b, out)?;
                    }
                }
                (true, v) => {
                    let x = f.kind.value(v)?;
                    if let Some(out) = self.repeated.get_mut(i) {
                        reserve(out, 1)?;
                        out.push(x);
                    }
                }
                (false, v) => {
                    let x = f.kind.value(v)?;
                    if let Some(s) = self.scalar.get_mut(i) {
                        *s = x;
                    }
                }
            }
        }
        for (i, f) in self.fields.iter().enumerate() {
            let Some(col) = topic.cols.get_mut(f.col) else {
                continue;
            };
            if f.repeated {
                let row = self.repeated.get(i).map(Vec::as_slice).unwrap_or_default();
                col.push_row(row, budget)?;
            } else {
                col.push_scalar(self.scalar.get(i).copied().unwrap_or(0.0))?;
            }
        }
        Ok(())
    }
}

fn flatten<'a>(
    prefix: String,
    v: &'a serde_json::Value,
    out: &mut Vec<(String, &'a serde_json::Value)>,
) {
    match v {
        serde_json::Value::Object(map) if !map.is_empty() || prefix.is_empty() => {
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

/// Decodes one JSON message into `topic`'s columns (see the module docs for the rules).
fn decode_json(
    data: &[u8],
    topic: &mut TopicAcc,
    budget: &mut Budget,
    row: &mut Vec<f64>,
) -> R<()> {
    use serde_json::Value as J;
    let value: J = serde_json::from_slice(data)
        .map_err(|e| E::Corrupt(format!("a message is not valid JSON: {e}")))?;
    let n = topic.log_time.len();
    let mut leaves = Vec::new();
    flatten(String::new(), &value, &mut leaves);
    for (name, v) in leaves {
        let name = if name.is_empty() {
            "value".to_string()
        } else {
            name
        };
        enum Leaf {
            Scalar(f64),
            Row,
            Skip,
        }
        let leaf = match v {
            J::Number(x) => Leaf::Scalar(x.as_f64().unwrap_or(f64::NAN)),
            J::Bool(b) => Leaf::Scalar(f64::from(u8::from(*b))),
            J::Null => Leaf::Skip,
            J::Array(items) if items.iter().all(|i| i.is_number() || i.is_null()) => {
                row.clear();
                reserve(row, items.len())?;
                row.extend(items.iter().map(|i| i.as_f64().unwrap_or(f64::NAN)));
                Leaf::Row
            }
            _ => {
                // Strings, arrays of other things: not a column; a column that had numbers
                // is left out.
                if let Some(&i) = topic.index.get(&name) {
                    if let Some(c) = topic.cols.get_mut(i) {
                        c.drop_values();
                    }
                }
                Leaf::Skip
            }
        };
        let vector = match leaf {
            Leaf::Skip => continue,
            Leaf::Scalar(_) => false,
            Leaf::Row => true,
        };
        let i = topic.column(&name, vector, budget)?;
        let Some(c) = topic.cols.get_mut(i) else {
            continue;
        };
        if c.rows > n {
            continue; // the same dotted name twice in one message: the first wins
        }
        match leaf {
            Leaf::Scalar(x) => c.push_scalar(x)?,
            Leaf::Row => c.push_row(row, budget)?,
            Leaf::Skip => {}
        }
    }
    Ok(())
}

#[derive(Debug)]
enum Decoder {
    Proto(ProtoDecoder),
    Json,
    Skip,
}

#[derive(Debug)]
struct ChannelState {
    key: (u16, String, String),
    topic: usize,
    decoder: Decoder,
}

#[derive(Debug)]
struct SchemaRec {
    name: String,
    encoding: String,
    data: Vec<u8>,
    /// The message's fields, decoded from `data` when a channel first needs them.
    fields: Option<Vec<DescribedField>>,
}

impl SchemaRec {
    /// The fields of this protobuf schema's message (decoded once, within `limits`).
    fn fields(&mut self, limits: &ReadLimits, topic: &str) -> R<Vec<DescribedField>> {
        if let Some(f) = &self.fields {
            return Ok(f.clone());
        }
        if self.data.len() as u64 > limits.max_schema_bytes {
            return Err(E::Limit(format!(
                "the protobuf schema `{}` of topic `{topic}` has {} bytes, above \
                 ReadLimits::max_schema_bytes = {}",
                self.name,
                self.data.len(),
                limits.max_schema_bytes
            )));
        }
        let f = schema::find_message(&self.data, &self.name)
            .map_err(|e| E::Corrupt(format!("schema `{}` of topic `{topic}`: {e}", self.name)))?;
        Ok(self.fields.insert(f).clone())
    }
}

struct State<'o> {
    log: String,
    options: &'o ReadOptions,
    schemas: HashMap<u16, SchemaRec>,
    /// By channel id.
    channels: Vec<Option<ChannelState>>,
    topics: Vec<(String, TopicAcc)>,
    topic_index: HashMap<String, usize>,
    metadata: BTreeMap<String, BTreeMap<String, String>>,
    budget: Budget,
    decompressed: u64,
    zstd: Option<zstd::bulk::Decompressor<'static>>,
    json_row: Vec<f64>,
}

/// A bounded reader of one record's body.
struct Body<'a> {
    data: &'a [u8],
    pos: usize,
}

impl<'a> Body<'a> {
    fn new(data: &'a [u8]) -> Self {
        Self { data, pos: 0 }
    }

    fn take(&mut self, n: u64, what: &str) -> R<&'a [u8]> {
        let left = self.data.len().saturating_sub(self.pos);
        let n = usize::try_from(n)
            .ok()
            .filter(|&n| n <= left)
            .ok_or_else(|| {
                E::Corrupt(format!(
                    "{what} declares {n} bytes, only {left} left in its record"
                ))
            })?;
        let out = self.data.get(self.pos..self.pos + n).unwrap_or_default();
        self.pos += n;
        Ok(out)
    }

    fn array<const N: usize>(&mut self, what: &str) -> R<[u8; N]> {
        let b = self.take(N as u64, what)?;
        let mut a = [0u8; N];
        a.copy_from_slice(b);
        Ok(a)
    }

    fn u16(&mut self, what: &str) -> R<u16> {
        Ok(u16::from_le_bytes(self.array(what)?))
    }

    fn u32(&mut self, what: &str) -> R<u32> {
        Ok(u32::from_le_bytes(self.array(what)?))
    }

    fn u64(&mut self, what: &str) -> R<u64> {
        Ok(u64::from_le_bytes(self.array(what)?))
    }

    fn string(&mut self, what: &str) -> R<&'a str> {
        let n = self.u32(what)?;
        let b = self.take(u64::from(n), what)?;
        std::str::from_utf8(b).map_err(|_| E::Corrupt(format!("{what} is not UTF-8")))
    }

    fn rest(&mut self) -> &'a [u8] {
        let out = self.data.get(self.pos..).unwrap_or_default();
        self.pos = self.data.len();
        out
    }
}

impl<'o> State<'o> {
    fn new(log: &str, options: &'o ReadOptions) -> Self {
        State {
            log: log.to_string(),
            options,
            schemas: HashMap::new(),
            channels: Vec::new(),
            topics: Vec::new(),
            topic_index: HashMap::new(),
            metadata: BTreeMap::new(),
            budget: Budget {
                used: 0,
                max: options.limits.max_output_bytes,
                why: "ReadLimits::max_output_bytes".into(),
            },
            decompressed: 0,
            zstd: None,
            json_row: Vec::new(),
        }
    }

    fn topic(&mut self, name: &str) -> usize {
        if let Some(&i) = self.topic_index.get(name) {
            return i;
        }
        self.topics.push((name.to_string(), TopicAcc::default()));
        let i = self.topics.len() - 1;
        self.topic_index.insert(name.to_string(), i);
        i
    }

    /// A Schema, Channel, Message or Metadata record at file offset `offset`.
    fn record(&mut self, op: u8, body: &[u8], offset: u64) -> Result<()> {
        self.record_inner(op, body)
            .map_err(|e| at(&self.log, offset, e))
    }

    fn record_inner(&mut self, op: u8, body: &[u8]) -> R<()> {
        let mut b = Body::new(body);
        match op {
            OP_SCHEMA => {
                let id = b.u16("schema id")?;
                let name = b.string("schema name")?;
                let encoding = b.string("schema encoding")?;
                let len = b.u32("schema data")?;
                let data = b.take(u64::from(len), "schema data")?;
                if id == 0 {
                    return Err(E::Corrupt("a schema has id 0".into()));
                }
                if let Some(s) = self.schemas.get(&id) {
                    if s.name != name || s.encoding != encoding || s.data != data {
                        return Err(E::Corrupt(format!(
                            "schema {id} is declared twice with different contents"
                        )));
                    }
                    return Ok(());
                }
                let mut copy = Vec::new();
                reserve(&mut copy, data.len())?;
                copy.extend_from_slice(data);
                self.schemas.insert(
                    id,
                    SchemaRec {
                        name: name.to_string(),
                        encoding: encoding.to_string(),
                        data: copy,
                        fields: None,
                    },
                );
            }
            OP_CHANNEL => {
                let id = b.u16("channel id")?;
                let schema_id = b.u16("channel schema id")?;
                let topic = b.string("channel topic")?;
                let encoding = b.string("channel message encoding")?;
                let meta_len = b.u32("channel metadata")?;
                b.take(u64::from(meta_len), "channel metadata")?;
                let key = (schema_id, topic.to_string(), encoding.to_string());
                if let Some(Some(c)) = self.channels.get(usize::from(id)) {
                    if c.key != key {
                        return Err(E::Corrupt(format!(
                            "channel {id} is declared twice with different contents"
                        )));
                    }
                    return Ok(());
                }
                let wanted = self
                    .options
                    .topics
                    .as_ref()
                    .is_none_or(|ts| ts.iter().any(|t| t == topic));
                let limits = self.options.limits;
                let mut schema = self.schemas.get_mut(&schema_id);
                if schema_id != 0 && schema.is_none() {
                    return Err(E::Corrupt(format!(
                        "channel {id} (`{topic}`) uses schema {schema_id}, not declared before it"
                    )));
                }
                let decoder = if !wanted {
                    Decoder::Skip
                } else if let Some(s) = schema
                    .as_deref_mut()
                    .filter(|s| encoding == "protobuf" && s.encoding == "protobuf")
                {
                    let fields = s.fields(&limits, topic)?;
                    let ti = self.topic(topic);
                    let acc = match self.topics.get_mut(ti) {
                        Some((_, acc)) => acc,
                        None => return Err(E::Corrupt("internal: topic index".into())),
                    };
                    Decoder::Proto(ProtoDecoder::new(fields, acc, &mut self.budget)?)
                } else if encoding == "json" {
                    Decoder::Json
                } else if self.options.skip_unsupported {
                    Decoder::Skip
                } else {
                    return Err(E::Unsupported(
                        topic.to_string(),
                        encoding.to_string(),
                        schema.map(|s| s.encoding.clone()).unwrap_or_default(),
                    ));
                };
                let topic_i = match decoder {
                    Decoder::Skip => usize::MAX,
                    _ => self.topic(topic),
                };
                let slot = usize::from(id);
                if self.channels.len() <= slot {
                    self.channels.resize_with(slot + 1, || None);
                }
                if let Some(s) = self.channels.get_mut(slot) {
                    *s = Some(ChannelState {
                        key,
                        topic: topic_i,
                        decoder,
                    });
                }
            }
            OP_MESSAGE => {
                let channel = b.u16("message channel id")?;
                let _sequence = b.u32("message sequence")?;
                let log_time = b.u64("message log time")?;
                let _publish_time = b.u64("message publish time")?;
                let data = b.rest();
                let Some(Some(ch)) = self.channels.get_mut(usize::from(channel)) else {
                    return Err(E::Corrupt(format!(
                        "a message is on channel {channel}, not declared before it"
                    )));
                };
                let Some((_, topic)) = self.topics.get_mut(ch.topic) else {
                    return Ok(()); // skipped channel
                };
                match &mut ch.decoder {
                    Decoder::Skip => return Ok(()),
                    Decoder::Json => {
                        decode_json(data, topic, &mut self.budget, &mut self.json_row)?
                    }
                    Decoder::Proto(p) => p.decode(data, topic, &mut self.budget)?,
                }
                topic.end_row(log_time, &mut self.budget)?;
            }
            OP_METADATA => {
                let name = b.string("metadata name")?;
                let len = b.u32("metadata map")?;
                let mut m = Body::new(b.take(u64::from(len), "metadata map")?);
                let mut map = BTreeMap::new();
                while m.pos < m.data.len() {
                    let k = m.string("metadata key")?;
                    let v = m.string("metadata value")?;
                    map.insert(k.to_string(), v.to_string());
                }
                self.metadata.insert(name.to_string(), map);
            }
            _ => {}
        }
        Ok(())
    }

    /// A Chunk record at `offset`: limits, decompression, CRC, then its records.
    fn chunk(
        &mut self,
        body: &[u8],
        offset: u64,
        dec: &mut Vec<u8>,
        hook: &mut Hook<'_>,
    ) -> Result<()> {
        let records = self
            .decompress(body, dec)
            .map_err(|e| at(&self.log, offset, e))?;
        let records: &[u8] = match records {
            Some(r) => r,
            None => dec.as_slice(),
        };
        let mut b = Body::new(records);
        let mut count = 0usize;
        while b.pos < b.data.len() {
            count += 1;
            if count % POLL_RECORDS == 0 {
                hook.poll(&self.log, offset)?;
            }
            let op = b
                .array::<1>("a record inside a chunk")
                .map_err(|e| at(&self.log, offset, e))?[0];
            let len = b
                .u64("a record inside a chunk")
                .map_err(|e| at(&self.log, offset, e))?;
            let rec = b
                .take(len, "a record inside a chunk")
                .map_err(|e| at(&self.log, offset, e))?;
            if matches!(op, OP_SCHEMA | OP_CHANNEL | OP_MESSAGE) {
                self.record(op, rec, offset)?;
            }
        }
        Ok(())
    }

    /// Checks the chunk header against the limits, decompresses into `dec` (or returns the
    /// uncompressed records) and checks the CRC.
    fn decompress<'b>(&mut self, body: &'b [u8], dec: &mut Vec<u8>) -> R<Option<&'b [u8]>> {
        let limits = &self.options.limits;
        let mut b = Body::new(body);
        let _start = b.u64("chunk start time")?;
        let _end = b.u64("chunk end time")?;
        let size = b.u64("chunk uncompressed size")?;
        let crc = b.u32("chunk CRC")?;
        let compression = b.string("chunk compression")?;
        let len = b.u64("chunk records")?;
        let data = b.take(len, "chunk records")?;
        let check_crc = |bytes: &[u8]| -> R<()> {
            if crc != 0 {
                let got = crc32fast::hash(bytes);
                if got != crc {
                    return Err(E::Corrupt(format!(
                        "chunk CRC mismatch: stored {crc:08x}, computed {got:08x}"
                    )));
                }
            }
            Ok(())
        };
        if compression.is_empty() {
            if size != len {
                return Err(E::Corrupt(format!(
                    "uncompressed chunk of {len} bytes declares {size} bytes"
                )));
            }
            check_crc(data)?;
            return Ok(Some(data));
        }
        if size > limits.max_chunk_bytes {
            return Err(E::Limit(format!(
                "chunk declares {size} bytes uncompressed, above ReadLimits::max_chunk_bytes = {}",
                limits.max_chunk_bytes
            )));
        }
        let allowed = len
            .saturating_mul(limits.max_chunk_ratio)
            .saturating_add(RATIO_FREE_BYTES);
        if size > allowed {
            return Err(E::Limit(format!(
                "chunk declares {size} bytes uncompressed from {len} compressed bytes, a ratio \
                 above ReadLimits::max_chunk_ratio = {}",
                limits.max_chunk_ratio
            )));
        }
        self.decompressed = self.decompressed.saturating_add(size);
        if self.decompressed > limits.max_total_bytes {
            return Err(E::Limit(format!(
                "decompressed chunks exceed ReadLimits::max_total_bytes = {} bytes",
                limits.max_total_bytes
            )));
        }
        let size = usize::try_from(size)
            .map_err(|_| E::Limit(format!("chunk of {size} bytes does not fit in memory")))?;
        // Reuse the buffer: only its growth is zero-filled.
        dec.truncate(size);
        dec.try_reserve_exact(size - dec.len())
            .map_err(|_| E::Alloc(format!("cannot allocate {size} bytes for a chunk")))?;
        dec.resize(size, 0);
        match compression {
            "zstd" => {
                let z = match &mut self.zstd {
                    Some(z) => z,
                    None => self.zstd.insert(
                        zstd::bulk::Decompressor::new()
                            .map_err(|e| E::Limit(format!("zstd: {e}")))?,
                    ),
                };
                let n = z
                    .decompress_to_buffer(data, dec.as_mut_slice())
                    .map_err(|e| {
                        E::Corrupt(format!(
                            "zstd data does not decompress to the declared {size} bytes: {e}"
                        ))
                    })?;
                if n != size {
                    return Err(E::Corrupt(format!(
                        "zstd data decompresses to {n} bytes, the chunk declares {size}"
                    )));
                }
            }
            "lz4" => {
                let mut d = lz4::Decoder::new(data)
                    .map_err(|e| E::Corrupt(format!("lz4 frame header: {e}")))?;
                d.read_exact(dec.as_mut_slice()).map_err(|e| {
                    E::Corrupt(format!(
                        "lz4 data does not decompress to the declared {size} bytes: {e}"
                    ))
                })?;
                let mut one = [0u8; 1];
                match d.read(&mut one) {
                    Ok(0) => {}
                    Ok(_) => {
                        return Err(E::Corrupt(format!(
                            "lz4 data decompresses to more than the declared {size} bytes"
                        )))
                    }
                    Err(e) => return Err(E::Corrupt(format!("lz4 data: {e}"))),
                }
            }
            other => {
                return Err(E::Corrupt(format!(
                    "unsupported chunk compression `{}`",
                    shown(other)
                )))
            }
        }
        check_crc(dec)?;
        Ok(None)
    }

    fn into_data(self) -> Result<LogData> {
        let mut topics = BTreeMap::new();
        for (name, acc) in self.topics {
            let t = acc.into_data().map_err(|e| at(&self.log, 0, e))?;
            topics.insert(name, t);
        }
        Ok(LogData {
            topics,
            metadata: self.metadata,
        })
    }
}

/// The caller's cancellation hook.
struct Hook<'c> {
    cancel: Cancel<'c>,
}

impl Hook<'_> {
    /// [`Error::Cancelled`] if the hook says stop.
    fn poll(&mut self, log: &str, offset: u64) -> Result<()> {
        if (self.cancel)() {
            return Err(Error::Cancelled {
                log: log.to_string(),
                offset,
            });
        }
        Ok(())
    }
}

/// The log, read front to back, with the CRC of what has been read.
struct Src<'c, S> {
    r: BufReader<S>,
    pos: u64,
    len: u64,
    crc: crc32fast::Hasher,
    log: String,
    hook: Hook<'c>,
    /// The hook is polled when `pos` reaches this.
    next_poll: u64,
}

impl<S: Read> Src<'_, S> {
    fn corrupt(&self, offset: u64, why: String) -> Error {
        Error::Corrupt {
            log: self.log.clone(),
            offset,
            reason: reason(why),
        }
    }

    fn fill(&mut self, buf: &mut [u8]) -> Result<()> {
        self.r.read_exact(buf).map_err(|source| {
            if source.kind() == io::ErrorKind::UnexpectedEof {
                self.corrupt(self.pos, "the log ends inside a record".into())
            } else {
                Error::Io {
                    action: "cannot read the log",
                    path: PathBuf::from(&self.log),
                    source,
                }
            }
        })?;
        self.crc.update(buf);
        self.pos += buf.len() as u64;
        Ok(())
    }

    /// Polls the hook if [`POLL_BYTES`] more have been read since the last time.
    fn poll(&mut self) -> Result<()> {
        if self.pos >= self.next_poll {
            self.next_poll = self.pos.saturating_add(POLL_BYTES);
            self.hook.poll(&self.log, self.pos)?;
        }
        Ok(())
    }

    fn u8(&mut self) -> Result<u8> {
        let mut a = [0u8; 1];
        self.fill(&mut a)?;
        Ok(a[0])
    }

    fn u64(&mut self) -> Result<u64> {
        let mut a = [0u8; 8];
        self.fill(&mut a)?;
        Ok(u64::from_le_bytes(a))
    }

    /// Loads `n` bytes (a record body starting at `offset`) into `out`, in pieces of
    /// [`POLL_BYTES`] with the hook polled between them.
    fn load(&mut self, n: u64, out: &mut Vec<u8>, limits: &ReadLimits, offset: u64) -> Result<()> {
        let limit = |why| Error::Limit {
            log: self.log.clone(),
            offset,
            reason: reason(why),
        };
        if n > limits.max_record_bytes {
            return Err(limit(format!(
                "a record of {n} bytes is above ReadLimits::max_record_bytes = {}",
                limits.max_record_bytes
            )));
        }
        let n = usize::try_from(n).unwrap_or(usize::MAX);
        out.truncate(n);
        out.try_reserve_exact(n - out.len())
            .map_err(|_| Error::OutOfMemory {
                log: self.log.clone(),
                offset,
                reason: reason(format!("cannot allocate {n} bytes for a record")),
            })?;
        out.resize(n, 0);
        for piece in out.chunks_mut(POLL_BYTES as usize) {
            self.fill(piece)?;
            self.poll()?;
        }
        Ok(())
    }

    /// Streams past `n` bytes (hashing them).
    fn skip(&mut self, mut n: u64) -> Result<()> {
        let mut buf = [0u8; 1 << 16];
        while n > 0 {
            let k = n.min(buf.len() as u64) as usize;
            let piece = buf.get_mut(..k).unwrap_or_default();
            self.fill(piece)?;
            self.poll()?;
            n -= k as u64;
        }
        Ok(())
    }
}

/// One pass over the log of `source` (from its current position): records of the data section
/// are handled (all of them when `messages`, else only metadata), the data section CRC, the
/// summary CRC, the footer and both magics are checked.
fn scan<S: Read + Seek>(
    state: &mut State<'_>,
    mut source: S,
    messages: bool,
    cancel: Cancel<'_>,
) -> Result<()> {
    let log = state.log.clone();
    let io_err = |action, source| Error::Io {
        action,
        path: PathBuf::from(&log),
        source,
    };
    let corrupt = |offset, why: String| Error::Corrupt {
        log: log.clone(),
        offset,
        reason: reason(why),
    };
    let read_err = |e| io_err("cannot read the log", e);
    let start = source.stream_position().map_err(read_err)?;
    let len = source
        .seek(SeekFrom::End(0))
        .map_err(read_err)?
        .saturating_sub(start);
    state.budget.plausible_for(len, &state.options.limits);
    if len < MIN_FILE {
        return Err(corrupt(
            0,
            format!("{len} bytes is too short for an MCAP file (at least {MIN_FILE})"),
        ));
    }
    let footer_at = len - TAIL;
    let mut tail = [0u8; TAIL as usize];
    source
        .seek(SeekFrom::Start(start + footer_at))
        .and_then(|_| source.read_exact(&mut tail))
        .map_err(read_err)?;
    let mut t = Body::new(&tail);
    let (op, rlen) = (
        t.array::<1>("footer").map_err(|e| at(&log, footer_at, e))?[0],
        t.u64("footer").map_err(|e| at(&log, footer_at, e))?,
    );
    let summary_start = t.u64("footer").map_err(|e| at(&log, footer_at, e))?;
    let summary_offset_start = t.u64("footer").map_err(|e| at(&log, footer_at, e))?;
    let summary_crc = t.u32("footer").map_err(|e| at(&log, footer_at, e))?;
    if op != OP_FOOTER || rlen != 20 || t.rest() != MAGIC {
        return Err(corrupt(
            footer_at,
            "no Footer record and closing magic at the end: the log is truncated or not MCAP"
                .into(),
        ));
    }
    if summary_start != 0 && !(8..=footer_at).contains(&summary_start) {
        return Err(corrupt(
            footer_at,
            format!("the footer's summary start {summary_start} is outside the log"),
        ));
    }
    source.seek(SeekFrom::Start(start)).map_err(read_err)?;
    let mut src = Src {
        r: BufReader::with_capacity(1 << 18, source),
        pos: 0,
        len,
        crc: crc32fast::Hasher::new(),
        log: log.clone(),
        hook: Hook { cancel },
        next_poll: 0,
    };
    let mut magic = [0u8; 8];
    src.fill(&mut magic)?;
    if magic != MAGIC {
        return Err(corrupt(0, "not an MCAP file (bad magic)".into()));
    }
    let limits = state.options.limits;
    let mut body = Vec::new();
    let mut dec = Vec::new();
    let mut in_data = true;
    let mut first = true;
    loop {
        src.poll()?;
        let offset = src.pos;
        let crc_before = src.crc.clone();
        let op = src.u8()?;
        let rlen = src.u64()?;
        let left = src.len.saturating_sub(src.pos);
        if rlen > left {
            return Err(corrupt(
                offset,
                format!("a record (opcode {op:#04x}) declares {rlen} bytes, only {left} left in the file"),
            ));
        }
        if first && op != OP_HEADER {
            return Err(corrupt(
                offset,
                format!("the first record (opcode {op:#04x}) is not a Header"),
            ));
        }
        first = false;
        match op {
            OP_FOOTER => {
                if offset != footer_at {
                    return Err(corrupt(
                        offset,
                        "a Footer record before the end of the file".into(),
                    ));
                }
                if in_data {
                    return Err(corrupt(
                        offset,
                        "no DataEnd record before the Footer".into(),
                    ));
                }
                if summary_start != 0 && summary_crc != 0 {
                    let mut h = crc_before;
                    h.update(&[op]);
                    h.update(&rlen.to_le_bytes());
                    h.update(&summary_start.to_le_bytes());
                    h.update(&summary_offset_start.to_le_bytes());
                    let got = h.finalize();
                    if got != summary_crc {
                        return Err(corrupt(
                            summary_start,
                            format!("summary section CRC mismatch: stored {summary_crc:08x}, computed {got:08x}"),
                        ));
                    }
                }
                return Ok(());
            }
            OP_DATA_END if in_data => {
                src.load(rlen, &mut body, &limits, offset)?;
                let stored = Body::new(&body)
                    .u32("data end CRC")
                    .map_err(|e| at(&log, offset, e))?;
                let got = crc_before.finalize();
                if stored != 0 && stored != got {
                    return Err(corrupt(
                        offset,
                        format!(
                            "data section CRC mismatch: stored {stored:08x}, computed {got:08x}"
                        ),
                    ));
                }
                in_data = false;
                if summary_start != 0 && src.pos != summary_start {
                    return Err(corrupt(
                        src.pos,
                        format!("the summary section should start here, the footer says {summary_start}"),
                    ));
                }
                src.crc = crc32fast::Hasher::new();
            }
            _ if !in_data => src.skip(rlen)?,
            OP_CHUNK if messages => {
                src.load(rlen, &mut body, &limits, offset)?;
                state.chunk(&body, offset, &mut dec, &mut src.hook)?;
            }
            OP_SCHEMA | OP_CHANNEL | OP_MESSAGE if messages => {
                src.load(rlen, &mut body, &limits, offset)?;
                state.record(op, &body, offset)?;
            }
            OP_METADATA => {
                src.load(rlen, &mut body, &limits, offset)?;
                state.record(op, &body, offset)?;
            }
            _ => src.skip(rlen)?,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_reason_is_one_line_of_at_most_600_characters() {
        let clean = "a record of 12 bytes is above the limit".to_string();
        assert_eq!(reason(clean.clone()), clean);
        let exactly = "x".repeat(600);
        assert_eq!(reason(exactly.clone()), exactly);
        let broken = format!("topic `a\nb\r\u{0}c` and then {}", "é".repeat(1000));
        let r = reason(broken);
        assert!(!r.chars().any(char::is_control), "{r:?}");
        assert!(r.starts_with("topic `a\\nb\\r\\u{0}c` and then é"), "{r}");
        // A reason quoting a name already shown keeps the name's escapes as they are.
        assert_eq!(reason(format!("name `{}`", shown("a\nb"))), "name `a\\nb`");
        assert_eq!(r.chars().count(), 601, "{r}");
        assert!(r.ends_with("é…"), "{r}");
        // Escapes count against the bound (300 U+0001 would be 1 500 characters escaped): the
        // 7 characters of text and 118 escapes of 5 fill 597 of the 600, then the mark.
        let r = reason(format!("topic `{}`", "\u{1}".repeat(300)));
        assert_eq!(r.chars().count(), 600 - 3 + 1, "{r}");
        assert!(r.ends_with("\\u{1}…"), "{r}");
        // The line and paragraph separators are escaped too.
        assert_eq!(shown("a\u{2028}b\u{2029}"), "a\\u{2028}b\\u{2029}");
        assert_eq!(shown(&"y".repeat(150)), format!("{}…", "y".repeat(100)));
    }
}
