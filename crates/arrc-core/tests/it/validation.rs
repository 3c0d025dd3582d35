//! Every validation rule is enforced by `new`, and the error names the parameter.

use arrc_core::basis::{motor_regressor, Fourier};
use arrc_core::{
    Arc, ArcParams, Arrc, ArrcParams, Baseline, BaselineParams, Dtrc, DtrcLoop, DtrcParams,
    FirstOrderArc, FirstOrderArcParams, FirstOrderArrc, FirstOrderArrcParams, ParamError,
};
use nalgebra::SVector;

fn name_of(e: &ParamError) -> &'static str {
    match *e {
        ParamError::NotFinite { name }
        | ParamError::NotPositive { name }
        | ParamError::Negative { name }
        | ParamError::BoundsInverted { name, .. }
        | ParamError::InitialOutsideBounds { name, .. }
        | ParamError::TooSmall { name, .. }
        | ParamError::OutOfRange { name, .. }
        | ParamError::Invalid { name, .. } => name,
    }
}

/// `r` is the expected error, and its message quotes the parameter name.
#[track_caller]
fn expect_err<T: core::fmt::Debug>(r: Result<T, ParamError>, want: ParamError) {
    match r {
        Ok(v) => panic!("accepted, expected {want:?}: {v:?}"),
        Err(e) => {
            assert_eq!(e, want);
            let msg = e.to_string();
            assert!(
                msg.contains(&format!("`{}`", name_of(&e))),
                "message {msg:?} does not name the parameter"
            );
        }
    }
}

const NAN: f64 = f64::NAN;
const INF: f64 = f64::INFINITY;

fn arc(p: ArcParams<f64, 4>) -> Result<(), ParamError> {
    Arc::new(p, motor_regressor(1.0)).map(|_| ())
}

#[test]
fn arc_params() {
    let ok = ArcParams::<f64, 4>::default();
    assert!(arc(ok).is_ok());
    use ParamError::*;
    let cases: Vec<(ArcParams<f64, 4>, ParamError)> = vec![
        (ArcParams { l1: NAN, ..ok }, NotFinite { name: "l1" }),
        (ArcParams { l1: 0.0, ..ok }, NotPositive { name: "l1" }),
        (ArcParams { k: -1.0, ..ok }, NotPositive { name: "k" }),
        (ArcParams { k_e: 0.0, ..ok }, NotPositive { name: "k_e" }),
        (ArcParams { k_a: INF, ..ok }, NotFinite { name: "k_a" }),
        (
            ArcParams { epsilon: 0.0, ..ok },
            NotPositive { name: "epsilon" },
        ),
        (ArcParams { d_max: -1.0, ..ok }, Negative { name: "d_max" }),
        (ArcParams { ts: 0.0, ..ok }, NotPositive { name: "ts" }),
        (
            ArcParams {
                h: Some(-1.0),
                ..ok
            },
            Negative { name: "h" },
        ),
        (ArcParams { h: Some(NAN), ..ok }, NotFinite { name: "h" }),
        (
            ArcParams {
                theta_min: SVector::from([-2.0, 3.0, -2.0, 0.0]),
                ..ok
            },
            BoundsInverted {
                name: "theta_min",
                upper: "theta_max",
                index: 1,
            },
        ),
        (
            ArcParams {
                theta_max: SVector::from([2.0, 2.0, NAN, 0.15]),
                ..ok
            },
            NotFinite { name: "theta_max" },
        ),
        (
            ArcParams {
                theta_hat0: SVector::from([0.0, 0.0, 0.0, 0.2]),
                ..ok
            },
            InitialOutsideBounds {
                name: "theta_hat0",
                lower: "theta_min",
                upper: "theta_max",
                index: 3,
            },
        ),
        (
            ArcParams {
                gamma: SVector::from([1.0, -1.0, 1.0, 0.0]),
                ..ok
            },
            Negative { name: "gamma" },
        ),
    ];
    for (p, want) in cases {
        expect_err(arc(p), want);
    }
    // h = Some(0) and Γ_i = 0 are allowed.
    assert!(arc(ArcParams { h: Some(0.0), ..ok }).is_ok());
}

