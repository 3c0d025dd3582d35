//! What differs between the motor form (43)-(51) and the first-order system (1): the error
//! metric, `u_s1` and the feed-forward term. The ARC and ARRC laws are written once over it
//! ([`super::adaptive`], [`super::repetitive`]).

use super::{FirstOrderInput, MotorInput};
use crate::basis::BasisInput;
use crate::real::Real;
use crate::robust::{u_s1_first_order, u_s1_motor, xi};

/// One form of the plant: its input and its robust feedback `u_s1`.
pub(crate) trait Form<T: Real> {
    /// The per-sample input.
    type Input;

    /// `true` when every field of `input` is finite.
    fn is_finite(input: &Self::Input) -> bool;

    /// The signals the basis sees.
    fn basis_input(input: &Self::Input) -> BasisInput<T>;

    /// `(e, s)`: the tracking error (`e1 = y − y_d`, or `z = x − x_d`) and the error metric
    /// the laws adapt on (`ξ = ė1 + l1 e1` (44), or `z`).
    fn errors(&self, input: &Self::Input) -> (T, T);

    /// `u_s1` of (49) or (12).
    fn u_s1(&self, e: T, s: T) -> T;

    /// `u_a` from the model compensation `base` (`−Φᵀθ̂` or `−φ̂_d`): `base` itself for the
    /// motor, `base + ẋ_d` on system (1) (9), (38).
    fn u_a(base: T, input: &Self::Input) -> T;
}

/// The motor form: `ξ = ė1 + l1 e1` (44), `u_s1 = −kξ − k_e e1 − k_a e1² ξ` (49).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Motor<T> {
    pub l1: T,
    pub k: T,
    pub k_e: T,
    pub k_a: T,
}

impl<T: Real> Form<T> for Motor<T> {
    type Input = MotorInput<T>;

    #[inline]
    fn is_finite(input: &MotorInput<T>) -> bool {
        input.is_finite()
    }

    #[inline]
    fn basis_input(input: &MotorInput<T>) -> BasisInput<T> {
        input.basis_input()
    }

    #[inline]
    fn errors(&self, input: &MotorInput<T>) -> (T, T) {
        let e1 = input.y - input.y_d;
        (e1, xi(self.l1, e1, input.v - input.v_d))
    }

    #[inline]
    fn u_s1(&self, e: T, s: T) -> T {
        u_s1_motor(self.k, self.k_e, self.k_a, e, s)
    }

    #[inline]
    fn u_a(base: T, _: &MotorInput<T>) -> T {
        base
    }
}

/// System (1): `z = x − x_d`, `u_s1 = −k_s1 z` (12).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct FirstOrder<T> {
    pub k_s1: T,
}

impl<T: Real> Form<T> for FirstOrder<T> {
    type Input = FirstOrderInput<T>;

    #[inline]
    fn is_finite(input: &FirstOrderInput<T>) -> bool {
        input.is_finite()
    }

    #[inline]
    fn basis_input(input: &FirstOrderInput<T>) -> BasisInput<T> {
        input.basis_input()
    }

    #[inline]
    fn errors(&self, input: &FirstOrderInput<T>) -> (T, T) {
        let z = input.x - input.x_d;
        (z, z)
    }

    #[inline]
    fn u_s1(&self, _: T, s: T) -> T {
        u_s1_first_order(self.k_s1, s)
    }

    #[inline]
    fn u_a(base: T, input: &FirstOrderInput<T>) -> T {
        base + input.x_d_dot
    }
}
