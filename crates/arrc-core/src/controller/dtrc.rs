//! The discrete-time repetitive controller (53) (Tomizuka's prototype repetitive controller with
//! a zero-phase Q filter).

use super::guard::{ratio_in_use, LearningGuard};
use crate::error::{check, ranges, ParamError};
use crate::real::{c, finite, plausible, Real};

/// Coefficients of (53). `Default` is the paper's:
/// `A = 1 − 1.96 q⁻¹ + 0.9608 q⁻²`, `B = 0.0151 q⁻¹ − 0.01431 q⁻²`, `Q = (q + 2 + q⁻¹)/4`,
/// `k_r = 1`. The period `N` is the length of the storage given to [`Dtrc::new`] (the paper's
/// N = 100 samples = the 10 ms period of the 100 Hz disturbance at 10 kHz). All coefficients
/// are dimensionless. With the `serde` feature: missing fields take the default, unknown ones
/// are refused, each array is a list of its fixed length.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct DtrcParams<T> {
    /// `[a0, a1, a2]` of the closed-loop model's denominator `A(q⁻¹) = a0 + a1 q⁻¹ + a2 q⁻²`
    /// (53). Paper: `[1, −1.96, 0.9608]`.
    pub a: [T; 3],
    /// `[b1, b2]` of the closed-loop model's numerator `B(q⁻¹) = b1 q⁻¹ + b2 q⁻²` (53); its zero
    /// `−b2/b1` must be stable, `|b2| < |b1|`, since `1/B` is realised. Paper:
    /// `[0.0151, −0.01431]`.
    pub b: [T; 2],
    /// `[q₊₁, q₀, q₋₁]` of the zero-phase filter `Q = q₊₁ q + q₀ + q₋₁ q⁻¹` (53). Paper:
    /// `[0.25, 0.5, 0.25]`.
    pub q: [T; 3],
    /// Repetitive gain `k_r > 0` multiplying Gr (53). Paper: 1.
    pub k_r: T,
    /// Output limit `u_max > 0` (V) of the [`DtrcLoop`](crate::DtrcLoop): its `|u|` is clamped
    /// to it and the sample reported [`Status::Saturated`](crate::Status::Saturated). The
    /// filter [`Dtrc`] alone (whose output `u_r` is in metres) does not read it. `None` (the
    /// default): unlimited.
    pub u_max: Option<T>,
    /// Learning guard `≥ 1` on the error `|e| = |y_d − y|`. When on, a held (non-finite)
    /// sample or an error larger than `outlier_ratio ×` the largest |e| of the previous period
    /// is a fault: it is not stored (the memory keeps the previous period's values, so the
    /// internal model repeats unchanged), nor is any sample within one period of the fault's
    /// first sample, so that neither the outlier nor the transient it causes is learned and
    /// replayed one period later. A new error that repeats
    /// is learned one period late. `None` (the default): 4 when `u_max` is set (or, in a
    /// [`DtrcLoop`](crate::DtrcLoop), when the baseline's `u_max` is), else off (the paper's
    /// filter: only non-finite errors are stored as 0, without a pause).
    pub outlier_ratio: Option<T>,
    /// The stage's top speed `v_max > 0` (m/s), for the [`DtrcLoop`](crate::DtrcLoop)'s
    /// plausibility test: a finite reading with `|v| > v_max`, or whose error `y_d − y` changed
    /// by more than `2 v_max T_s` since the previous sample, is one the stage cannot have
    /// produced (a glitch of the position reading, seen directly and again by a differenced
    /// velocity one window later). The loop does not act on it: it repeats its last output
    /// ([`Status::Rejected`](crate::Status::Rejected)), the memory slot is not written, and no
    /// learning pause follows, for at most two samples in a row (a one-sample glitch going up
    /// and coming down); a third is acted on. The filter [`Dtrc`] alone does not read it.
    /// `None` (the default): no test (the paper's loop).
    pub v_max: Option<T>,
}

