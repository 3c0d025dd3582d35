//! [`LogWriter`]: protobuf messages in a chunked MCAP file, written safely (see
//! [`crate::safe_file`]).

use std::collections::BTreeMap;
use std::fmt;
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};
use std::str::FromStr;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{mpsc, Arc};
use std::thread;

use crate::safe_file::Temp;
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::records::{
    MAGIC, OP_CHANNEL, OP_CHUNK, OP_CHUNK_INDEX, OP_DATA_END, OP_FOOTER, OP_HEADER, OP_MESSAGE,
    OP_MESSAGE_INDEX, OP_METADATA, OP_METADATA_INDEX, OP_SCHEMA, OP_STATISTICS, OP_SUMMARY_OFFSET,
};
use crate::safe_file;
use crate::schema::{self, FieldShape, TopicSpec};
use crate::wire;
use crate::METADATA_NAME;

/// Chunk compression of a log.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[cfg_attr(
    feature = "clap",
    derive(clap::ValueEnum),
    value(rename_all = "lowercase")
)]
#[serde(rename_all = "lowercase")]
pub enum Compression {
    /// zstd at [`ZSTD_LEVEL`] (-2) with [`ZSTD_MIN_MATCH`], single-threaded (one call per
    /// chunk): the default, chosen by measurement (module docs).
    #[default]
    Zstd,
    /// LZ4 frames (faster to write, larger files).
    Lz4,
    /// Uncompressed chunks.
    None,
}

impl Compression {
    /// Every compression, in the order of the error message of [`FromStr`].
    pub const ALL: [Compression; 3] = [Compression::Zstd, Compression::Lz4, Compression::None];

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
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        from_name(&Self::ALL, Self::name, "compression", s)
    }
}

/// The value of `all` whose `name` is `s`, or an error listing the names (one table per enum:
/// the names are written once, in `name`).
fn from_name<T: Copy>(all: &[T], name: fn(T) -> &'static str, field: &str, s: &str) -> Result<T> {
    all.iter().copied().find(|v| name(*v) == s).ok_or_else(|| {
        let names: Vec<String> = all.iter().map(|v| format!("`{}`", name(*v))).collect();
        Error::Invalid {
            field: field.into(),
            reason: format!("allowed {}; got `{s}`", names.join(", ")),
        }
    })
}

/// Precision of the logged numbers.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[cfg_attr(
    feature = "clap",
    derive(clap::ValueEnum),
    value(rename_all = "lowercase")
)]
#[serde(rename_all = "lowercase")]
pub enum Precision {
    /// protobuf `double`: values read back bit-exact.
    #[default]
    F64,
    /// protobuf `float`: values rounded to the nearest `f32` (about 7 significant digits).
    F32,
}

impl Precision {
    /// Every precision, in the order of the error message of [`FromStr`].
    pub const ALL: [Precision; 2] = [Precision::F64, Precision::F32];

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
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        from_name(&Self::ALL, Self::name, "precision", s)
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
    /// Target uncompressed chunk size, bytes (≥ 1024 and ≤ 256 MiB; default
    /// [`DEFAULT_CHUNK_SIZE`], 128 KiB).
    pub chunk_size: u64,
    /// Paths the log must never replace (e.g. the run's scenario file); compared by device and
    /// inode, so another spelling or a hard link of a protected file is refused too.
    pub protect: Vec<PathBuf>,
    /// Compress and write chunks on a second thread (default true). The caller's thread then
    /// only encodes messages; the bytes are identical either way (each chunk is compressed
    /// alone, in order, with the same parameters).
    pub background: bool,
    /// zstd level for [`Compression::Zstd`]: -7 (fastest, largest) ..= 19; default
    /// [`ZSTD_LEVEL`].
    pub zstd_level: i32,
    /// The Header record's `library` (what wrote the log); `None`: `arrc-mcap/<version>`.
    /// arrc-sim's runs give `arrc-sim/<version>`.
    pub library: Option<String>,
}

