//! Theorem 2.1 (and 3.1) on system (1), `ẋ = φ(x) + u + d`, with
//! `φ(x) = 0.5 sin x + 0.3 cos 2x`, `x_d(t) = sin 2πt` (T = 1 s).
//!
//! The plant is integrated by RK4 (2 steps per sample) with `u` held over the sample (ZOH) and
//! `d(t)` evaluated continuously; the controller runs at 10 kHz.
//!
//! `|∂φ/∂x| = |0.5 cos x − 0.6 sin 2x| ≤ 1.1 = p_φ`, so (11) holds with `p_φ = 1.1` and
//! `k_s1 = k + p_φ` satisfies (13) with `k = 5`.

use arrc_core::basis::Fourier;
use arrc_core::{
    ControlOutput, FirstOrderArc, FirstOrderArcParams, FirstOrderArrc, FirstOrderArrcParams,
    FirstOrderInput, Status,
};
use core::f64::consts::PI;
use nalgebra::SVector;

use crate::sim::rk4_scalar;

const TS: f64 = 1e-4;
const SAMPLES_PER_PERIOD: usize = 10_000;
const P_PHI: f64 = 1.1;
const K: f64 = 5.0;
const K_S1: f64 = K + P_PHI;
/// Harmonics of the ARC's Fourier basis, N = 2M + 1.
const M: usize = 6;
const NB: usize = 2 * M + 1;
const OMEGA: f64 = 2.0 * PI;
/// Bound of the non-periodic disturbance of part (a): |0.2 sin 7.3t + 0.1| ≤ 0.3.
const D_BOUND: f64 = 0.3;

fn phi(x: f64) -> f64 {
    0.5 * x.sin() + 0.3 * (2.0 * x).cos()
}

fn x_d(t: f64) -> f64 {
    (OMEGA * t).sin()
}

fn x_d_dot(t: f64) -> f64 {
    OMEGA * (OMEGA * t).cos()
}

fn d_nonperiodic(t: f64) -> f64 {
    0.2 * (7.3 * t).sin() + 0.1
}

/// Closes the loop for `samples` samples from `x(0) = x0`; returns `z_k = x(t_k) − x_d(t_k)`
/// at every sample (the value the controller saw).
fn run(
    mut ctrl: impl FnMut(&FirstOrderInput<f64>) -> ControlOutput<f64>,
    x0: f64,
    d: impl Fn(f64) -> f64,
    samples: usize,
) -> Vec<f64> {
    let mut x = x0;
    let mut z = Vec::with_capacity(samples);
    for k in 0..samples {
        let t = k as f64 * TS;
        let input = FirstOrderInput {
            t,
            x,
            x_d: x_d(t),
            x_d_dot: x_d_dot(t),
        };
        let out = ctrl(&input);
        assert_eq!(out.status, Status::Ok, "sample {k}");
        z.push(x - input.x_d);
        let u = out.u;
        let h = TS / 2.0;
        x = rk4_scalar(|tt, xx| phi(xx) + u + d(tt), t, x, h);
        x = rk4_scalar(|tt, xx| phi(xx) + u + d(tt), t + h, x, h);
    }
    z
}

/// The Fourier coefficients θ* of `φ_d(t) = φ(x_d(t))` by the trapezoidal rule (spectrally
/// accurate for a smooth periodic function) and the truncation residual
/// `max |φ_d − Φᵀθ*|` of the M-harmonic basis.
fn true_theta() -> (SVector<f64, NB>, f64) {
    let n = 4096;
    let mut th = SVector::<f64, NB>::zeros();
    for i in 0..n {
        let t = i as f64 / n as f64;
        let p = phi(x_d(t));
        th[0] += p / n as f64;
        for k in 1..=M {
            let a = k as f64 * OMEGA * t;
            th[2 * k - 1] += 2.0 * p * a.cos() / n as f64;
            th[2 * k] += 2.0 * p * a.sin() / n as f64;
        }
    }
    let mut resid = 0.0_f64;
    for i in 0..1000 {
        let t = i as f64 / 1000.0;
        let mut approx = th[0];
        for k in 1..=M {
            let a = k as f64 * OMEGA * t;
            approx += th[2 * k - 1] * a.cos() + th[2 * k] * a.sin();
        }
        resid = resid.max((approx - phi(x_d(t))).abs());
    }
    (th, resid)
}

/// Adaptation rate of the ARC. Not larger: with Γ/(2g) comparable to ω (g ≈ 100 /s the total
/// feedback gain) the estimate chases φ_d within the period instead of averaging over it, and
/// θ̂ converges much more slowly (Γ = 2000 leaves ~1e-3 after 4 periods; 400 gives 7e-5).
const GAMMA_ARC: f64 = 400.0;
/// Learning gain of the ARRC (per sample).
const GAMMA_ARRC: f64 = 200.0;

