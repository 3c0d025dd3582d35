//! Closed-loop simulator throughput (criterion; see `benches/README.md`).
//!
//! Group `closed_loop`: one iteration is a full `arrc_sim::run` of ONE simulated second (10 000
//! samples at 10 kHz) of the `tracking` preset with one controller, and the throughput is declared
//! as one element per iteration — so criterion's `elem/s` line reads directly as **simulated
//! seconds per wall second** (×real time). `log` variants also write the whole run as an MCAP
//! file at full rate (7 topics per sample, the CLI's `--out` path: `LogWriter` create, every
//! sample, `finish`), into the system temp folder.
//!
//! Group `sim_parts`: the per-sample pieces of that loop alone (plant RK4 step, sensors,
//! reference, one MCAP sample), to explain where the closed-loop time goes.

use std::hint::black_box;
use std::path::PathBuf;
use std::time::Duration;

use arrc::sim::{
    run, ControllerKind, Hooks, LogSample, LogWriter, RunOptions, RunResult, Scenario,
};
use criterion::{criterion_group, criterion_main, Criterion, Throughput};

/// Simulated seconds per iteration.
const DURATION_S: f64 = 1.0;

fn tracking() -> Scenario {
    match Scenario::preset("tracking") {
        Ok(s) => s,
        Err(e) => panic!("tracking preset: {e}"),
    }
}

fn run_once(scenario: &Scenario, kind: ControllerKind) -> RunResult {
    let options = RunOptions {
        seed: None,
        duration_s: Some(DURATION_S),
    };
    match run(scenario, kind, &options, Hooks::default()) {
        Ok(r) => r,
        Err(e) => panic!("run {kind}: {e}"),
    }
}

fn log_dir() -> PathBuf {
    let dir = std::env::temp_dir().join(format!("arrc-bench-{}", std::process::id()));
    if let Err(e) = std::fs::create_dir_all(&dir) {
        panic!("cannot create {}: {e}", dir.display());
    }
    dir
}

fn closed_loop(c: &mut Criterion) {
    let scenario = tracking();
    let dir = log_dir();
    let mut g = c.benchmark_group("closed_loop");
    g.throughput(Throughput::Elements(1));
    g.sample_size(10);
    for kind in [
        ControllerKind::Arc,
        ControllerKind::Arrc,
        ControllerKind::Dtrc,
        ControllerKind::Pid,
    ] {
        g.bench_function(format!("tracking/{kind}/no-log"), |b| {
            b.iter(|| black_box(run_once(black_box(&scenario), kind)))
        });
        let path = dir.join(format!("{kind}.mcap"));
        g.bench_function(format!("tracking/{kind}/log"), |b| {
            b.iter(|| {
                let r = run_once(black_box(&scenario), kind);
                let written = r.write_mcap(&path);
                if let Err(e) = written {
                    panic!("write_mcap: {e}");
                }
                black_box(r)
            })
        });
    }
    g.finish();
    let _ = std::fs::remove_dir_all(&dir);
}

fn sim_parts(c: &mut Criterion) {
    let scenario = tracking();
    let ts = scenario.sample_time();
    let mut g = c.benchmark_group("sim_parts");
    g.throughput(Throughput::Elements(1));

    // The plant replays the inputs of an ARC tracking run from the same initial state, so that
    // it sees the velocities of the real loop (the friction sign saturates except near the
    // reversals, the cogging polynomial stays within its reach).
    let recorded = run_once(&scenario, ControllerKind::Arc);
    let us = recorded.trace.u_applied.clone();
    let mut plant = match scenario.build_plant() {
        Ok(p) => p,
        Err(e) => panic!("plant: {e}"),
    };
    let mut i = 0usize;
    g.bench_function("plant.step (RK4, 4 sub-steps)", |b| {
        b.iter(|| {
            if i == us.len() {
                plant.reset();
                i = 0;
            }
            let u = us[i];
            i += 1;
            black_box(plant.step(black_box(u), 0.0, ts))
        })
    });

    let mut sensors = match scenario.build_sensors() {
        Ok(s) => s,
        Err(e) => panic!("sensors: {e}"),
    };
    let mut k = 0u64;
    g.bench_function("sensors.measure", |b| {
        b.iter(|| {
            k += 1;
            black_box(sensors.measure(black_box(k as f64 * 3e-7)))
        })
    });

    let mut k = 0u64;
    g.bench_function("reference.eval", |b| {
        b.iter(|| {
            k += 1;
            black_box(scenario.reference.eval(black_box(scenario.time(k))))
        })
    });

    let r = recorded;
    let dir = log_dir();
    let meta = match r.log_metadata() {
        Ok(m) => m,
        Err(e) => panic!("metadata: {e}"),
    };
    let mut w = match LogWriter::create(dir.join("parts.mcap"), &meta) {
        Ok(w) => w,
        Err(e) => panic!("log: {e}"),
    };
    let n = r.trace.len();
    let mut k = 0usize;
    g.bench_function("LogWriter.write (7 JSON messages)", |b| {
        b.iter(|| {
            let s: LogSample<'_> = match r.trace.sample(k % n) {
                Some(s) => s,
                None => panic!("sample {k}"),
            };
            if let Err(e) = w.write(k as u64, black_box(&s)) {
                panic!("write: {e}");
            }
            k += 1;
        })
    });
    drop(w); // unfinished: deleted
    g.finish();
    let _ = std::fs::remove_dir_all(&dir);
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
    targets = closed_loop, sim_parts
}
criterion_main!(benches);
