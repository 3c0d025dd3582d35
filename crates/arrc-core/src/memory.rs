//! The one-period memory of point-to-point repetitive learning (5), (29), (52).
//!
//! `L` learning slots hold φ̂_d at the learning instants of one period; slot `j` is visited every
//! `L · decimation` samples, i.e. once per period `T = L · decimation · Ts`. The storage is any
//! `S: AsRef<[T]> + AsMut<[T]>`: a `[T; L]` array (length fixed at compile time), a caller-owned
//! `&'static mut [T]` (a `static` buffer in firmware), or a `Vec`/`Box<[T]>` on a host. Nothing is
//! allocated here.
//!
//! ## The Q filter
//!
//! Optionally the update reads the previous period's memory through a zero-phase FIR low-pass
//! `Q` (the standard robust form of repetitive learning, Tomizuka; Hara et al.):
//!
//! ```text
//! φ̂(j, k) = Proj( Σ_{i=−m..m} q_i φ̂(j + i, k − 1) + Γ ξ )          (5) with Q
//! ```
//!
//! with symmetric taps [`QTaps`] (`[1]`, the default, is the paper's (5) bit for bit). Read in
//! time order, `φ̂(j + i, k − 1)` is the value learned `L − i` learning instants ago, so every
//! value read is at least `L − m` instants old, i.e. of the previous period. Slots `j + 1 …
//! j + m` still hold those values; slots `j − 1 … j − m` were already overwritten in this
//! period, so the memory keeps their last `m` overwritten values in `m` extra slots of the
//! caller's storage: **a memory of `L` slots needs `L + m` values** ([`memory_len`],
//! [`QTaps::storage_len`]), and `L ≥ 2m + 1` so that the filter window fits in one period.
//! The update costs O(m) per learning instant. A forgetting factor `α` (`φ̂ ← α φ̂ + Γξ`) is
//! the same as scaling the taps by `α`, e.g. `[0.99]`; it needs no parameter of its own.

use crate::error::{check, ParamError};
use crate::projection::proj;
use crate::real::{finite, Real};

/// Storage length (values) a period memory of `slots` learning slots needs with a Q filter of
/// `taps` taps (odd): `slots + (taps − 1)/2`. With the default single tap it is `slots`.
pub const fn memory_len(slots: usize, taps: usize) -> usize {
    slots + taps / 2
}

/// The symmetric taps `[q_{−m}, …, q_0, …, q_m]` of the zero-phase Q filter of the learning law
/// (5) (module docs), at most [`QTaps::CAPACITY`] of them, held in the type (`Copy`, no heap).
///
/// Always valid: built only by [`QTaps::new`] (or `Default`, `[1]`: the paper's law), which
/// requires an odd count `2m + 1 ≤ 17`, finite taps, symmetry `q_i = q_{−i}` (zero phase) and
/// `Σ|q_i| ≤ 1` (so the filtered memory stays inside `[φmin, φmax]` before the projection (6)
/// and the bound of Theorem 2.1 is kept), up to a rounding margin of `(2m + 1)·ε`. With the
/// `serde` feature it reads and writes a plain list, `[0.25, 0.5, 0.25]`, validated on reading.
#[derive(Debug, Clone, Copy)]
pub struct QTaps<T> {
    taps: [T; QTaps::<f64>::CAPACITY],
    len: usize,
}

impl<T: Real> QTaps<T> {
    /// Largest number of taps, `2·8 + 1` (m ≤ 8).
    pub const CAPACITY: usize = 17;

    /// `[1]`: no filter, the paper's law (5).
    pub fn identity() -> Self {
        let mut taps = [T::zero(); QTaps::<f64>::CAPACITY];
        if let Some(t) = taps.first_mut() {
            *t = T::one();
        }
        Self { taps, len: 1 }
    }

    /// Taps `[q_{−m}, …, q_m]`, validated (see the type's docs); the error names `q`.
    pub fn new(taps: &[T]) -> Result<Self, ParamError> {
        if taps.len() > Self::CAPACITY {
            return Err(ParamError::Invalid {
                name: "q",
                reason: "at most 17 taps (m <= 8)",
            });
        }
        let mut out = Self {
            taps: [T::zero(); QTaps::<f64>::CAPACITY],
            len: taps.len(),
        };
        for (o, &q) in out.taps.iter_mut().zip(taps) {
            *o = q;
        }
        out.validate()?;
        Ok(out)
    }

