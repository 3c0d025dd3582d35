//! Absurd but finite parameters and readings: refused by name, never returned or learned.

use arrc_core::basis::motor_regressor;
use arrc_core::{
    Arc, ArcParams, Baseline, BaselineParams, DtrcLoop, DtrcParams, MotorInput, ParamError, Status,
    MAX_SIGNAL,
};

fn name_of(e: ParamError) -> &'static str {
    e.name()
}

#[test]
fn absurd_finite_parameters_are_refused_naming_the_parameter() {
    let arc = ArcParams::<f64, 4>::default();
    assert!(arc.validate().is_ok());
    for (p, name) in [
        (ArcParams { k: 1e300, ..arc }, "k"),
        (
            ArcParams {
                epsilon: 1e-300,
                ..arc
            },
            "epsilon",
        ),
        (ArcParams { ts: 1e300, ..arc }, "ts"),
        (ArcParams { ts: 1e-300, ..arc }, "ts"),
        (ArcParams { l1: 1e300, ..arc }, "l1"),
        (
            ArcParams {
                u_max: Some(1e300),
                ..arc
            },
            "u_max",
        ),
    ] {
        let e = p.validate().unwrap_err();
        assert_eq!(name_of(e), name, "{e}");
        assert!(e.to_string().contains(name), "{e}");
    }
    let pid = BaselineParams::<f64>::default();
    assert!(pid.validate().is_ok());
    for (p, name) in [
        (BaselineParams { kp: 1e300, ..pid }, "kp"),
        (BaselineParams { ts: 1e-300, ..pid }, "ts"),
        (BaselineParams { kd: 1e300, ..pid }, "kd"),
    ] {
        assert_eq!(name_of(p.validate().unwrap_err()), name);
    }
    let dtrc = DtrcParams::<f64>::default();
    let p = DtrcParams {
        v_max: Some(1e-300),
        ..dtrc
    };
    assert_eq!(name_of(p.validate().unwrap_err()), "v_max");
    let p = DtrcParams {
        outlier_ratio: Some(0.5),
        ..dtrc
    };
    assert_eq!(name_of(p.validate().unwrap_err()), "outlier_ratio");
    let e = ArcParams { k: 1e300, ..arc }.validate().unwrap_err();
    assert_eq!(e.to_string(), "parameter `k` must be in (0, 1e9]");
}

fn input(y: f64) -> MotorInput<f64> {
    MotorInput {
        t: 0.0,
        y,
        v: 0.0,
        y_d: 0.0,
        v_d: 0.0,
        a_d: 0.0,
    }
}

#[test]
fn the_default_dtrc_never_returns_or_learns_a_finite_outlier() {
    const N: usize = 100;
    let mut dl = DtrcLoop::new(
        BaselineParams::default(),
        DtrcParams::default(),
        [0.0_f64; N],
    )
    .unwrap();
    for k in 0..30 * N {
        let y = if k == 2 * N + 7 {
            1e300
        } else {
            1e-6 * (k as f64 * 0.1).sin()
        };
        let o = dl.step(&input(y));
        assert!(o.u.abs() < 1e3, "sample {k}: u = {}", o.u);
        if k == 2 * N + 7 {
            assert_eq!(o.status, Status::HeldNonFinite);
        }
        let worst = dl
            .dtrc()
            .history()
            .iter()
            .fold(0.0_f64, |m, s| m.max(s.abs()));
        assert!(worst < 1.0, "sample {k}: memory holds {worst}");
    }
}

#[test]
fn no_controller_at_defaults_returns_an_absurd_u() {
    let mut arc = Arc::new(ArcParams::<f64, 4>::default(), motor_regressor(1.0)).unwrap();
    let mut pid = Baseline::new(BaselineParams::<f64>::default()).unwrap();
    for y in [1e300, -1e300, 1e10, 2.0 * MAX_SIGNAL, 1e5, -3e4] {
        let a = arc.step(&input(y));
        assert!(
            a.u.is_finite() && a.u.abs() <= MAX_SIGNAL,
            "ARC y = {y}: u = {}",
            a.u
        );
        let p = pid.step(&input(y));
        assert!(
            p.u.is_finite() && p.u.abs() <= MAX_SIGNAL,
            "PID y = {y}: u = {}",
            p.u
        );
    }
    // The estimate has not moved on any of them.
    assert_eq!(arc.theta_hat(), &ArcParams::<f64, 4>::default().theta_hat0);
}