/// Default [`WriteOptions::chunk_size`]: 128 KiB, so that the background thread starts
/// compressing early and the last chunk, compressed after the run, is short (module docs).
pub const DEFAULT_CHUNK_SIZE: u64 = 128 << 10;
/// zstd's minimum match length at levels up to [`ZSTD_MIN_MATCH_UP_TO_LEVEL`] (zstd's own is
/// 5-7 there): 4-byte matches find the repeated halves of 8-byte values and the one-byte
/// protobuf tags before them (module docs: smaller at about the same speed).
pub const ZSTD_MIN_MATCH: u32 = 4;
/// The highest zstd level given [`ZSTD_MIN_MATCH`] (the measured ones; higher levels keep
/// zstd's parameters).
pub const ZSTD_MIN_MATCH_UP_TO_LEVEL: i32 = 3;
/// Chunks queued for the background thread; when they are this many, the caller's thread
/// compresses the next chunk itself ([`Backend::submit`]), which keeps the backlog that
/// [`LogWriter::finish`] waits for short.
const QUEUE: usize = 2;
/// Default zstd level of [`Compression::Zstd`]: -2, one of zstd's fast levels (with
/// [`ZSTD_MIN_MATCH`]), chosen by measurement (module docs): under 160 B a sample at f64, and
/// fast enough for the background thread to keep up with the loop.
pub const ZSTD_LEVEL: i32 = -2;

impl Default for WriteOptions {
    fn default() -> Self {
        Self {
            compression: Compression::default(),
            precision: Precision::default(),
            chunk_size: DEFAULT_CHUNK_SIZE,
            protect: Vec::new(),
            background: true,
            zstd_level: ZSTD_LEVEL,
            library: None,
        }
    }
}

/// The output file with the count and CRC of the bytes written.
struct Out {
    file: BufWriter<Temp>,
    pos: u64,
    crc: crc32fast::Hasher,
}

impl Out {
    fn put(&mut self, b: &[u8]) -> io::Result<()> {
        self.file.write_all(b)?;
        self.crc.update(b);
        self.pos += b.len() as u64;
        Ok(())
    }

    /// Writes one record; returns its offset.
    fn record(&mut self, op: u8, body: &[u8]) -> io::Result<u64> {
        let at = self.pos;
        self.put(&[op])?;
        self.put(&(body.len() as u64).to_le_bytes())?;
        self.put(body)?;
        Ok(at)
    }
}

fn put_str(buf: &mut Vec<u8>, s: &str) {
    buf.extend_from_slice(&(s.len() as u32).to_le_bytes());
    buf.extend_from_slice(s.as_bytes());
}

fn put_u16(buf: &mut Vec<u8>, x: u16) {
    buf.extend_from_slice(&x.to_le_bytes());
}

fn put_u32(buf: &mut Vec<u8>, x: u32) {
    buf.extend_from_slice(&x.to_le_bytes());
}

fn put_u64(buf: &mut Vec<u8>, x: u64) {
    buf.extend_from_slice(&x.to_le_bytes());
}

/// A length-prefixed (u32 bytes) map body built by `f`.
fn put_map(buf: &mut Vec<u8>, f: impl FnOnce(&mut Vec<u8>)) {
    let at = buf.len();
    put_u32(buf, 0);
    f(buf);
    let n = (buf.len() - at - 4) as u32;
    if let Some(slot) = buf.get_mut(at..at + 4) {
        slot.copy_from_slice(&n.to_le_bytes());
    }
}

#[derive(Debug)]
struct Channel {
    /// Field shapes in order (field numbers 1, 2, ...).
    shapes: Vec<FieldShape>,
    width: usize,
    sequence: u32,
    topic: String,
    /// Messages in the whole log.
    count: u64,
    /// (log time, offset in the chunk) of this chunk's messages.
    index: Vec<(u64, u64)>,
}

