//! Measures the run log on a realistic stream: the tracking preset, ARC, 10 s at 10 kHz,
//! streamed through [`LogSink`] (the CLI's `--out` path: `/loop` and `/control` from the signal
//! table) for every compression and precision; prints bytes per sample, the CPU time of the
//! logged run against the unlogged one, and the time to read the log back (medians).
//!
//! `cargo run --release -p arrc-sim --example mcap_log_measure [-- REPS]`
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::time::{Duration, Instant};

use arrc_sim::mcap_log::{read_log, Compression, Precision, ReadLimits, WriteOptions};
use arrc_sim::{run_with, ControllerKind, LogOptions, LogSink, Recording, RunOptions, Scenario};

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
    let opts = RunOptions {
        duration_s: Some(10.0),
        ..RunOptions::default()
    };
    let samples = 100_000.0;
    let dir = std::env::temp_dir().join(format!("arrc-log-measure-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let unlogged = median(
        (0..reps)
            .map(|_| {
                let t0 = Instant::now();
                run_with(&s, ControllerKind::Arc, &opts, Recording::default()).unwrap();
                t0.elapsed()
            })
            .collect(),
    );
    println!(
        "tracking/arc, 10 s at 10 kHz; unlogged run {:.1} ms (median of {reps})",
        unlogged.as_secs_f64() * 1e3
    );
    println!(
        "{:<12} {:>10} {:>14} {:>16} {:>12}",
        "compression", "precision", "B/sample", "logged / unlogged", "read ms"
    );
    for compression in [Compression::Zstd, Compression::Lz4, Compression::None] {
        for precision in [Precision::F64, Precision::F32] {
            let path = dir.join("run.mcap");
            let write = WriteOptions {
                compression,
                precision,
                ..WriteOptions::default()
            };
            let logged = median(
                (0..reps)
                    .map(|_| {
                        let t0 = Instant::now();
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
                        t0.elapsed()
                    })
                    .collect(),
            );
            let size = std::fs::metadata(&path).unwrap().len() as f64;
            let read = median(
                (0..reps)
                    .map(|_| {
                        let t0 = Instant::now();
                        read_log(&path, &ReadLimits::default()).unwrap();
                        t0.elapsed()
                    })
                    .collect(),
            );
            println!(
                "{:<12} {:>10} {:>14.1} {:>16.2} {:>12.1}",
                format!("{compression:?}").to_lowercase(),
                format!("{precision:?}").to_lowercase(),
                size / samples,
                logged.as_secs_f64() / unlogged.as_secs_f64(),
                read.as_secs_f64() * 1e3
            );
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}
