//! Robust feedback: (12)-(14) for the first-order system (1) and the motor form (49).
//!
//! Both use the same smooth choice of `u_s2`: `u_s2 = −(h²/4ε)·s` for the error metric `s`
//! (`z` or `ξ`). With any `h ≥ |uncertainty|` it satisfies condition ii `s·u_s2 ≤ 0` trivially and
//! condition i because `s·(Δ + u_s2) ≤ |s|h − h²s²/4ε ≤ ε` (complete the square).

use crate::real::{c, Real};

/// The bound `h` of (49) as we read it (docs/model.md § Readings, 2):
/// `h = ‖θmax − θmin‖ · ‖Φ‖ + d_max`, which bounds `|Φᵀθ̃| + |d|` (condition i of (42)).
#[inline]
pub fn h_bound<T: Real>(range_norm: T, phi_norm: T, d_max: T) -> T {
    range_norm * phi_norm + d_max
}

/// `u_s2 = −(h²/4ε)·s`, the smooth robust term of (49) (and a valid choice for (14)).
#[inline]
pub fn u_s2<T: Real>(h: T, epsilon: T, s: T) -> T {
    -(h * h / (c::<T>(4.0) * epsilon)) * s
}

/// `u_s1 = −k_s1·z` of (12) for the first-order system, with `k_s1 ≥ k + p_φ` (13).
#[inline]
pub fn u_s1_first_order<T: Real>(k_s1: T, z: T) -> T {
    -k_s1 * z
}

/// `u_s1 = −kξ − k_e e1 − k_a e1² ξ` of (49) for the linear motor.
#[inline]
pub fn u_s1_motor<T: Real>(k: T, k_e: T, k_a: T, e1: T, xi: T) -> T {
    -k * xi - k_e * e1 - k_a * e1 * e1 * xi
}

/// The error metric ξ of (44): `ξ = ė1 + l1·e1` with `e1 = y − y_d`, `ė1 = v − v_d`.
#[inline]
pub fn xi<T: Real>(l1: T, e1: T, e1_dot: T) -> T {
    e1_dot + l1 * e1
}