/// The summary's ChunkIndex record bodies and statistics.
#[derive(Debug, Default)]
struct Summary {
    metadata_index: Vec<u8>,
    schemas: Vec<Vec<u8>>,
    channels: Vec<Vec<u8>>,
}

/// One full chunk to be written: its records, time range and per-channel message index.
struct Job {
    chunk: Vec<u8>,
    /// `chunk` already compressed by the caller's thread (see [`Backend::submit`]).
    compressed: Option<Vec<u8>>,
    time: (u64, u64),
    index: Vec<(u16, Vec<(u64, u64)>)>,
}

/// Compresses chunks and writes them with their message indexes; keeps the chunk indexes.
struct Sink {
    out: Out,
    compressor: Compressor,
    name: &'static str,
    compressed: Vec<u8>,
    chunk_indexes: Vec<Vec<u8>>,
    time: Option<(u64, u64)>,
}

impl Sink {
    fn write_chunk(&mut self, job: &Job) -> io::Result<()> {
        let (start, end) = job.time;
        let crc = crc32fast::hash(&job.chunk);
        let data: &[u8] = match (&job.compressed, &mut self.compressor) {
            (Some(done), _) => done,
            (None, Compressor::None) => &job.chunk,
            (None, c) => {
                c.compress(&job.chunk, &mut self.compressed)?;
                &self.compressed
            }
        };
        let out = &mut self.out;
        let mut head = Vec::with_capacity(64);
        put_u64(&mut head, start);
        put_u64(&mut head, end);
        put_u64(&mut head, job.chunk.len() as u64);
        put_u32(&mut head, crc);
        put_str(&mut head, self.name);
        put_u64(&mut head, data.len() as u64);
        let chunk_at = out.pos;
        out.put(&[OP_CHUNK])?;
        out.put(&((head.len() + data.len()) as u64).to_le_bytes())?;
        out.put(&head)?;
        out.put(data)?;
        let chunk_len = out.pos - chunk_at;
        let index_start = out.pos;
        let mut offsets = Vec::new();
        let mut body = Vec::new();
        for (id, index) in &job.index {
            body.clear();
            put_u16(&mut body, *id);
            put_u32(&mut body, (index.len() * 16) as u32);
            for &(t, o) in index {
                put_u64(&mut body, t);
                put_u64(&mut body, o);
            }
            offsets.push((*id, out.record(OP_MESSAGE_INDEX, &body)?));
        }
        let mut ci = Vec::new();
        put_u64(&mut ci, start);
        put_u64(&mut ci, end);
        put_u64(&mut ci, chunk_at);
        put_u64(&mut ci, chunk_len);
        put_map(&mut ci, |b| {
            for (id, o) in &offsets {
                put_u16(b, *id);
                put_u64(b, *o);
            }
        });
        put_u64(&mut ci, out.pos - index_start);
        put_str(&mut ci, self.name);
        put_u64(&mut ci, data.len() as u64);
        put_u64(&mut ci, job.chunk.len() as u64);
        self.chunk_indexes.push(ci);
        let (lo, hi) = self.time.unwrap_or((start, end));
        self.time = Some((lo.min(start), hi.max(end)));
        Ok(())
    }
}

/// `job` compressed on the caller's thread with `helper` (nothing for uncompressed logs).
fn help(helper: &mut Compressor, job: &mut Job) -> io::Result<()> {
    if !matches!(helper, Compressor::None) {
        let mut out = Vec::new();
        helper.compress(&job.chunk, &mut out)?;
        job.compressed = Some(out);
    }
    Ok(())
}

/// Where full chunks go.
enum Backend {
    Inline(Option<Box<Sink>>),
    Thread {
        jobs: Option<mpsc::SyncSender<Job>>,
        free: mpsc::Receiver<Vec<u8>>,
        handle: Option<thread::JoinHandle<io::Result<Sink>>>,
        abort: Arc<AtomicBool>,
        /// The caller's compressor, with the thread's parameters ([`Backend::submit`]).
        helper: Compressor,
    },
}

