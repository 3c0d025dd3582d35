//! arrc-mcap against the `mcap` crate (criterion; see `benches/README.md`): why the writer
//! encodes records itself and the reader decodes into columns itself.
//!
//! Group `mcap_write`: one iteration writes [`MESSAGES`] `/loop` messages (one simulated second
//! of the `tracking` run at 10 kHz: 19 doubles, 15 scalars and `theta_hat[4]`) to a new file in
//! the system temp folder and finishes it; throughput in messages. Both writers on one thread,
//! the same 128 KiB chunks, the same payload bytes, chunk and section CRCs, message and chunk
//! indexes:
//!
//! * `LogWriter/<c>`: arrc-mcap's writer (`background: false`), each message encoded straight
//!   into the open chunk buffer;
//! * `mcap::Writer/<c>`: the payload encoded into a reused buffer, then
//!   `Writer::write_to_known_channel` (one write through the chunk's CRC and compressor
//!   layers per message), the file synced at the end as `LogWriter::finish` does (which also
//!   renames its temporary);
//!
//! for `<c>` = `none` (the record path alone) and `zstd1` (zstd level 1 in both: mcap's level
//! is a `u32`, so arrc's default −2 cannot be given to it).
//!
//! Group `mcap_read`: one iteration reads that log (zstd, arrc's defaults) from memory:
//! `read_log_bytes` (every CRC, decoded into columns) against `mcap::MessageStream` (messages
//! only, not decoded; chunk CRCs checked as it goes).

use std::hint::black_box;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::time::Duration;

use arrc_mcap::{
    read_log_bytes, Compression, FieldShape, FieldSpec, LogWriter, ReadOptions, TopicSpec,
    WriteOptions,
};
use criterion::{criterion_group, criterion_main, Criterion, Throughput};

/// Messages per iteration.
const MESSAGES: u64 = 10_000;
/// Scalars and the vector's length of the `/loop` message.
const SCALARS: usize = 15;
const VECTOR: usize = 4;

fn topic() -> TopicSpec {
    let mut fields: Vec<FieldSpec> = (0..SCALARS)
        .map(|j| FieldSpec {
            name: format!("s{j}"),
            unit: "m".into(),
            description: String::new(),
            shape: FieldShape::Scalar,
        })
        .collect();
    fields.push(FieldSpec {
        name: "theta_hat".into(),
        unit: String::new(),
        description: String::new(),
        shape: FieldShape::Vector(VECTOR),
    });
    TopicSpec {
        topic: "/loop".into(),
        message: "arrc.Loop".into(),
        fields,
    }
}

/// Message `k`'s values: smooth, never zero (every field on the wire).
fn values(k: u64, out: &mut [f64; SCALARS + VECTOR]) {
    let t = k as f64 * 1e-4;
    for (j, x) in out.iter_mut().enumerate() {
        *x = (t * (j + 1) as f64).sin() + 1.5;
    }
}

/// The protobuf payload `LogWriter` writes for `v` (fields 1..=15 `double`, 16 packed).
fn encode(v: &[f64; SCALARS + VECTOR], buf: &mut Vec<u8>) {
    buf.clear();
    for (j, x) in v.iter().take(SCALARS).enumerate() {
        buf.push((((j + 1) as u8) << 3) | 1);
        buf.extend_from_slice(&x.to_le_bytes());
    }
    // Field 16, wire type 2: key 0x82 0x01, then the length.
    buf.extend_from_slice(&[0x82, 0x01, (VECTOR * 8) as u8]);
    for x in &v[SCALARS..] {
        buf.extend_from_slice(&x.to_le_bytes());
    }
}

fn dir() -> PathBuf {
    let d = std::env::temp_dir().join(format!("arrc-bench-mcap-{}", std::process::id()));
    if let Err(e) = std::fs::create_dir_all(&d) {
        panic!("{}: {e}", d.display());
    }
    d
}

fn with_log_writer(path: &Path, compression: Compression) {
    let options = WriteOptions {
        compression,
        zstd_level: 1,
        background: false,
        ..WriteOptions::default()
    };
    let mut w = match LogWriter::create(path, &[topic()], &Default::default(), &options) {
        Ok(w) => w,
        Err(e) => panic!("{e}"),
    };
    let mut v = [0.0; SCALARS + VECTOR];
    for k in 0..MESSAGES {
        values(k, &mut v);
        if let Err(e) = w.write(0, k * 100_000, black_box(&v)) {
            panic!("{e}");
        }
    }
    if let Err(e) = w.finish() {
        panic!("{e}");
    }
}

