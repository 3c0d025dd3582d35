//! Point-to-point ARRC for the first-order system (1): learning law (5) and control law (9).

use super::arrc::check_learning;
use super::form::FirstOrder;
use super::guard::ratio_in_use;
use super::repetitive::{Learning, LearningParams, RepetitiveCore};
use super::{ControlOutput, FirstOrderInput};
use crate::error::{check, ranges, ParamError};
use crate::memory::{PeriodMemory, QTaps};
use crate::real::{c, Real};

/// Parameters of the first-order ARRC (5), (9), (12)-(14).
///
/// Units follow the state `x` of system (1): z = x − x_d, u and φ in units of x per second.
/// The paper gives no numbers for system (1); `Default` is the simulator's `first-order`
/// preset: k_s1 = 20, ε = 0.05, Γ = 1000, learning at every sample, φ within ±2, d_max = 1.
/// With the `serde` feature: missing fields take the default, unknown ones are refused.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(
    feature = "serde",
    serde(
        default,
        deny_unknown_fields,
        bound(
            serialize = "T: Real + serde::Serialize",
            deserialize = "T: Real + serde::Deserialize<'de>"
        )
    )
)]
pub struct FirstOrderArrcParams<T> {
    /// `k_s1 > 0` (1/s) of u_s1 = −k_s1 z (12), chosen `≥ k + p_φ` (13). Default 20.
    pub k_s1: T,
    /// `ε > 0` (x²/s) of u_s2 = −(h²/4ε) z (14). Default 0.05.
    pub epsilon: T,
    /// Learning gain `Γ > 0` (1/s) of φ̂_d(t) = Proj(φ̂_d(t − T) + Γ z) (5), applied once per
    /// learning instant. Default 1000.
    pub gamma: T,
    /// φmin (x/s) of (2), the lower bound of the projection (6). Default −2.
    pub phi_min: T,
    /// φmax (x/s) of (2), the upper bound of the projection (6). Default 2.
    pub phi_max: T,
    /// φ̂_d(τ), τ ∈ [−T, 0] (x/s), inside the bounds. Default 0.
    pub phi_hat0: T,
    /// `d_max ≥ 0` (x/s): bound of the non-periodic disturbance |d| (3). Default 1.
    pub d_max: T,
    /// Override of the bound `h ≥ 0` (x/s) of u_s2 (14); `None` (the default) uses
    /// `(φmax − φmin) + d_max`.
    pub h: Option<T>,
    /// Output limit `u_max > 0` (x/s): `|u|` is clamped to it and the sample reported
    /// [`Status::Saturated`](crate::Status::Saturated) (the parts stay as computed). `None`
    /// (the default): the law (9) unlimited.
    pub u_max: Option<T>,
    /// Learning guard `≥ 1` on |z|, as
    /// [`ArrcParams::outlier_ratio`](crate::ArrcParams::outlier_ratio): a held sample or a
    /// |z| larger than `outlier_ratio ×` the previous period's largest is not learned and
    /// pauses learning for one period. `None` (the default): 4 when `u_max` is set, else off
    /// (the paper's law (5)).
    pub outlier_ratio: Option<T>,
    /// Taps of the zero-phase Q filter in the learning law, as
    /// [`ArrcParams::q`](crate::ArrcParams::q); a filter of half width `m` needs `L + m`
    /// values of storage ([`FirstOrderArrcParams::storage_len`]). Default `[1]`: the paper's
    /// law (5).
    pub q: QTaps<T>,
    /// Learn every `decimation`-th sample (`≥ 1`). Default 1.
    pub decimation: usize,
}

impl<T: Real> Default for FirstOrderArrcParams<T> {
    fn default() -> Self {
        Self {
            k_s1: c(20.0),
            epsilon: c(0.05),
            gamma: c(1000.0),
            phi_min: c(-2.0),
            phi_max: c(2.0),
            phi_hat0: T::zero(),
            d_max: T::one(),
            h: None,
            u_max: None,
            outlier_ratio: None,
            q: QTaps::identity(),
            decimation: 1,
        }
    }
}

impl<T: Real> FirstOrderArrcParams<T> {
    /// `h` in use: the override, or `(φmax − φmin) + d_max` (the bound of |φ̃_d| + |d|).
    pub fn h_value(&self) -> T {
        self.h.unwrap_or((self.phi_max - self.phi_min) + self.d_max)
    }

    /// Checks every field; the error names the first offending one.
    pub fn validate(&self) -> Result<(), ParamError> {
        check::in_range("k_s1", self.k_s1, ranges::GAIN)?;
        check::in_range("epsilon", self.epsilon, ranges::EPSILON)?;
        check::in_range("d_max", self.d_max, ranges::GAIN0)?;
        check_learning(
            self.gamma,
            self.phi_min,
            self.phi_max,
            self.phi_hat0,
            self.h,
            self.decimation,
            self.u_max,
            self.outlier_ratio,
        )?;
        self.q.validate()
    }

