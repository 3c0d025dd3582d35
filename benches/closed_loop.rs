//! Closed-loop simulator throughput (criterion; see `benches/README.md`).
//!
//! Group `closed_loop`: one iteration is a full run of ONE simulated second (10 000 samples at
//! 10 kHz) of the `tracking` preset with one controller, and the throughput is declared as one
//! element per iteration — so criterion's `elem/s` line reads directly as **simulated seconds
//! per wall second** (×real time). Variants: `no-log` streams to the online metrics only (the
//! CLI's `run` without `--out`); `trace` also keeps every sample in memory (Python's
//! `simulate`); `log` streams every sample to an MCAP file at full rate with the default
//! options (the CLI's `--out` path: one protobuf message per sample, zstd chunks compressed on a
//! background thread, fsync and rename at the end), into the system temp folder.
//!
//! Every case runs with each plant integrator (`plant.integrator`, the last part of its name:
//! `rk4x4`, the default, and `adaptive`), so the two are compared side by side in one run.
//!
//! Group `sim_parts`: the per-sample pieces of that loop alone (the plant's step with each
//! integrator, sensors, reference, one logged sample), to explain where the closed-loop time goes.

use std::hint::black_box;
use std::path::PathBuf;
use std::time::Duration;

use arrc::sim::mcap_log::{LogWriter, WriteOptions};
use arrc::sim::{
    log_topics, run, run_with, ControllerKind, Hooks, Integrator, Layout, LogOptions, LogSink,
    Recording, RunOptions, RunResult, Scenario,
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

const OPTIONS: RunOptions = RunOptions {
    seed: None,
    duration_s: Some(DURATION_S),
};

fn run_once(scenario: &Scenario, kind: ControllerKind) -> RunResult {
    match run(scenario, kind, &OPTIONS, Hooks::default()) {
        Ok(r) => r,
        Err(e) => panic!("run {kind}: {e}"),
    }
}

/// A run that keeps no trace, streaming to `sink` if given.
fn stream_once(scenario: &Scenario, kind: ControllerKind, sink: Option<&mut LogSink>) -> RunResult {
    let mut recording = Recording::default();
    if let Some(s) = sink {
        recording.sinks.push(s);
    }
    match run_with(scenario, kind, &OPTIONS, recording) {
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

/// The `tracking` preset with `plant.integrator = integrator`.
fn with_integrator(scenario: &Scenario, integrator: Integrator) -> Scenario {
    let mut s = scenario.clone();
    s.plant.integrator = integrator;
    s
}

fn closed_loop(c: &mut Criterion) {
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
        // Each variant with both integrators one after the other, so that they are measured
        // side by side under the same machine load.
        let scenarios = Integrator::ALL.map(|i| (i.name(), with_integrator(&tracking(), i)));
        for (name, scenario) in &scenarios {
            g.bench_function(format!("tracking/{kind}/no-log/{name}"), |b| {
                b.iter(|| black_box(stream_once(black_box(scenario), kind, None)))
            });
        }
        for (name, scenario) in &scenarios {
            g.bench_function(format!("tracking/{kind}/trace/{name}"), |b| {
                b.iter(|| black_box(run_once(black_box(scenario), kind)))
            });
        }
        for (name, scenario) in &scenarios {
            let path = dir.join(format!("{kind}-{name}.mcap"));
            g.bench_function(format!("tracking/{kind}/log/{name}"), |b| {
                b.iter(|| {
                    let mut sink = LogSink::new(&path, LogOptions::default());
                    let r = stream_once(black_box(scenario), kind, Some(&mut sink));
                    if let Err(e) = sink.finish() {
                        panic!("log: {e}");
                    }
                    black_box(r)
                })
            });
        }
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
    let us = match recorded.trace.signal("u_applied") {
        Ok(u) => u.to_vec(),
        Err(e) => panic!("{e}"),
    };
    for integrator in Integrator::ALL {
        let mut plant = match with_integrator(&scenario, integrator).build_plant() {
            Ok(p) => p,
            Err(e) => panic!("plant: {e}"),
        };
        let mut i = 0usize;
        g.bench_function(format!("plant.step/{}", integrator.name()), |b| {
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
    }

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
    let (signals, estimate) = r.control_layout();
    let controller_params = match r.controller.params_json() {
        Ok(v) => v,
        Err(e) => panic!("settings: {e}"),
    };
    let layout = Layout {
        scenario: &r.scenario,
        controller: r.controller.as_ref(),
        controller_params: &controller_params,
        signals,
        estimate,
        samples: r.samples,
    };
    let mut w = match LogWriter::create(
        &dir.join("parts.mcap"),
        &log_topics(&layout),
        &Default::default(),
        &WriteOptions::default(),
    ) {
        Ok(w) => w,
        Err(e) => panic!("log: {e}"),
    };
    let loop_values = vec![0.1_f64; arrc::sim::LOOP_SIGNALS.len() - 1];
    let control = vec![0.2_f64; signals.len() + estimate.map_or(0, |e| e.len)];
    let mut k = 0u64;
    g.bench_function("LogWriter.write (1 protobuf message)", |b| {
        b.iter(|| {
            let t = k * 100_000;
            if let Err(e) = w.write_parts(0, t, &[black_box(&loop_values), black_box(&control)]) {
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