    /// Checks the taps (always `Ok` for a value built by [`QTaps::new`]).
    pub fn validate(&self) -> Result<(), ParamError> {
        let q = self.as_slice();
        if q.len() % 2 == 0 || q.len() > Self::CAPACITY {
            return Err(ParamError::Invalid {
                name: "q",
                reason: "needs an odd number of taps q_-m..q_m, at most 17",
            });
        }
        let mut sum = T::zero();
        for (&a, &b) in q.iter().zip(q.iter().rev()) {
            check::finite_val("q", a)?;
            if a != b {
                return Err(ParamError::Invalid {
                    name: "q",
                    reason: "must be symmetric (zero phase): q_i = q_-i",
                });
            }
            sum += a.abs();
        }
        let n = nalgebra::convert::<f64, T>(q.len() as f64);
        if sum > T::one() + n * T::default_epsilon() {
            return Err(ParamError::Invalid {
                name: "q",
                reason: "needs sum |q_i| <= 1",
            });
        }
        Ok(())
    }

    /// The taps, `q_{−m}` first.
    pub fn as_slice(&self) -> &[T] {
        self.taps.get(..self.len).unwrap_or(&[])
    }

    /// Number of taps `2m + 1`.
    pub const fn len(&self) -> usize {
        self.len
    }

    /// Always `false`: there is at least one tap.
    pub const fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Half width `m`: the filter reads `m` slots on each side.
    pub const fn half_width(&self) -> usize {
        self.len / 2
    }

    /// Storage length for `slots` learning slots: `slots + m` ([`memory_len`]).
    pub const fn storage_len(&self, slots: usize) -> usize {
        memory_len(slots, self.len)
    }

    /// `true` for `[1]`.
    pub fn is_identity(&self) -> bool {
        self.as_slice() == [T::one()]
    }
}

impl<T: Real> Default for QTaps<T> {
    fn default() -> Self {
        Self::identity()
    }
}

impl<T: PartialEq> PartialEq for QTaps<T> {
    fn eq(&self, other: &Self) -> bool {
        self.len == other.len && self.taps.get(..self.len) == other.taps.get(..other.len)
    }
}

#[cfg(feature = "serde")]
impl<T: Real + serde::Serialize> serde::Serialize for QTaps<T> {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeSeq;
        let mut seq = serializer.serialize_seq(Some(self.len))?;
        for q in self.as_slice() {
            seq.serialize_element(q)?;
        }
        seq.end()
    }
}

#[cfg(feature = "serde")]
impl<'de, T: Real + serde::Deserialize<'de>> serde::Deserialize<'de> for QTaps<T> {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct Taps<T>(core::marker::PhantomData<T>);
        impl<'de, T: Real + serde::Deserialize<'de>> serde::de::Visitor<'de> for Taps<T> {
            type Value = QTaps<T>;
            fn expecting(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
                f.write_str("a list of at most 17 symmetric taps, e.g. [0.25, 0.5, 0.25]")
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(
                self,
                mut seq: A,
            ) -> Result<QTaps<T>, A::Error> {
                let mut buf = [T::zero(); QTaps::<f64>::CAPACITY];
                let mut len = 0usize;
                while let Some(q) = seq.next_element::<T>()? {
                    match buf.get_mut(len) {
                        Some(slot) => *slot = q,
                        None => {
                            // Count the surplus so that the message gives the length written.
                            let mut total = len.saturating_add(1);
                            while seq.next_element::<serde::de::IgnoredAny>()?.is_some() {
                                total = total.saturating_add(1);
                            }
                            return Err(serde::de::Error::custom(format_args!(
                                "parameter `q` has {total} taps; at most {} (an odd count 2m + 1, m <= 8)",
                                QTaps::<f64>::CAPACITY
                            )));
                        }
                    }
                    len += 1;
                }
                QTaps::new(buf.get(..len).unwrap_or(&[])).map_err(serde::de::Error::custom)
            }
        }
        deserializer.deserialize_seq(Taps(core::marker::PhantomData))
    }
}

