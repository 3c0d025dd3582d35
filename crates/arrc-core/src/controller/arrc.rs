//! Point-to-point ARRC for the linear motor: (49) with `u_a = −φ̂_d(t)` and the learning law (5),
//! parameters (52).

use super::form::Motor;
use super::guard::ratio_in_use;
use super::repetitive::{Learning, LearningParams, RepetitiveCore};
use super::{ControlOutput, MotorInput};
use crate::error::{check, ranges, ParamError};
use crate::memory::{PeriodMemory, QTaps};
use crate::real::{c, Real};

/// Parameters of the motor-form ARRC. `Default` is the paper's (52), learning every 4th sample
/// (2.5 kHz learning in a 10 kHz loop).
///
/// Units of the motor loop: `u` in V, `y` in m, ξ in m/s. With the `serde` feature: missing
/// fields take the default, unknown ones are refused.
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
pub struct ArrcParams<T> {
    /// `l1 > 0` (1/s) of the error metric ξ = ė1 + l1 e1 (44). Paper (52): 200.
    pub l1: T,
    /// `k > 0` (V·s/m), the gain on ξ in u_s1 = −kξ − k_e e1 − k_a e1² ξ (49). Paper (52): 20.
    pub k: T,
    /// `k_e > 0` (V/m), the gain on e1 in u_s1 (49). Paper (52): 20.
    pub k_e: T,
    /// `k_a > 0` (V·s/m³), the gain on e1² ξ in u_s1 (49). Paper (52): 20.
    pub k_a: T,
    /// `ε > 0` (V·m/s) of u_s2 = −(h²/4ε) ξ (49), the attenuation level of (42). Paper (52): 1.
    pub epsilon: T,
    /// Learning gain `Γ > 0` (V·s/m) of φ̂_d(t) = Proj(φ̂_d(t − T) + Γ ξ) (5), applied once per
    /// learning instant (not per second). Paper (52): 50.
    pub gamma: T,
    /// φmin (V) of (2), the lower bound of the projection (6). Paper (52): −2.
    pub phi_min: T,
    /// φmax (V) of (2), the upper bound of the projection (6). Paper (52): 2.
    pub phi_max: T,
    /// φ̂_d(0) (V) over the first period, inside [φmin, φmax]. Default 0.
    pub phi_hat0: T,
    /// `d_max ≥ 0` (V): bound of the non-periodic disturbance |d| (3). Default 1.
    pub d_max: T,
    /// Override of the bound `h ≥ 0` (V) of u_s2 (49); `None` (the default) uses
    /// `(φmax − φmin) + d_max`, the bound of |φ̃_d| + |d|.
    pub h: Option<T>,
    /// Output limit `u_max > 0` (V): `|u|` is clamped to it and the sample reported
    /// [`Status::Saturated`](crate::Status::Saturated) (the parts stay as computed). Setting it
    /// also turns the learning guard on (`outlier_ratio` 4 unless given). `None` (the
    /// default): the law (49) unlimited and unguarded, as in the paper.
    pub u_max: Option<T>,
    /// Learning guard `≥ 1`: when on, a held (non-finite) sample or a tracking error |e1|
    /// larger than `outlier_ratio ×` the largest |e1| of the previous period is a fault; it
    /// is not learned and learning pauses for one period from its first sample, so that neither an outlier
    /// (a glitch, a counter wrap) nor the transient it causes (the kick, a dropout's drift)
    /// is written into the memory and replayed one period later. The output is computed (and
    /// limited) as usual; during the pause the memory keeps the previous period's values. A
    /// new error that repeats is learned one period late. `None` (the default): 4 when `u_max`
    /// is set, else off (the paper's law (5)).
    pub outlier_ratio: Option<T>,
    /// Taps `[q_−m, …, q_m]` of the zero-phase Q filter on the previous period's memory in the
    /// learning law, `φ̂(j, k) = Proj(Σ_i q_i φ̂(j + i, k − 1) + Γ ξ)` ((5) with Q, see
    /// [`crate::memory`]): symmetric, at most 17, `Σ|q_i| ≤ 1`. A filter of half width `m`
    /// needs a storage of `L + m` values for `L` slots ([`ArrcParams::storage_len`]). Default
    /// `[1]`: the paper's law (5). A forgetting factor α is the taps scaled by α, e.g. `[0.99]`.
    pub q: QTaps<T>,
    /// Learn every `decimation`-th sample (`≥ 1`; 1 = learning at the loop rate). The period
    /// is `T = L · decimation · Ts` for a memory of `L` slots. Default 4.
    pub decimation: usize,
}

impl<T: Real> Default for ArrcParams<T> {
    fn default() -> Self {
        Self {
            l1: c(200.0),
            k: c(20.0),
            k_e: c(20.0),
            k_a: c(20.0),
            epsilon: c(1.0),
            gamma: c(50.0),
            phi_min: c(-2.0),
            phi_max: c(2.0),
            phi_hat0: T::zero(),
            d_max: c(1.0),
            h: None,
            u_max: None,
            outlier_ratio: None,
            q: QTaps::identity(),
            decimation: 4,
        }
    }
}

