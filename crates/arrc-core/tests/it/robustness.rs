//! Every controller fed random measurement sequences with NaN, ±∞, huge (±1e30, ±f64::MAX,
//! values whose products overflow) and ordinary values: the estimates and memories stay finite
//! and inside their bounds, a held sample reports `HeldNonFinite` with `u = 0`, a normal one has
//! a finite `u` equal to the sum of its parts, and a finite sample after the bad ones is `Ok`.

use arrc_core::basis::{motor_regressor, Fourier};
use arrc_core::{
    Arc, ArcParams, Arrc, ArrcParams, Baseline, BaselineParams, ControlOutput, Dtrc, DtrcLoop,
    DtrcParams, FirstOrderArc, FirstOrderArcParams, FirstOrderArrc, FirstOrderArrcParams,
    FirstOrderInput, MotorInput, Real, Status,
};
use core::f64::consts::PI;
use nalgebra::SVector;
use proptest::prelude::*;

/// One adversarial value.
fn value(with_huge: bool) -> BoxedStrategy<f64> {
    let nonfinite = prop_oneof![Just(f64::NAN), Just(f64::INFINITY), Just(f64::NEG_INFINITY)];
    let huge = prop_oneof![
        Just(1e30),
        Just(-1e30),
        Just(f64::MAX),
        Just(-f64::MAX),
        Just(8e306),
        Just(-8e306),
        Just(1.7e307),
        Just(1e154),
        Just(-1e103),
        Just(5e-324),
    ];
    if with_huge {
        prop_oneof![6 => -1.0..1.0_f64, 2 => nonfinite, 3 => huge].boxed()
    } else {
        prop_oneof![6 => -1.0..1.0_f64, 2 => nonfinite].boxed()
    }
}

fn sequence(with_huge: bool) -> impl Strategy<Value = Vec<[f64; 6]>> {
    proptest::collection::vec(proptest::array::uniform6(value(with_huge)), 1..40)
}

fn motor<T: Real>(r: &[f64; 6], cast: fn(f64) -> T) -> MotorInput<T> {
    MotorInput {
        t: cast(r[0]),
        y: cast(r[1]),
        v: cast(r[2]),
        y_d: cast(r[3]),
        v_d: cast(r[4]),
        a_d: cast(r[5]),
    }
}

fn first_order<T: Real>(r: &[f64; 6], cast: fn(f64) -> T) -> FirstOrderInput<T> {
    FirstOrderInput {
        t: cast(r[0]),
        x: cast(r[1]),
        x_d: cast(r[2]),
        x_d_dot: cast(r[3]),
    }
}

/// A quiet finite sample for the resumption check.
const CALM: [f64; 6] = [0.01, 1e-3, 0.0, 0.0, 0.0, 0.0];

/// The output contract of `ControlOutput`.
fn check_output<T: Real>(out: &ControlOutput<T>, input_finite: bool) -> Result<(), TestCaseError> {
    if !input_finite {
        prop_assert_eq!(out.status, Status::HeldNonFinite);
    }
    match out.status {
        Status::Saturated => prop_assert!(false, "no output limit is set: {:?}", out),
        Status::Rejected => prop_assert!(false, "no v_max is set: {:?}", out),
        Status::HeldNonFinite => {
            let z = T::zero();
            prop_assert!(
                out.u == z && out.u_a == z && out.u_s1 == z && out.u_s2 == z && out.xi == z,
                "{:?}",
                out
            );
        }
        Status::Ok => {
            prop_assert!(
                out.u.is_finite()
                    && out.u_a.is_finite()
                    && out.u_s1.is_finite()
                    && out.u_s2.is_finite(),
                "{:?}",
                out
            );
            let sum = out.u_a + out.u_s1 + out.u_s2;
            let scale = out.u_a.abs() + out.u_s1.abs() + out.u_s2.abs();
            let eps: f64 = if core::mem::size_of::<T>() == 4 {
                f64::from(f32::EPSILON)
            } else {
                f64::EPSILON
            };
            prop_assert!(
                (out.u - sum).abs() <= nalgebra::convert::<f64, T>(4.0 * eps) * scale,
                "{:?}",
                out
            );
        }
    }
    Ok(())
}

fn in_bounds<T: Real, const N: usize>(
    th: &SVector<T, N>,
    lo: &SVector<T, N>,
    hi: &SVector<T, N>,
) -> bool {
    th.iter()
        .zip(lo.iter().zip(hi.iter()))
        .all(|(&t, (&l, &h))| t.is_finite() && t >= l && t <= h)
}

fn arc_case<T: Real>(seq: &[[f64; 6]], cast: fn(f64) -> T) -> Result<(), TestCaseError> {
    let mut c = Arc::new(
        ArcParams::<T, 4>::default(),
        motor_regressor(cast(2.0 * PI)),
    )
    .unwrap();
    let p = *c.params();
    for r in seq {
        let i = motor(r, cast);
        let out = c.step(&i);
        check_output(&out, i.is_finite())?;
        prop_assert!(
            in_bounds(c.theta_hat(), &p.theta_min, &p.theta_max),
            "θ̂ = {}",
            c.theta_hat()
        );
    }
    prop_assert_eq!(c.step(&motor(&CALM, cast)).status, Status::Ok);
    Ok(())
}

