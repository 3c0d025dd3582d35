//! Smooth-basis ARC for the linear motor: (48)-(51).

use nalgebra::SVector;

use super::adaptive::{Adaptation, AdaptiveCore, AdaptiveParams};
use super::form::Motor;
use super::{ControlOutput, MotorInput};
use crate::basis::Basis;
use crate::error::{check, ranges, ParamError};
use crate::real::{c, Real};

/// Parameters of the motor-form ARC (49) with the adaptation law `θ̂̇ = Proj(ΓΦξ)` (39).
///
/// `Default` (for `N = 4`) is the paper's (51) as read in docs/model.md § Readings:
/// θmin = [−2, −2, −2, 0] (the printed `[−2, 2, 2, 0]` is a typo, reading 1), `Ts = 100 µs`
/// (10 kHz).
///
/// Units are those of the motor loop: `u` in V, `y` in m, ξ in m/s. With the `serde` feature
/// the struct reads from and writes to any serde format; a missing field takes its `Default`
/// value, an unknown one is refused, the vectors are lists of `N` numbers, and `ts` is not
/// serialized (see its doc).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(
    feature = "serde",
    serde(
        default,
        deny_unknown_fields,
        bound(
            serialize = "T: Real + serde::Serialize",
            deserialize = "T: Real + serde::Deserialize<'de>, ArcParams<T, N>: Default"
        )
    )
)]
pub struct ArcParams<T, const N: usize> {
    /// `l1 > 0` (1/s) of the error metric ξ = ė1 + l1 e1 (44). Paper (51): 400.
    pub l1: T,
    /// `k > 0` (V·s/m), the gain on ξ in u_s1 = −kξ − k_e e1 − k_a e1² ξ (49), bounded below
    /// by (50). Paper (51): 25.
    pub k: T,
    /// `k_e > 0` (V/m), the gain on e1 in u_s1 (49). Paper (51): 25.
    pub k_e: T,
    /// `k_a > 0` (V·s/m³), the gain on e1² ξ in u_s1 (49). Paper (51): 25.
    pub k_a: T,
    /// `ε > 0` (V·m/s) of u_s2 = −(h²/4ε) ξ (49): the attenuation level of condition i (42),
    /// `ξ (Δ + u_s2) ≤ ε`. Paper (51): 500.
    pub epsilon: T,
    /// `d_max ≥ 0` (V): bound of the non-periodic disturbance |d| (3), used in `h` (49).
    /// Paper (51): 1.
    pub d_max: T,
    /// θmin (37), one entry per basis function (V for the regressor of (51)): the lower
    /// bounds of the projection (40). Paper (51): [−2, −2, −2, 0].
    #[cfg_attr(feature = "serde", serde(with = "crate::serde_vec"))]
    pub theta_min: SVector<T, N>,
    /// θmax (37), one entry per basis function (V for (51)). Paper (51): [2, 2, 2, 0.15].
    #[cfg_attr(feature = "serde", serde(with = "crate::serde_vec"))]
    pub theta_max: SVector<T, N>,
    /// Initial estimate θ̂(0) (V for (51)), inside [θmin, θmax]. Paper (51): [0, 0, 0, 0.1].
    #[cfg_attr(feature = "serde", serde(with = "crate::serde_vec"))]
    pub theta_hat0: SVector<T, N>,
    /// Diagonal of the adaptation rate Γ ≥ 0 of θ̂̇ = Proj(ΓΦξ) (39) (V/m for (51)); a zero
    /// entry freezes that component. Paper (51): [1000, 1000, 1000, 0].
    #[cfg_attr(feature = "serde", serde(with = "crate::serde_vec"))]
    pub gamma: SVector<T, N>,
    /// Override of the bound `h ≥ 0` (V) of u_s2 (49); `None` (the default) evaluates
    /// `‖θmax−θmin‖·‖Φ‖ + d_max` every sample (docs/model.md § Readings, 2).
    pub h: Option<T>,
    /// Output limit `u_max > 0` (V): `|u|` is clamped to it and the sample reported
    /// [`Status::Saturated`](crate::Status::Saturated) (the parts stay as computed, θ̂ adapts
    /// as usual). `None` (the default): the law (49) unlimited, as in the paper.
    pub u_max: Option<T>,
    /// Sample period `Ts > 0` (s) of the Euler step of the adaptation law (39). Default 100 µs.
    ///
    /// Not serialized (`#[serde(skip)]`): the sample time is a property of the loop the
    /// controller runs in, not a tuning parameter, so a configuration file cannot disagree with
    /// the loop; a deserialized struct carries the default and the caller sets the loop's `Ts`.
    #[cfg_attr(feature = "serde", serde(skip))]
    pub ts: T,
}

