//! The X-Y loop against the single-axis loop (criterion; see `benches/README.md`).
//!
//! Group `xy_loop/<integrator>` (the plant's `rk4x4` and `adaptive` integrators): one iteration
//! is ONE simulated second (10 000 samples at 10 kHz) with one controller on every axis,
//! keeping no trace (the CLI's `run` without `--out`):
//! * `single/<kind>`: the single-axis loop on the X axis of the `circle` preset doing the X axis's
//!   motion ([`Contour::x_reference`](arrc::sim::Contour::x_reference): the circle's X
//!   component with its smooth start, from rest on the path; the X-Y loop's X axis bit for bit);
//! * `single-sine/<kind>`: the earlier baseline, the same axis following a plain sine of the
//!   circle's amplitude and period (from 10 mm off it, at full speed from the start);
//! * `circle/<kind>`: the X-Y loop on the `circle` preset (both axes and the contour metrics);
//! * `circle/<kind>/trace`: the X-Y loop keeping every sample (what `arrc.simulate` does);
//! * `.../log`: the run streamed to its MCAP log (`arrc-sim run --out`: a `LogSink`, an
//!   `XyLogSink`; zstd chunks, fsync, rename).

use std::hint::black_box;

use std::path::PathBuf;

use arrc::sim::{
    run_with, run_xy, AxisName, ControllerKind, Integrator, LogOptions, LogSink, Recording,
    Reference, RunOptions, Scenario, XyControllers, XyLogSink, XyRecording, XyScenario, XySink,
};
use criterion::{criterion_group, criterion_main, Criterion, Throughput};

const OPTIONS: RunOptions = RunOptions {
    seed: None,
    duration_s: Some(1.0),
};

fn log_dir() -> PathBuf {
    let dir = std::env::temp_dir().join(format!("arrc-bench-xy-{}", std::process::id()));
    if let Err(e) = std::fs::create_dir_all(&dir) {
        panic!("cannot create {}: {e}", dir.display());
    }
    dir
}

fn xy_loop(c: &mut Criterion) {
    let dir = log_dir();
    for integrator in Integrator::ALL {
        let mut xy = match XyScenario::preset("circle") {
            Ok(s) => s,
            Err(e) => panic!("circle preset: {e}"),
        };
        xy.x.plant.integrator = integrator;
        xy.y.plant.integrator = integrator;
        let mut single: Scenario = xy.axis(AxisName::X);
        match xy.contour.x_reference() {
            Some(r) => single.reference = r,
            None => panic!("the circle's X axis has a single-axis reference"),
        }
        let mut sine = single.clone();
        sine.reference = Reference::Sine {
            amplitude: 0.01,
            period: 1.0,
        };
        let mut g = c.benchmark_group(format!("xy_loop/{}", integrator.name()));
        g.throughput(Throughput::Elements(1));
        g.sample_size(10);
        for kind in [
            ControllerKind::Arc,
            ControllerKind::ArrcQ,
            ControllerKind::Pid,
        ] {
            for (name, s) in [("single", &single), ("single-sine", &sine)] {
                g.bench_function(format!("{name}/{kind}"), |b| {
                    b.iter(
                        || match run_with(black_box(s), kind, &OPTIONS, Recording::default()) {
                            Ok(r) => black_box(r),
                            Err(e) => panic!("{e}"),
                        },
                    )
                });
            }
            g.bench_function(format!("circle/{kind}"), |b| {
                b.iter(|| {
                    let c = XyControllers::both(kind);
                    match run_xy(black_box(&xy), c, &OPTIONS, XyRecording::default()) {
                        Ok(r) => black_box(r),
                        Err(e) => panic!("{e}"),
                    }
                })
            });
            g.bench_function(format!("circle/{kind}/trace"), |b| {
                b.iter(|| {
                    let rec = XyRecording {
                        trace_every: Some(1),
                        progress: None,
                        sinks: Vec::new(),
                    };
                    match run_xy(black_box(&xy), XyControllers::both(kind), &OPTIONS, rec) {
                        Ok(r) => black_box(r),
                        Err(e) => panic!("{e}"),
                    }
                })
            });
            for (name, s) in [("single", &single), ("single-sine", &sine)] {
                let path = dir.join(format!("{name}-{kind}.mcap"));
                g.bench_function(format!("{name}/{kind}/log"), |b| {
                    b.iter(|| {
                        let mut sink = LogSink::new(&path, LogOptions::default());
                        let mut rec = Recording::default();
                        rec.sinks.push(&mut sink);
                        let r = match run_with(black_box(s), kind, &OPTIONS, rec) {
                            Ok(r) => r,
                            Err(e) => panic!("{e}"),
                        };
                        if let Err(e) = sink.finish() {
                            panic!("log: {e}");
                        }
                        black_box(r)
                    })
                });
            }
            let path = dir.join(format!("circle-{kind}.mcap"));
            g.bench_function(format!("circle/{kind}/log"), |b| {
                b.iter(|| {
                    let mut sink = XyLogSink::new(&path, LogOptions::default());
                    let rec = XyRecording {
                        sinks: vec![&mut sink as &mut dyn XySink],
                        ..XyRecording::default()
                    };
                    let r = match run_xy(black_box(&xy), XyControllers::both(kind), &OPTIONS, rec) {
                        Ok(r) => r,
                        Err(e) => panic!("{e}"),
                    };
                    if let Err(e) = sink.finish() {
                        panic!("log: {e}");
                    }
                    black_box(r)
                })
            });
        }
        g.finish();
    }
    let _ = std::fs::remove_dir_all(&dir);
}

criterion_group!(benches, xy_loop);
criterion_main!(benches);
