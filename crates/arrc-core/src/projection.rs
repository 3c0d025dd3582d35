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
    // Iterators rather than indices: nothing here can panic.
    let bounds = min.iter().zip(max.iter());
    let rates = gamma.iter().zip(tau.iter());
    for ((th, (&g, &ta)), (&lo, &hi)) in theta_hat.iter_mut().zip(rates).zip(bounds) {
        let old = *th;
        let step = ts * g * ta;
        let new = if finite(step) { old + step } else { old };
        *th = proj(new, lo, hi, old);
    }
}
