//! The scalar type every controller is generic over.

use nalgebra::RealField;

/// A real scalar usable in a controller: `f32` for MCU firmware, `f64` on a host.
///
/// This is nalgebra's [`RealField`] (which brings `sin`, `cos`, `tanh`, `sqrt`, ... through libm
/// in `no_std` builds) plus `Copy`, so that values are passed around like plain numbers, plus
/// the one function whose best evaluation depends on the precision ([`Real::basis_sin_cos`]).
/// Implemented for `f32` and `f64`.
pub trait Real: RealField + Copy {
    /// `(sin x, cos x)` of the Fourier basis (33): for `f64` libm's `sin_cos` (the simulator's
    /// results, bit for bit as before), for `f32` the single-precision kernel
    /// [`sin_cos_f32`](crate::basis::sin_cos_f32) (libm's `sincosf` computes in `f64`, which a
    /// single-precision FPU does in software).
    fn basis_sin_cos(self) -> (Self, Self);
}

impl Real for f64 {
    #[inline]
    fn basis_sin_cos(self) -> (f64, f64) {
        nalgebra::ComplexField::sin_cos(self)
    }
}

impl Real for f32 {
    #[inline]
    fn basis_sin_cos(self) -> (f32, f32) {
        crate::basis::sin_cos_f32(self)
    }
}

/// Converts an `f64` constant into `T` (exact for `f64`, rounded to nearest for `f32`).
#[inline(always)]
pub fn c<T: Real>(x: f64) -> T {
    nalgebra::convert::<f64, T>(x)
}

/// `true` when `x` is neither NaN nor ±∞.
#[inline(always)]
pub fn finite<T: Real>(x: T) -> bool {
    x.is_finite()
}

/// The largest magnitude of a signal a controller acts on or returns (a reading, a reference,
/// an error, `u`): `1e9` in its unit (m, m/s, m/s², V). No stage produces a larger reading and
/// no actuator takes a larger command; a sample beyond it is held like a non-finite one, so
/// that a finite outlier (`y = 1e300`) neither gives an absurd `u` nor is learned.
pub const MAX_SIGNAL: f64 = 1e9;

/// `x` finite and `|x| <= MAX_SIGNAL`.
#[inline(always)]
pub fn plausible<T: Real>(x: T) -> bool {
    x.is_finite() && x.abs() <= c(MAX_SIGNAL)
}

/// The sign function used by the friction regressor: exact `sgn` (with `sgn(0) = 0`) or the smooth
/// `tanh(v / v_s)` that removes the discontinuity at zero velocity (docs/model.md § Readings, 3).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SignFn<T> {
    /// `sgn(v)`: `1` for `v > 0`, `-1` for `v < 0`, `0` at `v = 0`.
    Exact,
    /// `tanh(v / v_s)` with the velocity scale `v_s > 0` (m/s).
    Smooth(T),
}

impl<T: Real> SignFn<T> {
    /// Evaluates the sign function at `v`.
    #[inline]
    pub fn eval(&self, v: T) -> T {
        match *self {
            SignFn::Exact => {
                if v > T::zero() {
                    T::one()
                } else if v < T::zero() {
                    -T::one()
                } else {
                    T::zero()
                }
            }
            SignFn::Smooth(vs) => (v / vs).tanh(),
        }
    }
}