fn fo_arc_case<T: Real>(seq: &[[f64; 6]], cast: fn(f64) -> T) -> Result<(), TestCaseError> {
    let p = FirstOrderArcParams::<T, 5> {
        k_s1: cast(10.0),
        epsilon: cast(0.1),
        d_max: cast(0.5),
        theta_min: SVector::repeat(cast(-1.0)),
        theta_max: SVector::repeat(cast(2.0)),
        theta_hat0: SVector::zeros(),
        gamma: SVector::repeat(cast(1e3)),
        h: None,
        ts: cast(1e-4),
        ..Default::default()
    };
    let mut c = FirstOrderArc::new(p, Fourier::<T, 5>::new(cast(2.0 * PI))).unwrap();
    for r in seq {
        let i = first_order(r, cast);
        let out = c.step(&i);
        check_output(&out, i.is_finite())?;
        prop_assert!(
            in_bounds(c.theta_hat(), &p.theta_min, &p.theta_max),
            "θ̂ = {}",
            c.theta_hat()
        );
    }
    prop_assert_eq!(c.step(&first_order(&CALM, cast)).status, Status::Ok);
    Ok(())
}

fn arrc_case<T: Real>(seq: &[[f64; 6]], cast: fn(f64) -> T) -> Result<(), TestCaseError> {
    let p = ArrcParams::<T> {
        decimation: 2,
        ..ArrcParams::default()
    };
    let mut c = Arrc::new(p, [T::zero(); 7]).unwrap();
    for r in seq {
        let i = motor(r, cast);
        let out = c.step(&i);
        check_output(&out, i.is_finite())?;
        prop_assert!(c
            .memory()
            .values()
            .iter()
            .all(|&v| v.is_finite() && v >= p.phi_min && v <= p.phi_max));
    }
    prop_assert_eq!(c.step(&motor(&CALM, cast)).status, Status::Ok);
    Ok(())
}

fn fo_arrc_case<T: Real>(seq: &[[f64; 6]], cast: fn(f64) -> T) -> Result<(), TestCaseError> {
    let p = FirstOrderArrcParams::<T> {
        k_s1: cast(10.0),
        epsilon: cast(1.0),
        gamma: cast(5.0),
        phi_min: cast(-1.0),
        phi_max: cast(1.0),
        phi_hat0: T::zero(),
        d_max: T::zero(),
        h: None,
        decimation: 1,
        ..Default::default()
    };
    let mut c = FirstOrderArrc::new(p, [T::zero(); 5]).unwrap();
    for r in seq {
        let i = first_order(r, cast);
        let out = c.step(&i);
        check_output(&out, i.is_finite())?;
        prop_assert!(c
            .memory()
            .values()
            .iter()
            .all(|&v| v.is_finite() && v >= p.phi_min && v <= p.phi_max));
    }
    prop_assert_eq!(c.step(&first_order(&CALM, cast)).status, Status::Ok);
    Ok(())
}

fn baseline_case<T: Real>(seq: &[[f64; 6]], cast: fn(f64) -> T) -> Result<(), TestCaseError> {
    // With an integral term, to check its clamp: |u_i| ≤ integral_limit.
    let p = BaselineParams::<T> {
        ki: cast(1e4),
        integral_limit: cast(2.0),
        ..BaselineParams::default()
    };
    let mut c = Baseline::new(p).unwrap();
    for r in seq {
        let i = motor(r, cast);
        let out = c.step(&i);
        // The baseline reads y, v, y_d, v_d only; a NaN time or acceleration does not matter.
        if ![i.y, i.v, i.y_d, i.v_d].iter().all(|x| x.is_finite()) {
            prop_assert_eq!(out.status, Status::HeldNonFinite);
        }
        match out.status {
            Status::Saturated => prop_assert!(false, "no output limit is set: {:?}", out),
            Status::Rejected => prop_assert!(false, "no v_max is set: {:?}", out),
            Status::HeldNonFinite => prop_assert!(
                out.u == T::zero()
                    && out.u_p == T::zero()
                    && out.u_i == T::zero()
                    && out.u_d == T::zero()
            ),
            Status::Ok => {
                prop_assert!(out.u.is_finite() && out.u_p.is_finite() && out.u_d.is_finite());
                prop_assert!(
                    out.u_i.abs() <= p.integral_limit * cast(1.0 + 1e-6),
                    "u_i = {:?}",
                    out.u_i
                );
            }
        }
    }
    prop_assert_eq!(c.step(&motor(&CALM, cast)).status, Status::Ok);
    Ok(())
}

