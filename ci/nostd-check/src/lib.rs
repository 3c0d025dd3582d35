//! Builds and links every arrc-core controller, in f32 and f64, in a `no_std` final artifact
//! with no global allocator: if arrc-core (with default features off) pulled in `std`, the
//! duplicate `panic_impl` lang item would fail the build; if it allocated, the missing
//! `#[global_allocator]` would. Memories live in local arrays.
#![no_std]

use arrc_core::basis::{motor_regressor, Fourier};
use arrc_core::{
    Arc, ArcParams, Arrc, ArrcParams, Baseline, BaselineParams, Dtrc, DtrcLoop, DtrcParams,
    FirstOrderArc, FirstOrderArcParams, FirstOrderArrc, FirstOrderArrcParams, FirstOrderInput,
    MotorInput, Real,
};
use nalgebra::SVector;

#[panic_handler]
fn panic(_: &core::panic::PanicInfo<'_>) -> ! {
    loop {}
}

/// Converts an f64 constant.
fn c<T: Real>(x: f64) -> T {
    arrc_core::c(x)
}

/// Constructs every controller and steps each `steps` times; returns the sum of their outputs
/// (NaN if a constructor refused its parameters), so nothing can be optimised away.
fn step_all<T: Real>(y: T, v: T, steps: u32) -> T {
    let omega = c::<T>(core::f64::consts::TAU);
    let Ok(mut arc) = Arc::new(ArcParams::<T, 4>::default(), motor_regressor(omega)) else {
        return c(f64::NAN);
    };
    let fo_arc_params = FirstOrderArcParams::<T, 5> {
        k_s1: c(10.0),
        epsilon: c(0.1),
        d_max: c(0.5),
        theta_min: SVector::repeat(c(-1.0)),
        theta_max: SVector::repeat(c(1.0)),
        theta_hat0: SVector::zeros(),
        gamma: SVector::repeat(c(100.0)),
        h: None,
        ts: c(1e-4),
        ..Default::default()
    };
    let Ok(mut fo_arc) = FirstOrderArc::new(fo_arc_params, Fourier::<T, 5>::new(omega)) else {
        return c(f64::NAN);
    };
    let Ok(mut arrc) = Arrc::new(ArrcParams::<T>::default(), [T::zero(); 64]) else {
        return c(f64::NAN);
    };
    let fo_arrc_params = FirstOrderArrcParams::<T> {
        k_s1: c(10.0),
        epsilon: c(0.1),
        gamma: c(5.0),
        phi_min: c(-1.0),
        phi_max: c(1.0),
        phi_hat0: T::zero(),
        d_max: c(0.5),
        h: None,
        decimation: 1,
        ..Default::default()
    };
    let Ok(mut fo_arrc) = FirstOrderArrc::new(fo_arrc_params, [T::zero(); 32]) else {
        return c(f64::NAN);
    };
    let Ok(mut baseline) = Baseline::new(BaselineParams::<T>::default()) else {
        return c(f64::NAN);
    };
    let Ok(mut dtrc) = Dtrc::new(DtrcParams::<T>::default(), [T::zero(); 100]) else {
        return c(f64::NAN);
    };
    let Ok(mut dtrc_loop) = DtrcLoop::new(
        BaselineParams::default(),
        DtrcParams::default(),
        [T::zero(); 100],
    ) else {
        return c(f64::NAN);
    };
    let mut sum = T::zero();
    let ts = c::<T>(1e-4);
    let mut t = T::zero();
    for _ in 0..steps {
        let m = MotorInput {
            t,
            y,
            v,
            y_d: T::zero(),
            v_d: T::zero(),
            a_d: T::zero(),
        };
        let f = FirstOrderInput {
            t,
            x: y,
            x_d: T::zero(),
            x_d_dot: T::zero(),
        };
        sum += arc.step(&m).u;
        sum += fo_arc.step(&f).u;
        sum += arrc.step(&m).u;
        sum += fo_arrc.step(&f).u;
        sum += baseline.step(&m).u;
        sum += dtrc.step(-y);
        sum += dtrc_loop.step(&m).u;
        t += ts;
    }
    sum
}

/// Steps every controller in f32 and in f64 (C ABI, so the symbol is kept in the archive).
#[no_mangle]
pub extern "C" fn arrc_nostd_step(y: f32, v: f32, steps: u32) -> f32 {
    let s32 = step_all::<f32>(y, v, steps);
    let s64 = step_all::<f64>(f64::from(y), f64::from(v), steps);
    s32 + s64 as f32
}

/// The start-up gain check of (50) in f32 and f64 (C ABI, so the symbol is kept): the margin of
/// `k` for the paper's (51) gains against the given constants, or -1 when they fail (50).
#[no_mangle]
pub extern "C" fn arrc_nostd_require_gains(g1: f32, g3: f32) -> f32 {
    fn margin<T: Real>(g1: T, g3: T) -> T {
        let gammas = arrc_core::Gammas {
            g1,
            g2: T::zero(),
            g3,
            g4: T::zero(),
        };
        let gains = arrc_core::MotorGains::from(&ArcParams::<T, 4>::default());
        match arrc_core::require_gains(&gammas, &gains) {
            Ok(m) => m.k,
            Err(_) => -T::one(),
        }
    }
    margin::<f32>(g1, g3) + margin::<f64>(f64::from(g1), f64::from(g3)) as f32
}
