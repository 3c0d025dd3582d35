//! The bases (33), (35): Fourier values, stacking order and size, the motor regressor of (51).

use arrc_core::basis::{
    motor_regressor, motor_regressor_with, Acceleration, Basis, BasisInput, Fourier, Friction,
    Stack, Velocity, VelocitySource,
};
use arrc_core::SignFn;
use core::f64::consts::PI;
use nalgebra::SVector;
use proptest::prelude::*;

/// Direct evaluation of (33) in f64: `[1, cos ωt, sin ωt, …, cos mωt, sin mωt]`.
fn direct<const N: usize>(omega: f64, t: f64) -> SVector<f64, N> {
    let mut out = SVector::<f64, N>::zeros();
    out[0] = 1.0;
    for k in 1..=(N - 1) / 2 {
        out[2 * k - 1] = (k as f64 * omega * t).cos();
        out[2 * k] = (k as f64 * omega * t).sin();
    }
    out
}

fn max_abs_diff<const N: usize>(a: &SVector<f64, N>, b: &SVector<f64, N>) -> f64 {
    (a - b).amax()
}

#[test]
fn fourier_m3_known_times_f64() {
    let period = 0.37; // any T; ω = 2π/T
    let omega = 2.0 * PI / period;
    let f = Fourier::<f64, 7>::new(omega);
    assert_eq!(Fourier::<f64, 7>::harmonics(), 3);
    // t = 0: [1, 1, 0, 1, 0, 1, 0].
    let v0 = f.eval(&BasisInput::at(0.0));
    assert_eq!(
        v0,
        SVector::<f64, 7>::from([1.0, 1.0, 0.0, 1.0, 0.0, 1.0, 0.0])
    );
    // t = T/4: ωt = π/2 → cos = [0, −1, 0], sin = [1, 0, −1].
    let v4 = f.eval(&BasisInput::at(period / 4.0));
    let want4 = SVector::<f64, 7>::from([1.0, 0.0, 1.0, -1.0, 0.0, 0.0, -1.0]);
    assert!(max_abs_diff(&v4, &want4) < 1e-12, "{v4} vs {want4}");
    // t = T/8: ωt = π/4.
    let h = core::f64::consts::FRAC_1_SQRT_2;
    let v8 = f.eval(&BasisInput::at(period / 8.0));
    let want8 = SVector::<f64, 7>::from([1.0, h, h, 0.0, 1.0, -h, h]);
    assert!(max_abs_diff(&v8, &want8) < 1e-12, "{v8} vs {want8}");
    for t in [0.0, period / 4.0, period / 8.0, 0.123, 5.0 * period + 0.01] {
        let d = max_abs_diff(&f.eval(&BasisInput::at(t)), &direct::<7>(omega, t));
        assert!(d < 1e-12, "t = {t}: {d}");
    }
}

/// m = 20 (N = 41), where the angle-addition recurrence accumulates rounding: f64 to 1e-12, f32
/// (t wrapped to one period, as BasisInput documents) to 2e-5 against the f64 direct values.
///
/// The f32 tolerance: ωt itself is rounded to ~½ ulp of 2π (2.4e-7), and harmonic k multiplies
/// that phase error by k ≤ 20 (5e-6); the recurrence adds about one ulp per harmonic (≤ 20 ·
/// 6e-8 = 1.2e-6). 2e-5 leaves a factor ~3 above the sum.
#[test]
fn fourier_m20_recurrence_accuracy() {
    let omega = 2.0 * PI;
    let f64b = Fourier::<f64, 41>::new(omega);
    let f32b = Fourier::<f32, 41>::new(omega as f32);
    let (mut worst64, mut worst32) = (0.0_f64, 0.0_f64);
    for i in 0..=2000 {
        let t = i as f64 / 2000.0 * 0.9999;
        let d64 = max_abs_diff(&f64b.eval(&BasisInput::at(t)), &direct::<41>(omega, t));
        worst64 = worst64.max(d64);
        let t32 = t as f32;
        let v32 = f32b.eval(&BasisInput::at(t32)).map(f64::from);
        let d32 = max_abs_diff(&v32, &direct::<41>(omega, f64::from(t32)));
        worst32 = worst32.max(d32);
    }
    println!("Fourier m=20: max |recurrence − direct| f64 = {worst64:.3e}, f32 = {worst32:.3e}");
    assert!(worst64 < 1e-12, "f64: {worst64}");
    assert!(worst32 < 2e-5, "f32: {worst32}");
    // m = 3 in f32 too.
    let f3 = Fourier::<f32, 7>::new(omega as f32);
    for t in [0.0_f32, 0.25, 0.125, 0.7] {
        let d = max_abs_diff(
            &f3.eval(&BasisInput::at(t)).map(f64::from),
            &direct::<7>(omega, f64::from(t)),
        );
        assert!(d < 2e-6, "t = {t}: {d}");
    }
}