/// Ring buffer of φ̂_d over one period, with a learning decimation factor and an optional Q
/// filter (module docs).
#[derive(Debug, Clone)]
pub struct PeriodMemory<T, S> {
    /// `L` slots, then the `m` values last overwritten (a ring).
    storage: S,
    /// `L`.
    slots: usize,
    /// Slot of the current learning instant, `< L`.
    index: usize,
    /// Sample within the current learning interval, `< decimation`.
    phase: usize,
    decimation: usize,
    taps: QTaps<T>,
    /// Position of the oldest overwritten value in the history ring, `< m` (0 when `m = 0`).
    hist_head: usize,
    /// The value the current slot had before `learn` overwrote it in this sample.
    overwritten: Option<T>,
}

impl<T: Real, S: AsRef<[T]> + AsMut<[T]>> PeriodMemory<T, S> {
    /// Wraps `storage` (every slot set to `init`) and learns every `decimation`-th sample,
    /// without a Q filter: one slot per value. Refuses an empty storage (`memory`) and
    /// `decimation = 0`.
    pub fn new(storage: S, decimation: usize, init: T) -> Result<Self, ParamError> {
        Self::with_filter(storage, decimation, init, QTaps::identity())
    }

    /// As [`PeriodMemory::new`] with the Q filter `taps`: `storage` holds `L + m` values for
    /// `L` slots ([`QTaps::storage_len`]); it is refused (`memory`, [`ParamError::TooSmall`])
    /// unless `L ≥ 2m + 1`, i.e. below `3m + 1` values.
    pub fn with_filter(
        mut storage: S,
        decimation: usize,
        init: T,
        taps: QTaps<T>,
    ) -> Result<Self, ParamError> {
        taps.validate()?;
        let m = taps.half_width();
        let min = 3 * m + 1;
        if storage.as_ref().len() < min {
            return Err(ParamError::TooSmall {
                name: "memory",
                min,
            });
        }
        if decimation == 0 {
            return Err(ParamError::TooSmall {
                name: "decimation",
                min: 1,
            });
        }
        storage.as_mut().fill(init);
        Ok(Self {
            slots: storage.as_ref().len() - m,
            storage,
            index: 0,
            phase: 0,
            decimation,
            taps,
            hist_head: 0,
            overwritten: None,
        })
    }

    /// Number of learning slots `L` in one period.
    pub fn len(&self) -> usize {
        self.slots
    }

    /// Always `false`: an empty memory is refused by [`PeriodMemory::new`].
    pub fn is_empty(&self) -> bool {
        self.slots == 0
    }

    /// Samples per period, `L · decimation`.
    pub fn samples_per_period(&self) -> usize {
        self.len().saturating_mul(self.decimation)
    }

    /// The learning decimation factor.
    pub fn decimation(&self) -> usize {
        self.decimation
    }

    /// The Q filter's taps (`[1]` without a filter).
    pub fn taps(&self) -> &QTaps<T> {
        &self.taps
    }

    /// `true` when the current sample is a learning instant.
    pub fn is_learning_sample(&self) -> bool {
        self.phase == 0
    }

    /// φ̂_d of the current slot (held between learning instants).
    pub fn current(&self) -> T {
        self.slot(self.index)
    }

    #[inline]
    fn slot(&self, i: usize) -> T {
        self.storage
            .as_ref()
            .get(i)
            .copied()
            .unwrap_or_else(T::zero)
    }

    /// `Σ q_i φ̂(j + i, k − 1)`: the previous period's memory around the current slot through
    /// Q. Only called at a learning instant, before the slot is overwritten.
    #[inline]
    fn filtered(&self) -> T {
        let now = self.current();
        let q = self.taps.as_slice();
        let m = self.taps.half_width();
        let mut acc = q.get(m).copied().unwrap_or_else(T::one) * now;
        // q_m+i pairs φ̂(j + i) (not yet overwritten in this period) with φ̂(j − i) (kept in
        // the history ring: the i-th most recently overwritten value). One conditional
        // subtraction each instead of `%`: `index + i < 2L` and `hist_head + m − i < 2m`.
        let (l, s) = (self.slots, self.storage.as_ref());
        for (i, &qi) in (1..=m).zip(q.iter().skip(m + 1)) {
            let ahead = self.index + i;
            let ahead = if ahead >= l { ahead - l } else { ahead };
            let behind = self.hist_head + m - i;
            let behind = if behind >= m { behind - m } else { behind };
            let a = s.get(ahead).copied().unwrap_or_else(T::zero);
            let b = s.get(l + behind).copied().unwrap_or_else(T::zero);
            acc += qi * (a + b);
        }
        acc
    }

