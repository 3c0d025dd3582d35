//! The one-period memory of point-to-point repetitive learning (5), (29), (52).
//!
//! `L` learning slots hold φ̂_d at the learning instants of one period; slot `j` is visited every
//! `L · decimation` samples, i.e. once per period `T = L · decimation · Ts`. The storage is any
//! `S: AsRef<[T]> + AsMut<[T]>`: a `[T; L]` array (length fixed at compile time), a caller-owned
//! `&'static mut [T]` (a `static` buffer in firmware), or a `Vec`/`Box<[T]>` on a host. Nothing is
//! allocated here.

use crate::error::ParamError;
use crate::projection::proj;
use crate::real::{finite, Real};

/// Ring buffer of φ̂_d over one period, with a learning decimation factor.
#[derive(Debug, Clone)]
pub struct PeriodMemory<T, S> {
    storage: S,
    /// Slot of the current learning instant, `< len`.
    index: usize,
    /// Sample within the current learning interval, `< decimation`.
    phase: usize,
    decimation: usize,
    _t: core::marker::PhantomData<T>,
}

impl<T: Real, S: AsRef<[T]> + AsMut<[T]>> PeriodMemory<T, S> {
    /// Wraps `storage` (every slot set to `init`) and learns every `decimation`-th sample.
    /// Refuses an empty storage (`memory`) and `decimation = 0`.
    pub fn new(mut storage: S, decimation: usize, init: T) -> Result<Self, ParamError> {
        if storage.as_ref().is_empty() {
            return Err(ParamError::TooSmall {
                name: "memory",
                min: 1,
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
            storage,
            index: 0,
            phase: 0,
            decimation,
            _t: core::marker::PhantomData,
        })
    }

    /// Number of learning slots `L` in one period.
    pub fn len(&self) -> usize {
        self.storage.as_ref().len()
    }

    /// Always `false`: an empty memory is refused by [`PeriodMemory::new`].
    pub fn is_empty(&self) -> bool {
        self.storage.as_ref().is_empty()
    }

    /// Samples per period, `L · decimation`.
    pub fn samples_per_period(&self) -> usize {
        self.len().saturating_mul(self.decimation)
    }

    /// The learning decimation factor.
    pub fn decimation(&self) -> usize {
        self.decimation
    }

    /// `true` when the current sample is a learning instant.
    pub fn is_learning_sample(&self) -> bool {
        self.phase == 0
    }

    /// φ̂_d of the current slot (held between learning instants).
    pub fn current(&self) -> T {
        self.storage
            .as_ref()
            .get(self.index)
            .copied()
            .unwrap_or_else(T::zero)
    }

    /// The value [`PeriodMemory::learn`] would give the current slot, without writing it: at a
    /// learning instant `Proj(slot + increment)` (5) with bounds `[min, max]`, otherwise (or for
    /// a non-finite increment) the slot as it is. Lets a controller check a sample before the
    /// memory changes.
    pub fn next_value(&self, increment: T, min: T, max: T) -> T {
        let now = self.current();
        if self.phase == 0 && finite(increment) {
            proj(now + increment, min, max, now)
        } else {
            now
        }
    }

    /// At a learning instant, applies (5): `slot ← Proj(slot + increment)` with bounds
    /// `[min, max]`; does nothing between learning instants or for a non-finite increment.
    pub fn learn(&mut self, increment: T, min: T, max: T) {
        let next = self.next_value(increment, min, max);
        if let Some(slot) = self.storage.as_mut().get_mut(self.index) {
            *slot = next;
        }
    }

    /// Moves to the next sample.
    pub fn advance(&mut self) {
        self.phase += 1;
        if self.phase >= self.decimation {
            self.phase = 0;
            self.index += 1;
            if self.index >= self.len() {
                self.index = 0;
            }
        }
    }

    /// Every slot back to `init`, position back to the start of the period.
    pub fn reset(&mut self, init: T) {
        self.storage.as_mut().fill(init);
        self.index = 0;
        self.phase = 0;
    }

    /// The stored φ̂_d values, slot 0 first.
    pub fn values(&self) -> &[T] {
        self.storage.as_ref()
    }

    /// The slot of the current sample.
    pub fn index(&self) -> usize {
        self.index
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