/// Max abs errors of the f32 Fourier basis over `periods` periods of `samples` samples at
/// `Ts = 100 µs`, `t` wrapped to the period from the sample counter as the firmware does
/// (`(k mod samples) · Ts` in f32, ω = 2π / (samples · Ts) in f32):
/// `(f32 basis vs f64 sin_cos of the same f32 phase ωt, f32 basis vs the exact f64 basis,
/// libm's sincosf vs the exact f64 basis)`, over the entries `cos ωt`, `sin ωt`. The first
/// isolates the evaluation (kernel and recurrence); the second adds the rounding of ω and t
/// to f32 that any f32 evaluation pays, the third is that for libm's `sincosf`.
fn f32_basis_errors<const N: usize>(samples: usize, periods: usize) -> (f64, f64, f64) {
    use nalgebra::ComplexField;
    let ts32 = 1e-4_f32;
    let omega32 = core::f32::consts::TAU / (samples as f32 * ts32);
    let omega64 = 2.0 * PI / (samples as f64 * 1e-4);
    let b32 = Fourier::<f32, N>::new(omega32);
    let b64 = Fourier::<f64, N>::new(omega64);
    let (mut eval, mut total, mut libm) = (0.0_f64, 0.0_f64, 0.0_f64);
    for k in 0..samples * periods {
        let i = k % samples;
        let t32 = i as f32 * ts32;
        let phase = omega32 * t32;
        let v32 = b32.eval(&BasisInput::at(t32)).map(f64::from);
        // The same recurrence in f64 from the f32 phase: the f32 evaluation's own error.
        let at_phase = Fourier::<f64, N>::new(1.0).eval(&BasisInput::at(f64::from(phase)));
        eval = eval.max(max_abs_diff(&v32, &at_phase));
        let exact = b64.eval(&BasisInput::at(i as f64 * 1e-4));
        total = total.max(max_abs_diff(&v32, &exact));
        let (s, c) = ComplexField::sin_cos(phase);
        libm = libm
            .max((f64::from(c) - exact[1]).abs())
            .max((f64::from(s) - exact[2]).abs());
    }
    (eval, total, libm)
}

/// The f32 evaluation of the Fourier basis (the single-precision kernel `sin_cos_f32` and the
/// recurrence) against f64 `sin_cos`, over 100 periods of the paper's tasks at 10 kHz: the
/// tracking task (T = 1 s, 10 000 samples a period, 10⁶ samples) and regulation (T = 10 ms,
/// 100 samples). The kernel is stateless and `t` is wrapped, so every period sees the same
/// phases and the error does not grow with the run. docs/model.md § Bases quotes these figures:
/// `cargo test -p arrc-core --test it f32_fourier_basis_error -- --nocapture`.
#[test]
fn f32_fourier_basis_error_over_100_periods() {
    for (task, samples) in [("tracking", 10_000), ("regulation", 100)] {
        let (eval, total, libm) = f32_basis_errors::<3>(samples, 100);
        println!(
            "{task}, m = 1, 100 periods: max |f32 − f64 at the f32 phase| = {eval:.2e}, \
             max |f32 − exact f64| = {total:.2e} (libm sincosf: {libm:.2e})"
        );
        // Half an f32 ulp of 1 is 6e-8: the kernel is within about 1.3 of them.
        assert!(eval <= 1e-7, "{task}: evaluation error {eval:e}");
        // The f32 phase ωt (|ωt| < 2π) is within about 5e-7 rad of the exact one.
        assert!(total <= 1e-6, "{task}: total error {total:e}");
        assert!(total <= libm + 1e-7, "{task}: {total:e} vs libm {libm:e}");
    }
    // m = 20 (N = 41): the recurrence multiplies the phase error by the harmonic number.
    let (eval, total, _) = f32_basis_errors::<41>(10_000, 100);
    println!(
        "tracking, m = 20, 100 periods: max |f32 − f64 at the f32 phase| = {eval:.2e}, \
         max |f32 − exact f64| = {total:.2e}"
    );
    assert!(eval <= 2e-6, "m = 20: evaluation error {eval:e}");
    assert!(total <= 2e-5, "m = 20: total error {total:e}");
}