/// Checks the learning part shared by both ARRC forms.
#[allow(clippy::too_many_arguments)] // one argument per field of the two parameter structs
pub(crate) fn check_learning<T: Real>(
    gamma: T,
    phi_min: T,
    phi_max: T,
    phi_hat0: T,
    h: Option<T>,
    decimation: usize,
    u_max: Option<T>,
    outlier_ratio: Option<T>,
) -> Result<(), ParamError> {
    super::guard::check_limit_and_ratio(u_max, outlier_ratio)?;
    check::positive("gamma", gamma)?;
    check::bounds(
        ("phi_min", "phi_max", "phi_hat0"),
        0,
        phi_min,
        phi_max,
        phi_hat0,
    )?;
    super::arc::check_h(h)?;
    if decimation == 0 {
        return Err(ParamError::TooSmall {
            name: "decimation",
            min: 1,
        });
    }
    Ok(())
}

impl<T: Real> ArrcParams<T> {
    /// Checks every field; the error names the first offending one.
    pub fn validate(&self) -> Result<(), ParamError> {
        check::in_range("l1", self.l1, ranges::GAIN)?;
        check::in_range("k", self.k, ranges::GAIN)?;
        check::in_range("k_e", self.k_e, ranges::GAIN)?;
        check::in_range("k_a", self.k_a, ranges::GAIN)?;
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

    /// `h` in use: the override, or `(φmax − φmin) + d_max`.
    pub fn h_value(&self) -> T {
        self.h.unwrap_or((self.phi_max - self.phi_min) + self.d_max)
    }

    /// The learning guard in use: `outlier_ratio`, or 4 when only `u_max` is set, or off.
    pub fn outlier_ratio_value(&self) -> Option<T> {
        ratio_in_use(self.outlier_ratio, self.u_max)
    }
}

/// Adaptive robust repetitive controller for the linear motor:
///
/// ```text
/// u = −φ̂_d(t) + u_s1 + u_s2     (u_s1, u_s2 as (49))
/// φ̂_d(t) = Proj(φ̂_d(t − T) + Γ ξ(t))   at each learning instant (5)
/// ```
///
/// The update of a learning instant is used in the same sample, as (5) reads; between learning
/// instants the slot's value is held. The memory holds `L` slots; the period is
/// `T = L · decimation · Ts`, so the caller sizes the storage for the task period.
#[derive(Debug, Clone)]
pub struct Arrc<T: Real, S>(RepetitiveCore<T, ArrcParams<T>, S>);

impl<T: Real> LearningParams<T> for ArrcParams<T> {
    type Form = Motor<T>;

    #[inline]
    fn form(&self) -> Motor<T> {
        Motor {
            l1: self.l1,
            k: self.k,
            k_e: self.k_e,
            k_a: self.k_a,
        }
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
        ArrcParams::h_value(self)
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
        ArrcParams::outlier_ratio_value(self)
    }
}

impl<T: Real, S: AsRef<[T]> + AsMut<[T]>> Arrc<T, S> {
    /// Builds the controller on `storage` after validating `params`: `L` slots (one per
    /// learning instant of a period) plus the `m` values a Q filter of half width `m` keeps
    /// ([`ArrcParams::storage_len`]); every slot starts at φ̂_d(0). A storage below `3m + 1` values
    /// is refused (`memory`).
    pub fn new(params: ArrcParams<T>, storage: S) -> Result<Self, ParamError> {
        params.validate()?;
        Ok(Self(RepetitiveCore::new(params, storage)?))
    }

    /// One sample. Non-finite input (or a non-finite intermediate) returns
    /// [`ControlOutput::held`]: the memory is not written, but it still advances so that it
    /// stays aligned with the period. With the learning guard on
    /// ([`ArrcParams::outlier_ratio`]) a fault also pauses learning for one period. `u` is
    /// limited to `±u_max` when set.
    pub fn step(&mut self, input: &MotorInput<T>) -> ControlOutput<T> {
        self.0.step(input)
    }

    /// The output [`Arrc::step`] would give for `input`, without changing the controller (the
    /// memory is read, not copied): what a simulator that evaluates a system's output several
    /// times per sample calls before the one `step`.
    pub fn output(&self, input: &MotorInput<T>) -> ControlOutput<T> {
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
    pub fn params(&self) -> &ArrcParams<T> {
        self.0.params()
    }

    /// The learning guard in use ([`ArrcParams::outlier_ratio_value`]).
    pub fn outlier_ratio(&self) -> Option<T> {
        self.0.outlier_ratio()
    }

    /// Samples left before learning resumes after a fault (0: learning).
    pub fn learning_pause(&self) -> usize {
        self.0.learning_pause()
    }
}

/// The state: the memory of φ̂_d and the learning guard.
impl<T: Real, S: AsRef<[T]> + AsMut<[T]>> crate::state::State<T> for Arrc<T, S> {
    fn visit_state(&mut self, v: &mut dyn crate::state::StateVisitor<T>) {
        self.0.visit_state(v);
    }
}
