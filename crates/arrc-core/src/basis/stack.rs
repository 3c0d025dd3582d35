//! Stacking two bases into one regressor, with the total size checked at compile time.

use nalgebra::SVector;

use super::{Basis, BasisInput};
use crate::real::Real;

/// `Φ = [Φ_aᵀ, Φ_bᵀ]ᵀ`: the functions of `a` (size `NA`) followed by those of `b` (size `NB`).
///
/// Used as a `Basis<T, N>`, it requires `NA + NB == N`; any other `N` fails to compile (a
/// post-monomorphisation `const` assertion), so a mis-sized estimate vector cannot be built.
/// Stacks nest: `Stack<Stack<A, B, 3, 1>, C, 4, 2>` is a basis of size 6.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stack<A, B, const NA: usize, const NB: usize> {
    /// The first block of functions.
    pub a: A,
    /// The second block of functions.
    pub b: B,
}

impl<A, B, const NA: usize, const NB: usize> Stack<A, B, NA, NB> {
    /// Stacks `a` above `b`.
    pub const fn new(a: A, b: B) -> Self {
        Self { a, b }
    }
}

struct SizeCheck<const NA: usize, const NB: usize, const N: usize>;

impl<const NA: usize, const NB: usize, const N: usize> SizeCheck<NA, NB, N> {
    const OK: () = assert!(NA + NB == N, "stacked basis: NA + NB must equal N");
}

impl<T, A, B, const NA: usize, const NB: usize, const N: usize> Basis<T, N> for Stack<A, B, NA, NB>
where
    T: Real,
    A: Basis<T, NA>,
    B: Basis<T, NB>,
{
    fn validate(&self) -> Result<(), crate::ParamError> {
        self.a.validate()?;
        self.b.validate()
    }

    #[inline]
    fn eval(&self, input: &BasisInput<T>) -> SVector<T, N> {
        let () = SizeCheck::<NA, NB, N>::OK;
        let (pa, pb) = (self.a.eval(input), self.b.eval(input));
        let mut out = SVector::<T, N>::zeros();
        let parts = pa.as_slice().iter().chain(pb.as_slice());
        for (o, &v) in out.as_mut_slice().iter_mut().zip(parts) {
            *o = v;
        }
        out
    }
}