impl<T: Real> Default for DtrcParams<T> {
    fn default() -> Self {
        Self {
            a: [T::one(), c(-1.96), c(0.9608)],
            b: [c(0.0151), c(-0.01431)],
            q: [c(0.25), c(0.5), c(0.25)],
            k_r: T::one(),
            u_max: None,
            outlier_ratio: None,
            v_max: None,
        }
    }
}

impl<T: Real> DtrcParams<T> {
    /// Checks every field; the error names the first offending one.
    pub fn validate(&self) -> Result<(), ParamError> {
        for &a in &self.a {
            check::finite_val("a", a)?;
        }
        for &q in &self.q {
            check::finite_val("q", q)?;
        }
        let [b1, b2] = self.b;
        check::finite_val("b", b1)?;
        check::finite_val("b", b2)?;
        if b2.abs() >= b1.abs() {
            return Err(ParamError::Invalid {
                name: "b",
                reason: "B(q^-1) = b1 q^-1 + b2 q^-2 needs |b2| < |b1| (a stable zero)",
            });
        }
        super::guard::check_limit_and_ratio(self.u_max, self.outlier_ratio)?;
        check::optional_in_range("v_max", self.v_max, ranges::SCALE)?;
        check::in_range("k_r", self.k_r, ranges::GAIN)
    }
}

/// `Gr(q⁻¹) = k_r q⁻ᴺ A(q⁻¹) Q(q, q⁻¹) / (B(q⁻¹) (1 − Q(q, q⁻¹) q⁻ᴺ))` (53), realised as
///
/// ```text
/// m = Q q⁻ᴺ (m + e)                       internal model with Q filter
/// b1 w(k) + b2 w(k−1) = A(q⁻¹) m(k+1)     (A/B) m, the advance absorbed by q⁻ᴺ
/// u_r = k_r w
/// ```
///
/// where `e = y_d − y`. The memory holds `s = m + e` over the last `N` samples, so `N ≥ 3`
/// samples of storage are required. Non-finite errors are stored as `e = 0` (guard off; with
/// the learning guard on, a held sample keeps the previous period's value).
#[derive(Debug, Clone)]
pub struct Dtrc<T: Real, S> {
    params: DtrcParams<T>,
    /// `s(k−1) … s(k−N)` as a ring; `head` points at `s(k−N)`.
    history: S,
    head: usize,
    /// `m(k)`, computed one sample ahead.
    m_k: T,
    /// `m(k−1)`.
    m_km1: T,
    /// `w(k−1)`.
    w_km1: T,
    guard: LearningGuard<T>,
}

impl<T: Real, S: AsRef<[T]> + AsMut<[T]>> Dtrc<T, S> {
    /// Builds the filter on `storage` of length `N` (the period in samples, `N ≥ 3`).
    pub fn new(params: DtrcParams<T>, mut storage: S) -> Result<Self, ParamError> {
        params.validate()?;
        if storage.as_ref().len() < 3 {
            return Err(ParamError::TooSmall { name: "n", min: 3 });
        }
        storage.as_mut().fill(T::zero());
        let guard = LearningGuard::new(
            ratio_in_use(params.outlier_ratio, params.u_max),
            storage.as_ref().len(),
        );
        Ok(Self {
            params,
            history: storage,
            head: 0,
            m_k: T::zero(),
            m_km1: T::zero(),
            w_km1: T::zero(),
            guard,
        })
    }

    /// The period `N` in samples.
    pub fn period(&self) -> usize {
        self.history.as_ref().len()
    }

    /// `s` at `head + offset` (ring order), for `offset < N`.
    #[inline]
    fn at(&self, offset: usize) -> T {
        let h = self.history.as_ref();
        // One conditional subtraction instead of `%`: `head < N` and `offset ≤ 2 < N`, so the
        // index is below 2N. (An integer division costs more than the rest of the step.)
        let i = self.head + offset;
        let i = if i >= h.len() { i - h.len() } else { i };
        h.get(i).copied().unwrap_or_else(T::zero)
    }