#[test]
fn first_order_arc_params() {
    let ok = FirstOrderArcParams::<f64, 3> {
        k_s1: 1.0,
        epsilon: 1.0,
        d_max: 0.0,
        theta_min: SVector::repeat(-1.0),
        theta_max: SVector::repeat(1.0),
        theta_hat0: SVector::zeros(),
        gamma: SVector::repeat(1.0),
        h: None,
        ts: 1e-4,
        ..Default::default()
    };
    let mk = |p| FirstOrderArc::new(p, Fourier::<f64, 3>::new(1.0)).map(|_| ());
    assert!(mk(ok).is_ok());
    use ParamError::*;
    let cases = vec![
        (
            FirstOrderArcParams { k_s1: 0.0, ..ok },
            NotPositive { name: "k_s1" },
        ),
        (
            FirstOrderArcParams { epsilon: NAN, ..ok },
            NotFinite { name: "epsilon" },
        ),
        (
            FirstOrderArcParams { d_max: -INF, ..ok },
            NotFinite { name: "d_max" },
        ),
        (
            FirstOrderArcParams { ts: -1e-4, ..ok },
            NotPositive { name: "ts" },
        ),
        (
            FirstOrderArcParams { h: Some(INF), ..ok },
            NotFinite { name: "h" },
        ),
        (
            FirstOrderArcParams {
                theta_min: SVector::from([-1.0, -1.0, 1.5]),
                ..ok
            },
            BoundsInverted {
                name: "theta_min",
                upper: "theta_max",
                index: 2,
            },
        ),
        (
            FirstOrderArcParams {
                theta_hat0: SVector::from([-1.5, 0.0, 0.0]),
                ..ok
            },
            InitialOutsideBounds {
                name: "theta_hat0",
                lower: "theta_min",
                upper: "theta_max",
                index: 0,
            },
        ),
        (
            FirstOrderArcParams {
                theta_min: SVector::from([NAN, -1.0, -1.0]),
                ..ok
            },
            NotFinite { name: "theta_min" },
        ),
    ];
    for (p, want) in cases {
        expect_err(mk(p), want);
    }
}

#[test]
fn arrc_params() {
    let ok = ArrcParams::<f64>::default();
    let mk = |p: ArrcParams<f64>| Arrc::new(p, [0.0_f64; 8]).map(|_| ());
    assert!(mk(ok).is_ok());
    use ParamError::*;
    let cases = vec![
        (ArrcParams { l1: -1.0, ..ok }, NotPositive { name: "l1" }),
        (ArrcParams { k: NAN, ..ok }, NotFinite { name: "k" }),
        (ArrcParams { k_e: 0.0, ..ok }, NotPositive { name: "k_e" }),
        (ArrcParams { k_a: 0.0, ..ok }, NotPositive { name: "k_a" }),
        (
            ArrcParams {
                epsilon: -1.0,
                ..ok
            },
            NotPositive { name: "epsilon" },
        ),
        (ArrcParams { d_max: -0.1, ..ok }, Negative { name: "d_max" }),
        (
            ArrcParams { gamma: 0.0, ..ok },
            NotPositive { name: "gamma" },
        ),
        (
            ArrcParams { phi_min: 3.0, ..ok },
            BoundsInverted {
                name: "phi_min",
                upper: "phi_max",
                index: 0,
            },
        ),
        (
            ArrcParams { phi_max: INF, ..ok },
            NotFinite { name: "phi_max" },
        ),
        (
            ArrcParams {
                phi_hat0: 2.5,
                ..ok
            },
            InitialOutsideBounds {
                name: "phi_hat0",
                lower: "phi_min",
                upper: "phi_max",
                index: 0,
            },
        ),
        (
            ArrcParams {
                h: Some(-2.0),
                ..ok
            },
            Negative { name: "h" },
        ),
        (
            ArrcParams {
                decimation: 0,
                ..ok
            },
            TooSmall {
                name: "decimation",
                min: 1,
            },
        ),
    ];
    for (p, want) in cases {
        expect_err(mk(p), want);
    }
    // Zero memory length.
    let empty: [f64; 0] = [];
    expect_err(
        Arrc::new(ok, empty),
        TooSmall {
            name: "memory",
            min: 1,
        },
    );
    expect_err(
        Arrc::new(ok, Vec::<f64>::new()),
        TooSmall {
            name: "memory",
            min: 1,
        },
    );
}

