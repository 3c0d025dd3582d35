//! Known basis functions Φ whose amplitudes θ the smooth-basis ARC adapts, (31)-(35).
//!
//! A basis of size `N` maps the signals of one sample ([`BasisInput`]) to a regressor
//! `Φ ∈ ℝᴺ`; the periodic uncertainty is then modelled as `φ_d(t) = Φᵀθ` (34). The size is a
//! const generic, so a controller's estimate vector has its length fixed in the type, and
//! [`Stack`] joins two bases into one whose total size is checked when the program is compiled.

mod fourier;
mod motor;
mod physical;
mod sin_cos;
mod stack;

pub use fourier::Fourier;
pub use motor::{
    motor_regressor, motor_regressor_with, MotorBasisParams, MotorRegressor, SignKind,
};
pub use physical::{Acceleration, Friction, Velocity, VelocitySource};
pub use sin_cos::{sin_cos_f32, SIN_COS_F32_LIMIT};
pub use stack::Stack;

use nalgebra::SVector;

use crate::error::ParamError;
use crate::real::Real;

/// The signals of one sample a basis may depend on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BasisInput<T> {
    /// Time `t` (s). Fourier terms use `ω t`; with `f32` keep `t` wrapped to one period of the
    /// basis (the controllers in this crate take `t` from the caller as is).
    pub t: T,
    /// Measured velocity `v` (m/s) — `ẋ2` in (51), `v` in (35).
    pub v: T,
    /// Desired velocity `v_d = ẏ_d` (m/s).
    pub v_d: T,
    /// Desired acceleration `v̇_d = ÿ_d` (m/s²), the inertia term of (35).
    pub a_d: T,
}

impl<T: Real> BasisInput<T> {
    /// An input that only carries the time (for purely time-periodic bases such as Fourier).
    pub fn at(t: T) -> Self {
        Self {
            t,
            v: T::zero(),
            v_d: T::zero(),
            a_d: T::zero(),
        }
    }
}

/// A set of `N` known basis functions: the regressor Φ of (33)-(35).
pub trait Basis<T: Real, const N: usize> {
    /// Evaluates Φ for one sample.
    fn eval(&self, input: &BasisInput<T>) -> SVector<T, N>;

    /// Checks the basis's own parameters (a finite ω, a positive sign scale, ...); the
    /// controllers call it once in `new`. The default accepts everything.
    fn validate(&self) -> Result<(), ParamError> {
        Ok(())
    }
}
