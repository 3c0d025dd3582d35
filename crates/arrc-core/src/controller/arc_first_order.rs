//! Smooth-basis ARC for the first-order system (1): (36)-(39).

use nalgebra::SVector;

use super::adaptive::{Adaptation, AdaptiveCore, AdaptiveParams};
use super::arc::{check_adaptation, check_h};
use super::form::FirstOrder;
use super::{ControlOutput, FirstOrderInput};
use crate::basis::Basis;
use crate::error::{check, ranges, ParamError};
use crate::real::{c, Real};

/// Parameters of the first-order ARC (38)-(39).
///
/// Units follow the state `x` of system (1): z = x − x_d, u and φ in units of x per second.
/// The paper gives no numbers for system (1); `Default` (any `N`) is the simulator's
/// `first-order` preset: k_s1 = 20, ε = 0.05, every amplitude bounded by ±2 and adapted at
/// Γ = 5000, d_max = 1, `Ts = 100 µs`. With the `serde` feature: missing fields take the
/// default, unknown ones are refused, vectors are lists of `N` numbers, `ts` is not serialized.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(
    feature = "serde",
    serde(
        default,
        deny_unknown_fields,
        bound(
            serialize = "T: Real + serde::Serialize",
            deserialize = "T: Real + serde::Deserialize<'de>"
        )
    )
)]
pub struct FirstOrderArcParams<T, const N: usize> {
    /// `k_s1 > 0` (1/s) of u_s1 = −k_s1 z (12), chosen `≥ k + p_φ` (13). Default 20.
    pub k_s1: T,
    /// `ε > 0` (x²/s) of condition i (42) and u_s2 = −(h²/4ε) z (14). Default 0.05.
    pub epsilon: T,
    /// `d_max ≥ 0` (x/s): bound of the non-periodic disturbance |d| (3), used in `h`. Default 1.
    pub d_max: T,
    /// θmin (37), one entry per basis function (x/s): lower bounds of the projection (40).
    /// Default −2 for every entry.
    #[cfg_attr(feature = "serde", serde(with = "crate::serde_vec"))]
    pub theta_min: SVector<T, N>,
    /// θmax (37), one entry per basis function (x/s). Default 2 for every entry.
    #[cfg_attr(feature = "serde", serde(with = "crate::serde_vec"))]
    pub theta_max: SVector<T, N>,
    /// Initial estimate θ̂(0) (x/s), inside the bounds. Default 0 for every entry.
    #[cfg_attr(feature = "serde", serde(with = "crate::serde_vec"))]
    pub theta_hat0: SVector<T, N>,
    /// Diagonal of the adaptation rate Γ ≥ 0 of θ̂̇ = Proj(ΓΦz) (39) (1/s²).
    /// Default 5000 for every entry.
    #[cfg_attr(feature = "serde", serde(with = "crate::serde_vec"))]
    pub gamma: SVector<T, N>,
    /// Override of the bound `h ≥ 0` (x/s) of u_s2 (14); `None` (the default) uses
    /// `‖θmax−θmin‖·‖Φ‖ + d_max` each sample.
    pub h: Option<T>,
    /// Output limit `u_max > 0` (x/s): `|u|` is clamped to it and the sample reported
    /// [`Status::Saturated`](crate::Status::Saturated) (the parts stay as computed). `None`
    /// (the default): the law (38) unlimited.
    pub u_max: Option<T>,
    /// Sample period `Ts > 0` (s) of the Euler step of (39). Default 100 µs.
    ///
    /// Not serialized (`#[serde(skip)]`): the sample time belongs to the loop, not to the
    /// tuning; a deserialized struct carries the default and the caller sets the loop's `Ts`.
    #[cfg_attr(feature = "serde", serde(skip))]
    pub ts: T,
}