#[test]
fn first_order_arrc_params() {
    let ok = FirstOrderArrcParams::<f64> {
        k_s1: 1.0,
        epsilon: 1.0,
        gamma: 1.0,
        phi_min: -1.0,
        phi_max: 1.0,
        phi_hat0: 0.0,
        d_max: 0.0,
        h: None,
        decimation: 1,
        ..Default::default()
    };
    let mk = |p: FirstOrderArrcParams<f64>| FirstOrderArrc::new(p, [0.0_f64; 4]).map(|_| ());
    assert!(mk(ok).is_ok());
    use ParamError::*;
    let cases = vec![
        (
            FirstOrderArrcParams { k_s1: NAN, ..ok },
            NotFinite { name: "k_s1" },
        ),
        (
            FirstOrderArrcParams { epsilon: 0.0, ..ok },
            NotPositive { name: "epsilon" },
        ),
        (
            FirstOrderArrcParams { gamma: -1.0, ..ok },
            NotPositive { name: "gamma" },
        ),
        (
            FirstOrderArrcParams { d_max: NAN, ..ok },
            NotFinite { name: "d_max" },
        ),
        (
            FirstOrderArrcParams { phi_min: 1.5, ..ok },
            BoundsInverted {
                name: "phi_min",
                upper: "phi_max",
                index: 0,
            },
        ),
        (
            FirstOrderArrcParams {
                phi_hat0: -1.5,
                ..ok
            },
            InitialOutsideBounds {
                name: "phi_hat0",
                lower: "phi_min",
                upper: "phi_max",
                index: 0,
            },
        ),
        (
            FirstOrderArrcParams {
                phi_hat0: NAN,
                ..ok
            },
            NotFinite { name: "phi_hat0" },
        ),
        (
            FirstOrderArrcParams {
                decimation: 0,
                ..ok
            },
            TooSmall {
                name: "decimation",
                min: 1,
            },
        ),
    ];
    for (p, want) in cases {
        expect_err(mk(p), want);
    }
    expect_err(
        FirstOrderArrc::new(ok, [0.0_f64; 0]),
        TooSmall {
            name: "memory",
            min: 1,
        },
    );
}

#[test]
fn baseline_params() {
    let ok = BaselineParams::<f64>::default();
    assert!(Baseline::new(ok).is_ok());
    use ParamError::*;
    let cases = vec![
        (BaselineParams { kp: 0.0, ..ok }, NotPositive { name: "kp" }),
        (BaselineParams { ki: -1.0, ..ok }, Negative { name: "ki" }),
        (BaselineParams { kd: -1.0, ..ok }, Negative { name: "kd" }),
        (
            BaselineParams { kd_ref: NAN, ..ok },
            NotFinite { name: "kd_ref" },
        ),
        (
            BaselineParams {
                integral_limit: -1.0,
                ..ok
            },
            Negative {
                name: "integral_limit",
            },
        ),
        (BaselineParams { ts: 0.0, ..ok }, NotPositive { name: "ts" }),
    ];
    for (p, want) in cases {
        expect_err(Baseline::new(p), want);
    }
    let (a, b) = ([1.0, -1.96, 0.9608], [0.0151, -0.01431]);
    expect_err(
        BaselineParams::matched(a, b, 0.0, 0.1, 1e-4),
        NotPositive { name: "mass" },
    );
    expect_err(
        BaselineParams::matched(a, b, 0.025, -0.1, 1e-4),
        Negative { name: "damping" },
    );
    expect_err(
        BaselineParams::matched(a, b, 0.025, 0.1, NAN),
        NotFinite { name: "ts" },
    );
    // Unstable A (poles outside the unit circle).
    expect_err(
        BaselineParams::matched([1.0, -2.0, 1.1], b, 0.025, 0.1, 1e-4),
        Invalid {
            name: "a",
            reason: "A(q^-1) must have its poles inside the unit circle",
        },
    );
    // Bad B zero: −b2/b1 = 1.2 outside (0, 1).
    let r = BaselineParams::matched(a, [0.01, -0.012], 0.025, 0.1, 1e-4);
    assert!(matches!(r, Err(Invalid { name: "b", .. })), "{r:?}");
    expect_err(
        r,
        Invalid {
            name: "b",
            reason: "the zero -b2/b1 of B(q^-1) must lie in (0, 1)",
        },
    );
}

