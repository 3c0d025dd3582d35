//! The per-sample inputs of the controllers.

use crate::basis::BasisInput;
use crate::real::{plausible, Real};

/// One sample of the linear-motor loop (43): measurement and desired trajectory.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MotorInput<T> {
    /// Time (s), used by time-periodic bases (Fourier).
    pub t: T,
    /// Measured position `y` (m).
    pub y: T,
    /// Measured (estimated) velocity `ẏ` (m/s).
    pub v: T,
    /// Desired position `y_d` (m).
    pub y_d: T,
    /// Desired velocity `ẏ_d` (m/s).
    pub v_d: T,
    /// Desired acceleration `ÿ_d` (m/s²).
    pub a_d: T,
}

impl<T: Real> MotorInput<T> {
    /// `true` when every field is finite and within [`MAX_SIGNAL`](crate::MAX_SIGNAL)
    /// ([`plausible`]).
    pub fn is_finite(&self) -> bool {
        plausible(self.t)
            && plausible(self.y)
            && plausible(self.v)
            && plausible(self.y_d)
            && plausible(self.v_d)
            && plausible(self.a_d)
    }

    /// The signals a basis sees.
    pub fn basis_input(&self) -> BasisInput<T> {
        BasisInput {
            t: self.t,
            v: self.v,
            v_d: self.v_d,
            a_d: self.a_d,
        }
    }
}

/// One sample of the first-order system (1): state and desired trajectory.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FirstOrderInput<T> {
    /// Time (s).
    pub t: T,
    /// Measured state `x`.
    pub x: T,
    /// Desired state `x_d`.
    pub x_d: T,
    /// Its derivative `ẋ_d`.
    pub x_d_dot: T,
}

impl<T: Real> FirstOrderInput<T> {
    /// `true` when every field is finite and within [`MAX_SIGNAL`](crate::MAX_SIGNAL).
    pub fn is_finite(&self) -> bool {
        plausible(self.t) && plausible(self.x) && plausible(self.x_d) && plausible(self.x_d_dot)
    }

    /// The signals a basis sees: `v = x`, `v_d = x_d`, `a_d = ẋ_d`.
    pub fn basis_input(&self) -> BasisInput<T> {
        BasisInput {
            t: self.t,
            v: self.x,
            v_d: self.x_d,
            a_d: self.x_d_dot,
        }
    }
}