proptest! {
    #[test]
    fn fourier_matches_direct(t in 0.0..10.0_f64, omega in 0.1..700.0_f64) {
        // Keep ωt moderate: the direct sin/cos of a huge angle is itself inexact.
        let t = t % (2.0 * PI / omega * 3.0);
        let d = max_abs_diff(&Fourier::<f64, 11>::new(omega).eval(&BasisInput::at(t)), &direct::<11>(omega, t));
        prop_assert!(d < 1e-11, "{}", d);
    }
}

fn input(t: f64, v: f64, v_d: f64, a_d: f64) -> BasisInput<f64> {
    BasisInput { t, v, v_d, a_d }
}

/// Stacks land every function in its slot, in order, and nest.
#[test]
fn stack_order_and_size() {
    let omega = 2.0 * PI;
    // [Fourier(3) | friction | acceleration | velocity], N = 6, each with a distinct scale.
    let b = Stack::<_, _, 5, 1>::new(
        Stack::<_, _, 4, 1>::new(
            Stack::<_, _, 3, 1>::new(
                Fourier::<f64, 3>::new(omega),
                Friction::new(SignFn::Exact, VelocitySource::Measured, -2.0),
            ),
            Acceleration { scale: 3.0 },
        ),
        Velocity {
            source: VelocitySource::Desired,
            scale: -5.0,
        },
    );
    let (t, v, v_d, a_d) = (0.1, -0.4, 0.7, 11.0);
    let phi: SVector<f64, 6> = b.eval(&input(t, v, v_d, a_d));
    let want = [
        1.0,
        (omega * t).cos(),
        (omega * t).sin(),
        -2.0 * -1.0,
        3.0 * a_d,
        -5.0 * v_d,
    ];
    for (i, w) in want.iter().enumerate() {
        assert!((phi[i] - w).abs() < 1e-14, "slot {i}: {} vs {w}", phi[i]);
    }

    // The order of (35): [sgn(v), v̇_d, v, 1, cos ωt, sin ωt, …] with m = 2, N = 3 + 5 = 8.
    let b35 = Stack::<_, _, 3, 5>::new(
        Stack::<_, _, 2, 1>::new(
            Stack::<_, _, 1, 1>::new(
                Friction::new(SignFn::Exact, VelocitySource::Measured, 1.0),
                Acceleration { scale: 1.0 },
            ),
            Velocity {
                source: VelocitySource::Measured,
                scale: 1.0,
            },
        ),
        Fourier::<f64, 5>::new(omega),
    );
    let phi: SVector<f64, 8> = b35.eval(&input(t, v, v_d, a_d));
    let want = [
        -1.0,
        a_d,
        v,
        1.0,
        (omega * t).cos(),
        (omega * t).sin(),
        (2.0 * omega * t).cos(),
        (2.0 * omega * t).sin(),
    ];
    for (i, w) in want.iter().enumerate() {
        assert!(
            (phi[i] - w).abs() < 1e-14,
            "(35) slot {i}: {} vs {w}",
            phi[i]
        );
    }
}

/// Generic code that needs a `Basis<T, 4>` accepts `Stack<.., 3, 1>`: the size of a stack is
/// the sum of its parts. (A `Stack<.., 3, 1>` used as `Basis<T, 5>` fails to compile through a
/// `const` assertion; that is not exercised here.)
#[test]
fn stack_3_1_is_a_basis_of_4() {
    fn needs_four<B: Basis<f64, 4>>(b: &B, i: &BasisInput<f64>) -> SVector<f64, 4> {
        b.eval(i)
    }
    let s = Stack::<_, _, 3, 1>::new(Fourier::<f64, 3>::new(1.0), Acceleration { scale: 2.0 });
    let v = needs_four(&s, &input(0.0, 0.0, 0.0, 4.0));
    assert_eq!(v, SVector::<f64, 4>::new(1.0, 1.0, 0.0, 8.0));
}

