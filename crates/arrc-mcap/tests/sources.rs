//! The reader's sources (a path, a byte slice, a `Read + Seek` stream from its current
//! position), its cancellation hook and its schema limit.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::collections::BTreeMap;
use std::io::{Cursor, Seek, SeekFrom};
use std::sync::atomic::{AtomicBool, Ordering};

use arrc_mcap::{
    read_log, read_log_bytes, read_log_from, read_metadata, read_metadata_from, Error, FieldShape,
    FieldSpec, LogWriter, ReadLimits, ReadOptions, TopicSpec, WriteOptions, POLL_BYTES,
};

fn topic(fields: usize, description: &str) -> TopicSpec {
    TopicSpec {
        topic: "/loop".into(),
        message: "arrc.Loop".into(),
        fields: (0..fields)
            .map(|j| FieldSpec {
                name: format!("f{j}"),
                unit: "V".into(),
                description: description.into(),
                shape: if j == 0 {
                    FieldShape::Vector(2)
                } else {
                    FieldShape::Scalar
                },
            })
            .collect(),
    }
}

/// A log of `n` messages of `spec` written to a temporary directory: (dir, path, bytes).
fn write(spec: &TopicSpec, n: u64) -> (tempfile::TempDir, std::path::PathBuf, Vec<u8>) {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("log.mcap");
    let meta = BTreeMap::from([("k".to_string(), "v".to_string())]);
    let mut w = LogWriter::create(
        &path,
        std::slice::from_ref(spec),
        &meta,
        &WriteOptions::default(),
    )
    .expect("create");
    let width = spec.width();
    for k in 0..n {
        let row: Vec<f64> = (0..width)
            .map(|j| (k * 31 + j as u64) as f64 * 0.25)
            .collect();
        w.write(0, k * 1000, &row).expect("write");
    }
    w.finish().expect("finish");
    let bytes = std::fs::read(&path).expect("read");
    (dir, path, bytes)
}

#[test]
fn path_bytes_and_a_stream_after_a_prefix_read_the_same() {
    let (_dir, path, bytes) = write(&topic(5, "a field"), 20_000);
    let options = ReadOptions::default();
    let from_path = read_log(&path, &options.limits).expect("path");
    let from_bytes = read_log_bytes(&bytes, &options).expect("bytes");
    assert_eq!(from_path, from_bytes);
    assert_eq!(from_path.topics["/loop"].len(), 20_000);
    // A stream positioned after 100 bytes of something else: offsets count from there.
    let mut framed = vec![0xAB; 100];
    framed.extend_from_slice(&bytes);
    let mut stream = Cursor::new(framed);
    stream.seek(SeekFrom::Start(100)).expect("seek");
    let from_stream =
        read_log_from(&mut stream, "framed", &options, &mut || false).expect("stream");
    assert_eq!(from_stream, from_bytes);
    let mut stream = Cursor::new(stream.into_inner());
    stream.seek(SeekFrom::Start(100)).expect("seek");
    assert_eq!(
        read_metadata_from(&mut stream, "framed", &options.limits, &mut || false).expect("meta"),
        read_metadata(&path, &options.limits).expect("meta")
    );
    // Corrupt bytes are named `<bytes>`, a stream by the name given.
    let e = read_log_bytes(&bytes[..bytes.len() - 1], &options).expect_err("truncated");
    assert!(
        matches!(e, Error::Corrupt { ref log, .. } if log == "<bytes>"),
        "{e}"
    );
    let mut cut = Cursor::new(&bytes[..bytes.len() / 2]);
    let e = read_log_from(&mut cut, "half", &options, &mut || false).expect_err("half");
    assert!(
        e.to_string().starts_with("MCAP log `half` is corrupt"),
        "{e}"
    );
}

#[test]
fn the_cancellation_hook_is_polled_and_stops_the_read() {
    let (_dir, _path, bytes) = write(&topic(5, "a field"), 50_000);
    let options = ReadOptions::default();
    let mut calls = 0u64;
    read_log_from(Cursor::new(&bytes), "log", &options, &mut || {
        calls += 1;
        false
    })
    .expect("not cancelled");
    let input = bytes.len() as u64;
    assert!(
        calls >= input / POLL_BYTES,
        "{calls} polls for {input} bytes"
    );
    // Stop at the 3rd poll: an error naming the offset, and no more polls after it.
    let mut calls = 0u64;
    let e = read_log_from(Cursor::new(&bytes), "log", &options, &mut || {
        calls += 1;
        calls == 3
    })
    .expect_err("cancelled");
    assert_eq!(calls, 3);
    match e {
        Error::Cancelled { log, offset } => {
            assert_eq!(log, "log");
            assert!(offset > 0 && offset < input, "{offset}");
        }
        other => panic!("not Cancelled: {other}"),
    }
    // An AtomicBool set elsewhere (here: before the read) stops it at the first poll.
    let stop = AtomicBool::new(true);
    let e = read_log_from(Cursor::new(&bytes), "log", &options, &mut || {
        stop.load(Ordering::Relaxed)
    })
    .expect_err("cancelled");
    // (the first poll is after the 8-byte magic)
    assert!(matches!(e, Error::Cancelled { offset: 8, .. }), "{e}");
}

