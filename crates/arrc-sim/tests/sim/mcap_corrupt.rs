//! `arrc_sim::mcap_log` reader against a corpus of corrupt files, generated from a valid small
//! log: truncations, flipped bytes, huge declared sizes, decompression bombs, a big attachment.
//! Every case must be an `Err` (or, where a flip hits a CRC field only, the original values),
//! never a panic or an abort.

use std::collections::BTreeMap;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

use arrc_sim::mcap_log::Error;
use arrc_sim::mcap_log::{read_log, read_metadata, Compression, LogData, ReadLimits, WriteOptions};

use crate::mcap_roundtrip::write_log;
use crate::temp_dir;

const MAGIC: [u8; 8] = [0x89, b'M', b'C', b'A', b'P', 0x30, b'\r', b'\n'];

/// A valid log of 300 samples in chunks of 4 KiB.
fn valid(dir: &Path, compression: Compression) -> (PathBuf, Vec<u8>, LogData) {
    let path = dir.join(format!("valid-{compression}.mcap"));
    let options = WriteOptions {
        compression,
        chunk_size: 4096,
        ..WriteOptions::default()
    };
    write_log(&path, 300, &options);
    let bytes = std::fs::read(&path).unwrap();
    let data = read_log(&path, &ReadLimits::default()).unwrap();
    (path, bytes, data)
}

/// Top-level records: (offset, opcode, body offset, body length), up to and with the footer.
fn records(bytes: &[u8]) -> Vec<(usize, u8, usize, usize)> {
    let mut out = Vec::new();
    let mut p = 8;
    while p + 9 <= bytes.len() {
        let op = bytes[p];
        let len = u64::from_le_bytes(bytes[p + 1..p + 9].try_into().unwrap()) as usize;
        out.push((p, op, p + 9, len));
        if op == 0x02 {
            break;
        }
        p += 9 + len;
    }
    out
}

fn read_both(path: &Path, limits: &ReadLimits) -> (Result<LogData, Error>, bool) {
    let data = read_log(path, limits);
    let meta_ok = read_metadata(path, limits).is_ok();
    (data, meta_ok)
}

fn put(path: &Path, bytes: &[u8]) {
    std::fs::write(path, bytes).unwrap();
}

#[test]
fn truncated_anywhere_is_an_error() {
    let dir = temp_dir("mcap_corrupt_truncate");
    for compression in [Compression::Zstd, Compression::Lz4, Compression::None] {
        let (_, bytes, _) = valid(&dir, compression);
        let bad = dir.join("cut.mcap");
        let n = bytes.len();
        let mut cuts: Vec<usize> = (0..n).step_by(n / 300 + 1).collect();
        cuts.extend(0..64.min(n));
        cuts.extend(n.saturating_sub(200)..n);
        for cut in cuts {
            put(&bad, &bytes[..cut]);
            let (data, meta_ok) = read_both(&bad, &ReadLimits::default());
            assert!(
                data.is_err(),
                "{compression}: cut at {cut} of {n} read back"
            );
            assert!(!meta_ok, "{compression}: cut at {cut}: metadata read back");
        }
    }
}

/// Flips bytes at many offsets (everything in the first 256 bytes and around every record
/// header, and a stride through the rest, compressed data included).
#[test]
fn a_flipped_byte_anywhere_is_an_error_or_changes_nothing() {
    let dir = temp_dir("mcap_corrupt_flip");
    for compression in [Compression::Zstd, Compression::Lz4, Compression::None] {
        let (_, bytes, original) = valid(&dir, compression);
        let bad = dir.join("flip.mcap");
        let n = bytes.len();
        let mut offsets: Vec<usize> = (0..256.min(n)).collect();
        for (at, _, body, _) in records(&bytes) {
            offsets.extend(at..(body + 40).min(n));
        }
        offsets.extend((0..n).step_by(11));
        offsets.extend(n.saturating_sub(64)..n);
        offsets.sort_unstable();
        offsets.dedup();
        let mut unchanged = 0;
        for &off in &offsets {
            for mask in [0x01u8, 0xff] {
                let mut b = bytes.clone();
                b[off] ^= mask;
                put(&bad, &b);
                match read_log(&bad, &ReadLimits::default()) {
                    Err(_) => {}
                    Ok(data) => {
                        assert_eq!(
                            format!("{data:?}"),
                            format!("{original:?}"),
                            "{compression}: flip {mask:#x} at {off} read back different values"
                        );
                        unchanged += 1;
                    }
                }
            }
        }
        eprintln!(
            "{compression}: {} flips at {} offsets of {n} bytes: {unchanged} read back unchanged, the rest refused",
            offsets.len() * 2,
            offsets.len()
        );
    }
}

