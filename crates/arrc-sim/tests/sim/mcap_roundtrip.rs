//! `arrc_sim::mcap_log`: writing and reading back (protobuf, JSON from another writer,
//! compressions, precisions, determinism).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use arrc_sim::mcap_log::Error;
use arrc_sim::mcap_log::{
    read_log, read_log_with, read_metadata, Compression, FieldShape, FieldSpec, LogWriter,
    Precision, ReadLimits, ReadOptions, TopicSpec, WriteOptions,
};

use crate::temp_dir;

fn field(name: &str, unit: &str, shape: FieldShape) -> FieldSpec {
    FieldSpec {
        name: name.into(),
        unit: unit.into(),
        description: format!("the signal {name}"),
        shape,
    }
}

/// Two topics: `/plant` (scalars) and `/control` (scalars and a vector).
pub fn specs() -> Vec<TopicSpec> {
    vec![
        TopicSpec {
            topic: "/plant".into(),
            message: "arrc.Plant".into(),
            fields: ["y_d", "y", "e1"]
                .iter()
                .map(|n| field(n, "m", FieldShape::Scalar))
                .collect(),
        },
        TopicSpec {
            topic: "/control".into(),
            message: "arrc.Control".into(),
            fields: vec![
                field("u", "V", FieldShape::Scalar),
                field("theta_hat", "", FieldShape::Vector(4)),
                field("xi", "m/s", FieldShape::Scalar),
            ],
        },
    ]
}

/// Row `k` of topic `t` (deterministic values with zeros, negative zero and non-finite ones).
pub fn row(t: usize, k: u64) -> Vec<f64> {
    let x = k as f64;
    match t {
        0 => vec![
            (x * 0.01).sin(),
            if k % 7 == 0 { 0.0 } else { -x },
            1e-9 * x,
        ],
        _ => vec![
            if k == 3 { -0.0 } else { x * 0.5 },
            x,
            -x,
            if k == 5 { f64::NAN } else { 0.25 },
            if k == 6 {
                f64::INFINITY
            } else {
                1.0 / (x + 1.0)
            },
            (x * 0.3).cos(),
        ],
    }
}

pub fn metadata() -> BTreeMap<String, String> {
    let mut m = BTreeMap::new();
    m.insert("controller".to_string(), "arc".to_string());
    m.insert("scenario".to_string(), "[plant]\nmass = 0.1\n".to_string());
    m
}

/// Writes `n` samples of both topics at 1 kHz to `path`.
pub fn write_log(path: &Path, n: u64, options: &WriteOptions) -> PathBuf {
    let mut w = LogWriter::create(path, &specs(), &metadata(), options).unwrap();
    for k in 0..n {
        let t = k * 1_000_000;
        w.write(0, t, &row(0, k)).unwrap();
        w.write(1, t, &row(1, k)).unwrap();
    }
    w.finish().unwrap()
}

fn same(a: f64, b: f64) -> bool {
    a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
}

#[test]
fn protobuf_round_trip_is_bit_exact_for_every_compression() {
    let dir = temp_dir("mcap_round_trip");
    for compression in [Compression::Zstd, Compression::Lz4, Compression::None] {
        let path = dir.join(format!("{compression}.mcap"));
        let options = WriteOptions {
            compression,
            chunk_size: 4096, // several chunks
            ..WriteOptions::default()
        };
        write_log(&path, 500, &options);
        let log = read_log(&path, &ReadLimits::default()).unwrap();
        assert_eq!(log.metadata.get("arrc"), Some(&metadata()));
        let plant = &log.topics["/plant"];
        let control = &log.topics["/control"];
        assert_eq!(plant.len(), 500);
        assert_eq!(control.len(), 500);
        assert_eq!(plant.log_time_ns[499], 499_000_000);
        for (t, topic) in [(0, plant), (1, control)] {
            let spec = &specs()[t];
            for k in 0..500u64 {
                let expected = row(t, k);
                let mut got = Vec::new();
                for f in &spec.fields {
                    let c = &topic.fields[&f.name];
                    assert_eq!(c.vector, matches!(f.shape, FieldShape::Vector(_)));
                    got.extend_from_slice(c.row(k as usize).unwrap());
                }
                assert_eq!(got.len(), expected.len());
                for (a, b) in got.iter().zip(&expected) {
                    assert!(
                        same(*a, *b),
                        "{compression} topic {t} sample {k}: {a} vs {b}"
                    );
                }
            }
        }
        // -0.0 keeps its sign (it is written: its bits are not all zero).
        assert!(control.fields["u"].values[3].is_sign_negative());
        assert_eq!(
            read_metadata(&path, &ReadLimits::default()).unwrap(),
            log.metadata
        );
    }
}

