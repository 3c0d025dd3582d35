//! The logs [`LogWriter`] writes, read by the official Rust reader (the `mcap` crate, the
//! version in Cargo.lock): its summary reader (`Summary::read`), its indexed reader
//! (`sans_io::IndexedReader`, log-time order from the chunk and message indexes) and its
//! linear readers (`MessageStream`, `io::MessageReader` with chunk CRCs checked before any
//! record of a chunk is parsed); the schema decoded by prost as a typed `FileDescriptorSet`.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::collections::BTreeMap;
use std::io::Cursor;

use arrc_mcap::{
    read_log_bytes, read_metadata_bytes, Compression, FieldShape, FieldSpec, LogWriter,
    ReadOptions, TopicSpec, WriteOptions, METADATA_NAME,
};
use mcap::sans_io::{IndexedReadEvent, IndexedReader, LinearReaderOptions};
use prost::Message as _;
use prost_types::field_descriptor_proto::{Label, Type};
use prost_types::FileDescriptorSet;

/// Messages on the first topic (several chunks at the 4 KiB chunk size below).
const N: u64 = 600;

fn topics() -> Vec<TopicSpec> {
    let f = |name: &str, shape| FieldSpec {
        name: name.into(),
        unit: "m".into(),
        description: format!("field {name}"),
        shape,
    };
    vec![
        TopicSpec {
            topic: "/loop".into(),
            message: "arrc.Loop".into(),
            fields: vec![
                f("y", FieldShape::Scalar),
                f("u", FieldShape::Scalar),
                f("theta_hat", FieldShape::Vector(3)),
            ],
        },
        TopicSpec {
            topic: "/fault".into(),
            message: "arrc.Fault".into(),
            fields: vec![f("stuck", FieldShape::Scalar)],
        },
    ]
}

/// `/loop` message `k`: y, u, theta_hat[3] (y = 0 at k = 0: left out on the wire, read as 0).
fn row(k: u64) -> [f64; 5] {
    let x = k as f64;
    [
        x * 1e-3,
        -0.5 * x,
        1.0 + x,
        f64::MIN_POSITIVE * x,
        1e300 / (1.0 + x),
    ]
}

/// A log written by [`LogWriter`] into a temporary directory, as bytes.
fn log_bytes(compression: Compression) -> Vec<u8> {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("log.mcap");
    let options = WriteOptions {
        compression,
        chunk_size: 4096,
        ..WriteOptions::default()
    };
    let meta = BTreeMap::from([("seed".to_string(), "7".to_string())]);
    let mut w = LogWriter::create(&path, &topics(), &meta, &options).expect("create");
    for k in 0..N {
        w.write(0, k * 100_000, &row(k)).expect("write");
        if k % 200 == 0 {
            w.write(1, k * 100_000, &[(k / 200) as f64]).expect("write");
        }
    }
    w.finish().expect("finish");
    std::fs::read(&path).expect("read back")
}

/// (topic, log time, payload) of every message.
type Messages = Vec<(String, u64, Vec<u8>)>;

fn by_message_stream(bytes: &[u8]) -> Messages {
    mcap::MessageStream::new(bytes)
        .expect("stream")
        .map(|m| {
            let m = m.expect("message");
            (m.channel.topic.clone(), m.log_time, m.data.into_owned())
        })
        .collect()
}

fn prevalidating() -> LinearReaderOptions {
    LinearReaderOptions::default()
        .with_prevalidate_chunk_crcs(true)
        .with_validate_data_section_crc(true)
        .with_validate_summary_section_crc(true)
        .with_record_length_limit(1 << 20)
}

fn by_message_reader(bytes: &[u8]) -> mcap::McapResult<Messages> {
    mcap::io::MessageReader::new_with_options(Cursor::new(bytes), prevalidating())
        .map(|m| m.map(|m| (m.channel.topic.clone(), m.log_time, m.data.into_owned())))
        .collect()
}