impl<T: Real, const N: usize> Default for FirstOrderArcParams<T, N> {
    fn default() -> Self {
        Self {
            k_s1: c(20.0),
            epsilon: c(0.05),
            d_max: T::one(),
            theta_min: SVector::repeat(c(-2.0)),
            theta_max: SVector::repeat(c(2.0)),
            theta_hat0: SVector::zeros(),
            gamma: SVector::repeat(c(5000.0)),
            h: None,
            u_max: None,
            ts: c(1e-4),
        }
    }
}

impl<T: Real, const N: usize> FirstOrderArcParams<T, N> {
    /// Checks every field; the error names the first offending one.
    pub fn validate(&self) -> Result<(), ParamError> {
        check::in_range("k_s1", self.k_s1, ranges::GAIN)?;
        check::in_range("epsilon", self.epsilon, ranges::EPSILON)?;
        check::in_range("d_max", self.d_max, ranges::GAIN0)?;
        check::in_range("ts", self.ts, ranges::TS)?;
        check_h(self.h)?;
        check::optional_in_range("u_max", self.u_max, ranges::U_MAX)?;
        check_adaptation(
            &self.theta_min,
            &self.theta_max,
            &self.theta_hat0,
            &self.gamma,
        )
    }
}

/// ARC for `ẋ = φ(x) + u + d` (1) with `φ_d(t) = Φᵀθ` (34), law (38)-(39):
///
/// ```text
/// z = x − x_d,  u = −Φᵀθ̂ + ẋ_d − k_s1 z − (h²/4ε) z,
/// θ̂ ← clamp(θ̂ + Ts Γ Φ z, θmin, θmax)
/// ```
///
/// The basis sees `v = x`, `v_d = x_d`, `a_d = ẋ_d` ([`FirstOrderInput::basis_input`]).
#[derive(Debug, Clone)]
pub struct FirstOrderArc<T: Real, B, const N: usize>(
    AdaptiveCore<T, FirstOrderArcParams<T, N>, B, N>,
);

impl<T: Real, const N: usize> AdaptiveParams<T, N> for FirstOrderArcParams<T, N> {
    type Form = FirstOrder<T>;

    #[inline]
    fn form(&self) -> FirstOrder<T> {
        FirstOrder { k_s1: self.k_s1 }
    }

    #[inline]
    fn adaptation(&self) -> Adaptation<'_, T, N> {
        Adaptation {
            theta_min: &self.theta_min,
            theta_max: &self.theta_max,
            theta_hat0: &self.theta_hat0,
            gamma: &self.gamma,
            epsilon: self.epsilon,
            d_max: self.d_max,
            h: self.h,
            u_max: self.u_max,
            ts: self.ts,
        }
    }
}

impl<T: Real, B: Basis<T, N>, const N: usize> FirstOrderArc<T, B, N> {
    /// Builds the controller after validating `params` and the basis ([`Basis::validate`]).
    pub fn new(params: FirstOrderArcParams<T, N>, basis: B) -> Result<Self, ParamError> {
        params.validate()?;
        basis.validate()?;
        Ok(Self(AdaptiveCore::new(params, basis)))
    }

    /// One sample; non-finite input (or a non-finite intermediate) returns
    /// [`ControlOutput::held`] and keeps θ̂. `u` is limited to `±u_max` when set.
    pub fn step(&mut self, input: &FirstOrderInput<T>) -> ControlOutput<T> {
        self.0.step(input)
    }

    /// Returns θ̂ to θ̂(0).
    pub fn reset(&mut self) {
        self.0.reset();
    }

    /// The current estimate θ̂.
    pub fn theta_hat(&self) -> &SVector<T, N> {
        self.0.theta_hat()
    }

    /// The validated parameters.
    pub fn params(&self) -> &FirstOrderArcParams<T, N> {
        self.0.params()
    }

    /// The basis Φ.
    pub fn basis(&self) -> &B {
        self.0.basis()
    }
}

/// The state: θ̂.
impl<T: Real, B, const N: usize> crate::state::State<T> for FirstOrderArc<T, B, N> {
    fn visit_state(&mut self, v: &mut dyn crate::state::StateVisitor<T>) {
        self.0.visit_state(v);
    }
}
