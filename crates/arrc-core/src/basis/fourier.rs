//! The truncated Fourier basis (33).

use nalgebra::SVector;

use super::{Basis, BasisInput};
use crate::error::{check, ParamError};
use crate::real::Real;

/// `Φ = [1, cos ωt, sin ωt, …, cos mωt, sin mωt]ᵀ` (33), `N = 2m + 1`.
///
/// With amplitudes `θ = [A0/2, A1, B1, …, Am, Bm]ᵀ` this is the Fourier series (32) of the
/// periodic uncertainty. One `sin`/`cos` pair is evaluated per call ([`Real::basis_sin_cos`]:
/// libm in `f64`, the single-precision kernel [`super::sin_cos_f32`] in `f32`); the higher
/// harmonics come from the angle-addition recurrence `cos (k+1)x = cos kx cos x − sin kx sin x`,
/// `sin (k+1)x = sin kx cos x + cos kx sin x`.
///
/// `N` must be odd; an even `N` is a compile-time error.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fourier<T, const N: usize> {
    /// Fundamental frequency ω = 2π/T (rad/s).
    pub omega: T,
}

impl<T: Real, const N: usize> Fourier<T, N> {
    const ODD: () = assert!(N % 2 == 1, "a Fourier basis has N = 2m + 1 (odd) functions");

    /// A basis of `m = (N − 1)/2` harmonics of `omega` (rad/s).
    pub fn new(omega: T) -> Self {
        let () = Self::ODD;
        Self { omega }
    }

    /// Number of harmonics `m`.
    pub const fn harmonics() -> usize {
        (N - 1) / 2
    }
}

impl<T: Real, const N: usize> Basis<T, N> for Fourier<T, N> {
    fn validate(&self) -> Result<(), ParamError> {
        check::finite_val("omega", self.omega)
    }

    #[inline]
    fn eval(&self, input: &BasisInput<T>) -> SVector<T, N> {
        let () = Self::ODD;
        let (s1, c1) = (self.omega * input.t).basis_sin_cos();
        let mut out = SVector::<T, N>::zeros();
        // A slice iterator: nalgebra's strided one costs several instructions per entry.
        let mut it = out.as_mut_slice().iter_mut();
        if let Some(o) = it.next() {
            *o = T::one();
        }
        let (mut ck, mut sk) = (c1, s1);
        while let (Some(oc), Some(os)) = (it.next(), it.next()) {
            *oc = ck;
            *os = sk;
            let next_c = ck * c1 - sk * s1;
            sk = sk * c1 + ck * s1;
            ck = next_c;
        }
        out
    }
}
