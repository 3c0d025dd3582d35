//! Step latency of every controller, f32 and f64 (criterion; see `benches/README.md`).
//!
//! One iteration is one `step` on the next of `INPUTS` seeded inputs (cycled), so the time per
//! iteration is the latency of one sample, and the throughput line (`elem/s`) is samples per
//! second. Inputs and outputs pass through `black_box`; controllers keep their state across
//! iterations, as in a real loop (estimates adapt, memories fill and wrap).

use std::hint::black_box;
use std::time::Duration;

use arrc::core::projection::project_step;
use arrc::core::{MotorInput, Real};
use criterion::measurement::WallTime;
use criterion::{criterion_group, criterion_main, BenchmarkGroup, Criterion, Throughput};

mod common;
use common::{arc_fourier, arc_motor, arrc, dtrc, motor_inputs, proj_case, INPUTS, TS};

const SEED: u64 = 0x5EED_A22C;

/// Benches `step` of a motor controller on the seeded inputs.
fn bench_motor<T: Real, O>(
    g: &mut BenchmarkGroup<'_, WallTime>,
    id: &str,
    mut step: impl FnMut(&MotorInput<T>) -> O,
) {
    let inputs = motor_inputs::<T>(SEED);
    let mut i = 0usize;
    g.bench_function(id, |b| {
        b.iter(|| {
            let input = &inputs[i & (INPUTS - 1)];
            i = i.wrapping_add(1);
            step(black_box(input))
        })
    });
}

fn group<'a>(c: &'a mut Criterion, name: &str) -> BenchmarkGroup<'a, WallTime> {
    let mut g = c.benchmark_group(name);
    g.throughput(Throughput::Elements(1));
    g
}

fn arc_group(c: &mut Criterion) {
    let mut g = group(c, "arc");
    macro_rules! arc {
        ($t:ty, $name:literal, $ctrl:expr) => {{
            let mut a = $ctrl;
            bench_motor::<$t, _>(&mut g, $name, |x| a.step(x));
        }};
    }
    arc!(f32, "f32/motor N=4", arc_motor::<f32>());
    arc!(f64, "f64/motor N=4", arc_motor::<f64>());
    arc!(f32, "f32/fourier m=10 N=21", arc_fourier::<f32, 21>());
    arc!(f64, "f64/fourier m=10 N=21", arc_fourier::<f64, 21>());
    arc!(f32, "f32/fourier m=20 N=41", arc_fourier::<f32, 41>());
    arc!(f64, "f64/fourier m=20 N=41", arc_fourier::<f64, 41>());
    g.finish();
}

fn arrc_group(c: &mut Criterion) {
    let mut g = group(c, "arrc");
    for len in [2_500usize, 10_000, 100_000] {
        let mut a32 = arrc::<f32>(len);
        bench_motor::<f32, _>(&mut g, &format!("f32/L={len}"), |x| a32.step(x));
        let mut a64 = arrc::<f64>(len);
        bench_motor::<f64, _>(&mut g, &format!("f64/L={len}"), |x| a64.step(x));
    }
    g.finish();
}

fn dtrc_group(c: &mut Criterion) {
    let mut g = group(c, "dtrc");
    for n in [100usize, 1_000] {
        let mut d32 = dtrc::<f32>(n);
        bench_motor::<f32, _>(&mut g, &format!("f32/N={n}"), |x| d32.step(x));
        let mut d64 = dtrc::<f64>(n);
        bench_motor::<f64, _>(&mut g, &format!("f64/N={n}"), |x| d64.step(x));
    }
    g.finish();
}

fn projection_group(c: &mut Criterion) {
    let mut g = group(c, "projection");
    macro_rules! proj {
        ($t:ty, $n:literal, $name:literal) => {{
            let mut p = proj_case::<$t, $n>(SEED);
            let ts: $t = TS as $t;
            let mut i = 0usize;
            g.bench_function($name, |b| {
                b.iter(|| {
                    let tau = &p.taus[i & (INPUTS - 1)];
                    i = i.wrapping_add(1);
                    project_step(&mut p.theta, &p.gamma, black_box(tau), ts, &p.min, &p.max);
                    black_box(&p.theta);
                })
            });
        }};
    }
    proj!(f32, 4, "f32/N=4");
    proj!(f64, 4, "f64/N=4");
    proj!(f32, 41, "f32/N=41");
    proj!(f64, 41, "f64/N=41");
    g.finish();
}

fn config() -> Criterion {
    // Short windows: the whole `cargo bench` stays within a few minutes on a shared 2-core box;
    // the stable comparison is the callgrind instruction count (benches/README.md).
    Criterion::default()
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(2))
        .sample_size(50)
        .noise_threshold(0.05)
}

criterion_group! {
    name = step;
    config = config();
    targets = arc_group, arrc_group, dtrc_group, projection_group
}
criterion_main!(step);
