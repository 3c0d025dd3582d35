//! Shared pieces of the benches: seeded inputs and the controllers under test, built the same way
//! for criterion (`benches/step.rs`), the instruction counts (`benches/instructions.rs`) and the
//! allocation test (`tests/alloc.rs` has its own copy: it is another crate).
//!
//! Inputs come from a fixed-seed xorshift generator (no dependency, same numbers on every
//! machine): a tracking trajectory `y_d = 0.05 (1 − cos 2πt)` sampled at 10 kHz with the time
//! wrapped to one period (so the f32 Fourier terms keep their precision), and a measured position
//! and velocity within a few µm and mm/s of it, so that every branch of the controllers (signs,
//! clamps) is exercised as in a real loop.

#![allow(dead_code)] // every bench binary uses a different subset

use arrc::core::basis::{motor_regressor, Fourier, MotorRegressor};
use arrc::core::{
    c, Arc, ArcParams, Arrc, ArrcParams, BaselineParams, DtrcLoop, DtrcParams, MotorInput, Real,
};
use nalgebra::SVector;

/// Number of pre-computed inputs the benches cycle through (a power of two: the index is masked).
pub const INPUTS: usize = 1 << 12;

/// Sample period of every controller, s (10 kHz).
pub const TS: f64 = 1e-4;

/// xorshift64* with a fixed seed: deterministic, dependency-free bench inputs.
pub struct XorShift(u64);

impl XorShift {
    /// A generator for `seed` (0 is mapped to a non-zero state).
    pub fn new(seed: u64) -> Self {
        Self(seed.max(1))
    }

    /// Uniform in [−1, 1).
    pub fn next_signed(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let x = self.0.wrapping_mul(0x2545_F491_4F6C_DD1D);
        (x >> 11) as f64 * (2.0 / (1u64 << 53) as f64) - 1.0
    }
}

/// `INPUTS` seeded samples of the tracking loop, converted to `T`.
pub fn motor_inputs<T: Real>(seed: u64) -> Vec<MotorInput<T>> {
    let mut rng = XorShift::new(seed);
    let w = 2.0 * core::f64::consts::PI;
    (0..INPUTS)
        .map(|k| {
            let t = (k as f64 * TS) % 1.0;
            let (s, co) = (w * t).sin_cos();
            let (y_d, v_d, a_d) = (0.05 * (1.0 - co), 0.05 * w * s, 0.05 * w * w * co);
            MotorInput {
                t: c(t),
                y: c(y_d + 5e-6 * rng.next_signed()),
                v: c(v_d + 2e-3 * rng.next_signed()),
                y_d: c(y_d),
                v_d: c(v_d),
                a_d: c(a_d),
            }
        })
        .collect()
}

/// The ARC of (51) with the motor regressor (N = 4), paper defaults.
pub fn arc_motor<T: Real>() -> Arc<T, MotorRegressor<T>, 4> {
    let omega = c::<T>(2.0 * core::f64::consts::PI);
    match Arc::new(ArcParams::<T, 4>::default(), motor_regressor(omega)) {
        Ok(a) => a,
        Err(e) => panic!("ARC (51) refused: {e}"),
    }
}

/// An ARC on a Fourier basis of `m = (N − 1)/2` harmonics of 2π rad/s, the gains of (51), every
/// amplitude in [−2, 2] adapted with Γ = 1000.
pub fn arc_fourier<T: Real, const N: usize>() -> Arc<T, Fourier<T, N>, N> {
    let d = ArcParams::<T, 4>::default();
    let params = ArcParams::<T, N> {
        l1: d.l1,
        k: d.k,
        k_e: d.k_e,
        k_a: d.k_a,
        epsilon: d.epsilon,
        d_max: d.d_max,
        theta_min: SVector::repeat(c(-2.0)),
        theta_max: SVector::repeat(c(2.0)),
        theta_hat0: SVector::zeros(),
        gamma: SVector::repeat(c(1000.0)),
        h: None,
        u_max: None,
        ts: c(TS),
    };
    match Arc::new(params, Fourier::new(c(2.0 * core::f64::consts::PI))) {
        Ok(a) => a,
        Err(e) => panic!("Fourier ARC refused: {e}"),
    }
}

/// The ARRC of (52) with a memory of `len` slots, learning at every sample (decimation 1: the
/// period is `len` samples, and every sample reads and writes the memory — the costliest case).
pub fn arrc<T: Real>(len: usize) -> Arrc<T, Vec<T>> {
    let params = ArrcParams::<T> {
        decimation: 1,
        ..ArrcParams::default()
    };
    match Arrc::new(params, vec![T::zero(); len]) {
        Ok(a) => a,
        Err(e) => panic!("ARRC refused: {e}"),
    }
}

/// DTRC (53) with the paper's coefficients in its matched baseline loop, period `n` samples.
pub fn dtrc<T: Real>(n: usize) -> DtrcLoop<T, Vec<T>> {
    match DtrcLoop::new(
        BaselineParams::default(),
        DtrcParams::default(),
        vec![T::zero(); n],
    ) {
        Ok(d) => d,
        Err(e) => panic!("DTRC refused: {e}"),
    }
}

/// Seeded (θ̂, Γ, τ, θmin, θmax) for the projection alone: θ̂ starts inside [−1, 1] and takes
/// random steps of up to ±0.1 (Γ = 1000, Ts = 10⁻⁴, |τ| ≤ 1), so components reach their bounds
/// now and then, as estimates do in a loop.
pub struct ProjCase<T: Real, const N: usize> {
    /// Estimate, updated in place.
    pub theta: SVector<T, N>,
    /// Diagonal of Γ.
    pub gamma: SVector<T, N>,
    /// `INPUTS` increments τ.
    pub taus: Vec<SVector<T, N>>,
    /// Lower bounds.
    pub min: SVector<T, N>,
    /// Upper bounds.
    pub max: SVector<T, N>,
}

/// A projection case of size `N`.
pub fn proj_case<T: Real, const N: usize>(seed: u64) -> ProjCase<T, N> {
    let mut rng = XorShift::new(seed);
    let mut v = |scale: f64| SVector::<T, N>::from_fn(|_, _| c(scale * rng.next_signed()));
    ProjCase {
        theta: v(1.0),
        gamma: SVector::repeat(c(1000.0)),
        taus: (0..INPUTS).map(|_| v(1.0)).collect(),
        min: SVector::repeat(c(-1.0)),
        max: SVector::repeat(c(1.0)),
    }
}
