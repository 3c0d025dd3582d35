//! The X-Y loop against the single-axis loop (criterion; see `benches/README.md`).
//!
//! Group `xy_loop`: one iteration is ONE simulated second (10 000 samples at 10 kHz) with one
//! controller on every axis, keeping no trace (the CLI's `run` without `--out`):
//! `single/<kind>` is the single-axis loop on the X axis of the `circle` preset (its plant,
//! following the X component of the circle as a cosine), `circle/<kind>` the X-Y loop on the
//! `circle` preset (both axes and the contour metrics), `circle/<kind>/trace` the X-Y loop
//! keeping every sample (what `arrc.simulate` does). The X-Y loop has no MCAP log yet.

use std::hint::black_box;

use arrc::sim::{
    run_with, run_xy, AxisName, ControllerKind, Recording, Reference, RunOptions, Scenario,
    XyControllers, XyRecording, XyScenario,
};
use criterion::{criterion_group, criterion_main, Criterion, Throughput};

const OPTIONS: RunOptions = RunOptions {
    seed: None,
    duration_s: Some(1.0),
};

fn xy_loop(c: &mut Criterion) {
    let xy = match XyScenario::preset("circle") {
        Ok(s) => s,
        Err(e) => panic!("circle preset: {e}"),
    };
    let mut single: Scenario = xy.axis(AxisName::X);
    single.reference = Reference::Sine {
        amplitude: 0.01,
        period: 1.0,
    };
    let mut g = c.benchmark_group("xy_loop");
    g.throughput(Throughput::Elements(1));
    g.sample_size(10);
    for kind in [
        ControllerKind::Arc,
        ControllerKind::ArrcQ,
        ControllerKind::Pid,
    ] {
        g.bench_function(format!("single/{kind}"), |b| {
            b.iter(
                || match run_with(black_box(&single), kind, &OPTIONS, Recording::default()) {
                    Ok(r) => black_box(r),
                    Err(e) => panic!("{e}"),
                },
            )
        });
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
    }
    g.finish();
}

criterion_group!(benches, xy_loop);
criterion_main!(benches);