/// (51): `Φ = [1, cos ωt, sin ωt, −sgn(·)]`, default sign = tanh(v_d / 1 mm/s) of the desired
/// velocity; `motor_regressor_with` gives the exact sign of the measured velocity.
#[test]
fn motor_regressor_values() {
    let omega = 2.0 * PI;
    let r = motor_regressor(omega);
    let t = 0.3;
    for (v_d, want_fric) in [
        (0.1, -1.0),
        (-0.1, 1.0),
        (0.0, 0.0),
        (1e-3, -(1.0_f64).tanh()),
    ] {
        // The measured velocity is deliberately of the other sign: the default reads v_d.
        let phi: SVector<f64, 4> = r.eval(&input(t, -v_d, v_d, 0.0));
        assert!((phi[0] - 1.0).abs() < 1e-15);
        assert!((phi[1] - (omega * t).cos()).abs() < 1e-12);
        assert!((phi[2] - (omega * t).sin()).abs() < 1e-12);
        assert!(
            (phi[3] - want_fric).abs() < 1e-12,
            "v_d = {v_d}: {} vs {want_fric}",
            phi[3]
        );
    }
    let exact = motor_regressor_with(omega, SignFn::Exact, VelocitySource::Measured);
    for (v, want) in [(1e-9, -1.0), (-1e-9, 1.0), (0.0, 0.0)] {
        let phi: SVector<f64, 4> = exact.eval(&input(t, v, -v, 0.0));
        assert_eq!(phi[3], want, "v = {v}");
    }
    // f32 works the same.
    let r32 = motor_regressor(omega as f32);
    let phi32: SVector<f32, 4> = r32.eval(&BasisInput {
        t: 0.25,
        v: 0.0,
        v_d: 0.05,
        a_d: 0.0,
    });
    assert!(
        (phi32[1]).abs() < 1e-6 && (phi32[2] - 1.0).abs() < 1e-6 && (phi32[3] + 1.0).abs() < 1e-6
    );
}

/// `MotorBasisParams::default().regressor(ω)` is `motor_regressor(ω)`, and every sign/velocity
/// choice gives what `motor_regressor_with` gives (same struct, same values at sample inputs).
#[test]
fn motor_basis_params_build_the_same_regressor() {
    use arrc_core::basis::{MotorBasisParams, SignKind};
    let omega = 2.0 * PI;
    let d = MotorBasisParams::<f64>::default();
    assert_eq!(d.regressor(omega), Ok(motor_regressor(omega)));
    let inputs = [
        BasisInput {
            t: 0.1,
            v: 2e-3,
            v_d: -1e-3,
            a_d: 0.5,
        },
        BasisInput {
            t: 0.7,
            v: -5e-4,
            v_d: 0.0,
            a_d: -0.2,
        },
    ];
    for sign in [SignKind::Smooth, SignKind::Exact] {
        for source in [VelocitySource::Desired, VelocitySource::Measured] {
            for given in [None, Some(200.0 * PI)] {
                let p = MotorBasisParams {
                    omega: given,
                    sign,
                    sign_velocity: source,
                    sign_velocity_scale: 2e-3,
                };
                let sign_fn = match sign {
                    SignKind::Smooth => SignFn::Smooth(2e-3),
                    SignKind::Exact => SignFn::Exact,
                };
                let want = motor_regressor_with(given.unwrap_or(omega), sign_fn, source);
                let got = p.regressor(omega).unwrap();
                assert_eq!(got, want, "{sign:?} {source:?} {given:?}");
                for i in &inputs {
                    let (g, w): (SVector<f64, 4>, SVector<f64, 4>) = (got.eval(i), want.eval(i));
                    assert_eq!(g, w);
                }
            }
        }
    }
}

/// The basis settings are checked by name: ω > 0 (given or defaulted), the smooth sign's scale
/// > 0 (ignored by the exact sign).
#[test]
fn motor_basis_params_validation() {
    use arrc_core::basis::{MotorBasisParams, SignKind};
    use arrc_core::ParamError;
    let d = MotorBasisParams::<f64>::default();
    let bad_omega = MotorBasisParams {
        omega: Some(-1.0),
        ..d
    };
    assert_eq!(
        bad_omega.validate(),
        Err(ParamError::NotPositive { name: "omega" })
    );
    assert_eq!(
        d.regressor(f64::NAN),
        Err(ParamError::NotFinite { name: "omega" })
    );
    assert_eq!(
        d.regressor(0.0),
        Err(ParamError::NotPositive { name: "omega" })
    );
    let bad_scale = MotorBasisParams {
        sign_velocity_scale: 0.0,
        ..d
    };
    assert_eq!(
        bad_scale.regressor(1.0),
        Err(ParamError::NotPositive {
            name: "sign_velocity_scale"
        })
    );
    let exact = MotorBasisParams {
        sign: SignKind::Exact,
        ..bad_scale
    };
    assert!(exact.regressor(1.0).is_ok());
}
