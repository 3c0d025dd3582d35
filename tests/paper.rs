//! The paper's section 4, claim by claim, on the simulated stage (docs/model.md § Scenarios).
//!
//! Each test runs the presets of `arrc-sim paper` and asserts what the paper claims where our
//! simulation reproduces it; where it does not, the test asserts what does hold instead and says
//! so (the README's "Reproducing the paper" lists both). Numbers are the metrics of
//! docs/model.md § Metrics.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use arrc_sim::{
    apply_override, run, ControllerKind, Hooks, Profile, RunOptions, RunResult, Scenario,
};
use ControllerKind::{Arc, Arrc, Dtrc, Pid};

fn sim(preset: &str, kind: ControllerKind, profile: Profile, set: &[(&str, i64)]) -> RunResult {
    let mut s = profile.apply(Scenario::preset(preset).unwrap());
    for &(k, v) in set {
        apply_override(&mut s, kind, k, toml::Value::Integer(v)).unwrap();
    }
    let r = run(&s, kind, &RunOptions::default(), Hooks::default()).unwrap();
    assert_eq!(r.held, 0);
    r
}

/// The trace's column `name`.
fn col<'a>(r: &'a RunResult, name: &str) -> &'a [f64] {
    r.trace.signal(name).unwrap()
}

fn um(x: f64) -> f64 {
    x * 1e6
}

/// max |e1| over `[t0, t1)`.
fn max_err(r: &RunResult, t0: f64, t1: f64) -> f64 {
    col(r, "t")
        .iter()
        .zip(col(r, "e1"))
        .filter(|(t, _)| **t >= t0 && **t < t1)
        .fold(0.0_f64, |m, (_, e)| m.max(e.abs()))
}

/// Figs 2-4: set-point regulation under d = 0.2 sin(200πt).
#[test]
fn regulation_dtrc_and_arc_remove_the_disturbance_arrc_does_not() {
    let p = Profile::Ideal;
    let pid = sim("regulation", Pid, p, &[]);
    let dtrc = sim("regulation", Dtrc, p, &[]);
    let arrc = sim("regulation", Arrc, p, &[]);
    let arc = sim("regulation", Arc, p, &[]);
    let f = |r: &RunResult| r.metrics.final_error;
    println!(
        "final um: pid {:.2} dtrc {:.2} arrc {:.2} arc {:.2}; transient um: dtrc {:.2} arrc {:.2} arc {:.2}; convergence s: dtrc {:.3} arc {:.3}",
        um(f(&pid)), um(f(&dtrc)), um(f(&arrc)), um(f(&arc)),
        um(dtrc.metrics.transient), um(arrc.metrics.transient), um(arc.metrics.transient),
        dtrc.metrics.convergence_time, arc.metrics.convergence_time
    );
    // Reproduced: DTRC and ARC leave a small fraction of what the baseline feedback leaves.
    assert!(f(&dtrc) < 0.25 * f(&pid));
    assert!(f(&arc) < 0.15 * f(&pid));
    // Reproduced: ARC has a smaller transient than DTRC and converges first.
    assert!(arc.metrics.transient < 0.6 * dtrc.metrics.transient);
    assert!(arc.metrics.convergence_time < dtrc.metrics.convergence_time);
    // Not reproduced: the point-to-point learning of ARRC diverges at high frequency on the
    // sampled loop (see README), so its final error exceeds the baseline's and its chattering
    // grows tenfold; its first-period transient is the smallest of the three (the update Γξ
    // acts at once, a stiffer feedback), not ARC's.
    assert!(f(&arrc) > f(&pid));
    let chat = |r: &RunResult, i: usize| r.metrics.per_period[i].rms_du;
    assert!(chat(&arrc, 29) > 10.0 * chat(&arrc, 0));
    assert!(arrc.metrics.transient < arc.metrics.transient);
}

/// Fig 5: tracking y_d = 0.05(1 − cos 2πt), no load, on the calibrated (paper) profile.
#[test]
fn tracking_arc_transient_convergence_and_final_error() {
    for p in [Profile::Paper, Profile::Ideal] {
        let arc = sim("tracking", Arc, p, &[]);
        let arrc = sim("tracking", Arrc, p, &[]);
        let per = |r: &RunResult| {
            r.metrics
                .per_period
                .iter()
                .map(|q| um(q.max_abs_e1))
                .collect::<Vec<_>>()
        };
        println!(
            "{:?}: ARC transient {:.2} final {:.2} conv {:.4}; ARRC per period {:.2?}",
            p,
            um(arc.metrics.transient),
            um(arc.metrics.final_error),
            arc.metrics.convergence_time,
            per(&arrc)
        );
        // Reproduced: transient < 20 µm, converged within the first period, final ≤ ARRC's.
        assert!(arc.metrics.transient < 20e-6);
        assert!(arc.metrics.convergence_time < 1.0);
        assert!(arc.metrics.final_error <= arrc.metrics.final_error);
        // Not reproduced: ARRC converging within two or three periods. What holds: its learning
        // works at first (period 1 better than period 0) and then the error grows again.
        let e = per(&arrc);
        assert!(e[1] < e[0]);
        assert!(e[4] > e[2]);
    }
    // The calibration of the paper profile: ARC's final error in the paper's 6-7 µm ± 50 %.
    let arc = sim("tracking", Arc, Profile::Paper, &[]);
    assert!((3e-6..=10.5e-6).contains(&arc.metrics.final_error));
}

