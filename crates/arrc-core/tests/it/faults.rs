//! Faults on the closed loop (issue 13): the output limit `u_max` and the learning guard.
//!
//! The tracking task of (51) (T = 1 s, 10 kHz) on the test motor with a periodic disturbance
//! (friction on the desired velocity and a force ripple). A fault is injected into the
//! measurement: a 1 mm glitch of `y` for one sample, 10 ms of NaN dropout, or `y = 1e300`.
//! Run `cargo test -p arrc-core --test it faults -- --nocapture` to read the numbers.

use arrc_core::basis::motor_regressor;
use arrc_core::{
    Arc, ArcParams, Arrc, ArrcParams, BaselineParams, DtrcLoop, DtrcParams, MotorInput, Status,
};
use core::f64::consts::PI;

use crate::sim::Motor;

const TS: f64 = 1e-4;
/// Samples per period of the tracking task (T = 1 s).
const P: usize = 10_000;

fn reference(t: f64) -> (f64, f64, f64) {
    let w = 2.0 * PI;
    (
        0.05 * (1.0 - (w * t).cos()),
        0.05 * w * (w * t).sin(),
        0.05 * w * w * (w * t).cos(),
    )
}

/// Periodic disturbance (V): Coulomb friction on the desired velocity and a force ripple.
fn d(t: f64) -> f64 {
    let (_, v_d, _) = reference(t);
    -0.1 * (v_d / 1e-3).tanh() + 0.1 * (2.0 * PI * t).sin()
}

/// What a sensor fault does to the measurement of sample `k`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Fault {
    None,
    /// `y` offset by `offset` m for one sample at `k0`.
    Glitch {
        k0: usize,
        offset: f64,
    },
    /// `y`, `v` NaN for `len` samples from `k0`.
    Dropout {
        k0: usize,
        len: usize,
    },
    /// `y = value` for one sample at `k0`.
    Outlier {
        k0: usize,
        value: f64,
    },
}

pub struct Run {
    /// |e1| of every sample (true position).
    pub err: Vec<f64>,
    pub u: Vec<f64>,
    pub max_u: f64,
    /// The estimates were inside their bounds after every sample.
    pub estimates_ok: bool,
    /// Largest |estimate| seen (θ̂, φ̂_d or DTRC's memory).
    pub max_estimate: f64,
}

/// One controller under test: `step` returns `(u, status, estimates inside bounds, largest
/// |estimate|)`.
type Ctrl = Box<dyn FnMut(&MotorInput<f64>) -> (f64, Status, bool, f64)>;

/// A tracking run of `periods` periods with `fault` in the measurement.
fn track(mut ctrl: Ctrl, periods: usize, fault: Fault) -> Run {
    let mut plant = Motor::paper();
    let n = periods * P;
    let mut run = Run {
        err: Vec::with_capacity(n),
        u: Vec::with_capacity(n),
        max_u: 0.0,
        estimates_ok: true,
        max_estimate: 0.0,
    };
    for k in 0..n {
        let t = k as f64 * TS;
        let (y_d, v_d, a_d) = reference(t);
        let (mut y, mut v) = (plant.y, plant.v);
        match fault {
            Fault::Glitch { k0, offset } if k == k0 => y += offset,
            Fault::Dropout { k0, len } if (k0..k0 + len).contains(&k) => {
                y = f64::NAN;
                v = f64::NAN;
            }
            Fault::Outlier { k0, value } if k == k0 => y = value,
            _ => {}
        }
        let (u, _status, ok, est) = ctrl(&MotorInput {
            t,
            y,
            v,
            y_d,
            v_d,
            a_d,
        });
        run.estimates_ok &= ok;
        run.max_estimate = run.max_estimate.max(est);
        run.max_u = run.max_u.max(u.abs());
        run.err.push((plant.y - y_d).abs());
        run.u.push(u);
        plant.advance(u, d, t, TS, 2);
    }
    run
}

fn max_abs(x: &[f64]) -> f64 {
    x.iter().fold(0.0_f64, |m, &v| m.max(v.abs()))
}