/// Truncation error of the basis, absorbed into `d_max` (it acts as a non-periodic term).
const TRUNCATION: f64 = 1e-3;

fn arc_params(gamma: f64) -> FirstOrderArcParams<f64, NB> {
    FirstOrderArcParams {
        k_s1: K_S1,
        epsilon: 1.0,
        d_max: D_BOUND + TRUNCATION,
        theta_min: SVector::repeat(-1.0),
        theta_max: SVector::repeat(1.0),
        theta_hat0: SVector::zeros(),
        gamma: SVector::repeat(gamma),
        h: None,
        ts: TS,
        ..Default::default()
    }
}

fn arrc_params(gamma: f64) -> FirstOrderArrcParams<f64> {
    FirstOrderArrcParams {
        k_s1: K_S1,
        epsilon: 0.02,
        gamma,
        phi_min: -1.0,
        phi_max: 1.0,
        phi_hat0: 0.0,
        d_max: D_BOUND,
        h: None,
        decimation: 1,
        ..Default::default()
    }
}

/// Checks (15) at every sample; returns the largest `|z|² / bound` over `t > 0` and over
/// `t ≥ 0.1 s` (after the transient, where the ε/k ball dominates the bound).
///
/// Sampling tolerance: (15) is proved for continuous-time control; with the input held over
/// `Ts` = 100 µs the sampled loop differs from it by O(gain·Ts) ≈ 1 % of the error per sample
/// (total feedback gain ≤ 300 /s here, so gain·Ts ≤ 0.03 and the first-order effect on |z|² of
/// the held input within one sample is below 1 %). We allow `|z|² ≤ 1.01 · bound`. At t = 0 the
/// bound is |z(0)|² itself, so right after the start the bound is nearly tight.
fn check_bound_15(z: &[f64], epsilon: f64, what: &str) -> (f64, f64) {
    let z0 = z[0];
    let (mut worst, mut worst_late) = (0.0_f64, 0.0_f64);
    for (k, &zk) in z.iter().enumerate() {
        let t = k as f64 * TS;
        let e = (-2.0 * K * t).exp();
        let bound = e * z0 * z0 + epsilon / K * (1.0 - e);
        assert!(
            zk * zk <= 1.01 * bound,
            "{what}: (15) violated at t = {t}: |z|² = {} > {bound}",
            zk * zk
        );
        if k > 0 {
            worst = worst.max(zk * zk / bound);
        }
        if t >= 0.1 {
            worst_late = worst_late.max(zk * zk / bound);
        }
    }
    (worst, worst_late)
}

fn max_abs(z: &[f64]) -> f64 {
    z.iter().fold(0.0_f64, |m, &v| m.max(v.abs()))
}

#[test]
fn true_phi_d_is_inside_the_bounds() {
    let (th, resid) = true_theta();
    println!(
        "first-order ARC: θ* = {:?}, truncation residual (m = {M}) = {resid:.2e}",
        th.as_slice()
    );
    assert!(th.iter().all(|v| v.abs() < 1.0), "θ* outside [−1, 1]");
    assert!(
        resid < TRUNCATION,
        "truncation {resid} exceeds the margin put into d_max"
    );
    // The ARRC bound |φ_d| ≤ 1 too.
    assert!((0..1000).all(|i| phi(x_d(i as f64 / 1000.0)).abs() < 1.0));
}

/// Theorem 2.1 A for the ARC (Theorem 3.1): with the bounded non-periodic d, (15) holds.
#[test]
fn arc_bound_15_with_nonperiodic_disturbance() {
    let p = arc_params(GAMMA_ARC);
    let mut c = FirstOrderArc::new(p, Fourier::<f64, NB>::new(OMEGA)).unwrap();
    let z = run(|i| c.step(i), 0.5, d_nonperiodic, 2 * SAMPLES_PER_PERIOD);
    let (worst, late) = check_bound_15(&z, p.epsilon, "ARC");
    let th = c.theta_hat();
    assert!(th.iter().all(|v| (-1.0..=1.0).contains(v)));
    println!(
        "first-order ARC (a): max |z|²/bound(15): {worst:.3e} over t > 0, {late:.3e} over t ≥ 0.1 s; max |z| over t ∈ [1.5, 2) s = {:.3e}",
        max_abs(&z[3 * SAMPLES_PER_PERIOD / 2..])
    );
}