fn by_indexed_reader(bytes: &[u8], summary: &mcap::Summary) -> Messages {
    let mut reader = IndexedReader::new(summary).expect("indexed reader");
    let mut out = Vec::new();
    while let Some(event) = reader.next_event() {
        match event.expect("event") {
            IndexedReadEvent::ReadChunkRequest { offset, length } => {
                let start = usize::try_from(offset).expect("offset");
                let chunk = bytes.get(start..start + length).expect("chunk in file");
                reader
                    .insert_chunk_record_data(offset, chunk)
                    .expect("insert chunk");
            }
            IndexedReadEvent::Message { header, data } => {
                let topic = summary.channels[&header.channel_id].topic.clone();
                out.push((topic, header.log_time, data.to_vec()));
            }
        }
    }
    out
}

/// The doubles of a `/loop` payload by field number (fixed64 fields, one packed field).
fn decode_loop(data: &[u8]) -> (BTreeMap<u32, f64>, Vec<f64>) {
    let mut scalars = BTreeMap::new();
    let mut packed = Vec::new();
    let mut i = 0;
    while i < data.len() {
        let key = data[i];
        i += 1;
        match key & 7 {
            1 => {
                let b: [u8; 8] = data[i..i + 8].try_into().expect("8 bytes");
                scalars.insert(u32::from(key >> 3), f64::from_le_bytes(b));
                i += 8;
            }
            2 => {
                let n = usize::from(data[i]);
                i += 1;
                for c in data[i..i + n].chunks_exact(8) {
                    packed.push(f64::from_le_bytes(c.try_into().expect("8 bytes")));
                }
                i += n;
            }
            w => panic!("unexpected wire type {w}"),
        }
    }
    (scalars, packed)
}

#[test]
fn summary_read_finds_schemas_channels_statistics_and_indexes() {
    for compression in [Compression::Zstd, Compression::Lz4, Compression::None] {
        let bytes = log_bytes(compression);
        let summary = mcap::Summary::read(&bytes)
            .expect("summary")
            .expect("a summary section");
        let stats = summary.stats.as_ref().expect("statistics");
        assert_eq!(stats.message_count, N + 3, "{compression}");
        assert_eq!(stats.channel_count, 2);
        assert_eq!(stats.metadata_count, 1);
        assert_eq!(stats.chunk_count as usize, summary.chunk_indexes.len());
        assert!(summary.chunk_indexes.len() > 5, "several chunks");
        let expected = match compression {
            Compression::Zstd => "zstd",
            Compression::Lz4 => "lz4",
            Compression::None => "",
        };
        assert!(summary
            .chunk_indexes
            .iter()
            .all(|c| c.compression == expected));
        let topics: BTreeMap<u16, (String, String)> = summary
            .channels
            .iter()
            .map(|(id, c)| {
                let s = c.schema.as_ref().expect("schema");
                (*id, (c.topic.clone(), s.name.clone()))
            })
            .collect();
        assert_eq!(
            topics,
            BTreeMap::from([
                (0, ("/loop".into(), "arrc.Loop".into())),
                (1, ("/fault".into(), "arrc.Fault".into()))
            ])
        );
        assert_eq!(summary.metadata_indexes.len(), 1);
        assert_eq!(summary.metadata_indexes[0].name, METADATA_NAME);
        let meta = mcap::read::metadata(&bytes, &summary.metadata_indexes[0]).expect("metadata");
        assert_eq!(meta.metadata.get("seed").map(String::as_str), Some("7"));
        assert_eq!(
            read_metadata_bytes(&bytes, &Default::default()).expect("ours")[METADATA_NAME],
            meta.metadata
        );
    }
}