fn rms(x: &[f64]) -> f64 {
    (x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt()
}

const U_MAX: f64 = 10.0;

fn arc(u_max: Option<f64>) -> Ctrl {
    let p = ArcParams {
        u_max,
        ..ArcParams::default()
    };
    let mut c = Arc::new(p, motor_regressor(2.0 * PI)).unwrap();
    Box::new(move |i| {
        let o = c.step(i);
        let th = c.theta_hat();
        let ok = (0..4).all(|j| th[j] >= p.theta_min[j] && th[j] <= p.theta_max[j]);
        (o.u, o.status, ok, th.amax())
    })
}

fn arrc(u_max: Option<f64>, outlier_ratio: Option<f64>) -> Ctrl {
    let p = ArrcParams {
        u_max,
        outlier_ratio,
        ..ArrcParams::default()
    };
    let mut c = Arrc::new(p, vec![0.0; P / p.decimation]).unwrap();
    Box::new(move |i| {
        let o = c.step(i);
        let m = c.memory().values();
        let ok = m.iter().all(|&v| v >= p.phi_min && v <= p.phi_max);
        (o.u, o.status, ok, max_abs(m))
    })
}

fn dtrc(u_max: Option<f64>, outlier_ratio: Option<f64>) -> Ctrl {
    let p = DtrcParams {
        u_max,
        outlier_ratio,
        ..DtrcParams::default()
    };
    let mut c = DtrcLoop::new(BaselineParams::default(), p, vec![0.0; P]).unwrap();
    Box::new(move |i| {
        let o = c.step(i);
        let h = c.dtrc().history();
        (o.u, o.status, h.iter().all(|v| v.is_finite()), max_abs(h))
    })
}

/// The fault starts in period 3 (t = 3.5 s), after the learning has settled.
const K0: usize = 35_000;
const PERIODS: usize = 6;

/// After a 1 mm glitch of one sample and after 10 ms of dropout, ARC, ARRC and DTRC with
/// `u_max = 10 V` (and so the default learning guard) keep their estimates in bounds, never
/// output more than 10 V, and one period after the fault their worst error over a period is
/// within 2× the worst of the period before the fault.
#[test]
fn glitch_and_dropout_recover_within_one_period() {
    let faults = [
        (
            "glitch 1 mm",
            Fault::Glitch {
                k0: K0,
                offset: 1e-3,
            },
            1,
        ),
        ("dropout 10 ms", Fault::Dropout { k0: K0, len: 100 }, 100),
    ];
    println!("max |e1| (um) over one period: before the fault, during, one period after");
    for (name, make) in [
        ("ARC", (|| arc(Some(U_MAX))) as fn() -> Ctrl),
        ("ARRC", || arrc(Some(U_MAX), None)),
        ("DTRC", || dtrc(Some(U_MAX), None)),
    ] {
        let clean = track(make(), PERIODS, Fault::None);
        for (fault_name, fault, len) in faults {
            let r = track(make(), PERIODS, fault);
            let before = max_abs(&r.err[K0 - P..K0]);
            let during = max_abs(&r.err[K0..K0 + P]);
            let after = max_abs(&r.err[K0 + len + P..K0 + len + 2 * P]);
            let clean_after = max_abs(&clean.err[K0 + len + P..K0 + len + 2 * P]);
            println!(
                "{name:5} {fault_name:14} {:9.4} {:9.4} {:9.4}   (no fault: {:.4}); max |u| {:.2} V",
                before * 1e6,
                during * 1e6,
                after * 1e6,
                clean_after * 1e6,
                r.max_u
            );
            assert!(
                r.estimates_ok,
                "{name} {fault_name}: an estimate left its bounds"
            );
            assert!(
                r.max_estimate <= 2.0 * clean.max_estimate,
                "{name} {fault_name}: largest estimate {} vs {} without the fault",
                r.max_estimate,
                clean.max_estimate
            );
            assert!(r.max_u <= U_MAX, "{name} {fault_name}: |u| = {}", r.max_u);
            assert!(
                during > 4.0 * before,
                "{name} {fault_name}: the fault must show"
            );
            assert!(
                after <= 2.0 * before,
                "{name} {fault_name}: {after:e} one period after vs {before:e} before"
            );
        }
    }
}

/// The paper's laws have no guard: the same 1 mm glitch is learned by ARRC and DTRC and
/// replayed period after period (what the guard prevents; the test above would fail).
#[test]
fn without_the_guard_a_glitch_is_learned() {
    let fault = Fault::Glitch {
        k0: K0,
        offset: 1e-3,
    };
    for (name, c) in [
        ("ARRC", arrc(Some(U_MAX), Some(1e30))),
        ("DTRC", dtrc(Some(U_MAX), Some(1e30))),
    ] {
        let r = track(c, PERIODS, fault);
        let before = max_abs(&r.err[K0 - P..K0]);
        let after = max_abs(&r.err[K0 + 1 + P..K0 + 1 + 2 * P]);
        println!(
            "{name} without the guard: {:.3} um before, {:.3} um one period after",
            before * 1e6,
            after * 1e6
        );
        assert!(after > 5.0 * before, "{name}: {after:e} vs {before:e}");
    }
}

/// A DTRC loop with `u_max = 10 V` fed one `y = 1e300` sample never outputs more than 10 V,
/// and one period later its output is that of the run without the outlier (RMS within 2×);
/// so does the paper's filter (no limit, no guard): a reading beyond `MAX_SIGNAL` is held like
/// a non-finite one, never learned.
#[test]
fn dtrc_outlier_1e300_is_not_learned() {
    let fault = Fault::Outlier {
        k0: K0,
        value: 1e300,
    };
    let window = K0 + 1 + P..K0 + 1 + 2 * P;
    let clean = track(dtrc(Some(U_MAX), None), PERIODS, Fault::None);
    let r = track(dtrc(Some(U_MAX), None), PERIODS, fault);
    let (a, b) = (rms(&r.u[window.clone()]), rms(&clean.u[window.clone()]));
    println!(
        "DTRC, y = 1e300 once: max |u| {:.2} V; RMS u one period later {a:.4} V vs {b:.4} V without it",
        r.max_u
    );
    assert!(r.max_u <= U_MAX, "|u| = {}", r.max_u);
    assert!(r.u.iter().all(|u| u.is_finite()));
    assert!(a <= 2.0 * b && b <= 2.0 * a, "RMS {a} vs {b}");
    let paper = track(dtrc(None, None), PERIODS, fault);
    let p = rms(&paper.u[window]);
    println!("the paper's DTRC: RMS u one period later {p:e} V");
    assert!(paper.u.iter().all(|u| u.is_finite() && u.abs() < 1e3));
    let clean = track(dtrc(None, None), PERIODS, Fault::None);
    let c = rms(&clean.u[K0 + 1 + P..K0 + 1 + 2 * P]);
    assert!(
        p <= 2.0 * c && c <= 2.0 * p,
        "the unguarded filter learned it: {p} vs {c}"
    );
}

/// On a fault-free run the limit (never reached here) and the guard change nothing: the
/// outputs are bit-identical to the paper's laws, and learning never pauses.
#[test]
fn limit_and_guard_leave_a_fault_free_run_unchanged() {
    for (name, limited, paper) in [
        ("ARC", arc(Some(U_MAX)), arc(None)),
        ("ARRC", arrc(Some(U_MAX), None), arrc(None, None)),
        ("DTRC", dtrc(Some(U_MAX), None), dtrc(None, None)),
    ] {
        let (a, b) = (track(limited, 4, Fault::None), track(paper, 4, Fault::None));
        assert!(a.max_u < U_MAX);
        let same =
            a.u.iter()
                .zip(&b.u)
                .all(|(x, y)| x.to_bits() == y.to_bits());
        assert!(same, "{name}: the limited run differs from the paper's law");
    }
}

/// A large error saturates every controller: `u = ±u_max`, status `Saturated`, the parts as
/// the unlimited law computes them (so `u` is not their sum), and the estimates updated
/// exactly as without the limit.
#[test]
fn saturation_clamps_u_and_keeps_the_parts() {
    use arrc_core::basis::Fourier;
    use arrc_core::{
        Baseline, ControlOutput, FirstOrderArc, FirstOrderArcParams, FirstOrderArrc,
        FirstOrderArrcParams, FirstOrderInput,
    };
    let input = MotorInput {
        t: 0.1,
        y: 2e-3,
        v: 0.0,
        y_d: 0.0,
        v_d: 0.0,
        a_d: 0.0,
    };
    let fo_input = FirstOrderInput {
        t: 0.1,
        x: 0.5,
        x_d: 0.0,
        x_d_dot: 0.0,
    };
    let lim = 0.5;
    fn same_parts(a: &ControlOutput<f64>, b: &ControlOutput<f64>, lim: f64) {
        assert_eq!(b.status, Status::Ok);
        assert_eq!(a.status, Status::Saturated);
        assert_eq!(a.u, -lim, "{a:?}");
        assert_eq!((a.u_a, a.u_s1, a.u_s2, a.xi), (b.u_a, b.u_s1, b.u_s2, b.xi));
        assert!(b.u < -lim && (a.u_a + a.u_s1 + a.u_s2) == b.u);
    }

    let mk = |u_max| {
        let p = ArcParams {
            u_max,
            ..ArcParams::default()
        };
        Arc::new(p, motor_regressor(2.0 * PI)).unwrap()
    };
    let (mut a, mut b) = (mk(Some(lim)), mk(None));
    same_parts(&a.step(&input), &b.step(&input), lim);
    assert_eq!(a.theta_hat(), b.theta_hat());

    let mk = |u_max| {
        let p = FirstOrderArcParams::<f64, 3> {
            u_max,
            ..Default::default()
        };
        FirstOrderArc::new(p, Fourier::new(2.0 * PI)).unwrap()
    };
    let (mut a, mut b) = (mk(Some(lim)), mk(None));
    same_parts(&a.step(&fo_input), &b.step(&fo_input), lim);
    assert_eq!(a.theta_hat(), b.theta_hat());

    let mk = |u_max| {
        let p = ArrcParams {
            u_max,
            ..ArrcParams::default()
        };
        Arrc::new(p, [0.0; 8]).unwrap()
    };
    let (mut a, mut b) = (mk(Some(lim)), mk(None));
    same_parts(&a.step(&input), &b.step(&input), lim);
    assert_eq!(a.memory().values(), b.memory().values());

    let mk = |u_max| {
        let p = FirstOrderArrcParams {
            u_max,
            ..Default::default()
        };
        FirstOrderArrc::new(p, [0.0; 8]).unwrap()
    };
    let (mut a, mut b) = (mk(Some(lim)), mk(None));
    same_parts(&a.step(&fo_input), &b.step(&fo_input), lim);
    assert_eq!(a.memory().values(), b.memory().values());

    let mk = |u_max| {
        Baseline::new(BaselineParams {
            u_max,
            ..BaselineParams::default()
        })
        .unwrap()
    };
    let (a, b) = (mk(Some(lim)).step(&input), mk(None).step(&input));
    assert_eq!((a.status, b.status), (Status::Saturated, Status::Ok));
    assert_eq!((a.u, a.u_p, a.u_i, a.u_d), (-lim, b.u_p, b.u_i, b.u_d));

    // The loop's limit is the smaller of the DTRC's and the baseline's.
    for (dl, bl) in [(Some(lim), None), (None, Some(lim)), (Some(lim), Some(2.0))] {
        let mut l = DtrcLoop::new(
            BaselineParams {
                u_max: bl,
                ..BaselineParams::default()
            },
            DtrcParams {
                u_max: dl,
                ..DtrcParams::default()
            },
            [0.0; 10],
        )
        .unwrap();
        assert_eq!(l.u_max(), Some(lim));
        let o = l.step(&input);
        assert_eq!((o.status, o.u), (Status::Saturated, -lim), "{dl:?} {bl:?}");
        assert!(o.u_p + o.u_i + o.u_d < -lim);
    }
}

/// `u_max` must be finite and > 0, `outlier_ratio` finite and ≥ 1, each refused by name.
#[test]
fn limits_are_validated() {
    use arrc_core::{
        FirstOrderArcParams, FirstOrderArrcParams, ParamError,
        ParamError::{NotFinite, NotPositive},
    };
    for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let want = if bad.is_finite() {
            NotPositive { name: "u_max" }
        } else {
            NotFinite { name: "u_max" }
        };
        let u_max = Some(bad);
        let errs = [
            ArcParams {
                u_max,
                ..ArcParams::<f64, 4>::default()
            }
            .validate(),
            FirstOrderArcParams::<f64, 3> {
                u_max,
                ..Default::default()
            }
            .validate(),
            ArrcParams {
                u_max,
                ..ArrcParams::default()
            }
            .validate(),
            FirstOrderArrcParams {
                u_max,
                ..Default::default()
            }
            .validate(),
            BaselineParams {
                u_max,
                ..BaselineParams::default()
            }
            .validate(),
            DtrcParams {
                u_max,
                ..DtrcParams::default()
            }
            .validate(),
        ];
        for (i, e) in errs.into_iter().enumerate() {
            assert_eq!(e, Err(want), "struct {i}, u_max = {bad}");
        }
    }
    for bad in [0.5, -1.0, f64::NAN] {
        let r = Some(bad);
        let errs = [
            ArrcParams {
                outlier_ratio: r,
                ..ArrcParams::default()
            }
            .validate(),
            FirstOrderArrcParams {
                outlier_ratio: r,
                ..Default::default()
            }
            .validate(),
            DtrcParams {
                outlier_ratio: r,
                ..DtrcParams::default()
            }
            .validate(),
        ];
        for e in errs {
            match e {
                Err(ParamError::OutOfRange { name, .. })
                | Err(ParamError::NotPositive { name })
                | Err(ParamError::Negative { name })
                | Err(NotFinite { name }) => {
                    assert_eq!(name, "outlier_ratio")
                }
                other => panic!("outlier_ratio = {bad}: {other:?}"),
            }
        }
    }
    // The guard is on with ratio 4 exactly when a limit is set and no ratio is given.
    let p = ArrcParams::<f64>::default();
    assert_eq!(p.outlier_ratio_value(), None);
    let p = ArrcParams {
        u_max: Some(1.0),
        ..p
    };
    assert_eq!(p.outlier_ratio_value(), Some(4.0));
    let p = ArrcParams {
        outlier_ratio: Some(8.0),
        ..p
    };
    assert_eq!(p.outlier_ratio_value(), Some(8.0));
}