/// Fig 6: with the 9.1 kg payload the tracking is almost the same as without load.
#[test]
fn payload_changes_the_final_error_little() {
    for p in [Profile::Paper, Profile::Ideal] {
        for kind in [Arc, Arrc] {
            let free = sim("tracking", kind, p, &[]).metrics.final_error;
            let load = sim("tracking-payload", kind, p, &[]).metrics.final_error;
            println!(
                "{p:?} {kind}: final no load {:.2} um, payload {:.2} um",
                um(free),
                um(load)
            );
            assert!(load <= 1.5 * free, "{p:?} {kind}");
        }
    }
}

/// Figs 7-8: a 0.5 V step at t = 4 s.
#[test]
fn step_disturbance_is_absorbed_by_the_arc_estimates_within_a_period() {
    let r = sim("tracking-step", Arc, Profile::Paper, &[]);
    let before = max_err(&r, 3.0, 4.0);
    let jump = max_err(&r, 4.0, 4.1);
    // Settling: the first time after which |e1| stays below twice the pre-step final error.
    let settle = col(&r, "t")
        .iter()
        .zip(col(&r, "e1"))
        .filter(|(t, _)| **t >= 4.0)
        .filter(|(_, e)| e.abs() >= 2.0 * before)
        .map(|(t, _)| *t)
        .fold(4.0_f64, f64::max);
    let idx = |t: f64| (t * 1e4).round() as usize;
    let theta_hat = r.trace.estimate().unwrap().1;
    let theta1 = |t: f64| theta_hat[idx(t) * 4];
    // u_a at the same phase of the reference one period before and after the step.
    let u_a = col(&r, "u_a");
    let du_a = u_a[idx(5.25)] - u_a[idx(3.25)];
    println!(
        "before {:.2} um, jump {:.2} um, settled {:.4} s after the step, theta1 {:.3} -> {:.3}",
        um(before),
        um(jump),
        settle - 4.0,
        theta1(3.99),
        theta1(5.0)
    );
    assert!(jump > 2.0 * before);
    assert!(settle - 4.0 < 1.0);
    // The estimates move to absorb the step: u_a = −Φᵀθ̂ changes by −0.5 V (it cancels +0.5 V),
    // mostly through the constant amplitude θ1.
    println!("u_a change over the step, same phase: {du_a:.3} V");
    assert!((du_a + 0.5).abs() < 0.1);
    assert!(theta1(5.0) - theta1(3.99) > 0.3);
    // The paper's "more than 50 µm": not reproduced, ARC adapts within milliseconds on our
    // plant; what the step would cost without adaptation is 0.5 V over the loop stiffness
    // (about 50 µm), which the frozen-Γ run shows.
    let frozen = {
        let mut s = Profile::Paper.apply(Scenario::preset("tracking-step").unwrap());
        let zeros = toml::Value::Array(vec![toml::Value::Float(0.0); 4]);
        apply_override(&mut s, Arc, "gamma", zeros).unwrap();
        run(&s, Arc, &RunOptions::default(), Hooks::default()).unwrap()
    };
    let frozen_jump = max_err(&frozen, 4.0, 4.5);
    println!("jump without adaptation {:.2} um", um(frozen_jump));
    assert!(frozen_jump > 40e-6);
    assert!(jump < frozen_jump);
}

