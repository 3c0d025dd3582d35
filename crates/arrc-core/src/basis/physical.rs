//! The physical basis terms of Remark 3.1 / (35): friction sign, desired acceleration, velocity.
//!
//! Each is a basis of size 1 with a `scale` (usually `−1` for the motor, so that the amplitude is
//! the positive physical coefficient: `φ_d = −Mÿ_d − Bẏ_d − A_f sgn(ẏ_d) − …` in (46) and
//! `u_a = −Φᵀθ̂` give θ = [M, B, A_f] with Φ = [−ÿ_d, −ẏ_d, −sgn(ẏ_d)]). Stack them with
//! [`super::Stack`] and a [`super::Fourier`] basis to build (35).

use nalgebra::SVector;

use super::{Basis, BasisInput};
use crate::error::{check, ParamError};
use crate::real::{Real, SignFn};

/// Which velocity a physical term reads. With the `serde` feature: the lowercase strings
/// `"measured"` and `"desired"`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "lowercase"))]
pub enum VelocitySource {
    /// `"measured"`: the measured velocity `v` (the paper's `sgn(ẋ2)` in (51)).
    Measured,
    /// `"desired"`: the desired velocity `v_d = ẏ_d` (noise free; what φ_d(t) of (46) is
    /// defined on).
    #[default]
    Desired,
}

impl VelocitySource {
    #[inline]
    fn pick<T: Real>(self, input: &BasisInput<T>) -> T {
        match self {
            VelocitySource::Measured => input.v,
            VelocitySource::Desired => input.v_d,
        }
    }
}

/// Coulomb friction regressor `scale · sgn(v)` (Remark 3.1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Friction<T> {
    /// Exact or smooth sign.
    pub sign: SignFn<T>,
    /// Measured or desired velocity.
    pub source: VelocitySource,
    /// Multiplier (−1 for the motor convention of (51), docs/model.md § Readings, 3).
    pub scale: T,
}

impl<T: Real> Friction<T> {
    /// A friction term `scale · sign(source velocity)`.
    pub fn new(sign: SignFn<T>, source: VelocitySource, scale: T) -> Self {
        Self {
            sign,
            source,
            scale,
        }
    }
}

impl<T: Real> Basis<T, 1> for Friction<T> {
    fn validate(&self) -> Result<(), ParamError> {
        if let SignFn::Smooth(vs) = self.sign {
            check::positive("sign_velocity_scale", vs)?;
        }
        check::finite_val("scale", self.scale)
    }

    #[inline]
    fn eval(&self, input: &BasisInput<T>) -> SVector<T, 1> {
        SVector::<T, 1>::new(self.scale * self.sign.eval(self.source.pick(input)))
    }
}

/// Inertia regressor `scale · v̇_d` (desired acceleration, Remark 3.1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Acceleration<T> {
    /// Multiplier (−1 for the motor convention).
    pub scale: T,
}

impl<T: Real> Basis<T, 1> for Acceleration<T> {
    fn validate(&self) -> Result<(), ParamError> {
        check::finite_val("scale", self.scale)
    }

    #[inline]
    fn eval(&self, input: &BasisInput<T>) -> SVector<T, 1> {
        SVector::<T, 1>::new(self.scale * input.a_d)
    }
}

/// Damping regressor `scale · v` (Remark 3.1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Velocity<T> {
    /// Measured or desired velocity.
    pub source: VelocitySource,
    /// Multiplier (−1 for the motor convention).
    pub scale: T,
}

impl<T: Real> Basis<T, 1> for Velocity<T> {
    fn validate(&self) -> Result<(), ParamError> {
        check::finite_val("scale", self.scale)
    }

    #[inline]
    fn eval(&self, input: &BasisInput<T>) -> SVector<T, 1> {
        SVector::<T, 1>::new(self.scale * self.source.pick(input))
    }
}
