//! DTRC (53) in its baseline loop on the nominal plant `M ÿ = u + d − B ẏ` (M = 0.025, B = 0.1),
//! Ts = 100 µs, N = 100, against the baseline alone; and how close the baseline's nominal
//! closed loop is to the model B/A that Gr inverts.

use arrc_core::{Baseline, BaselineParams, Dtrc, DtrcLoop, DtrcParams, MotorInput, Status};
use core::f64::consts::PI;

use crate::sim::Motor;

const TS: f64 = 1e-4;
const N: usize = 100;
const PAPER_A: [f64; 3] = [1.0, -1.96, 0.9608];
const PAPER_B: [f64; 2] = [0.0151, -0.01431];

/// 0.2 sin(200πt) V at the plant input: period 10 ms = N samples.
fn d(t: f64) -> f64 {
    0.2 * (200.0 * PI * t).sin()
}

fn regulation_input(t: f64, plant: &Motor) -> MotorInput<f64> {
    MotorInput {
        t,
        y: plant.y,
        v: plant.v,
        y_d: 0.0,
        v_d: 0.0,
        a_d: 0.0,
    }
}

/// Runs `periods` periods of set-point regulation at 0 and returns `|y|` at every sample.
fn regulate(mut ctrl: impl FnMut(&MotorInput<f64>) -> f64, periods: usize) -> Vec<f64> {
    let mut plant = Motor::paper();
    let mut err = Vec::with_capacity(periods * N);
    for k in 0..periods * N {
        let t = k as f64 * TS;
        let u = ctrl(&regulation_input(t, &plant));
        err.push(plant.y.abs());
        plant.advance(u, d, t, TS, 4);
    }
    err
}

fn max_over_last_period(e: &[f64]) -> f64 {
    e[e.len() - N..].iter().fold(0.0_f64, |m, &v| m.max(v))
}

#[test]
fn dtrc_rejects_the_periodic_disturbance_the_baseline_leaves() {
    let periods = 30;
    let mut dl = DtrcLoop::new(
        BaselineParams::default(),
        DtrcParams::default(),
        [0.0_f64; N],
    )
    .unwrap();
    assert_eq!(dl.dtrc().period(), N);
    let e_dtrc = regulate(
        |i| {
            let o = dl.step(i);
            assert_eq!(o.status, Status::Ok);
            o.u
        },
        periods,
    );
    let mut bl = Baseline::new(BaselineParams::default()).unwrap();
    let e_base = regulate(
        |i| {
            let o = bl.step(i);
            assert_eq!(o.status, Status::Ok);
            o.u
        },
        periods,
    );
    let (r_dtrc, r_base) = (max_over_last_period(&e_dtrc), max_over_last_period(&e_base));
    let first = e_dtrc[..N].iter().fold(0.0_f64, |m, &v| m.max(v));
    println!(
        "DTRC: max |y| over period 30: DTRC loop {r_dtrc:.3e} m, baseline alone {r_base:.3e} m, ratio {:.3e} (DTRC period 1: {first:.3e} m)",
        r_dtrc / r_base
    );
    assert!(
        r_base > 1e-6,
        "the disturbance must be visible without DTRC"
    );
    assert!(r_dtrc < 0.1 * r_base, "residual ratio {}", r_dtrc / r_base);
    // The error decreases period after period (learning, not just a different gain).
    let p10 = e_dtrc[9 * N..10 * N].iter().fold(0.0_f64, |m, &v| m.max(v));
    assert!(r_dtrc < p10, "period 30 {r_dtrc} not below period 10 {p10}");
}

#[test]
fn baseline_default_is_the_matched_design() {
    let m = BaselineParams::matched(PAPER_A, PAPER_B, 0.025, 0.1, TS).unwrap();
    let d = BaselineParams::<f64>::default();
    for (name, a, b) in [
        ("kp", d.kp, m.kp),
        ("kd", d.kd, m.kd),
        ("kd_ref", d.kd_ref, m.kd_ref),
        ("ki", d.ki, m.ki),
        ("ts", d.ts, m.ts),
    ] {
        assert!(
            (a - b).abs() <= 1e-9 * b.abs(),
            "{name}: default {a} vs matched {b}"
        );
    }
    assert_eq!(d.integral_limit, m.integral_limit);
}

/// The closed loop of the baseline on the ZOH-sampled plant, `r` → `y`, with
/// `ṙ = (r_k − r_{k−1})/Ts` as `DtrcLoop` feeds it.
fn baseline_step_response(p: &BaselineParams<f64>, r: f64, samples: usize) -> Vec<f64> {
    let mut bl = Baseline::new(*p).unwrap();
    let mut plant = Motor::paper();
    let mut r_prev = 0.0;
    let mut y = Vec::with_capacity(samples);
    for k in 0..samples {
        let t = k as f64 * TS;
        let rk = if k >= 1 { r } else { 0.0 };
        let o = bl.step_reference(plant.y, plant.v, rk, (rk - r_prev) / TS);
        r_prev = rk;
        y.push(plant.y);
        plant.advance(o.u, |_| 0.0, t, TS, 4);
    }
    y
}