/// With the guard on, a held sample pauses learning for exactly one period, and the paused
/// slots keep their values.
#[test]
fn a_held_sample_pauses_learning_for_one_period() {
    let p = ArrcParams {
        outlier_ratio: Some(4.0),
        decimation: 1,
        ..ArrcParams::default()
    };
    let mut c = Arrc::new(p, [0.0; 5]).unwrap();
    let mut i = MotorInput {
        t: 0.0,
        y: 1e-4,
        v: 0.0,
        y_d: 0.0,
        v_d: 0.0,
        a_d: 0.0,
    };
    for _ in 0..5 {
        c.step(&i);
    }
    let learned = c.memory().values().to_vec();
    assert!(learned.iter().all(|&v| v > 0.0), "{learned:?}");
    c.step(&MotorInput { y: f64::NAN, ..i });
    assert_eq!(c.learning_pause(), 4);
    for k in 0..4 {
        i.y = 1e-4 * (1.0 + 0.1 * k as f64);
        assert_eq!(c.step(&i).status, Status::Ok);
    }
    assert_eq!(c.learning_pause(), 0);
    assert_eq!(
        c.memory().values(),
        &learned[..],
        "nothing learned during the pause"
    );
    c.step(&i);
    assert_ne!(
        c.memory().values(),
        &learned[..],
        "learning resumes after one period"
    );
}

