//! A controller's state as a flat list of numbers: what changes while it runs (estimates,
//! memories, integrators, indices), not its parameters. One pass ([`State::visit_state`])
//! visits every value in a fixed order, so the same code takes a snapshot and restores it: a
//! restored controller continues exactly as the original would (the simulator's checkpoints
//! and Python's `pickle`).
//!
//! A restore is checked: an index beyond its bound or a missing value stops it, and the caller
//! keeps its controller unchanged (it restores into a copy).

use crate::real::Real;

/// A pass over a state: [`StateVisitor::real`] sees each real value, [`StateVisitor::index`]
/// each index with its exclusive bound, [`StateVisitor::flag`] each flag.
pub trait StateVisitor<T> {
    /// A real value.
    fn real(&mut self, x: &mut T);
    /// An index `< bound` (a restore refuses a larger one).
    fn index(&mut self, i: &mut usize, bound: usize);
    /// A flag.
    fn flag(&mut self, b: &mut bool);
}

/// A value with a state.
pub trait State<T> {
    /// Visits every value of the state, in a fixed order.
    fn visit_state(&mut self, v: &mut dyn StateVisitor<T>);
}

/// Visits every value of `xs`.
pub(crate) fn reals<T>(v: &mut dyn StateVisitor<T>, xs: &mut [T]) {
    for x in xs {
        v.real(x);
    }
}

/// Visits an optional value as a flag and a value (zero when absent).
pub(crate) fn optional<T: Real>(v: &mut dyn StateVisitor<T>, x: &mut Option<T>) {
    let mut has = x.is_some();
    let mut value = x.unwrap_or_else(T::zero);
    v.flag(&mut has);
    v.real(&mut value);
    *x = has.then_some(value);
}
