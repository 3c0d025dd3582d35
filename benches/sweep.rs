//! Sweep driver: parallel speed-up and per-run overhead (criterion; see `benches/README.md`,
//! "Sweeps").
//!
//! Group `sweep32`: one iteration is a whole 32-run sweep (ARC on `noise`, 4 gains `k` × 8
//! seeds, 0.5 s = 5 000 samples each), with `jobs = 1` and `jobs = 2`; the ratio of the two
//! medians is the speed-up.
//!
//! Group `sweep1000`: one iteration is 1 000 runs of 0.1 s (ARC on `noise`, 10 gains × 100
//! seeds): `sweep` is `Sweep::run` with `jobs = 1` (pool start, the per-run overrides, the
//! rows), `alone` the same 1 000 runs as separate `run_with` calls on scenarios built before
//! the timing (the simulation alone). The ratio is the driver's overhead.
//!
//! Group `plan`: one iteration plans (parses and checks, no run) a spec whose grid has 10⁴
//! values of one key: `k_10000` a controller parameter (ARC's k), `mass_10000` a scenario field
//! (`plant.mass`, which re-reads the whole scenario per value). Every point is applied and the
//! values are checked to be distinct (a hash): linear in the values.

use std::hint::black_box;
use std::time::Duration;

use arrc::sim::sweep::{Sweep, SweepOptions, SweepScenario, SweepSpec};
use arrc::sim::{apply_override, run_with, Recording, RunOptions, Scenario};
use criterion::{criterion_group, criterion_main, Criterion, Throughput};

fn sweep(text: &str) -> Sweep {
    match SweepSpec::from_toml_str(text, None).and_then(|s| Sweep::from_spec(&s, None)) {
        Ok(s) => s,
        Err(e) => panic!("bench spec: {e}"),
    }
}

const GRID32: &str = r#"
scenario = "noise"
controller = "arc"
duration_s = 0.5
seeds = 8
[grid]
k = [10.0, 25.0, 40.0, 55.0]
"#;

const GRID1000: &str = r#"
scenario = "noise"
controller = "arc"
duration_s = 0.1
seeds = 100
[grid]
k = [10.0, 15.0, 20.0, 25.0, 30.0, 35.0, 40.0, 45.0, 50.0, 55.0]
"#;

fn run_sweep(s: &Sweep, jobs: usize) -> usize {
    let options = SweepOptions {
        jobs: Some(jobs),
        ..SweepOptions::default()
    };
    match s.run(&options) {
        Ok(rows) => black_box(rows).len(),
        Err(e) => panic!("sweep: {e}"),
    }
}

fn sweep32(c: &mut Criterion) {
    let s = sweep(GRID32);
    assert_eq!(s.len(), 32);
    let mut g = c.benchmark_group("sweep32");
    g.sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(5))
        .throughput(Throughput::Elements(32));
    for jobs in [1, 2] {
        g.bench_function(format!("jobs{jobs}"), |b| b.iter(|| run_sweep(&s, jobs)));
    }
    g.finish();
}

fn sweep1000(c: &mut Criterion) {
    let s = sweep(GRID1000);
    assert_eq!(s.len(), 1000);
    let (SweepScenario::Axis(base), Some(kind)) = (s.base(), s.controller().kind()) else {
        panic!("a single-axis sweep")
    };
    // The same runs, built outside the timing.
    let runs: Vec<(Scenario, RunOptions)> = (0..s.len())
        .map(|i| {
            let Some((overrides, seed)) = s.point(i) else {
                panic!("run {i}")
            };
            let mut sc = Scenario::clone(base);
            for (k, v) in overrides {
                if let Err(e) = apply_override(&mut sc, kind, &k, v) {
                    panic!("{k}: {e}");
                }
            }
            let options = RunOptions {
                seed: Some(seed),
                duration_s: s.duration_s(),
            };
            (sc, options)
        })
        .collect();
    let mut g = c.benchmark_group("sweep1000");
    g.sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(5))
        .throughput(Throughput::Elements(1000));
    g.bench_function("sweep", |b| b.iter(|| run_sweep(&s, 1)));
    g.bench_function("alone", |b| {
        b.iter(|| {
            let mut sum = 0.0;
            for (sc, options) in &runs {
                match run_with(sc, kind, options, Recording::default()) {
                    Ok(r) => sum += r.metrics.final_error,
                    Err(e) => panic!("run: {e}"),
                }
            }
            black_box(sum)
        })
    });
    g.finish();
}

/// A spec of `ARC` on `tracking` whose grid is `key = [values]`, 10⁴ values.
fn plan_spec(key: &str, value: impl Fn(usize) -> f64) -> String {
    let values: Vec<String> = (0..10_000).map(|i| format!("{:?}", value(i))).collect();
    format!(
        "scenario = \"tracking\"\ncontroller = \"arc\"\n[grid]\n\"{key}\" = [{}]\n",
        values.join(", ")
    )
}

fn plan(c: &mut Criterion) {
    let mut g = c.benchmark_group("plan");
    g.sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(5))
        .throughput(Throughput::Elements(10_000));
    let cases = [
        ("k_10000", plan_spec("k", |i| 10.0 + i as f64 * 1e-3)),
        (
            "mass_10000",
            plan_spec("plant.mass", |i| 0.02 + i as f64 * 1e-6),
        ),
    ];
    for (name, text) in &cases {
        assert_eq!(sweep(text).len(), 10_000);
        g.bench_function(*name, |b| b.iter(|| black_box(sweep(text)).len()));
    }
    g.finish();
}

criterion_group!(benches, sweep32, sweep1000, plan);
criterion_main!(benches);