proptest::proptest! {
    /// On arbitrary measurements (huge, non-finite, ordinary), every limited controller keeps
    /// `|u| ≤ u_max` and its estimates in bounds.
    #[test]
    fn limited_outputs_never_exceed_u_max(
        seq in proptest::collection::vec(
            (
                proptest::prop_oneof![-1e-2..1e-2_f64, proptest::strategy::Just(1e300),
                    proptest::strategy::Just(-2147.48), proptest::strategy::Just(f64::NAN)],
                proptest::prop_oneof![-1.0..1.0_f64, proptest::strategy::Just(1e300)],
            ),
            1..200,
        )
    ) {
        let mut ctrls = [arc(Some(U_MAX)), arrc(Some(U_MAX), None), dtrc(Some(U_MAX), None)];
        for (k, &(y, v)) in seq.iter().enumerate() {
            let t = k as f64 * TS;
            let (y_d, v_d, a_d) = reference(t);
            for c in ctrls.iter_mut() {
                let (u, _, ok, _) = c(&MotorInput { t, y, v, y_d, v_d, a_d });
                proptest::prop_assert!(u.abs() <= U_MAX && ok, "u = {}", u);
            }
        }
    }
}

/// DTRC's plausibility test (`v_max`): a 1 mm glitch of one sample is rejected going up and
/// coming down (the last output repeated, the memory slot unwritten, no learning pause), a
/// velocity above the top speed is rejected, at most two samples in a row and then acted on
/// while it lasts, a rejection after a held sample repeats u = 0, and ordinary samples are not
/// touched.
#[test]
fn dtrc_v_max_rejects_a_glitch_and_nothing_else() {
    let p = DtrcParams {
        u_max: Some(U_MAX),
        v_max: Some(1.0),
        ..DtrcParams::default()
    };
    let mut c = DtrcLoop::new(BaselineParams::default(), p, vec![0.0; 8]).unwrap();
    let at = |y: f64, v: f64| MotorInput {
        t: 0.0,
        y,
        v,
        y_d: 1e-5,
        v_d: 0.0,
        a_d: 0.0,
    };
    let mut last = c.step(&at(0.0, 0.0));
    for k in 0..20 {
        // 1 um a sample at 10 kHz = 10 mm/s: plausible.
        last = c.step(&at(1e-6 * f64::from(k), 0.01));
        assert_eq!(last.status, Status::Ok);
    }
    let memory = c.dtrc().history().to_vec();
    let glitched = c.step(&at(19e-6 + 1e-3, 0.01));
    assert_eq!(glitched.status, Status::Rejected);
    assert_eq!((glitched.u, glitched.u_p), (last.u, last.u_p));
    let back = c.step(&at(19e-6, 0.01));
    assert_eq!(back.status, Status::Rejected, "the way down is a jump too");
    assert_eq!(c.dtrc().learning_pause(), 0, "no pause after a rejection");
    assert_eq!(
        c.dtrc().history(),
        &memory[..],
        "no slot written while rejected"
    );
    assert_eq!(c.step(&at(19e-6, 0.01)).status, Status::Ok);
    // A velocity reading above the top speed: rejected twice, then acted on for as long as it
    // lasts (a real overspeed must not be held two samples in three).
    assert_eq!(c.step(&at(19e-6, 2.5)).status, Status::Rejected);
    assert_eq!(c.step(&at(19e-6, 2.5)).status, Status::Rejected);
    for _ in 0..5 {
        assert_ne!(c.step(&at(19e-6, 2.5)).status, Status::Rejected);
    }
    assert_ne!(c.step(&at(19e-6, 0.01)).status, Status::Rejected);
    assert_eq!(
        c.step(&at(19e-6, 2.5)).status,
        Status::Rejected,
        "count starts again"
    );
    // After a held sample, a rejected one repeats the safe output u = 0, not the output from
    // before the dropout.
    assert_eq!(c.step(&at(f64::NAN, 0.01)).status, Status::HeldNonFinite);
    let r = c.step(&at(19e-6, 2.5));
    assert_eq!((r.status, r.u, r.u_p), (Status::Rejected, 0.0, 0.0));
    // Without v_max nothing is rejected.
    let mut plain = DtrcLoop::new(
        BaselineParams::default(),
        DtrcParams {
            u_max: Some(U_MAX),
            ..DtrcParams::default()
        },
        vec![0.0; 8],
    )
    .unwrap();
    assert_ne!(plain.step(&at(1e-3, 3.0)).status, Status::Rejected);
    assert_ne!(plain.step(&at(0.0, 3.0)).status, Status::Rejected);
    assert!(DtrcLoop::new(
        BaselineParams::default(),
        DtrcParams {
            v_max: Some(-1.0),
            ..DtrcParams::default()
        },
        vec![0.0; 8],
    )
    .is_err());
}