/// `y = B(q⁻¹)/A(q⁻¹) r` by its difference equation.
fn model_step_response(r: f64, samples: usize) -> Vec<f64> {
    let [_, a1, a2] = PAPER_A;
    let [b1, b2] = PAPER_B;
    let rk = |k: isize| if k >= 1 { r } else { 0.0 };
    let mut y = vec![0.0_f64; samples];
    for k in 0..samples {
        let ki = k as isize;
        let y1 = if k >= 1 { y[k - 1] } else { 0.0 };
        let y2 = if k >= 2 { y[k - 2] } else { 0.0 };
        y[k] = -a1 * y1 - a2 * y2 + b1 * rk(ki - 1) + b2 * rk(ki - 2);
    }
    y
}

/// Step response of the nominal baseline loop against B/A; threshold 0.1 of the step.
///
/// Why 0.1: B/A is only a model for the DTRC's inverse, and its static gain is
/// B(1)/A(1) = 0.00079/0.0008 = 0.9875 against the PD loop's exact 1, so 1.25 % of the step is
/// a floor no design can remove; the PD matches the poles and zero by s = ln z / Ts, so the
/// remaining transient difference comes from the ZOH, not from the design. What DTRC really
/// needs is the frequency-domain condition checked in `baseline_frequency_response_vs_model`.
#[test]
fn baseline_step_response_is_close_to_b_over_a() {
    let step = 1e-3;
    let n = 2000;
    let y_loop = baseline_step_response(&BaselineParams::default(), step, n);
    let y_model = model_step_response(step, n);
    let worst = y_loop
        .iter()
        .zip(&y_model)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0_f64, f64::max)
        / step;
    println!(
        "baseline vs B/A: max |y_loop − y_model| / step = {worst:.4} (final values {:.5}, {:.5} of the step)",
        y_loop[n - 1] / step,
        y_model[n - 1] / step
    );
    assert!(worst < 0.025, "normalised step difference {worst}");
    assert!(
        (y_loop[n - 1] / step - 1.0).abs() < 1e-3,
        "the PD loop has unit static gain"
    );
}

/// Complex numbers, just enough for two transfer functions.
#[derive(Debug, Clone, Copy)]
struct C(f64, f64);

impl C {
    fn add(self, o: C) -> C {
        C(self.0 + o.0, self.1 + o.1)
    }
    fn sub(self, o: C) -> C {
        C(self.0 - o.0, self.1 - o.1)
    }
    fn mul(self, o: C) -> C {
        C(self.0 * o.0 - self.1 * o.1, self.0 * o.1 + self.1 * o.0)
    }
    fn div(self, o: C) -> C {
        let n = o.0 * o.0 + o.1 * o.1;
        C(
            (self.0 * o.0 + self.1 * o.1) / n,
            (self.1 * o.0 - self.0 * o.1) / n,
        )
    }
    fn scale(self, s: f64) -> C {
        C(self.0 * s, self.1 * s)
    }
    fn abs(self) -> f64 {
        self.0.hypot(self.1)
    }
    fn expj(w: f64) -> C {
        C(w.cos(), w.sin())
    }
}

/// `H(z)` of the sampled baseline loop, `r → y`: exact ZOH discretisation of the plant
/// (`x⁺ = F x + G u`), the controller `u = kp (r − y) + kd_ref (1 − z⁻¹) r / Ts − kd v`.
fn loop_frequency_response(p: &BaselineParams<f64>, w: f64) -> C {
    let (m, b, ts) = (0.025, 0.1, TS);
    let a = b / m;
    let e = (-a * ts).exp();
    // F = [[1, (1−e)/a], [0, e]], G = [(ts − (1−e)/a)/b, (1−e)/b].
    let (f12, f22) = ((1.0 - e) / a, e);
    let (g1, g2) = ((ts - (1.0 - e) / a) / b, (1.0 - e) / b);
    // Closed loop: x⁺ = (F − G K) x + G r_eff, K = [kp, kd], r_eff = (kp + kd_ref (1 − z⁻¹)/Ts) r.
    let (c11, c12) = (1.0 - g1 * p.kp, f12 - g1 * p.kd);
    let (c21, c22) = (-g2 * p.kp, f22 - g2 * p.kd);
    let z = C::expj(w);
    let zi = C::expj(-w);
    // y = [1 0] (zI − Acl)⁻¹ G r_eff; (zI − Acl)⁻¹ = adj / det.
    let m11 = z.sub(C(c11, 0.0));
    let m12 = C(-c12, 0.0);
    let m21 = C(-c21, 0.0);
    let m22 = z.sub(C(c22, 0.0));
    let det = m11.mul(m22).sub(m12.mul(m21));
    // first row of adj = [m22, −m12]
    let num = m22.scale(g1).sub(m12.scale(g2));
    let r_eff = C(p.kp, 0.0).add(C(1.0, 0.0).sub(zi).scale(p.kd_ref / ts));
    num.div(det).mul(r_eff)
}