/// The paper's central claim (the `noise` scenario, docs/model.md § Scenarios): point-to-point
/// learning chatters under measurement noise, smooth bases do not.
#[test]
fn noise_arrc_chatters_and_its_chattering_grows_arc_stays_flat() {
    let p = Profile::Ideal;
    let fast = sim("noise", Arrc, p, &[("decimation", 1)]);
    let slow = sim("noise", Arrc, p, &[("decimation", 4)]);
    let arc = sim("noise", Arc, p, &[]);
    let chat = |r: &RunResult, i: usize| r.metrics.per_period[i].rms_du;
    println!(
        "chattering mV per period: ARRC@10kHz {:.1?} ARRC@2.5kHz {:.1?} ARC {:.1?}",
        (0..5).map(|i| chat(&fast, i) * 1e3).collect::<Vec<_>>(),
        (0..5).map(|i| chat(&slow, i) * 1e3).collect::<Vec<_>>(),
        (0..5).map(|i| chat(&arc, i) * 1e3).collect::<Vec<_>>()
    );
    // Reproduced in the first period: ARRC@10kHz > ARRC@2.5kHz > ARC.
    assert!(chat(&fast, 0) > chat(&slow, 0));
    assert!(chat(&slow, 0) > chat(&arc, 0));
    // Reproduced: ARRC's chattering grows from the first to the fifth period, ARC's stays flat.
    assert!(chat(&fast, 4) > 1.5 * chat(&fast, 0));
    assert!(chat(&slow, 4) > 1.5 * chat(&slow, 0));
    assert!((chat(&arc, 4) / chat(&arc, 0) - 1.0).abs() < 0.2);
    // Not reproduced: the slower learning rate lessening the chattering over the whole run; the
    // 4-sample hold adds phase lag and its chattering grows faster (README).
    assert!(slow.metrics.chattering > fast.metrics.chattering);
}

/// Theorems 2.1 and 3.1 on the first-order system (1): bound (15) in general, z → 0 when d = 0.
#[test]
fn first_order_bound_15_and_convergence() {
    // k of (13): k_s1 − p_φ with p_φ = max |φ'(x)| = 0.5 + 2·0.3 for φ = 0.5 sin x + 0.3 cos 2x.
    let (k_s1, eps) = (20.0, 0.05);
    let k = k_s1 - 1.1;
    for kind in [Arc, Arrc] {
        for with_d in [false, true] {
            let mut s = Scenario::preset("first-order").unwrap();
            s.first_order.initial_state = 0.05;
            if with_d {
                // Bounded, not periodic with T: |d| ≤ 0.4 < d_max = 1.
                s.disturbances = vec![arrc_sim::Disturbance::Sine {
                    amplitude: 0.3,
                    frequency_hz: 2.7,
                    phase: 0.0,
                }];
                s.disturbances.push(arrc_sim::Disturbance::Step {
                    amplitude: 0.1,
                    time: 2.0,
                });
            }
            let r = run(&s, kind, &RunOptions::default(), Hooks::default()).unwrap();
            let z0 = col(&r, "e1")[0];
            let mut worst_ratio = 0.0_f64;
            for (&t, &z) in col(&r, "t").iter().zip(col(&r, "e1")) {
                let bound = (-2.0 * k * t).exp() * z0 * z0 + eps / k * (1.0 - (-2.0 * k * t).exp());
                worst_ratio = worst_ratio.max(z * z / bound);
            }
            let first = max_err(&r, 0.0, 1.0);
            let last = max_err(&r, 9.0, 10.0);
            println!(
                "{kind} d={with_d}: max |z|²/bound {worst_ratio:.3e}, last/first period {:.3e}",
                last / first
            );
            // (15) holds at every sample (1 % for the zero-order hold of a 10 kHz loop).
            assert!(worst_ratio <= 1.01, "{kind} d={with_d}");
            if !with_d {
                assert!(last < 0.05 * first, "{kind}: z does not decay");
            }
        }
    }
}

/// Why ARRC does not converge on our stage (README): the phase lag of the sampled loop. With a
/// 1-sample velocity difference, no quantisation and full-rate learning, the per-period growth
/// of its chattering almost stops; with the defaults it is several-fold.
#[test]
fn arrc_growth_comes_from_the_loop_lag() {
    let run8 = |set: &[(&str, i64)]| {
        let mut s = Scenario::preset("tracking").unwrap();
        s.duration_s = 8.0;
        for &(k, v) in set {
            apply_override(&mut s, Arrc, k, toml::Value::Integer(v)).unwrap();
        }
        run(&s, Arrc, &RunOptions::default(), Hooks::default()).unwrap()
    };
    let low_lag = run8(&[
        ("decimation", 1),
        ("sensors.velocity_window", 1),
        ("sensors.resolution", 0),
    ]);
    let default = run8(&[]);
    let growth = |r: &RunResult| r.metrics.per_period[7].rms_du / r.metrics.per_period[0].rms_du;
    let err = |r: &RunResult, i: usize| um(r.metrics.per_period[i].max_abs_e1);
    println!(
        "chattering growth over 8 periods: low lag {:.2}x, defaults {:.2}x; low-lag error per period {:.3?} um",
        growth(&low_lag),
        growth(&default),
        (0..8).map(|i| err(&low_lag, i)).collect::<Vec<_>>()
    );
    assert!(growth(&low_lag) < 4.0);
    assert!(growth(&default) > 8.0);
    assert!(err(&low_lag, 5) < 1.0);
    assert!(err(&default, 7) > 3.0 * err(&low_lag, 7));
}