/// Recomputes the data section CRC in DataEnd after a patch (or sets it to 0, "not
/// available"), so that the chunk's own checks are what is tested.
fn fix_data_crc(bytes: &mut [u8], zero: bool) {
    let recs = records(bytes);
    let &(at, _, body, _) = recs.iter().find(|r| r.1 == 0x0f).unwrap();
    fix_data_crc_at(bytes, at, body, zero);
}

fn fix_data_crc_at(bytes: &mut [u8], at: usize, body: usize, zero: bool) {
    let crc = if zero {
        0
    } else {
        crc32fast::hash(&bytes[..at])
    };
    bytes[body..body + 4].copy_from_slice(&crc.to_le_bytes());
    // The summary CRC does not cover the data section: nothing else to fix.
}

#[test]
fn flips_inside_compressed_chunks_are_caught_by_the_chunk_checks() {
    let dir = temp_dir("mcap_corrupt_chunk");
    for compression in [Compression::Zstd, Compression::Lz4, Compression::None] {
        let (_, bytes, original) = valid(&dir, compression);
        let bad = dir.join("chunk.mcap");
        let chunks: Vec<_> = records(&bytes)
            .into_iter()
            .filter(|r| r.1 == 0x06)
            .collect();
        assert!(chunks.len() >= 3, "{}", chunks.len());
        let mut tested = 0;
        let mut unchanged = 0;
        for &(_, _, body, len) in chunks.iter().take(3) {
            for off in (body..body + len).step_by(3) {
                let mut b = bytes.clone();
                b[off] ^= 0x10;
                fix_data_crc(&mut b, true);
                put(&bad, &b);
                if let Ok(data) = read_log(&bad, &ReadLimits::default()) {
                    // Only the chunk's time range (not covered by a CRC, not used) may change.
                    assert_eq!(
                        format!("{data:?}"),
                        format!("{original:?}"),
                        "{compression}: flip at {off} (chunk body at {body}) read back different values"
                    );
                    unchanged += 1;
                }
                tested += 1;
            }
        }
        eprintln!("{compression}: {tested} flips in chunks (data CRC off): {unchanged} read back unchanged (chunk time range, zstd frame header bits), the rest refused");
        assert!(tested > 100);
    }
}

#[test]
fn declared_sizes_of_2_pow_62_are_refused_quickly() {
    let dir = temp_dir("mcap_corrupt_huge");
    let (_, bytes, _) = valid(&dir, Compression::Zstd);
    let bad = dir.join("huge.mcap");
    let recs = records(&bytes);
    let huge = 1u64 << 62;
    let chunk = *recs.iter().find(|r| r.1 == 0x06).unwrap();
    let schema = *recs.iter().find(|r| r.1 == 0x03).unwrap();
    let index = *recs.iter().find(|r| r.1 == 0x07).unwrap();
    let (c_at, _, c_body, _) = chunk;
    let data_end = *recs.iter().find(|r| r.1 == 0x0f).unwrap();
    // (what, offset, new little-endian bytes)
    let cases: Vec<(&str, usize, Vec<u8>)> = vec![
        ("chunk record length", c_at + 1, huge.to_le_bytes().to_vec()),
        (
            "chunk uncompressed size",
            c_body + 16,
            huge.to_le_bytes().to_vec(),
        ),
        (
            "chunk records length",
            c_body + 28 + 4 + 4,
            huge.to_le_bytes().to_vec(),
        ),
        (
            "schema record length",
            schema.0 + 1,
            huge.to_le_bytes().to_vec(),
        ),
        (
            "schema name length",
            schema.2 + 2,
            u32::MAX.to_le_bytes().to_vec(),
        ),
        (
            "message index length",
            index.0 + 1,
            huge.to_le_bytes().to_vec(),
        ),
        (
            "record length = rest of file + 1",
            c_at + 1,
            ((bytes.len() - c_at - 9 + 1) as u64).to_le_bytes().to_vec(),
        ),
    ];
    for (what, off, patch) in cases {
        for fix in [false, true] {
            let mut b = bytes.clone();
            b[off..off + patch.len()].copy_from_slice(&patch);
            if fix {
                fix_data_crc_at(&mut b, data_end.0, data_end.2, false);
            }
            put(&bad, &b);
            let t = Instant::now();
            let e = read_log(&bad, &ReadLimits::default()).unwrap_err();
            let dt = t.elapsed();
            eprintln!(
                "{what} (data CRC fixed: {fix}): {:.1} ms: {e}",
                dt.as_secs_f64() * 1e3
            );
            assert!(
                matches!(e, Error::Corrupt { .. } | Error::Limit { .. }),
                "{e:?}"
            );
        }
    }
}

