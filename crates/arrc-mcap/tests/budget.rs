//! The output budget: the columns a log may give are bounded by its size
//! (`ReadLimits::max_output_ratio`), and a budget given by the caller is obeyed.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::collections::BTreeMap;

use arrc_mcap::{
    read_log_bytes, Error, FieldShape, FieldSpec, LogWriter, ReadLimits, ReadOptions, TopicSpec,
    WriteOptions, OUTPUT_FREE_BYTES, RATIO_FREE_BYTES,
};

/// A log of `n` messages of 19 constant doubles (compresses far better than a real run).
fn constant_log(n: u64) -> Vec<u8> {
    let spec = TopicSpec {
        topic: "/loop".into(),
        message: "arrc.Loop".into(),
        fields: (0..19)
            .map(|j| FieldSpec {
                name: format!("f{j}"),
                unit: "V".into(),
                description: String::new(),
                shape: FieldShape::Scalar,
            })
            .collect(),
    };
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("c.mcap");
    let mut w =
        LogWriter::create(&path, &[spec], &BTreeMap::new(), &WriteOptions::default()).unwrap();
    let row = [0.0; 19];
    for k in 0..n {
        w.write(0, k, &row).unwrap();
    }
    w.finish().unwrap();
    std::fs::read(&path).unwrap()
}

#[test]
fn the_columns_are_bounded_by_what_the_log_can_hold() {
    let n = 500_000;
    let bytes = constant_log(n);
    let columns = n * 20 * 8;
    let ratio = columns as f64 / bytes.len() as f64;
    eprintln!(
        "{n} constant rows: {} bytes of log, {columns} bytes of columns ({ratio:.1}x)",
        bytes.len()
    );
    // The default ratio (100) admits an honest log of constant values.
    let log = read_log_bytes(&bytes, &ReadOptions::default()).unwrap();
    assert_eq!(log.topics["/loop"].log_time_ns.len() as u64, n);
    // A ratio of 1 does not: the columns are over the log's size plus the free 64 MiB.
    assert!(columns > bytes.len() as u64 + OUTPUT_FREE_BYTES);
    let strict = ReadOptions {
        limits: ReadLimits {
            max_output_ratio: 1,
            ..ReadLimits::default()
        },
        ..ReadOptions::default()
    };
    let e = read_log_bytes(&bytes, &strict).unwrap_err();
    assert!(matches!(e, Error::Limit { .. }), "{e}");
    assert!(e.to_string().contains("max_output_ratio = 1 times"), "{e}");
    // The caller's own budget.
    let small = ReadOptions {
        limits: ReadLimits {
            max_output_bytes: 1 << 20,
            ..ReadLimits::default()
        },
        ..ReadOptions::default()
    };
    let e = read_log_bytes(&bytes, &small).unwrap_err();
    assert!(
        e.to_string()
            .contains("1048576 bytes (ReadLimits::max_output_bytes)"),
        "{e}"
    );
    assert_eq!(ReadLimits::default().max_output_bytes, 4 << 30);
}

/// A crafted multi-chunk zstd log (the `mcap` crate's writer, no message indexes) of `n` empty
/// messages on the `/loop` channel of [`constant_log`], all at time 0, in chunks of at most
/// [`RATIO_FREE_BYTES`] (so that no chunk is subject to the chunk-ratio limit): every message
/// decodes to a row of 19 zeros and costs a fraction of a byte of file.
fn bomb(n: u64) -> Vec<u8> {
    let honest = constant_log(1);
    let first = mcap::MessageStream::new(&honest)
        .unwrap()
        .next()
        .unwrap()
        .unwrap();
    let channel = first.channel;
    let schema = channel.schema.clone().unwrap();
    let mut out = std::io::Cursor::new(Vec::new());
    let mut w = mcap::WriteOptions::new()
        .compression(Some(mcap::Compression::Zstd))
        .emit_message_indexes(false)
        .chunk_size(Some(RATIO_FREE_BYTES / 2))
        .create(&mut out)
        .unwrap();
    let schema_id = w
        .add_schema(&schema.name, &schema.encoding, &schema.data)
        .unwrap();
    let channel_id = w
        .add_channel(
            schema_id,
            &channel.topic,
            &channel.message_encoding,
            &channel.metadata,
        )
        .unwrap();
    for _ in 0..n {
        let header = mcap::records::MessageHeader {
            channel_id,
            sequence: 0,
            log_time: 0,
            publish_time: 0,
        };
        w.write_to_known_channel(&header, &[]).unwrap();
    }
    w.finish().unwrap();
    drop(w);
    out.into_inner()
}

#[test]
fn a_multi_chunk_zstd_bomb_under_the_chunk_ratio_is_refused_by_the_output_budget() {
    let n = 1_000_000;
    let bytes = bomb(n);
    let columns = n * 20 * 8;
    eprintln!(
        "bomb: {n} rows in {} bytes of log, {columns} bytes of columns ({:.0}x)",
        bytes.len(),
        columns as f64 / bytes.len() as f64
    );
    // It is a valid log: with no output ratio it reads as n rows of zeros, so the chunks are
    // within the decompression limits (max_chunk_ratio, max_chunk_bytes).
    let open = ReadOptions {
        limits: ReadLimits {
            max_output_ratio: u64::MAX,
            ..ReadLimits::default()
        },
        ..ReadOptions::default()
    };
    let log = read_log_bytes(&bytes, &open).unwrap();
    let loop_ = &log.topics["/loop"];
    assert_eq!(loop_.log_time_ns.len() as u64, n);
    // The default limits refuse it, by the output ratio (the columns it would give are over
    // 100 times its size plus the free 64 MiB), as soon as the budget is spent.
    assert!(columns > 100 * bytes.len() as u64 + OUTPUT_FREE_BYTES);
    let e = read_log_bytes(&bytes, &ReadOptions::default()).unwrap_err();
    assert!(matches!(e, Error::Limit { .. }), "{e}");
    assert!(
        e.to_string().contains("max_output_ratio = 100 times"),
        "{e}"
    );
}
