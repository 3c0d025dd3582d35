//! The output budget: the columns a log may give are bounded by its size
//! (`ReadLimits::max_output_ratio`), and a budget given by the caller is obeyed.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::collections::BTreeMap;

use arrc_mcap::{
    read_log_bytes, Error, FieldShape, FieldSpec, LogWriter, ReadLimits, ReadOptions, TopicSpec,
    WriteOptions, OUTPUT_FREE_BYTES,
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