/// A dropout longer than a period does not leave the guard with a bound of 0: the period held
/// throughout keeps the previous period's bound, so the ordinary samples after it are not
/// outliers and are learned once the pause has run out.
#[test]
fn a_period_held_throughout_keeps_the_previous_bound() {
    let p = ArrcParams {
        outlier_ratio: Some(4.0),
        decimation: 1,
        ..ArrcParams::default()
    };
    let mut c = Arrc::new(p, [0.0; 4]).unwrap();
    let i = MotorInput {
        t: 0.0,
        y: 1e-4,
        v: 0.0,
        y_d: 0.0,
        v_d: 0.0,
        a_d: 0.0,
    };
    for _ in 0..4 {
        c.step(&i);
    }
    // Eight held samples: two whole periods. The pause, armed at the first, re-armed at the
    // fifth (the dropout outlasted it), runs out exactly when the dropout ends.
    for _ in 0..8 {
        c.step(&MotorInput { y: f64::NAN, ..i });
    }
    assert_eq!(c.learning_pause(), 0);
    let before = c.memory().values().to_vec();
    c.step(&i);
    assert_eq!(
        c.learning_pause(),
        0,
        "an ordinary sample is not an outlier"
    );
    assert_ne!(c.memory().values(), &before[..], "and it is learned");
}