#[test]
fn f32_precision_rounds_to_f32() {
    let dir = temp_dir("mcap_f32");
    let path = dir.join("f32.mcap");
    let options = WriteOptions {
        precision: Precision::F32,
        ..WriteOptions::default()
    };
    write_log(&path, 50, &options);
    let log = read_log(&path, &ReadLimits::default()).unwrap();
    for k in 0..50u64 {
        let got = log.field("/plant", "y_d").unwrap().values[k as usize];
        let want = row(0, k)[0] as f32 as f64;
        assert_eq!(got.to_bits(), want.to_bits());
    }
}

#[test]
fn equal_input_gives_equal_bytes_with_or_without_the_background_thread() {
    let dir = temp_dir("mcap_deterministic");
    for compression in [Compression::Zstd, Compression::Lz4, Compression::None] {
        let options = |background| WriteOptions {
            compression,
            chunk_size: 4096,
            background,
            ..WriteOptions::default()
        };
        let a = write_log(&dir.join("a.mcap"), 3000, &options(true));
        let a = std::fs::read(a).unwrap();
        let b = write_log(&dir.join("b.mcap"), 3000, &options(true));
        let c = write_log(&dir.join("c.mcap"), 3000, &options(false));
        assert_eq!(a, std::fs::read(b).unwrap(), "{compression}");
        assert_eq!(a, std::fs::read(c).unwrap(), "{compression}");
    }
}

#[test]
fn write_checks_topic_and_length() {
    let dir = temp_dir("mcap_write_checks");
    let mut w = LogWriter::create(
        &dir.join("x.mcap"),
        &specs(),
        &BTreeMap::new(),
        &WriteOptions::default(),
    )
    .unwrap();
    let e = w.write(1, 0, &[1.0; 5]).unwrap_err().to_string();
    assert!(e.contains("takes 6 values, got 5"), "{e}");
    let e = w.write(2, 0, &[]).unwrap_err().to_string();
    assert!(e.contains("must be < 2"), "{e}");
    let mut bad = specs();
    bad[1].fields[2].name = "u".into();
    let e = LogWriter::create(
        &dir.join("y.mcap"),
        &bad,
        &BTreeMap::new(),
        &WriteOptions::default(),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("topics[1].fields[2].name"), "{e}");
    assert!(!dir.join("y.mcap").exists());
    let e = "gzip".parse::<Compression>().unwrap_err().to_string();
    assert!(e.contains("zstd"), "{e}");
    assert_eq!("lz4".parse::<Compression>().unwrap(), Compression::Lz4);
    assert_eq!("f32".parse::<Precision>().unwrap(), Precision::F32);
}