#[test]
fn a_schema_above_max_schema_bytes_is_refused_before_it_is_decoded() {
    // 20 000 fields with 80-byte descriptions: a descriptor set of about 2.5 MB.
    let spec = topic(20_000, &"d".repeat(80));
    let (_dir, _path, bytes) = write(&spec, 3);
    let options = ReadOptions::default();
    let e = read_log_bytes(&bytes, &options).expect_err("over the limit");
    assert!(matches!(e, Error::Limit { .. }), "{e}");
    assert!(e.to_string().contains("max_schema_bytes"), "{e}");
    let roomy = ReadOptions {
        limits: ReadLimits {
            max_schema_bytes: 8 << 20,
            ..ReadLimits::default()
        },
        ..ReadOptions::default()
    };
    let log = read_log_bytes(&bytes, &roomy).expect("within a larger limit");
    assert_eq!(log.topics["/loop"].fields.len(), 20_000);
    assert_eq!(
        log.topics["/loop"].fields["f19999"].values,
        [20000.0 * 0.25, 20031.0 * 0.25, 20062.0 * 0.25]
    );
}

/// What decoding a descriptor set can allocate per wire byte: an element of a repeated
/// message field with nothing set is 2 bytes on the wire (key and length 0) and
/// `size_of::<T>()` in memory; the largest ratio is printed with `--nocapture` (the bound quoted
/// by `ReadLimits::max_schema_bytes`).
#[test]
fn decoded_descriptor_amplification_is_bounded() {
    use prost_types::*;
    let sizes = [
        (
            "FileDescriptorProto",
            std::mem::size_of::<FileDescriptorProto>(),
        ),
        ("DescriptorProto", std::mem::size_of::<DescriptorProto>()),
        (
            "FieldDescriptorProto",
            std::mem::size_of::<FieldDescriptorProto>(),
        ),
        (
            "EnumDescriptorProto",
            std::mem::size_of::<EnumDescriptorProto>(),
        ),
        (
            "ServiceDescriptorProto",
            std::mem::size_of::<ServiceDescriptorProto>(),
        ),
        (
            "MethodDescriptorProto",
            std::mem::size_of::<MethodDescriptorProto>(),
        ),
        (
            "UninterpretedOption",
            std::mem::size_of::<UninterpretedOption>(),
        ),
        (
            "source_code_info::Location",
            std::mem::size_of::<source_code_info::Location>(),
        ),
    ];
    let (name, largest) = sizes
        .iter()
        .max_by_key(|(_, n)| *n)
        .copied()
        .unwrap_or_default();
    println!(
        "largest element: {name}, {largest} bytes, {}x its 2 wire bytes",
        largest / 2
    );
    assert!(largest / 2 <= 512, "{sizes:?}");
}

/// The message of `bytes`' error, asserted to be `Corrupt` and on one line.
fn corrupt_on_one_line(bytes: &[u8]) -> String {
    let e = read_log_bytes(bytes, &ReadOptions::default()).unwrap_err();
    let m = e.to_string();
    assert!(matches!(e, Error::Corrupt { .. }), "{m}");
    assert!(!m.contains('\n') && !m.contains('\r'), "{m:?}");
    m
}

/// A chunk whose compression name holds a line break (found by the `mcap_read` fuzz target) is
/// refused on one line, with the name escaped.
#[test]
fn a_compression_name_with_a_line_break_is_refused_on_one_line() {
    let m = corrupt_on_one_line(include_bytes!("data/compression-name-with-a-newline.mcap"));
    assert!(m.contains("unsupported chunk compression `zs\\nd`"), "{m}");
}

/// A protobuf schema that does not decode, on a channel whose topic holds a line break (found
/// by the `mcap_read` fuzz target): refused as corrupt on one line, the topic escaped.
#[test]
fn a_schema_error_quoting_a_topic_with_a_line_break_is_on_one_line() {
    let m = corrupt_on_one_line(include_bytes!("data/topic-name-with-a-newline.mcap"));
    assert!(
        m.contains("schema `arrc.Control` of topic `/  \\u{0}\\n\\u{2}/e`"),
        "{m}"
    );
}
