//! Measures the run log on a realistic stream: the tracking preset, ARC, 10 s at 10 kHz,
//! streamed through [`LogSink`] (the CLI's `--out` path: one `/loop` message a sample from the
//! signal tables) for every compression and precision; prints bytes per sample, the wall time
//! of the logged run against the unlogged one, and the time to read the log back (medians).
//!
//! `cargo run --release -p arrc-sim --example mcap_log_measure [-- REPS]`; `LEVELS=-3,1,3`
//! gives a zstd row per level (default: the default level only), `CHUNK_KIB=256` another chunk
//! size, `DURATION=1` runs of 1 s (the criterion `closed_loop` case) instead of 10 s.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::time::{Duration, Instant};

use arrc_sim::mcap_log::{read_log, Compression, Precision, ReadLimits, WriteOptions};
use arrc_sim::{run_with, ControllerKind, LogOptions, LogSink, Recording, RunOptions, Scenario};

/// CPU time (user + system, all threads) of this process so far, from `/proc/self/stat` (Linux;
/// zero elsewhere), in clock ticks of 10 ms.
fn cpu() -> Duration {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    let after = stat.rsplit_once(')').map_or("", |(_, r)| r);
    let f: Vec<u64> = after
        .split_whitespace()
        .map(|x| x.parse().unwrap_or(0))
        .collect();
    // Fields 14 and 15 (utime, stime) are the 12th and 13th after the `)`.
    let ticks = f.get(11).copied().unwrap_or(0) + f.get(12).copied().unwrap_or(0);
    Duration::from_millis(ticks * 10)
}

/// Median wall time of `reps` calls of `f`, and their mean CPU time.
fn time(reps: usize, mut f: impl FnMut()) -> (Duration, Duration) {
    let c0 = cpu();
    let walls = (0..reps)
        .map(|_| {
            let t0 = Instant::now();
            f();
            t0.elapsed()
        })
        .collect();
    (median(walls), (cpu() - c0) / reps as u32)
}

fn median(mut v: Vec<Duration>) -> Duration {
    v.sort();
    v[v.len() / 2]
}

fn main() {
    let reps: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(7);
    let s = Scenario::preset("tracking").unwrap();
    let duration: f64 = std::env::var("DURATION")
        .map(|d| d.parse().unwrap())
        .unwrap_or(10.0);
    let opts = RunOptions {
        duration_s: Some(duration),
        ..RunOptions::default()
    };
    let samples = (duration * s.sample_rate_hz).round();
    let levels: Vec<i32> = std::env::var("LEVELS")
        .map(|l| l.split(',').map(|x| x.trim().parse().unwrap()).collect())
        .unwrap_or_else(|_| vec![WriteOptions::default().zstd_level]);
    let chunk_size = std::env::var("CHUNK_KIB")
        .map(|c| c.parse::<u64>().unwrap() * 1024)
        .unwrap_or(WriteOptions::default().chunk_size);
    let dir = std::env::temp_dir().join(format!("arrc-log-measure-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (unlogged, unlogged_cpu) = time(reps, || {
        run_with(&s, ControllerKind::Arc, &opts, Recording::default()).unwrap();
    });
    println!(
        "tracking/arc, {duration} s at 10 kHz; unlogged run {:.1} ms wall (median of {reps}), {:.1} ms CPU (mean)",
        unlogged.as_secs_f64() * 1e3,
        unlogged_cpu.as_secs_f64() * 1e3
    );
    println!(
        "{:<12} {:>9} {:>9} {:>18} {:>17} {:>8}",
        "compression",
        "precision",
        "B/sample",
        "logged/unlogged wall",
        "logged/unlogged CPU",
        "read ms"
    );
    let mut settings: Vec<(Compression, i32)> =
        levels.iter().map(|&l| (Compression::Zstd, l)).collect();
    settings.extend([(Compression::Lz4, 0), (Compression::None, 0)]);
    for (compression, zstd_level) in settings {
        for precision in [Precision::F64, Precision::F32] {
            let path = dir.join("run.mcap");
            let write = WriteOptions {
                compression,
                precision,
                zstd_level: if compression == Compression::Zstd {
                    zstd_level
                } else {
                    WriteOptions::default().zstd_level
                },
                chunk_size,
                ..WriteOptions::default()
            };
            let (logged, logged_cpu) = time(reps, || {
                let mut sink = LogSink::new(
                    &path,
                    LogOptions {
                        every: 1,
                        write: write.clone(),
                    },
                );
                let rec = Recording {
                    sinks: vec![&mut sink],
                    ..Recording::default()
                };
                run_with(&s, ControllerKind::Arc, &opts, rec).unwrap();
                sink.finish().unwrap();
            });
            let size = std::fs::metadata(&path).unwrap().len() as f64;
            let (read, _) = time(reps, || {
                read_log(&path, &ReadLimits::default()).unwrap();
            });
            println!(
                "{:<12} {:>9} {:>9.1} {:>18.2} {:>17.2} {:>8.1}",
                match compression {
                    Compression::Zstd => format!("zstd {zstd_level}"),
                    c => c.to_string(),
                },
                format!("{precision:?}").to_lowercase(),
                size / samples,
                logged.as_secs_f64() / unlogged.as_secs_f64(),
                logged_cpu.as_secs_f64() / unlogged_cpu.as_secs_f64(),
                read.as_secs_f64() * 1e3
            );
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}
