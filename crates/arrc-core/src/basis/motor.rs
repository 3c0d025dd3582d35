//! The regressor of (51) for the linear motor, and its settings as one parameter struct.

use super::{Fourier, Friction, Stack, VelocitySource};
use crate::error::{check, ParamError};
use crate::real::{c, Real, SignFn};

/// The ready-made regressor of (51) for the linear motor:
/// `Φ = [1, cos ωt, sin ωt, −sgn(v)]ᵀ`, i.e. a one-harmonic [`Fourier`] basis stacked with a
/// [`Friction`] term.
///
/// The friction entry is `−sgn(·)` (docs/model.md § Readings, 3) so that θ4 ∈ [0, 0.15] is the
/// Coulomb amplitude A_f and `u_a = −Φᵀθ̂` compensates friction with the right sign.
pub type MotorRegressor<T> = Stack<Fourier<T, 3>, Friction<T>, 3, 1>;

/// Builds the regressor of (51) for the fundamental `omega` (rad/s): 2π for the tracking
/// experiments (T = 1 s), 200π for set-point regulation (docs/model.md § Readings, 4).
///
/// The friction sign defaults to the smooth sign `tanh(v_d / 1 mm/s)` of the **desired**
/// velocity: (46) defines φ_d(t) on the desired trajectory (`F_fn(ẏ_d)`), and the measured
/// velocity — differences of a 1 µm encoder — is too coarse near reversals for an exact sign.
/// The paper prints `sgn(ẋ2)`; [`motor_regressor_with`] gives that reading too.
pub fn motor_regressor<T: Real>(omega: T) -> MotorRegressor<T> {
    motor_regressor_with(omega, SignFn::Smooth(c(1e-3)), VelocitySource::Desired)
}

/// [`motor_regressor`] with the friction sign function and its velocity chosen by the caller.
pub fn motor_regressor_with<T: Real>(
    omega: T,
    sign: SignFn<T>,
    source: VelocitySource,
) -> MotorRegressor<T> {
    Stack::new(Fourier::new(omega), Friction::new(sign, source, -T::one()))
}

/// Which sign function the friction entry `−sgn(v)` of the regressor (51) uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "lowercase"))]
pub enum SignKind {
    /// `"smooth"`: `tanh(v / sign_velocity_scale)`, continuous at zero velocity
    /// (docs/model.md § Readings, 3). The default.
    #[default]
    Smooth,
    /// `"exact"`: `sgn(v)` as printed in (51), with `sgn(0) = 0`.
    Exact,
}

/// The settings of the motor regressor (51) `Φ = [1, cos ωt, sin ωt, −sgn(v)]ᵀ`, declared once
/// for every caller (simulator, scenario files, Python). `Default`: the task frequency of the
/// caller, the smooth sign of the desired velocity with a 1 mm/s scale, i.e. exactly
/// [`motor_regressor`].
///
/// With the `serde` feature: missing fields take the default, unknown ones are refused, the
/// enums are the lowercase strings `"smooth"`/`"exact"` and `"desired"`/`"measured"`.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct MotorBasisParams<T> {
    /// Fundamental frequency ω (rad/s) of the Fourier terms `cos ωt`, `sin ωt` of (33), (51);
    /// `> 0`. `None` (the default): the caller's task frequency `2π/T` (2π for the tracking
    /// experiments, 200π for regulation).
    pub omega: Option<T>,
    /// Sign function of the friction entry `−sgn(v)` of (51): `"smooth"` (default) or
    /// `"exact"`.
    pub sign: SignKind,
    /// Velocity the friction sign reads: `"desired"` ẏ_d (default; φ_d(t) of (46) is defined on
    /// the desired trajectory) or `"measured"` ẋ2 (the paper's printed `sgn(ẋ2)` in (51)).
    pub sign_velocity: VelocitySource,
    /// Velocity scale `v_s > 0` (m/s) of the smooth sign `tanh(v / v_s)`; read only when
    /// `sign` is `"smooth"`. Default 1e-3 (1 mm/s).
    pub sign_velocity_scale: T,
}

impl<T: Real> Default for MotorBasisParams<T> {
    fn default() -> Self {
        Self {
            omega: None,
            sign: SignKind::Smooth,
            sign_velocity: VelocitySource::Desired,
            sign_velocity_scale: c(1e-3),
        }
    }
}

impl<T: Real> MotorBasisParams<T> {
    /// Checks every field; the error names the first offending one: `omega` finite and `> 0`
    /// when given, `sign_velocity_scale` finite and `> 0` when the sign is smooth.
    pub fn validate(&self) -> Result<(), ParamError> {
        if let Some(omega) = self.omega {
            check::positive("omega", omega)?;
        }
        if self.sign == SignKind::Smooth {
            check::positive("sign_velocity_scale", self.sign_velocity_scale)?;
        }
        Ok(())
    }

    /// The sign function these settings select.
    pub fn sign_fn(&self) -> SignFn<T> {
        match self.sign {
            SignKind::Smooth => SignFn::Smooth(self.sign_velocity_scale),
            SignKind::Exact => SignFn::Exact,
        }
    }

    /// Builds the regressor, `omega` defaulting to `default_omega` (rad/s, the caller's
    /// `2π/T`): the same value as
    /// `motor_regressor_with(omega, self.sign_fn(), self.sign_velocity)`. Refuses invalid
    /// settings ([`MotorBasisParams::validate`]) and a `default_omega` that is not finite and
    /// `> 0` when it is used.
    pub fn regressor(&self, default_omega: T) -> Result<MotorRegressor<T>, ParamError> {
        self.validate()?;
        let omega = match self.omega {
            Some(omega) => omega,
            None => {
                check::positive("omega", default_omega)?;
                default_omega
            }
        };
        Ok(motor_regressor_with(
            omega,
            self.sign_fn(),
            self.sign_velocity,
        ))
    }
}