    /// One sample: the repetitive output `u_r(k)` for the error `e(k) = y_d − y`. A non-finite
    /// error is stored as 0; with the learning guard on ([`DtrcParams::outlier_ratio`]) neither
    /// it nor an outlier nor any sample within one period of the fault's first sample is
    /// stored: the memory keeps the previous period's values.
    pub fn step(&mut self, e: T) -> T {
        // A finite error beyond `MAX_SIGNAL` (`y = 1e300`) is held like a non-finite one:
        // never learned, so never replayed.
        if !plausible(e) {
            return self.step_held();
        }
        let learn = self.guard.admits(e);
        self.record(if learn { Some(e) } else { None })
    }

    /// A held sample of the loop (a measurement it cannot use): as [`Dtrc::step`] with a
    /// non-finite error.
    pub fn step_held(&mut self) -> T {
        self.guard.fault();
        self.record(None)
    }

    /// A sample its loop rejected as implausible ([`DtrcParams::v_max`]): the recursion
    /// advances, the slot keeps its value (with or without the guard), and no pause follows.
    pub fn step_rejected(&mut self) -> T {
        let u_r = self.filter(None);
        self.guard.advance();
        u_r
    }

    /// One sample of the recursion; `e = None` for a sample not learned: without the guard
    /// that stores `e = 0` (the paper's filter), with it the slot keeps the previous period's
    /// value, so the internal model repeats unchanged.
    #[inline]
    fn record(&mut self, e: Option<T>) -> T {
        let e = match (e, self.guard.ratio()) {
            (None, None) => Some(T::zero()),
            (e, _) => e,
        };
        let u_r = self.filter(e);
        self.guard.advance();
        u_r
    }

    /// The recursion of (53); the memory stores `m + e`, or is left as it is for `None`.
    #[inline]
    fn filter(&mut self, e: Option<T>) -> T {
        let p = &self.params;
        // m(k+1) = q₊ s(k−N+2) + q₀ s(k−N+1) + q₋ s(k−N).
        let ([q_p, q_0, q_m], [a0, a1, a2], [b1, b2]) = (p.q, p.a, p.b);
        let m_next = q_p * self.at(2) + q_0 * self.at(1) + q_m * self.at(0);
        let a_m = a0 * m_next + a1 * self.m_k + a2 * self.m_km1;
        let w = (a_m - b2 * self.w_km1) / b1;
        let n = self.period();
        if let (Some(e), Some(slot)) = (e, self.history.as_mut().get_mut(self.head)) {
            let s_k = self.m_k + e;
            *slot = if finite(s_k) { s_k } else { T::zero() };
        }
        self.head = if self.head + 1 >= n { 0 } else { self.head + 1 };
        self.m_km1 = self.m_k;
        self.m_k = if finite(m_next) { m_next } else { T::zero() };
        self.w_km1 = if finite(w) { w } else { T::zero() };
        p.k_r * self.w_km1
    }

    /// Clears the memory and the filter states.
    pub fn reset(&mut self) {
        self.history.as_mut().fill(T::zero());
        self.head = 0;
        self.m_k = T::zero();
        self.m_km1 = T::zero();
        self.w_km1 = T::zero();
        self.guard.reset();
    }

    /// The learning guard in use: `outlier_ratio`, or 4 when `u_max` is set, or off.
    pub fn outlier_ratio(&self) -> Option<T> {
        self.guard.ratio()
    }

    /// Samples left before learning resumes after a fault (0: learning).
    pub fn learning_pause(&self) -> usize {
        self.guard.pause()
    }

    /// The validated parameters.
    pub fn params(&self) -> &DtrcParams<T> {
        &self.params
    }

    /// The internal-model memory `s = m + e` over the last N samples (ring order).
    pub fn history(&self) -> &[T] {
        self.history.as_ref()
    }
}

/// The state: the history ring and its head, m(k), m(k−1), w(k−1) and the learning guard.
impl<T: Real, S: AsRef<[T]> + AsMut<[T]>> crate::state::State<T> for Dtrc<T, S> {
    fn visit_state(&mut self, v: &mut dyn crate::state::StateVisitor<T>) {
        let len = self.history.as_ref().len();
        crate::state::reals(v, self.history.as_mut());
        v.index(&mut self.head, len.max(1));
        v.real(&mut self.m_k);
        v.real(&mut self.m_km1);
        v.real(&mut self.w_km1);
        self.guard.visit_state(v);
    }
}