/// A hand-made MCAP file: Header, one Chunk with `data` compressed as `compression` declaring
/// `declared` bytes, DataEnd (CRC 0), Footer (no summary).
fn one_chunk_file(compression: &str, declared: u64, data: &[u8]) -> Vec<u8> {
    fn record(out: &mut Vec<u8>, op: u8, body: &[u8]) {
        out.push(op);
        out.extend_from_slice(&(body.len() as u64).to_le_bytes());
        out.extend_from_slice(body);
    }
    let mut f = MAGIC.to_vec();
    let mut header = Vec::new();
    header.extend_from_slice(&0u32.to_le_bytes());
    header.extend_from_slice(&0u32.to_le_bytes());
    record(&mut f, 0x01, &header);
    let mut chunk = Vec::new();
    chunk.extend_from_slice(&0u64.to_le_bytes());
    chunk.extend_from_slice(&0u64.to_le_bytes());
    chunk.extend_from_slice(&declared.to_le_bytes());
    chunk.extend_from_slice(&0u32.to_le_bytes());
    chunk.extend_from_slice(&(compression.len() as u32).to_le_bytes());
    chunk.extend_from_slice(compression.as_bytes());
    chunk.extend_from_slice(&(data.len() as u64).to_le_bytes());
    chunk.extend_from_slice(data);
    record(&mut f, 0x06, &chunk);
    record(&mut f, 0x0f, &0u32.to_le_bytes());
    record(&mut f, 0x02, &[0u8; 20]);
    f.extend_from_slice(&MAGIC);
    f
}

fn zeros_compressed(compression: &str, total: u64) -> Vec<u8> {
    let piece = vec![0u8; 1 << 20];
    let mut out = Vec::new();
    match compression {
        "zstd" => {
            let mut e = zstd::stream::Encoder::new(&mut out, 1).unwrap();
            for _ in 0..total / piece.len() as u64 {
                e.write_all(&piece).unwrap();
            }
            e.finish().unwrap();
        }
        _ => {
            let mut e = lz4::EncoderBuilder::new().build(&mut out).unwrap();
            for _ in 0..total / piece.len() as u64 {
                e.write_all(&piece).unwrap();
            }
            let (_, r) = e.finish();
            r.unwrap();
        }
    }
    out
}

#[test]
fn decompression_bombs_are_refused() {
    let dir = temp_dir("mcap_corrupt_bomb");
    let bad = dir.join("bomb.mcap");
    let zstd_bomb = zeros_compressed("zstd", 1 << 30);
    let lz4_bomb = zeros_compressed("lz4", 64 << 20);
    eprintln!(
        "zstd bomb: {} bytes for 1 GiB of zeros; lz4: {} bytes for 64 MiB",
        zstd_bomb.len(),
        lz4_bomb.len()
    );
    let cases: Vec<(&str, &str, u64, &[u8])> = vec![
        ("zstd, honest size 1 GiB", "zstd", 1 << 30, &zstd_bomb),
        ("zstd, declared 60 MB", "zstd", 60_000_000, &zstd_bomb),
        ("zstd, declared 1 MB", "zstd", 1_000_000, &zstd_bomb),
        ("lz4, honest size 64 MiB", "lz4", 64 << 20, &lz4_bomb),
        ("lz4, declared 1 MB", "lz4", 1_000_000, &lz4_bomb),
    ];
    for (what, compression, declared, data) in cases {
        put(&bad, &one_chunk_file(compression, declared, data));
        let t = Instant::now();
        let e = read_log(&bad, &ReadLimits::default()).unwrap_err();
        eprintln!(
            "{what}: refused in {:.1} ms: {e}",
            t.elapsed().as_secs_f64() * 1e3
        );
        assert!(
            matches!(e, Error::Corrupt { .. } | Error::Limit { .. }),
            "{e:?}"
        );
    }
    // A hand-made file of the same layout with a real chunk reads (the layout is right).
    let mut records = Vec::new();
    records.push(0x01u8); // a Header record inside a chunk is ignored
    records.extend_from_slice(&8u64.to_le_bytes());
    records.extend_from_slice(&[0u8; 8]);
    let z = zstd::bulk::compress(&records, 1).unwrap();
    put(&bad, &one_chunk_file("zstd", records.len() as u64, &z));
    assert!(read_log(&bad, &ReadLimits::default())
        .unwrap()
        .topics
        .is_empty());
}