    /// The value [`PeriodMemory::learn`] would give the current slot, without writing it: at a
    /// learning instant `Proj(Σ q_i slot_{j+i} + increment)` (5) with bounds `[min, max]`
    /// (`Proj(slot + increment)` without a filter), otherwise (or for a non-finite increment)
    /// the slot as it is. Lets a controller check a sample before the memory changes.
    pub fn next_value(&self, increment: T, min: T, max: T) -> T {
        let now = self.current();
        if self.phase == 0 && finite(increment) {
            proj(self.filtered() + increment, min, max, now)
        } else {
            now
        }
    }

    /// At a learning instant, applies (5): `slot ← Proj(Σ q_i slot_{j+i} + increment)` with
    /// bounds `[min, max]`; does nothing between learning instants or for a non-finite
    /// increment.
    pub fn learn(&mut self, increment: T, min: T, max: T) {
        if self.phase != 0 {
            return;
        }
        let next = self.next_value(increment, min, max);
        self.store(next);
    }

    /// Writes `value` into the current slot at a learning instant (what
    /// [`PeriodMemory::next_value`] returned for it), so that a controller that checked the
    /// value does not compute it twice. Does nothing between learning instants.
    #[inline]
    pub(crate) fn store(&mut self, value: T) {
        if self.phase != 0 {
            return;
        }
        if self.taps.half_width() > 0 && self.overwritten.is_none() {
            self.overwritten = Some(self.current());
        }
        if let Some(slot) = self.storage.as_mut().get_mut(self.index) {
            *slot = value;
        }
    }

    /// Moves to the next sample. Leaving a learning instant, the slot's value of the previous
    /// period (overwritten or not) enters the filter's history.
    pub fn advance(&mut self) {
        if self.phase == 0 && self.taps.half_width() > 0 {
            self.retire();
        }
        self.phase += 1;
        if self.phase >= self.decimation {
            self.phase = 0;
            self.index += 1;
            if self.index >= self.len() {
                self.index = 0;
            }
        }
    }

    /// Records the previous period's value of the current slot in the history ring.
    #[inline]
    fn retire(&mut self) {
        let m = self.taps.half_width();
        let old = self.overwritten.take().unwrap_or_else(|| self.current());
        if let Some(h) = self.storage.as_mut().get_mut(self.slots + self.hist_head) {
            *h = old;
        }
        self.hist_head = if self.hist_head + 1 >= m {
            0
        } else {
            self.hist_head + 1
        };
    }

    /// Every slot back to `init`, position back to the start of the period.
    pub fn reset(&mut self, init: T) {
        self.storage.as_mut().fill(init);
        self.index = 0;
        self.phase = 0;
        self.hist_head = 0;
        self.overwritten = None;
    }

    /// The stored φ̂_d values of the `L` slots, slot 0 first (without the filter's history).
    pub fn values(&self) -> &[T] {
        self.storage.as_ref().get(..self.slots).unwrap_or(&[])
    }

    /// The slot of the current sample.
    pub fn index(&self) -> usize {
        self.index
    }
}

/// The state: every slot and overwritten value, the slot index, the learning phase, the
/// history head and the value overwritten in this sample.
impl<T: Real, S: AsRef<[T]> + AsMut<[T]>> crate::state::State<T> for PeriodMemory<T, S> {
    fn visit_state(&mut self, v: &mut dyn crate::state::StateVisitor<T>) {
        crate::state::reals(v, self.storage.as_mut());
        v.index(&mut self.index, self.slots);
        v.index(&mut self.phase, self.decimation);
        v.index(&mut self.hist_head, self.taps.half_width().max(1));
        crate::state::optional(v, &mut self.overwritten);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `next_value` predicts exactly what `learn` writes, at and between learning instants,
    /// including clamping and non-finite increments.
    #[test]
    fn next_value_predicts_learn() {
        let Ok(mut m) = PeriodMemory::new([0.0_f64; 3], 2, 0.5) else {
            panic!("memory refused")
        };
        for (k, inc) in [0.3, 1.0, -0.2, f64::NAN, -5.0, f64::INFINITY, 0.1, 0.0]
            .into_iter()
            .enumerate()
        {
            let predicted = m.next_value(inc, -1.0, 1.0);
            m.learn(inc, -1.0, 1.0);
            assert_eq!(m.current(), predicted, "sample {k}");
            m.advance();
        }
    }
}