impl Backend {
    fn start(sink: Sink, options: &WriteOptions) -> io::Result<Backend> {
        if !options.background {
            return Ok(Backend::Inline(Some(Box::new(sink))));
        }
        let helper = Compressor::new(options)?;
        let (jobs, rx) = mpsc::sync_channel::<Job>(QUEUE);
        let (free_tx, free) = mpsc::channel();
        let abort = Arc::new(AtomicBool::new(false));
        let stop = Arc::clone(&abort);
        let mut sink = sink;
        let handle = thread::Builder::new()
            .name("arrc-mcap-writer".into())
            .spawn(move || -> io::Result<Sink> {
                for job in rx {
                    if stop.load(Ordering::Relaxed) {
                        break;
                    }
                    sink.write_chunk(&job)?;
                    let mut buf = job.chunk;
                    buf.clear();
                    let _ = free_tx.send(buf);
                }
                Ok(sink)
            })?;
        Ok(Backend::Thread {
            jobs: Some(jobs),
            free,
            handle: Some(handle),
            abort,
            helper,
        })
    }

    /// Hands over `job`; returns the buffer to fill next.
    ///
    /// With the thread, the caller's thread compresses `job` itself when the thread is
    /// behind (its queue is full) and when `last` (nothing else is left to do but wait), with
    /// a compressor of the same parameters: the two threads share the compression, the bytes
    /// are the same as if one thread had compressed every chunk, and chunks are written in
    /// order.
    fn submit(&mut self, job: Job, last: bool) -> io::Result<Vec<u8>> {
        match self {
            Backend::Inline(Some(sink)) => {
                sink.write_chunk(&job)?;
                let mut buf = job.chunk;
                buf.clear();
                Ok(buf)
            }
            Backend::Inline(None) => Err(io::Error::other("an earlier write of this log failed")),
            Backend::Thread {
                jobs, free, helper, ..
            } => {
                let capacity = job.chunk.capacity();
                let Some(tx) = jobs.as_ref() else {
                    return Err(io::Error::other("the log writer thread stopped"));
                };
                let sent = if last {
                    let mut job = job;
                    help(helper, &mut job)?;
                    tx.send(job).map_err(|_| ())
                } else {
                    match tx.try_send(job) {
                        Ok(()) => Ok(()),
                        Err(mpsc::TrySendError::Full(mut job)) => {
                            help(helper, &mut job)?;
                            tx.send(job).map_err(|_| ())
                        }
                        Err(mpsc::TrySendError::Disconnected(_)) => Err(()),
                    }
                };
                match sent {
                    Ok(()) => Ok(free
                        .try_recv()
                        .unwrap_or_else(|_| Vec::with_capacity(capacity))),
                    // The thread stopped on an error: return that error.
                    Err(()) => Err(self
                        .take_sink()
                        .err()
                        .unwrap_or_else(|| io::Error::other("the log writer thread stopped"))),
                }
            }
        }
    }

    /// Waits for every chunk to be written; returns the sink (once).
    fn take_sink(&mut self) -> io::Result<Sink> {
        match self {
            Backend::Inline(sink) => sink
                .take()
                .map(|s| *s)
                .ok_or_else(|| io::Error::other("an earlier write of this log failed")),
            Backend::Thread { jobs, handle, .. } => {
                drop(jobs.take());
                match handle.take().map(thread::JoinHandle::join) {
                    Some(Ok(result)) => result,
                    Some(Err(_)) => Err(io::Error::other("the log writer thread panicked")),
                    None => Err(io::Error::other("an earlier write of this log failed")),
                }
            }
        }
    }
}

impl Drop for Backend {
    /// Stops the thread without writing what is queued; the temporary goes with the sink.
    fn drop(&mut self) {
        if let Backend::Thread {
            jobs,
            handle,
            abort,
            ..
        } = self
        {
            abort.store(true, Ordering::Relaxed);
            drop(jobs.take());
            if let Some(h) = handle.take() {
                let _ = h.join();
            }
        }
    }
}