#[test]
fn dtrc_params() {
    let ok = DtrcParams::<f64>::default();
    assert!(Dtrc::new(ok, [0.0_f64; 3]).is_ok());
    use ParamError::*;
    let bad_zero = Invalid {
        name: "b",
        reason: "B(q^-1) = b1 q^-1 + b2 q^-2 needs |b2| < |b1| (a stable zero)",
    };
    let cases = vec![
        (
            DtrcParams {
                b: [0.01, -0.02],
                ..ok
            },
            bad_zero,
        ),
        (
            DtrcParams {
                b: [0.0, 0.0],
                ..ok
            },
            bad_zero,
        ),
        (
            DtrcParams {
                b: [NAN, 0.0],
                ..ok
            },
            NotFinite { name: "b" },
        ),
        (
            DtrcParams {
                a: [1.0, INF, 0.9],
                ..ok
            },
            NotFinite { name: "a" },
        ),
        (
            DtrcParams {
                q: [0.25, NAN, 0.25],
                ..ok
            },
            NotFinite { name: "q" },
        ),
        (DtrcParams { k_r: 0.0, ..ok }, NotPositive { name: "k_r" }),
    ];
    for (p, want) in cases {
        expect_err(Dtrc::new(p, [0.0_f64; 100]), want);
    }
    // Storage shorter than 3 samples.
    expect_err(Dtrc::new(ok, [0.0_f64; 2]), TooSmall { name: "n", min: 3 });
    expect_err(
        DtrcLoop::new(BaselineParams::default(), ok, [0.0_f64; 2]),
        TooSmall { name: "n", min: 3 },
    );
    // The loop checks its baseline too.
    expect_err(
        DtrcLoop::new(
            BaselineParams {
                kp: -1.0,
                ..BaselineParams::default()
            },
            ok,
            [0.0_f64; 100],
        ),
        NotPositive { name: "kp" },
    );
}

/// Display: each variant names the parameter (and the index or the minimum where it has one).
#[test]
fn display_strings() {
    use ParamError::*;
    let cases = [
        (NotFinite { name: "alpha" }, vec!["`alpha`", "finite"]),
        (NotPositive { name: "alpha" }, vec!["`alpha`", "> 0"]),
        (Negative { name: "alpha" }, vec!["`alpha`", ">= 0"]),
        (
            BoundsInverted {
                name: "theta_min",
                upper: "theta_max",
                index: 7,
            },
            vec!["`theta_min`", "[7]"],
        ),
        (
            InitialOutsideBounds {
                name: "theta_hat0",
                lower: "theta_min",
                upper: "theta_max",
                index: 2,
            },
            vec!["`theta_hat0`", "[2]"],
        ),
        (
            TooSmall {
                name: "memory",
                min: 3,
            },
            vec!["`memory`", "3"],
        ),
        (
            Invalid {
                name: "b",
                reason: "why not",
            },
            vec!["`b`", "why not"],
        ),
    ];
    for (e, parts) in cases {
        let s = e.to_string();
        for p in parts {
            assert!(s.contains(p), "{s:?} lacks {p:?}");
        }
        // core::error::Error is implemented.
        let _: &dyn core::error::Error = &e;
    }
}

/// The basis's own parameters are checked by the controllers' `new` too.
#[test]
fn basis_parameters_are_validated() {
    use arrc_core::basis::{motor_regressor_with, VelocitySource};
    use arrc_core::SignFn;
    let p = ArcParams::<f64, 4>::default();
    let basis = |omega, sign| motor_regressor_with(omega, sign, VelocitySource::Desired);
    expect_err(
        Arc::new(p, basis(NAN, SignFn::Exact)),
        ParamError::NotFinite { name: "omega" },
    );
    for vs in [0.0, -1e-3, NAN] {
        let want = if vs.is_nan() {
            ParamError::NotFinite {
                name: "sign_velocity_scale",
            }
        } else {
            ParamError::NotPositive {
                name: "sign_velocity_scale",
            }
        };
        expect_err(Arc::new(p, basis(1.0, SignFn::Smooth(vs))), want);
    }
    assert!(Arc::new(p, basis(1.0, SignFn::Smooth(1e-3))).is_ok());
    let fo = FirstOrderArcParams::<f64, 3> {
        k_s1: 1.0,
        epsilon: 1.0,
        d_max: 0.0,
        theta_min: SVector::repeat(-1.0),
        theta_max: SVector::repeat(1.0),
        theta_hat0: SVector::zeros(),
        gamma: SVector::repeat(1.0),
        h: None,
        ts: 1e-3,
        ..Default::default()
    };
    expect_err(
        FirstOrderArc::new(fo, Fourier::<f64, 3>::new(INF)),
        ParamError::NotFinite { name: "omega" },
    );
}