    /// Storage length (values) for a memory of `slots` learning slots with these taps:
    /// `slots + m` ([`QTaps::storage_len`]); `slots` itself without a filter.
    pub fn storage_len(&self, slots: usize) -> usize {
        self.q.storage_len(slots)
    }

    /// The learning guard in use: `outlier_ratio`, or 4 when only `u_max` is set, or off.
    pub fn outlier_ratio_value(&self) -> Option<T> {
        ratio_in_use(self.outlier_ratio, self.u_max)
    }
}

/// ARRC for `ẋ = φ(x) + u + d` (1):
///
/// ```text
/// z = x − x_d,  φ̂_d(t) = Proj(φ̂_d(t − T) + Γ z)   (5)
/// u = −φ̂_d(t) + ẋ_d − k_s1 z − (h²/4ε) z           (9), (12)
/// ```
#[derive(Debug, Clone)]
pub struct FirstOrderArrc<T: Real, S>(RepetitiveCore<T, FirstOrderArrcParams<T>, S>);

impl<T: Real> LearningParams<T> for FirstOrderArrcParams<T> {
    type Form = FirstOrder<T>;

    #[inline]
    fn form(&self) -> FirstOrder<T> {
        FirstOrder { k_s1: self.k_s1 }
    }

    #[inline]
    fn learning(&self) -> Learning<T> {
        Learning {
            gamma: self.gamma,
            phi_min: self.phi_min,
            phi_max: self.phi_max,
            phi_hat0: self.phi_hat0,
            u_max: self.u_max,
        }
    }

    fn h_value(&self) -> T {
        FirstOrderArrcParams::h_value(self)
    }

    fn s2_epsilon(&self) -> T {
        self.epsilon
    }

    fn learning_decimation(&self) -> usize {
        self.decimation
    }

    fn taps(&self) -> QTaps<T> {
        self.q
    }

    fn outlier_ratio_value(&self) -> Option<T> {
        FirstOrderArrcParams::outlier_ratio_value(self)
    }
}

impl<T: Real, S: AsRef<[T]> + AsMut<[T]>> FirstOrderArrc<T, S> {
    /// Builds the controller on `storage` after validating `params`: `L` slots (one per
    /// learning instant of a period) plus the `m` values a Q filter of half width `m` keeps
    /// ([`FirstOrderArrcParams::storage_len`]); every slot starts at φ̂_d(0). A storage below `3m + 1` values
    /// is refused (`memory`).
    pub fn new(params: FirstOrderArrcParams<T>, storage: S) -> Result<Self, ParamError> {
        params.validate()?;
        Ok(Self(RepetitiveCore::new(params, storage)?))
    }

    /// One sample. Non-finite input (or a non-finite intermediate) returns
    /// [`ControlOutput::held`]: the memory is not written, but it still advances so that it
    /// stays aligned with the period. With the learning guard on
    /// ([`FirstOrderArrcParams::outlier_ratio`]) a fault also pauses learning for one period. `u` is
    /// limited to `±u_max` when set.
    pub fn step(&mut self, input: &FirstOrderInput<T>) -> ControlOutput<T> {
        self.0.step(input)
    }

    /// The output [`FirstOrderArrc::step`] would give for `input`, without changing the
    /// controller (the memory is read, not copied).
    pub fn output(&self, input: &FirstOrderInput<T>) -> ControlOutput<T> {
        self.0.output(input)
    }

    /// Memory back to φ̂_d(0), position back to the start of the period, no learning pause.
    pub fn reset(&mut self) {
        self.0.reset();
    }

    /// φ̂_d of the current slot.
    pub fn phi_hat(&self) -> T {
        self.0.memory().current()
    }

    /// The one-period memory.
    pub fn memory(&self) -> &PeriodMemory<T, S> {
        self.0.memory()
    }

    /// The validated parameters.
    pub fn params(&self) -> &FirstOrderArrcParams<T> {
        self.0.params()
    }

    /// The learning guard in use ([`FirstOrderArrcParams::outlier_ratio_value`]).
    pub fn outlier_ratio(&self) -> Option<T> {
        self.0.outlier_ratio()
    }

    /// Samples left before learning resumes after a fault (0: learning).
    pub fn learning_pause(&self) -> usize {
        self.0.learning_pause()
    }
}

/// The state: the memory of φ̂_d and the learning guard.
impl<T: Real, S: AsRef<[T]> + AsMut<[T]>> crate::state::State<T> for FirstOrderArrc<T, S> {
    fn visit_state(&mut self, v: &mut dyn crate::state::StateVisitor<T>) {
        self.0.visit_state(v);
    }
}