#[test]
fn a_50_mb_attachment_is_streamed_past_not_loaded() {
    let dir = temp_dir("mcap_corrupt_attachment");
    let path = dir.join("attached.mcap");
    let file = std::io::BufWriter::new(std::fs::File::create(&path).unwrap());
    let mut w = mcap::Writer::new(file).unwrap();
    let ch = w.add_channel(0, "/x", "json", &BTreeMap::new()).unwrap();
    let total = 50u64 << 20;
    w.start_attachment(
        total,
        mcap::records::AttachmentHeader {
            log_time: 0,
            create_time: 0,
            name: "big.bin".into(),
            media_type: "application/octet-stream".into(),
        },
    )
    .unwrap();
    let piece = vec![7u8; 1 << 20];
    for _ in 0..50 {
        w.put_attachment_bytes(&piece).unwrap();
    }
    w.finish_attachment().unwrap();
    for k in 0..10u64 {
        let header = mcap::records::MessageHeader {
            channel_id: ch,
            sequence: k as u32,
            log_time: k,
            publish_time: k,
        };
        w.write_to_known_channel(&header, format!("{{\"a\": {k}}}").as_bytes())
            .unwrap();
    }
    w.finish().unwrap();
    drop(w);
    // No record above 1 MiB may be loaded: the attachment is 50 MiB.
    let limits = ReadLimits {
        max_record_bytes: 1 << 20,
        ..ReadLimits::default()
    };
    let t = Instant::now();
    let log = read_log(&path, &limits).unwrap();
    eprintln!(
        "50 MiB attachment: read in {:.1} ms",
        t.elapsed().as_secs_f64() * 1e3
    );
    assert_eq!(
        log.topics["/x"].fields["a"].values,
        (0..10).map(|k| k as f64).collect::<Vec<_>>()
    );
    // Its bytes are still covered by the data section CRC.
    let mut b = std::fs::read(&path).unwrap();
    let mid = b.len() / 2;
    b[mid] ^= 1;
    put(&path, &b);
    let e = read_log(&path, &limits).unwrap_err().to_string();
    assert!(e.contains("data section CRC"), "{e}");
}

#[test]
fn not_mcap_files_are_refused() {
    let dir = temp_dir("mcap_corrupt_other");
    let p = dir.join("x.mcap");
    for bytes in [&b""[..], b"hello", &[0u8; 1000], &MAGIC] {
        put(&p, bytes);
        assert!(matches!(
            read_log(&p, &ReadLimits::default()),
            Err(Error::Corrupt { .. })
        ));
    }
    let e = read_log(&dir, &ReadLimits::default()).unwrap_err();
    assert!(
        matches!(e, Error::Corrupt { .. } | Error::Io { .. }),
        "{e:?}"
    );
    let e = read_log(&dir.join("missing.mcap"), &ReadLimits::default()).unwrap_err();
    assert!(
        matches!(&e, Error::Io { source, .. } if source.kind() == std::io::ErrorKind::NotFound),
        "{e:?}"
    );
}

/// Random damage (several bytes overwritten, a piece cut out or repeated), from a fixed
/// seed: always an error, never a panic.
#[test]
fn random_damage_is_an_error() {
    let dir = temp_dir("mcap_corrupt_random");
    let (_, bytes, original) = valid(&dir, Compression::Zstd);
    let bad = dir.join("random.mcap");
    let mut state: u64 = 0x9e37_79b9_7f4a_7c15;
    let mut next = move |n: usize| {
        state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        ((state >> 33) as usize) % n.max(1)
    };
    let n = bytes.len();
    let mut unchanged = 0;
    for case in 0..400 {
        let mut b = bytes.clone();
        match case % 3 {
            0 => {
                for _ in 0..1 + next(8) {
                    let at = next(n);
                    b[at] = next(256) as u8;
                }
            }
            1 => {
                let at = next(n);
                let len = 1 + next(200);
                b.drain(at..(at + len).min(n));
            }
            _ => {
                let at = next(n);
                let len = 1 + next(200);
                let piece: Vec<u8> = b[at..(at + len).min(n)].to_vec();
                let pos = next(n);
                b.splice(pos..pos, piece);
            }
        }
        put(&bad, &b);
        match read_log(&bad, &ReadLimits::default()) {
            Err(_) => {}
            Ok(data) => {
                assert_eq!(format!("{data:?}"), format!("{original:?}"), "case {case}");
                unchanged += 1;
            }
        }
        let _ = read_metadata(&bad, &ReadLimits::default());
    }
    eprintln!("random damage: 400 cases, {unchanged} unchanged (a byte rewritten to itself)");
}
