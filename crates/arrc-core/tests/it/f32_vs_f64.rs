//! The same closed loop with the controller in f32 and in f64: the motor ARC of (51) tracking
//! `y_d = 0.05 (1 − cos 2πt)` for 1 s on the frictionless plant `M ÿ = u − B ẏ` (plant in f64 in
//! both runs, as the physical world is; the f32 controller sees f32-rounded measurements).

use arrc_core::basis::motor_regressor;
use arrc_core::{Arc, ArcParams, MotorInput, Real, Status};
use core::f64::consts::PI;

use crate::sim::Motor;

const TS: f64 = 1e-4;

/// Returns `(y, u)` at every sample.
fn run<T: Real + Into<f64>>(cast: impl Fn(f64) -> T) -> (Vec<f64>, Vec<f64>) {
    let mut arc = Arc::new(
        ArcParams::<T, 4>::default(),
        motor_regressor(cast(2.0 * PI)),
    )
    .unwrap();
    let mut plant = Motor::paper();
    let (mut ys, mut us) = (Vec::new(), Vec::new());
    for k in 0..10_000 {
        let t = k as f64 * TS;
        let w = 2.0 * PI;
        let input = MotorInput {
            t: cast(t),
            y: cast(plant.y),
            v: cast(plant.v),
            y_d: cast(0.05 * (1.0 - (w * t).cos())),
            v_d: cast(0.05 * w * (w * t).sin()),
            a_d: cast(0.05 * w * w * (w * t).cos()),
        };
        let out = arc.step(&input);
        assert_eq!(out.status, Status::Ok);
        let u: f64 = out.u.into();
        ys.push(plant.y);
        us.push(u);
        plant.advance(u, |_| 0.0, t, TS, 4);
    }
    (ys, us)
}

/// Tolerances: f32 rounds y ≈ 0.1 m to ~4e-9 m and v to ~2e-8 m/s, so ξ = ė + 400 e is known
/// to ~2e-6 m/s and u = … − k ξ (k = 25) to ~5e-5 V — a few 1e-4 of max |u| ≈ 0.3 V. The loop
/// is stable, so these errors do not accumulate: y may differ by what 5e-5 V moves the plant
/// through the closed loop, well below 1 µm. Asserted: max |Δu| ≤ 1e-3·max|u|, max |Δy| ≤ 1e-6 m.
#[test]
fn arc_f32_matches_f64() {
    let (y64, u64_) = run::<f64>(|x| x);
    let (y32, u32_) = run::<f32>(|x| x as f32);
    let umax = u64_.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    let du = u64_
        .iter()
        .zip(&u32_)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0_f64, f64::max);
    let dy = y64
        .iter()
        .zip(&y32)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0_f64, f64::max);
    let emax = y64
        .iter()
        .enumerate()
        .map(|(k, y)| (y - 0.05 * (1.0 - (2.0 * PI * k as f64 * TS).cos())).abs())
        .fold(0.0_f64, f64::max);
    println!(
        "f32 vs f64 motor ARC, 1 s: max|Δu| = {du:.3e} V (= {:.3e}·max|u|, max|u| = {umax:.3}), max|Δy| = {dy:.3e} m (tracking error max {emax:.3e} m)",
        du / umax
    );
    assert!(du <= 1e-3 * umax, "u deviation {du}");
    assert!(dy <= 1e-6, "y deviation {dy}");
}