fn with_mcap_writer(path: &Path, compression: Option<mcap::Compression>, schema: &[u8]) {
    let file = match std::fs::File::create(path) {
        Ok(f) => BufWriter::with_capacity(1 << 16, f),
        Err(e) => panic!("{e}"),
    };
    let options = mcap::WriteOptions::new()
        .compression(compression)
        .compression_level(1)
        .compression_threads(0)
        .chunk_size(Some(arrc_mcap::DEFAULT_CHUNK_SIZE));
    let mut w = match options.create(file) {
        Ok(w) => w,
        Err(e) => panic!("{e}"),
    };
    let channel = match w
        .add_schema("arrc.Loop", "protobuf", schema)
        .and_then(|s| w.add_channel(s, "/loop", "protobuf", &Default::default()))
    {
        Ok(c) => c,
        Err(e) => panic!("{e}"),
    };
    let mut v = [0.0; SCALARS + VECTOR];
    let mut buf = Vec::with_capacity(256);
    for k in 0..MESSAGES {
        values(k, &mut v);
        encode(black_box(&v), &mut buf);
        let header = mcap::records::MessageHeader {
            channel_id: channel,
            sequence: k as u32,
            log_time: k * 100_000,
            publish_time: k * 100_000,
        };
        if let Err(e) = w.write_to_known_channel(&header, &buf) {
            panic!("{e}");
        }
    }
    if let Err(e) = w.finish() {
        panic!("{e}");
    }
    // As `LogWriter::finish` does (it also renames a temporary): the bytes on the disk.
    match w.into_inner().into_inner() {
        Ok(f) => {
            if let Err(e) = f.sync_all() {
                panic!("{e}");
            }
        }
        Err(e) => panic!("{e}"),
    }
}

fn mcap_write(c: &mut Criterion) {
    let d = dir();
    let path = d.join("w.mcap");
    // The schema LogWriter writes, taken from one of its logs.
    with_log_writer(&path, Compression::None);
    let schema = match std::fs::read(&path).map(|b| mcap::Summary::read(&b)) {
        Ok(Ok(Some(s))) => s
            .schemas
            .values()
            .next()
            .map(|s| s.data.to_vec())
            .unwrap_or_default(),
        other => panic!("summary: {:?}", other.map(|r| r.map(|_| ()))),
    };
    let mut g = c.benchmark_group("mcap_write");
    g.throughput(Throughput::Elements(MESSAGES));
    g.sample_size(20);
    for (name, ours, theirs) in [
        ("none", Compression::None, None),
        ("zstd1", Compression::Zstd, Some(mcap::Compression::Zstd)),
    ] {
        g.bench_function(format!("LogWriter/{name}"), |b| {
            b.iter(|| with_log_writer(&path, ours))
        });
        g.bench_function(format!("mcap::Writer/{name}"), |b| {
            b.iter(|| with_mcap_writer(&path, theirs, &schema))
        });
    }
    g.finish();
    let _ = std::fs::remove_dir_all(&d);
}

fn mcap_read(c: &mut Criterion) {
    let d = dir();
    let path = d.join("r.mcap");
    let options = WriteOptions::default();
    let mut w = match LogWriter::create(&path, &[topic()], &Default::default(), &options) {
        Ok(w) => w,
        Err(e) => panic!("{e}"),
    };
    let mut v = [0.0; SCALARS + VECTOR];
    for k in 0..MESSAGES {
        values(k, &mut v);
        if let Err(e) = w.write(0, k * 100_000, &v) {
            panic!("{e}");
        }
    }
    let bytes = match w.finish().and_then(|p| {
        std::fs::read(&p).map_err(|source| arrc_mcap::Error::Io {
            action: "cannot read",
            path: p,
            source,
        })
    }) {
        Ok(b) => b,
        Err(e) => panic!("{e}"),
    };
    let mut g = c.benchmark_group("mcap_read");
    g.throughput(Throughput::Elements(MESSAGES));
    g.bench_function("read_log_bytes (columns)", |b| {
        b.iter(
            || match read_log_bytes(black_box(&bytes), &ReadOptions::default()) {
                Ok(log) => black_box(log),
                Err(e) => panic!("{e}"),
            },
        )
    });
    g.bench_function("mcap::MessageStream (messages, not decoded)", |b| {
        b.iter(|| {
            let stream = match mcap::MessageStream::new(black_box(&bytes)) {
                Ok(s) => s,
                Err(e) => panic!("{e}"),
            };
            let mut n = 0usize;
            for m in stream {
                match m {
                    Ok(m) => n += m.data.len(),
                    Err(e) => panic!("{e}"),
                }
            }
            black_box(n)
        })
    });
    g.finish();
    let _ = std::fs::remove_dir_all(&d);
}

fn config() -> Criterion {
    Criterion::default()
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(3))
        .noise_threshold(0.05)
}

criterion_group! {
    name = benches;
    config = config();
    targets = mcap_write, mcap_read
}
criterion_main!(benches);
