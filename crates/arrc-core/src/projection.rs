//! Discontinuous projection, (6) for a scalar estimate and (40) per component of a vector.
//!
//! On a sampled controller the adaptation law θ̂̇ = Proj_θ̂(Γ Φ ξ) (39) is implemented as one
//! explicit Euler step followed by clamping every component to `[θmin_i, θmax_i]`
//! ([`project_step`]). The clamp is exactly the scalar map (6), so property P1 (7) — the estimate
//! never leaves its bounds — holds at every sample, and the discrete form of P2 (8),
//! `θ̃ᵀ (Γ⁻¹ (Proj(θ̂ + Γτ) − θ̂) − τ) ≤ 0` for every θ inside the bounds, holds as well.
//!
//! Non-finite values never enter an estimate: a NaN or infinite increment leaves that component
//! as it was.

use nalgebra::SVector;

use crate::real::{finite, Real};

/// The scalar projection (6): `max` if `value > max`, `min` if `value < min`, `value` otherwise.
///
/// A NaN `value` returns `fallback` (the caller passes the previous estimate), so NaN cannot
/// reach an estimate. ±∞ are clamped to the bound on their side like any other value.
#[inline]
pub fn proj<T: Real>(value: T, min: T, max: T, fallback: T) -> T {
    if value > max {
        max
    } else if value < min {
        min
    } else if finite(value) {
        value
    } else {
        fallback
    }
}

/// The continuous-time vector projection (40): component `i` of `tau` is set to 0 when θ̂_i sits
/// on its upper bound and τ_i > 0, or on its lower bound and τ_i < 0; it passes unchanged
/// otherwise.
///
/// Used for analysis and tests; the controllers use its discrete form [`project_step`].
pub fn proj_rate<T: Real, const N: usize>(
    theta_hat: &SVector<T, N>,
    tau: &SVector<T, N>,
    min: &SVector<T, N>,
    max: &SVector<T, N>,
) -> SVector<T, N> {
    let mut out = *tau;
    let bounds = min.iter().zip(max.iter());
    for ((o, &th), (&lo, &hi)) in out.iter_mut().zip(theta_hat.iter()).zip(bounds) {
        if (th >= hi && *o > T::zero()) || (th <= lo && *o < T::zero()) {
            *o = T::zero();
        }
    }
    out
}

/// One sample of (39): `θ̂ ← clamp(θ̂ + Ts · Γ ∘ τ, θmin, θmax)` with `τ = Φ ξ` and Γ diagonal
/// (`gamma` holds its diagonal). Components whose increment is not finite are left unchanged.
#[inline]
pub fn project_step<T: Real, const N: usize>(
    theta_hat: &mut SVector<T, N>,
    gamma: &SVector<T, N>,
    tau: &SVector<T, N>,
    ts: T,
    min: &SVector<T, N>,
    max: &SVector<T, N>,
) {
    // Iterators rather than indices: nothing here can panic. Slice iterators, not nalgebra's
    // strided matrix iterators: the five-way zip of those cost ~50 instructions per component
    // (benches/README.md); over contiguous slices the loop is a few instructions per component.
    let bounds = min.as_slice().iter().zip(max.as_slice());
    let rates = gamma.as_slice().iter().zip(tau.as_slice());
    let estimates = theta_hat.as_mut_slice().iter_mut();
    for ((th, (&g, &ta)), (&lo, &hi)) in estimates.zip(rates).zip(bounds) {
        let old = *th;
        let step = ts * g * ta;
        let new = if finite(step) { old + step } else { old };
        // `proj(new, lo, hi, old)` written as selects the compiler can vectorise: ±∞ clamp to
        // their bound like any value, and only a NaN (which fails both comparisons) falls back
        // to `old` — the same result as `proj` for every input, with `lo ≤ hi`.
        let clamped = if new > hi { hi } else { new };
        let clamped = if clamped < lo { lo } else { clamped };
        #[allow(clippy::eq_op)] // `x == x` is false exactly for NaN
        let is_number = clamped == clamped;
        *th = if is_number { clamped } else { old };
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The select form inside `project_step` gives exactly `proj(old + step, lo, hi, old)`,
    /// including ±∞, NaN, signed zeros and values on the bounds.
    #[test]
    fn project_step_equals_proj_of_the_euler_step() {
        let specials = [
            0.0,
            -0.0,
            1e-300,
            -2.0,
            -1.0,
            -0.5,
            0.5,
            1.0,
            2.0,
            1e300,
            f64::MAX,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
        ];
        let (lo, hi) = (-1.0, 1.0);
        for &old in &[-1.0, -0.25, 0.0, -0.0, 0.75, 1.0] {
            for &tau in &specials {
                let mut th = SVector::<f64, 1>::new(old);
                project_step(
                    &mut th,
                    &SVector::<f64, 1>::new(1.0),
                    &SVector::<f64, 1>::new(tau),
                    1.0,
                    &SVector::<f64, 1>::new(lo),
                    &SVector::<f64, 1>::new(hi),
                );
                let new = if tau.is_finite() { old + tau } else { old };
                let want = proj(new, lo, hi, old);
                assert_eq!(th[0].to_bits(), want.to_bits(), "old {old} tau {tau}");
            }
        }
    }
}