enum Compressor {
    Zstd(Box<zstd::bulk::Compressor<'static>>),
    Lz4(u32),
    None,
}

impl Compressor {
    /// The compressor of `options` (zstd: single-threaded, [`ZSTD_MIN_MATCH`] up to
    /// [`ZSTD_MIN_MATCH_UP_TO_LEVEL`]); two made from equal options give equal bytes.
    fn new(options: &WriteOptions) -> io::Result<Compressor> {
        Ok(match options.compression {
            Compression::Zstd => {
                let mut z = zstd::bulk::Compressor::new(options.zstd_level)?;
                if options.zstd_level <= ZSTD_MIN_MATCH_UP_TO_LEVEL {
                    z.set_parameter(zstd::zstd_safe::CParameter::MinMatch(ZSTD_MIN_MATCH))?;
                }
                Compressor::Zstd(Box::new(z))
            }
            Compression::Lz4 => Compressor::Lz4(0),
            Compression::None => Compressor::None,
        })
    }

    /// `chunk` compressed alone into `out` (cleared first); `out` is left empty for `None`.
    fn compress(&mut self, chunk: &[u8], out: &mut Vec<u8>) -> io::Result<()> {
        out.clear();
        match self {
            Compressor::Zstd(z) => {
                out.reserve(zstd::zstd_safe::compress_bound(chunk.len()));
                z.compress_to_buffer(chunk, out)?;
            }
            Compressor::Lz4(level) => {
                let mut enc = lz4::EncoderBuilder::new()
                    .level(*level)
                    .block_checksum(lz4::liblz4::BlockChecksum::NoBlockChecksum)
                    .build(out)?;
                enc.write_all(chunk)?;
                let (_, r) = enc.finish();
                r?;
            }
            Compressor::None => {}
        }
        Ok(())
    }
}

/// Writes one MCAP log of protobuf messages (see the module docs for the format).
///
/// Created with [`LogWriter::create`], fed with [`LogWriter::write`], completed with
/// [`LogWriter::finish`]. Until `finish` returns, the target path is untouched; a writer
/// dropped without `finish` removes its temporary file.
pub struct LogWriter {
    path: PathBuf,
    protect: Vec<PathBuf>,
    backend: Option<Backend>,
    channels: Vec<Channel>,
    f32: bool,
    chunk_size: usize,
    /// The open chunk's records, uncompressed.
    chunk: Vec<u8>,
    chunk_time: Option<(u64, u64)>,
    summary: Summary,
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

fn io_error(path: &Path, source: io::Error) -> Error {
    Error::Io {
        action: safe_file::storage_action(&source, "cannot write the log"),
        path: path.to_path_buf(),
        source,
    }
}

impl LogWriter {
    /// Checks the target and the topics, creates the temporary file beside `path`, and writes
    /// the header, one schema and channel per topic (channel ids 0, 1, ... in order) and the
    /// metadata record `"arrc"` holding `metadata`.
    ///
    /// Refused: a target that is a symlink, directory, FIFO, device or socket, or one of
    /// `options.protect` ([`Error::UnsafeTarget`]); invalid topic or field names, or
    /// duplicates ([`Error::Invalid`]); a `chunk_size` out of range.
    pub fn create(
        path: &Path,
        topics: &[TopicSpec],
        metadata: &BTreeMap<String, String>,
        options: &WriteOptions,
    ) -> Result<LogWriter> {
        schema::validate(topics)?;
        if !(1024..=(256 << 20)).contains(&options.chunk_size) {
            return Err(Error::Invalid {
                field: "chunk_size".into(),
                reason: format!(
                    "allowed 1024 ..= 268435456 bytes, got {}",
                    options.chunk_size
                ),
            });
        }
        if !(-7..=19).contains(&options.zstd_level) {
            return Err(Error::Invalid {
                field: "zstd_level".into(),
                reason: format!("allowed -7 ..= 19, got {}", options.zstd_level),
            });
        }
        if let Some(l) = options.library.as_ref().filter(|l| l.len() > (1 << 30)) {
            return Err(Error::Invalid {
                field: "library".into(),
                reason: format!("at most 1 GiB, got {} bytes", l.len()),
            });
        }
        if let Some((k, v)) = metadata
            .iter()
            .find(|(k, v)| k.len() > (1 << 30) || v.len() > (1 << 30))
        {
            return Err(Error::Invalid {
                field: format!("metadata.{}", k.chars().take(40).collect::<String>()),
                reason: format!(
                    "keys and values of at most 1 GiB, got {} + {} bytes",
                    k.len(),
                    v.len()
                ),
            });
        }
        // Single-threaded (no workers): equal input gives equal bytes on any machine.
        let compressor = Compressor::new(options).map_err(|e| io_error(path, e))?;
        let tmp = safe_file::create_temp(path, &options.protect)?;
        let mut out = Out {
            file: BufWriter::with_capacity(1 << 16, tmp),
            pos: 0,
            crc: crc32fast::Hasher::new(),
        };
        let f32 = options.precision == Precision::F32;
        let mut summary = Summary::default();
        let mut channels = Vec::with_capacity(topics.len());
        let io = |e| io_error(path, e);
        out.put(&MAGIC).map_err(io)?;
        let mut body = Vec::new();
        put_str(&mut body, "");
        put_str(
            &mut body,
            options
                .library
                .as_deref()
                .unwrap_or(concat!("arrc-mcap/", env!("CARGO_PKG_VERSION"))),
        );
        out.record(OP_HEADER, &body).map_err(io)?;
        for (i, t) in topics.iter().enumerate() {
            let set = schema::file_descriptor_set(t, f32);
            let mut schema = Vec::new();
            put_u16(&mut schema, i as u16 + 1);
            put_str(&mut schema, &t.message);
            put_str(&mut schema, "protobuf");
            put_u32(&mut schema, set.len() as u32);
            schema.extend_from_slice(&set);
            out.record(OP_SCHEMA, &schema).map_err(io)?;
            let mut channel = Vec::new();
            put_u16(&mut channel, i as u16);
            put_u16(&mut channel, i as u16 + 1);
            put_str(&mut channel, &t.topic);
            put_str(&mut channel, "protobuf");
            put_map(&mut channel, |_| {});
            out.record(OP_CHANNEL, &channel).map_err(io)?;
            summary.schemas.push(schema);
            summary.channels.push(channel);
            channels.push(Channel {
                shapes: t.fields.iter().map(|f| f.shape).collect(),
                width: t.width(),
                sequence: 0,
                topic: t.topic.clone(),
                count: 0,
                index: Vec::new(),
            });
        }
        let mut meta = Vec::new();
        put_str(&mut meta, METADATA_NAME);
        put_map(&mut meta, |b| {
            for (k, v) in metadata {
                put_str(b, k);
                put_str(b, v);
            }
        });
        let at = out.record(OP_METADATA, &meta).map_err(io)?;
        put_u64(&mut summary.metadata_index, at);
        put_u64(&mut summary.metadata_index, out.pos - at);
        put_str(&mut summary.metadata_index, METADATA_NAME);
        let chunk_size = usize::try_from(options.chunk_size).unwrap_or(1 << 20);
        let name = match options.compression {
            Compression::Zstd => "zstd",
            Compression::Lz4 => "lz4",
            Compression::None => "",
        };
        let sink = Sink {
            out,
            compressor,
            name,
            compressed: Vec::new(),
            chunk_indexes: Vec::new(),
            time: None,
        };
        Ok(LogWriter {
            path: path.to_path_buf(),
            protect: options.protect.clone(),
            backend: Some(Backend::start(sink, options).map_err(|e| Error::Io {
                action: "cannot start the log writer thread for",
                path: path.to_path_buf(),
                source: e,
            })?),
            channels,
            f32,
            chunk_size,
            chunk: Vec::with_capacity(chunk_size + 4096),
            chunk_time: None,
            summary,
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
        self.write_parts(topic, log_time_ns, &[values])
    }

    /// [`LogWriter::write`] of the values of `parts` one after the other (their lengths must
    /// add up to the topic's [`TopicSpec::width`]; a part may end inside a vector field): one
    /// message from several slices without copying them together first.
    pub fn write_parts(&mut self, topic: usize, log_time_ns: u64, parts: &[&[f64]]) -> Result<()> {
        let Some(ch) = self.channels.get_mut(topic) else {
            return Err(Error::Invalid {
                field: "topic".into(),
                reason: format!("topic index must be < {}, got {topic}", self.channels.len()),
            });
        };
        let given: usize = parts.iter().map(|p| p.len()).sum();
        if given != ch.width {
            return Err(Error::Invalid {
                field: "values".into(),
                reason: format!(
                    "topic `{}` takes {} values, got {given}",
                    ch.topic, ch.width
                ),
            });
        }
        if self.backend.is_none() {
            return Err(io_error(
                &self.path,
                io::Error::other("an earlier write of this log failed"),
            ));
        }
        // The Message record, straight into the open chunk: opcode, length (patched below),
        // channel, sequence, log and publish time, then the protobuf payload.
        let buf = &mut self.chunk;
        let at = buf.len();
        buf.push(OP_MESSAGE);
        put_u64(buf, 0);
        put_u16(buf, topic as u16);
        put_u32(buf, ch.sequence);
        put_u64(buf, log_time_ns);
        put_u64(buf, log_time_ns);
        let mut values = parts.iter().flat_map(|p| p.iter().copied());
        for (j, shape) in ch.shapes.iter().enumerate() {
            let number = j as u32 + 1;
            match shape {
                FieldShape::Scalar => {
                    let x = values.next().unwrap_or(0.0);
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
                        for x in values.by_ref().take(*n) {
                            buf.extend_from_slice(&(x as f32).to_le_bytes());
                        }
                    } else {
                        wire::put_varint(buf, *n as u64 * 8);
                        for x in values.by_ref().take(*n) {
                            buf.extend_from_slice(&x.to_le_bytes());
                        }
                    }
                }
            }
        }
        let len = (buf.len() - at - 9) as u64;
        if let Some(slot) = buf.get_mut(at + 1..at + 9) {
            slot.copy_from_slice(&len.to_le_bytes());
        }
        ch.sequence = ch.sequence.wrapping_add(1);
        ch.count += 1;
        ch.index.push((log_time_ns, at as u64));
        let (lo, hi) = self.chunk_time.unwrap_or((log_time_ns, log_time_ns));
        self.chunk_time = Some((lo.min(log_time_ns), hi.max(log_time_ns)));
        self.messages += 1;
        if self.chunk.len() >= self.chunk_size {
            self.flush_chunk(false)?;
        }
        Ok(())
    }

    /// Hands the open chunk to the backend (`last`: at [`LogWriter::finish`]). After an error
    /// the temporary is removed and every later call fails.
    fn flush_chunk(&mut self, last: bool) -> Result<()> {
        let Some((start, end)) = self.chunk_time.take() else {
            return Ok(());
        };
        let Some(backend) = self.backend.as_mut() else {
            return Ok(());
        };
        let index = self
            .channels
            .iter_mut()
            .enumerate()
            .filter(|(_, c)| !c.index.is_empty())
            .map(|(id, c)| (id as u16, std::mem::take(&mut c.index)))
            .collect();
        let job = Job {
            chunk: std::mem::take(&mut self.chunk),
            compressed: None,
            time: (start, end),
            index,
        };
        match backend.submit(job, last) {
            Ok(buf) => {
                self.chunk = buf;
                Ok(())
            }
            Err(e) => {
                self.backend = None;
                Err(io_error(&self.path, e))
            }
        }
    }

    /// Writes the summary and footer, syncs the file, checks the target again and renames the
    /// temporary over it (atomically). Returns the path. On error the temporary is removed and
    /// the target is untouched.
    pub fn finish(mut self) -> Result<PathBuf> {
        let path = self.path.clone();
        self.flush_chunk(true)?;
        let io = |e| io_error(&path, e);
        let sink = match self.backend.take() {
            Some(mut b) => b.take_sink().map_err(io)?,
            None => {
                return Err(io(io::Error::other("an earlier write of this log failed")));
            }
        };
        let Sink {
            mut out,
            chunk_indexes,
            time,
            ..
        } = sink;
        let data_crc = out.crc.clone().finalize();
        out.record(OP_DATA_END, &data_crc.to_le_bytes())
            .map_err(io)?;
        let summary_start = out.pos;
        out.crc = crc32fast::Hasher::new();
        let mut groups = Vec::new();
        let mut group = |out: &mut Out, op: u8, bodies: &[Vec<u8>]| -> io::Result<()> {
            if bodies.is_empty() {
                return Ok(());
            }
            let at = out.pos;
            for b in bodies {
                out.record(op, b)?;
            }
            groups.push((op, at, out.pos - at));
            Ok(())
        };
        group(&mut out, OP_SCHEMA, &self.summary.schemas).map_err(io)?;
        group(&mut out, OP_CHANNEL, &self.summary.channels).map_err(io)?;
        let mut stats = Vec::new();
        let (t0, t1) = time.unwrap_or((0, 0));
        put_u64(&mut stats, self.messages);
        put_u16(&mut stats, self.channels.len() as u16);
        put_u32(&mut stats, self.channels.len() as u32);
        put_u32(&mut stats, 0); // attachments
        put_u32(&mut stats, 1); // metadata
        put_u32(&mut stats, chunk_indexes.len() as u32);
        put_u64(&mut stats, t0);
        put_u64(&mut stats, t1);
        put_map(&mut stats, |b| {
            for (id, ch) in self.channels.iter().enumerate() {
                put_u16(b, id as u16);
                put_u64(b, ch.count);
            }
        });
        group(&mut out, OP_STATISTICS, &[stats]).map_err(io)?;
        group(
            &mut out,
            OP_METADATA_INDEX,
            std::slice::from_ref(&self.summary.metadata_index),
        )
        .map_err(io)?;
        group(&mut out, OP_CHUNK_INDEX, &chunk_indexes).map_err(io)?;
        let offsets_start = out.pos;
        for (op, at, len) in groups {
            let mut b = Vec::with_capacity(17);
            b.push(op);
            put_u64(&mut b, at);
            put_u64(&mut b, len);
            out.record(OP_SUMMARY_OFFSET, &b).map_err(io)?;
        }
        let mut footer = Vec::with_capacity(29);
        footer.push(OP_FOOTER);
        put_u64(&mut footer, 20);
        put_u64(&mut footer, summary_start);
        put_u64(&mut footer, offsets_start);
        out.put(&footer).map_err(io)?;
        let summary_crc = out.crc.clone().finalize();
        out.put(&summary_crc.to_le_bytes()).map_err(io)?;
        out.put(&MAGIC).map_err(io)?;
        let tmp = out.file.into_inner().map_err(|e| Error::Io {
            action: safe_file::storage_action(e.error(), "cannot write the log"),
            path: path.clone(),
            source: e.into_error(),
        })?;
        safe_file::persist(tmp, &path, &self.protect)?;
        Ok(path)
    }
}

impl Drop for LogWriter {
    /// An unfinished log's temporary is removed (with the backend's file).
    fn drop(&mut self) {
        drop(self.backend.take());
    }
}