#[test]
fn the_schema_is_a_typed_file_descriptor_set() {
    let bytes = log_bytes(Compression::Zstd);
    let summary = mcap::Summary::read(&bytes).expect("summary").expect("some");
    let loop_schema = summary.channels[&0].schema.as_ref().expect("schema");
    assert_eq!(loop_schema.encoding, "protobuf");
    let set = FileDescriptorSet::decode(&loop_schema.data[..]).expect("prost decodes it");
    assert_eq!(set.file.len(), 1);
    let file = &set.file[0];
    assert_eq!(file.name(), "arrc/Loop.proto");
    assert_eq!(file.package(), "arrc");
    assert_eq!(file.syntax(), "proto3");
    let message = &file.message_type[0];
    assert_eq!(message.name(), "Loop");
    let fields: Vec<(&str, i32, Label, Type)> = message
        .field
        .iter()
        .map(|f| (f.name(), f.number(), f.label(), f.r#type()))
        .collect();
    assert_eq!(
        fields,
        [
            ("y", 1, Label::Optional, Type::Double),
            ("u", 2, Label::Optional, Type::Double),
            ("theta_hat", 3, Label::Repeated, Type::Double),
        ]
    );
    let comments: Vec<&str> = file
        .source_code_info
        .as_ref()
        .expect("comments")
        .location
        .iter()
        .map(|l| l.leading_comments())
        .collect();
    assert_eq!(
        comments,
        [" field y [m]\n", " field u [m]\n", " field theta_hat [m]\n"]
    );
}

#[test]
fn indexed_message_stream_and_prevalidating_readers_agree_with_ours() {
    for compression in [Compression::Zstd, Compression::Lz4, Compression::None] {
        let bytes = log_bytes(compression);
        let summary = mcap::Summary::read(&bytes).expect("summary").expect("some");
        let linear = by_message_stream(&bytes);
        let checked = by_message_reader(&bytes).expect("CRCs hold");
        let indexed = by_indexed_reader(&bytes, &summary);
        assert_eq!(linear.len() as u64, N + 3);
        assert_eq!(linear, checked, "{compression}");
        // The file is in log-time order already; the indexed reader's order is log time,
        // equal times in file order.
        assert_eq!(linear, indexed, "{compression}");
        let ours = read_log_bytes(&bytes, &ReadOptions::default()).expect("ours");
        let loop_topic = &ours.topics["/loop"];
        let mut k = 0u64;
        for (topic, time, data) in &linear {
            if topic != "/loop" {
                continue;
            }
            assert_eq!(*time, k * 100_000);
            assert_eq!(loop_topic.log_time_ns[k as usize], *time);
            let (scalars, packed) = decode_loop(data);
            let want = row(k);
            for (number, name) in [(1u32, "y"), (2, "u")] {
                let got = scalars.get(&number).copied().unwrap_or(0.0);
                let col = &ours.topics["/loop"].fields[name];
                assert_eq!(
                    got.to_bits(),
                    want[number as usize - 1].to_bits(),
                    "{name} {k}"
                );
                assert_eq!(
                    col.values[k as usize].to_bits(),
                    got.to_bits(),
                    "{name} {k}"
                );
            }
            let theta = ours.topics["/loop"].fields["theta_hat"].row(k as usize);
            assert_eq!(packed.as_slice(), &want[2..]);
            assert_eq!(theta, Some(&want[2..]));
            k += 1;
        }
        assert_eq!(k, N);
    }
}

#[test]
fn a_flipped_chunk_byte_stops_the_prevalidating_reader_before_that_chunk() {
    let bytes = log_bytes(Compression::None);
    let summary = mcap::Summary::read(&bytes).expect("summary").expect("some");
    let second = &summary.chunk_indexes[1];
    let before: usize = summary
        .read_message_indexes(&bytes, &summary.chunk_indexes[0])
        .expect("message indexes")
        .values()
        .map(Vec::len)
        .sum();
    assert!(before > 0);
    // A byte inside the second chunk's records (uncompressed: a message payload byte, which a
    // reader without CRCs would decode into a wrong value).
    let at = usize::try_from(second.chunk_start_offset + second.chunk_length / 2).expect("at");
    let mut bad = bytes.clone();
    bad[at] ^= 0x10;
    let mut seen = 0;
    let mut error = None;
    for m in mcap::io::MessageReader::new_with_options(Cursor::new(&bad[..]), prevalidating()) {
        match m {
            Ok(_) => seen += 1,
            Err(e) => {
                error = Some(e);
                break;
            }
        }
    }
    assert!(
        matches!(error, Some(mcap::McapError::BadChunkCrc { .. })),
        "{error:?}"
    );
    assert_eq!(seen, before, "no message of the bad chunk is yielded");
    let ours = read_log_bytes(&bad, &ReadOptions::default()).expect_err("ours refuses it too");
    assert!(ours.to_string().contains("chunk CRC mismatch"), "{ours}");
}