impl<T: Real> Default for ArcParams<T, 4> {
    fn default() -> Self {
        Self {
            l1: c(400.0),
            k: c(25.0),
            k_e: c(25.0),
            k_a: c(25.0),
            epsilon: c(500.0),
            d_max: c(1.0),
            theta_min: SVector::<T, 4>::new(c(-2.0), c(-2.0), c(-2.0), T::zero()),
            theta_max: SVector::<T, 4>::new(c(2.0), c(2.0), c(2.0), c(0.15)),
            theta_hat0: SVector::<T, 4>::new(T::zero(), T::zero(), T::zero(), c(0.1)),
            gamma: SVector::<T, 4>::new(c(1000.0), c(1000.0), c(1000.0), T::zero()),
            h: None,
            u_max: None,
            ts: c(1e-4),
        }
    }
}

/// Validates θmin, θmax, θ̂(0) and Γ of an adaptation law (37), (39).
pub(crate) fn check_adaptation<T: Real, const N: usize>(
    theta_min: &SVector<T, N>,
    theta_max: &SVector<T, N>,
    theta_hat0: &SVector<T, N>,
    gamma: &SVector<T, N>,
) -> Result<(), ParamError> {
    let bounds = theta_min.iter().zip(theta_max.iter());
    for (i, ((&lo, &hi), (&th, &g))) in bounds.zip(theta_hat0.iter().zip(gamma.iter())).enumerate()
    {
        check::bounds(("theta_min", "theta_max", "theta_hat0"), i, lo, hi, th)?;
        check::in_range("gamma", g, ranges::GAIN0)?;
    }
    Ok(())
}

/// Validates an optional override of `h`.
pub(crate) fn check_h<T: Real>(h: Option<T>) -> Result<(), ParamError> {
    match h {
        Some(h) => check::in_range("h", h, ranges::GAIN0),
        None => Ok(()),
    }
}

impl<T: Real, const N: usize> ArcParams<T, N> {
    /// Checks every field; the error names the first offending one.
    pub fn validate(&self) -> Result<(), ParamError> {
        check::in_range("l1", self.l1, ranges::GAIN)?;
        check::in_range("k", self.k, ranges::GAIN)?;
        check::in_range("k_e", self.k_e, ranges::GAIN)?;
        check::in_range("k_a", self.k_a, ranges::GAIN)?;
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

/// The smooth-basis adaptive robust controller for the linear motor, (48)-(51):
///
/// ```text
/// u = u_a + u_s1 + u_s2,   u_a = −Φᵀθ̂,
/// u_s1 = −kξ − k_e e1 − k_a e1² ξ,   u_s2 = −(h²/4ε) ξ,
/// θ̂ ← clamp(θ̂ + Ts Γ Φ ξ, θmin, θmax)      (Euler step of θ̂̇ = Proj(ΓΦξ), then (6))
/// ```
///
/// `u` of a sample uses θ̂ before that sample's update. The basis `B` (size `N`) is any
/// [`Basis`]; [`crate::basis::motor_regressor`] gives the one of (51).
#[derive(Debug, Clone)]
pub struct Arc<T: Real, B, const N: usize>(AdaptiveCore<T, ArcParams<T, N>, B, N>);

impl<T: Real, const N: usize> AdaptiveParams<T, N> for ArcParams<T, N> {
    type Form = Motor<T>;

    #[inline]
    fn form(&self) -> Motor<T> {
        Motor {
            l1: self.l1,
            k: self.k,
            k_e: self.k_e,
            k_a: self.k_a,
        }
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

impl<T: Real, B: Basis<T, N>, const N: usize> Arc<T, B, N> {
    /// Builds the controller after validating `params` and the basis ([`Basis::validate`]).
    pub fn new(params: ArcParams<T, N>, basis: B) -> Result<Self, ParamError> {
        params.validate()?;
        basis.validate()?;
        Ok(Self(AdaptiveCore::new(params, basis)))
    }

    /// One sample: computes `u` and its parts, then adapts θ̂.
    ///
    /// A non-finite input (or a non-finite intermediate) returns [`ControlOutput::held`] and
    /// leaves θ̂ unchanged. `u` is limited to `±u_max` when set
    /// ([`Status::Saturated`](crate::Status::Saturated)).
    pub fn step(&mut self, input: &MotorInput<T>) -> ControlOutput<T> {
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
    pub fn params(&self) -> &ArcParams<T, N> {
        self.0.params()
    }

    /// The basis Φ.
    pub fn basis(&self) -> &B {
        self.0.basis()
    }
}

/// The state: θ̂.
impl<T: Real, B, const N: usize> crate::state::State<T> for Arc<T, B, N> {
    fn visit_state(&mut self, v: &mut dyn crate::state::StateVisitor<T>) {
        self.0.visit_state(v);
    }
}