/// DTRC has no bounds, only finiteness: its memory faithfully integrates huge (finite) errors,
/// so the resumption check uses sequences without huge values (`resume`).
fn dtrc_loop_case<T: Real>(
    seq: &[[f64; 6]],
    cast: fn(f64) -> T,
    resume: bool,
) -> Result<(), TestCaseError> {
    let mut c = DtrcLoop::new(
        BaselineParams::<T>::default(),
        DtrcParams::default(),
        [T::zero(); 10],
    )
    .unwrap();
    let mut f = Dtrc::new(DtrcParams::<T>::default(), [T::zero(); 4]).unwrap();
    for r in seq {
        let i = motor(r, cast);
        let out = c.step(&i);
        if !i.is_finite() {
            prop_assert_eq!(out.status, Status::HeldNonFinite);
        }
        match out.status {
            Status::Saturated => prop_assert!(false, "no output limit is set: {:?}", out),
            Status::Rejected => prop_assert!(false, "no v_max is set: {:?}", out),
            Status::HeldNonFinite => prop_assert!(
                out.u == T::zero() && out.u_p == T::zero() && out.u_d == T::zero(),
                "{:?}",
                out
            ),
            Status::Ok => prop_assert!(out.u.is_finite() && out.u_r.is_finite()),
        }
        prop_assert!(c.dtrc().history().iter().all(|v| v.is_finite()));
        let ur = f.step(cast(r[1]));
        prop_assert!(ur.is_finite());
        prop_assert!(f.history().iter().all(|v| v.is_finite()));
    }
    if resume {
        prop_assert_eq!(c.step(&motor(&CALM, cast)).status, Status::Ok);
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    #[test]
    fn arc_f64(seq in sequence(true)) { arc_case::<f64>(&seq, |x| x)?; }
    #[test]
    fn arc_f32(seq in sequence(true)) { arc_case::<f32>(&seq, |x| x as f32)?; }
    #[test]
    fn first_order_arc_f64(seq in sequence(true)) { fo_arc_case::<f64>(&seq, |x| x)?; }
    #[test]
    fn first_order_arc_f32(seq in sequence(true)) { fo_arc_case::<f32>(&seq, |x| x as f32)?; }
    #[test]
    fn arrc_f64(seq in sequence(true)) { arrc_case::<f64>(&seq, |x| x)?; }
    #[test]
    fn arrc_f32(seq in sequence(true)) { arrc_case::<f32>(&seq, |x| x as f32)?; }
    #[test]
    fn first_order_arrc_f64(seq in sequence(true)) { fo_arrc_case::<f64>(&seq, |x| x)?; }
    #[test]
    fn first_order_arrc_f32(seq in sequence(true)) { fo_arrc_case::<f32>(&seq, |x| x as f32)?; }
    #[test]
    fn baseline_f64(seq in sequence(true)) { baseline_case::<f64>(&seq, |x| x)?; }
    #[test]
    fn baseline_f32(seq in sequence(true)) { baseline_case::<f32>(&seq, |x| x as f32)?; }
    #[test]
    fn dtrc_loop_f64(seq in sequence(true)) { dtrc_loop_case::<f64>(&seq, |x| x, false)?; }
    #[test]
    fn dtrc_loop_f32(seq in sequence(true)) { dtrc_loop_case::<f32>(&seq, |x| x as f32, false)?; }
    #[test]
    fn dtrc_loop_resumes_f64(seq in sequence(false)) { dtrc_loop_case::<f64>(&seq, |x| x, true)?; }
    #[test]
    fn dtrc_loop_resumes_f32(seq in sequence(false)) { dtrc_loop_case::<f32>(&seq, |x| x as f32, true)?; }
}

/// Regression: finite parts whose sum overflows (u_s1 ≈ −1.6e308, u_s2 ≈ −5e307) must not be
/// reported as a normal sample with u = −∞.
#[test]
fn arrc_overflowing_sum_is_held() {
    let mut c = Arrc::new(ArrcParams::<f64>::default(), [0.0_f64; 4]).unwrap();
    let out = c.step(&MotorInput {
        t: 0.0,
        y: 0.0,
        v: 8e306,
        y_d: 0.0,
        v_d: 0.0,
        a_d: 0.0,
    });
    assert!(
        out.status == Status::HeldNonFinite || out.u.is_finite(),
        "{out:?}"
    );
    let p = FirstOrderArrcParams::<f64> {
        k_s1: 10.0,
        epsilon: 1.0,
        gamma: 5.0,
        phi_min: -1.0,
        phi_max: 1.0,
        phi_hat0: 0.0,
        d_max: 0.0,
        h: None,
        decimation: 1,
        ..Default::default()
    };
    let mut c = FirstOrderArrc::new(p, [0.0_f64; 4]).unwrap();
    let out = c.step(&FirstOrderInput {
        t: 0.0,
        x: 1.7e307,
        x_d: 0.0,
        x_d_dot: 0.0,
    });
    assert!(
        out.status == Status::HeldNonFinite || out.u.is_finite(),
        "{out:?}"
    );
    let out = c.step(&FirstOrderInput {
        t: 0.0,
        x: 0.0,
        x_d: 0.0,
        x_d_dot: f64::MAX,
    });
    assert!(
        out.status == Status::HeldNonFinite || out.u.is_finite(),
        "{out:?}"
    );
}