/// A log written by another writer (the `mcap` crate) with JSON messages, out of log-time
/// order, and a channel of an unsupported encoding.
fn foreign_json_log(path: &Path) {
    let file = std::io::BufWriter::new(std::fs::File::create(path).unwrap());
    let mut w = mcap::Writer::new(file).unwrap();
    let s = w.add_schema("Pose", "jsonschema", b"{}").unwrap();
    let json = w.add_channel(s, "/pose", "json", &BTreeMap::new()).unwrap();
    let cbor = w
        .add_channel(0, "/other", "cbor", &BTreeMap::new())
        .unwrap();
    let msgs: [(u64, &str); 4] = [
        (
            30,
            r#"{"pose": {"x": 3, "y": null}, "v": [1, 2], "name": "c", "flag": true}"#,
        ),
        (
            10,
            r#"{"pose": {"x": 1, "y": 1.5}, "v": [3, null], "name": "a"}"#,
        ),
        (20, r#"{"pose": {"x": 2}, "v": [5, 6], "mixed": 1}"#),
        (20, r#"{"pose": {"x": 2.5, "y": 4}, "mixed": "s"}"#),
    ];
    for (i, (t, m)) in msgs.iter().enumerate() {
        let header = mcap::records::MessageHeader {
            channel_id: json,
            sequence: i as u32,
            log_time: *t,
            publish_time: *t,
        };
        w.write_to_known_channel(&header, m.as_bytes()).unwrap();
    }
    let header = mcap::records::MessageHeader {
        channel_id: cbor,
        sequence: 0,
        log_time: 0,
        publish_time: 0,
    };
    w.write_to_known_channel(&header, &[0xa0]).unwrap();
    w.finish().unwrap();
}

#[test]
fn foreign_json_log_is_flattened_and_sorted() {
    let dir = temp_dir("mcap_json");
    let path = dir.join("foreign.mcap");
    foreign_json_log(&path);
    let log = read_log(&path, &ReadLimits::default()).unwrap();
    assert!(
        !log.topics.contains_key("/other"),
        "cbor skipped by default"
    );
    let pose = &log.topics["/pose"];
    assert_eq!(pose.log_time_ns, vec![10, 20, 20, 30]);
    assert_eq!(pose.fields["pose.x"].values, vec![1.0, 2.0, 2.5, 3.0]);
    let y = &pose.fields["pose.y"].values;
    assert_eq!(y[0], 1.5);
    assert!(y[1].is_nan(), "missing → NaN");
    assert_eq!(y[2], 4.0);
    assert!(y[3].is_nan(), "null → NaN");
    let v = &pose.fields["v"];
    assert!(v.vector);
    assert_eq!(v.width, 2);
    assert_eq!(v.row(0).unwrap()[0], 3.0);
    assert!(v.row(0).unwrap()[1].is_nan());
    assert_eq!(v.row(1).unwrap(), &[5.0, 6.0]);
    assert!(v.row(2).unwrap().iter().all(|x| x.is_nan()));
    assert_eq!(v.row(3).unwrap(), &[1.0, 2.0]);
    let flag = &pose.fields["flag"].values;
    assert_eq!(flag[3], 1.0);
    assert!(flag[0].is_nan());
    assert!(!pose.fields.contains_key("name"), "strings are not columns");
    assert!(
        !pose.fields.contains_key("mixed"),
        "a field changing kind is left out"
    );

    let strict = ReadOptions {
        skip_unsupported: false,
        ..ReadOptions::default()
    };
    let e = read_log_with(&path, &strict).unwrap_err();
    assert!(matches!(e, Error::UnsupportedEncoding { ref topic, .. } if topic == "/other"));
    let only = ReadOptions {
        topics: Some(vec!["/other".into()]),
        ..strict
    };
    let e = read_log_with(&path, &only).unwrap_err().to_string();
    assert!(e.contains("cbor"), "{e}");
    let pose_only = ReadOptions {
        topics: Some(vec!["/pose".into()]),
        skip_unsupported: false,
        ..ReadOptions::default()
    };
    let log = read_log_with(&path, &pose_only).unwrap();
    assert_eq!(log.topics.keys().collect::<Vec<_>>(), vec!["/pose"]);
}

/// Writes `n` samples of the round-trip log to `$ARRC_MCAP_KEEP` (for the official Python
/// reader check): `ARRC_MCAP_KEEP=/tmp/x.mcap cargo test ... keep_a_log -- --ignored`. A tool,
/// not a test: it asserts nothing, so it is ignored in a normal run.
#[test]
#[ignore = "writes a log for external readers when ARRC_MCAP_KEEP is set; asserts nothing"]
fn keep_a_log_for_external_readers() {
    let Ok(path) = std::env::var("ARRC_MCAP_KEEP") else {
        return;
    };
    let compression = std::env::var("ARRC_MCAP_COMPRESSION")
        .ok()
        .and_then(|c| c.parse().ok())
        .unwrap_or_default();
    write_log(
        Path::new(&path),
        1000,
        &WriteOptions {
            compression,
            chunk_size: 8192,
            ..WriteOptions::default()
        },
    );
}
