//! The fault rule of the learning controllers (ARRC, DTRC): learn only what repeats.

use crate::error::{check, ranges, ParamError};
use crate::real::{c, Real};

/// Checks an output limit (`> 0`, finite) and a learning guard ratio (`≥ 1`, finite), both
/// optional: the parameters shared by ARRC and DTRC.
pub(crate) fn check_limit_and_ratio<T: Real>(
    u_max: Option<T>,
    outlier_ratio: Option<T>,
) -> Result<(), ParamError> {
    check::optional_in_range("u_max", u_max, ranges::U_MAX)?;
    check::optional_in_range("outlier_ratio", outlier_ratio, ranges::RATIO)
}

/// The ratio the guard uses when only an output limit is set.
pub(crate) const DEFAULT_OUTLIER_RATIO: f64 = 4.0;

/// The guard in use for `outlier_ratio`, `u_max`: the ratio given, else
/// [`DEFAULT_OUTLIER_RATIO`] when a limit is set, else off (the paper's laws).
pub(crate) fn ratio_in_use<T: Real>(outlier_ratio: Option<T>, u_max: Option<T>) -> Option<T> {
    outlier_ratio.or(u_max.map(|_| c(DEFAULT_OUTLIER_RATIO)))
}

/// Decides whether a sample may be written into a repetitive memory.
///
/// Off (`ratio = None`), every finite sample is learned: the paper's laws. On, a *fault* is
/// not learned, and learning pauses for one period from the fault's first sample. A fault is a held (non-finite)
/// sample, or an error larger than `ratio ×` the largest error of the previous period (none in
/// the first period): repetitive learning assumes that what it learns repeats, and a one-off
/// error many times the last period's worst (a glitch, a counter wrap, the kick of an outlier)
/// does not. The pause keeps out the plant's transient after a fault as well (the drift of a
/// dropout, the response to a kick): a memory that learned it would replay it one period later
/// as an echo of the same size. During the pause the memory keeps the previous period's values,
/// which still compensate the periodic part. A new error that does repeat (a changed load) is
/// learned one period late: the period of its first appearance sets the next bound.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct LearningGuard<T> {
    ratio: Option<T>,
    /// Samples per period.
    period: usize,
    /// Sample within the period, `< period`.
    phase: usize,
    /// Samples left before learning resumes.
    pause: usize,
    /// Largest finite |e| of the previous complete period (`None` during the first).
    env_prev: Option<T>,
    /// Largest finite |e| so far in this period.
    env_cur: T,
    /// This period has had a finite sample (a period without one keeps the previous bound).
    seen_cur: bool,
    /// The previous sample was a fault.
    in_fault: bool,
}

impl<T: Real> LearningGuard<T> {
    pub(crate) fn new(ratio: Option<T>, period: usize) -> Self {
        Self {
            ratio,
            period,
            phase: 0,
            pause: 0,
            env_prev: None,
            env_cur: T::zero(),
            seen_cur: false,
            in_fault: false,
        }
    }

    /// Records a held sample: with the guard on, it is a fault ([`Self::start_pause`]). Off,
    /// it does nothing.
    #[inline]
    pub(crate) fn fault(&mut self) {
        if self.ratio.is_some() {
            self.start_pause();
        }
    }

    /// A fault sample: a new fault pauses learning for one period from its first sample. The
    /// samples of the same fault do not extend the pause (a 10 ms dropout pauses one period,
    /// not one period and 10 ms, so that its own phases are learned again one period later),
    /// unless it outlasts the pause.
    #[inline]
    fn start_pause(&mut self) {
        if !self.in_fault || self.pause == 0 {
            self.pause = self.period;
        }
        self.in_fault = true;
    }

    /// `true` when a finite sample with error `e` may be learned; an outlier is a fault.
    #[inline]
    pub(crate) fn admits(&mut self, e: T) -> bool {
        let Some(ratio) = self.ratio else {
            return true;
        };
        let size = e.abs();
        match self.env_prev {
            Some(env) if size > ratio * env => self.start_pause(),
            _ => self.in_fault = false,
        }
        if size > self.env_cur {
            self.env_cur = size;
        }
        self.seen_cur = true;
        self.pause == 0
    }

    /// Moves to the next sample.
    #[inline]
    pub(crate) fn advance(&mut self) {
        if self.ratio.is_none() {
            return;
        }
        self.pause = self.pause.saturating_sub(1);
        self.phase += 1;
        if self.phase >= self.period {
            self.phase = 0;
            // A period held throughout (a dropout longer than a period) says nothing about
            // the error: a bound of 0 would make every sample of the next one an outlier.
            if self.seen_cur {
                self.env_prev = Some(self.env_cur);
            }
            self.env_cur = T::zero();
            self.seen_cur = false;
        }
    }

    /// Back to the state of a new controller.
    pub(crate) fn reset(&mut self) {
        *self = Self::new(self.ratio, self.period);
    }

    pub(crate) fn ratio(&self) -> Option<T> {
        self.ratio
    }

    pub(crate) fn pause(&self) -> usize {
        self.pause
    }
}

impl<T: Real> LearningGuard<T> {
    /// The state ([`crate::State`]): phase, pause, the two envelopes and the flags.
    pub(crate) fn visit_state(&mut self, v: &mut dyn crate::state::StateVisitor<T>) {
        v.index(&mut self.phase, self.period.max(1));
        v.index(&mut self.pause, usize::MAX);
        crate::state::optional(v, &mut self.env_prev);
        v.real(&mut self.env_cur);
        v.flag(&mut self.seen_cur);
        v.flag(&mut self.in_fault);
    }
}