fn model_frequency_response(w: f64) -> C {
    let zi = C::expj(-w);
    let zi2 = C::expj(-2.0 * w);
    let bq = zi.scale(PAPER_B[0]).add(zi2.scale(PAPER_B[1]));
    let aq = C(PAPER_A[0], 0.0)
        .add(zi.scale(PAPER_A[1]))
        .add(zi2.scale(PAPER_A[2]));
    bq.div(aq)
}

/// Frequency responses, 0 to Nyquist. The prototype repetitive controller with Q converges
/// when `|Q(e^{jω}) (1 − k_r H(e^{jω}) A/B(e^{jω}))| < 1` at every ω (Tomizuka et al.), H the
/// loop it plugs into; this is asserted, with the relative model error |H/(B/A) − 1| printed.
#[test]
fn baseline_frequency_response_vs_model() {
    let p = BaselineParams::default();
    // The analytic H against the simulated loop at DC (a sanity check of the formula).
    assert!((loop_frequency_response(&p, 1e-9).abs() - 1.0).abs() < 1e-6);
    let (mut worst_rel, mut worst_rel_w, mut worst_rc) = (0.0_f64, 0.0, 0.0_f64);
    let mut at_100hz = 0.0;
    let q = DtrcParams::<f64>::default().q;
    for i in 1..=5000 {
        let w = PI * i as f64 / 5000.0; // rad/sample
        let h = loop_frequency_response(&p, w);
        let g = model_frequency_response(w);
        let rel = h.div(g).sub(C(1.0, 0.0)).abs();
        if rel > worst_rel {
            worst_rel = rel;
            worst_rel_w = w;
        }
        let qw = q[1] + (q[0] + q[2]) * w.cos(); // zero-phase Q, real
        let rc = (qw * C(1.0, 0.0).sub(h.div(g)).abs()).abs();
        worst_rc = worst_rc.max(rc);
        if i == 100 {
            // ω = π/50 rad/sample = 100 Hz at 10 kHz.
            at_100hz = rel;
        }
    }
    println!(
        "baseline vs B/A frequency response: |H/(B/A) − 1| = {at_100hz:.4} at 100 Hz, max {worst_rel:.4} at {:.0} Hz; max |Q(1 − H·A/B)| = {worst_rc:.4}",
        worst_rel_w / (2.0 * PI * TS)
    );
    assert!(at_100hz < 0.06);
    assert!(
        worst_rc < 0.45,
        "DTRC convergence condition violated: {worst_rc}"
    );
}

/// `Dtrc` realises (53): its output equals the one of the difference equation
/// `(1 − Q q⁻ᴺ) B u_r = q⁻ᴺ A Q e`, solved here directly for `u_r(m)`:
/// `b1 u(m) = −b2 u(m−1) + Σ q_j [(B u)(n_j) + (A e)(n_j)]`, `n = m+2−N, m+1−N, m−N`.
#[test]
fn dtrc_matches_its_transfer_function() {
    for n_per in [3_usize, 5, 100] {
        let p = DtrcParams::<f64> {
            k_r: 1.0,
            ..DtrcParams::default()
        };
        let mut f = Dtrc::new(p, vec![0.0; n_per]).unwrap();
        let len = 6 * n_per + 20;
        // Deterministic pseudo-random error sequence.
        let mut state = 0x2545_f491_u64;
        let e: Vec<f64> = (0..len)
            .map(|_| {
                state = state
                    .wrapping_mul(6_364_136_223_846_793_005)
                    .wrapping_add(1_442_695_040_888_963_407);
                ((state >> 11) as f64 / (1u64 << 53) as f64) - 0.5
            })
            .collect();
        let [_, a1, a2] = p.a;
        let [b1, b2] = p.b;
        let at = |v: &[f64], i: isize| {
            if i >= 0 && (i as usize) < v.len() {
                v[i as usize]
            } else {
                0.0
            }
        };
        let mut u = vec![0.0_f64; len];
        for m in 0..len {
            let mi = m as isize;
            let np = n_per as isize;
            let bu = |u: &[f64], n: isize| b1 * at(u, n - 1) + b2 * at(u, n - 2);
            let ae = |n: isize| at(&e, n) + a1 * at(&e, n - 1) + a2 * at(&e, n - 2);
            let mut rhs = -b2 * at(&u, mi - 1);
            for (qc, n) in [
                (p.q[0], mi + 2 - np),
                (p.q[1], mi + 1 - np),
                (p.q[2], mi - np),
            ] {
                rhs += qc * (bu(&u, n) + ae(n));
            }
            u[m] = rhs / b1;
        }
        let scale = u.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        for (k, (&ek, &uk)) in e.iter().zip(&u).enumerate() {
            let got = f.step(ek);
            assert!(
                (got - uk).abs() <= 1e-9 * scale.max(1.0),
                "N = {n_per}, k = {k}: {got} vs {uk}"
            );
        }
        assert!(scale > 1.0, "the comparison must see a non-trivial output");
    }
}