/// Theorem 2.1 A for the ARRC.
#[test]
fn arrc_bound_15_with_nonperiodic_disturbance() {
    let p = arrc_params(GAMMA_ARRC);
    let mut c = FirstOrderArrc::new(p, vec![0.0_f64; SAMPLES_PER_PERIOD]).unwrap();
    let z = run(|i| c.step(i), 0.5, d_nonperiodic, 2 * SAMPLES_PER_PERIOD);
    let (worst, late) = check_bound_15(&z, p.epsilon, "ARRC");
    assert!(c.memory().values().iter().all(|v| (-1.0..=1.0).contains(v)));
    println!(
        "first-order ARRC (a): max |z|²/bound(15): {worst:.3e} over t > 0, {late:.3e} over t ≥ 0.1 s; max |z| over t ∈ [1.5, 2) s = {:.3e}",
        max_abs(&z[3 * SAMPLES_PER_PERIOD / 2..])
    );
}

/// Error over the steady part (t ∈ [0.2, 1) s) of one period without learning: the reference
/// the learning must beat.
fn steady_error_without_learning(z: &[f64]) -> f64 {
    max_abs(&z[SAMPLES_PER_PERIOD / 5..SAMPLES_PER_PERIOD])
}

/// Theorem 2.1 B for the ARC: with d = 0, asymptotic tracking. After 5 periods the error over
/// the last one is < 5 % of |z(0)| and < 10 % of what the same robust loop leaves without
/// adaptation (Γ = 0), so the adaptation, not the robust gain, does the work.
#[test]
fn arc_asymptotic_tracking_without_disturbance() {
    let z0 = 0.5;
    let periods = 5;
    let mut c = FirstOrderArc::new(arc_params(GAMMA_ARC), Fourier::<f64, NB>::new(OMEGA)).unwrap();
    let z = run(|i| c.step(i), z0, |_| 0.0, periods * SAMPLES_PER_PERIOD);
    let last = max_abs(&z[(periods - 1) * SAMPLES_PER_PERIOD..]);
    let mut off = FirstOrderArc::new(arc_params(0.0), Fourier::<f64, NB>::new(OMEGA)).unwrap();
    let z_off = run(|i| off.step(i), z0, |_| 0.0, SAMPLES_PER_PERIOD);
    let no_learning = steady_error_without_learning(&z_off);
    println!(
        "first-order ARC (b): max |z| over period {periods} = {last:.3e} = {:.3e}·|z(0)|; without adaptation {no_learning:.3e} (ratio {:.3e})",
        last / z0,
        last / no_learning
    );
    assert!(last < 0.05 * z0);
    assert!(last < 0.1 * no_learning);
    // The estimate approaches the true Fourier coefficients (the basis is persistently exciting).
    let (th_true, _) = true_theta();
    let err = (c.theta_hat() - th_true).amax();
    println!("first-order ARC (b): max |θ̂ − θ*| after {periods} periods = {err:.3e}");
    assert!(err < 0.02, "θ̂ = {}", c.theta_hat());
}

/// Theorem 2.1 B for the ARRC, over 10 periods. The error over the last period is < 5 % of
/// |z(0)| and < 10 % of the no-learning error; over t ∈ [0.2, 1) s of it, < 1 %. The early part
/// of each period keeps an echo of the initial transient (it saturated the slots of the first
/// milliseconds at ±1); that fast pattern is filtered by the loop before it reaches z, so it is
/// unlearned only slowly — z → 0 (Theorem 2.1 B) does not need φ̂_d → φ_d slot by slot.
#[test]
fn arrc_asymptotic_tracking_without_disturbance() {
    let z0 = 0.5;
    let periods = 10;
    let mut c =
        FirstOrderArrc::new(arrc_params(GAMMA_ARRC), vec![0.0_f64; SAMPLES_PER_PERIOD]).unwrap();
    let z = run(|i| c.step(i), z0, |_| 0.0, periods * SAMPLES_PER_PERIOD);
    let last_period = &z[(periods - 1) * SAMPLES_PER_PERIOD..];
    let last = max_abs(last_period);
    let last_steady = max_abs(&last_period[SAMPLES_PER_PERIOD / 5..]);
    // "Without learning": Γ → 0 (the law needs Γ > 0).
    let mut off =
        FirstOrderArrc::new(arrc_params(1e-12), vec![0.0_f64; SAMPLES_PER_PERIOD]).unwrap();
    let z_off = run(|i| off.step(i), z0, |_| 0.0, SAMPLES_PER_PERIOD);
    let no_learning = steady_error_without_learning(&z_off);
    println!(
        "first-order ARRC (b): max |z| over period {periods} = {last:.3e} = {:.3e}·|z(0)| ({last_steady:.3e} over t ∈ [0.2, 1) s); without learning {no_learning:.3e} (ratio {:.3e})",
        last / z0,
        last / no_learning
    );
    assert!(last < 0.05 * z0);
    assert!(last < 0.1 * no_learning);
    assert!(last_steady < 0.01 * no_learning);
}
