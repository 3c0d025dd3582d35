//! The point-to-point ARRC law, once for both forms: (5), (9), (12)-(14) on system (1), (49)
//! with `u_a = −φ̂_d(t)` and (52) for the motor.

use super::form::Form;
use super::guard::LearningGuard;
use super::output::saturate;
use super::ControlOutput;
use crate::error::ParamError;
use crate::memory::{PeriodMemory, QTaps};
use crate::real::{finite, Real};
use crate::robust::u_s2;

/// The fields of an ARRC parameter struct that the learning law reads every sample.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Learning<T> {
    pub gamma: T,
    pub phi_min: T,
    pub phi_max: T,
    pub phi_hat0: T,
    pub u_max: Option<T>,
}

/// An ARRC parameter struct: its form, the learning law's fields and what sizes the memory.
pub(crate) trait LearningParams<T: Real> {
    /// The plant's form.
    type Form: Form<T>;
    /// The form's gains.
    fn form(&self) -> Self::Form;
    /// The learning law's per-sample fields.
    fn learning(&self) -> Learning<T>;
    /// `h` in use.
    fn h_value(&self) -> T;
    /// ε of u_s2.
    fn s2_epsilon(&self) -> T;
    /// Learning decimation.
    fn learning_decimation(&self) -> usize;
    /// The Q filter.
    fn taps(&self) -> QTaps<T>;
    /// The learning guard in use.
    fn outlier_ratio_value(&self) -> Option<T>;
}

/// The ARRC law over validated parameters `P` and a caller-owned memory `S`:
///
/// ```text
/// (e, s) = errors,  φ̂_d ← Proj(Σ q_i φ̂_d(j + i, k − 1) + Γ s)   at each learning instant (5)
/// u = u_a(−φ̂_d) + u_s1(e, s) − (h²/4ε) s
/// ```
///
/// with the finiteness rule of [`super::adaptive::AdaptiveCore`]: a sample whose input, `s`,
/// `u_s1`, `u_s2` or `u` is not finite is held and leaves the memory unwritten (it still
/// advances, staying aligned with the period).
#[derive(Debug, Clone)]
pub(crate) struct RepetitiveCore<T: Real, P, S> {
    params: P,
    memory: PeriodMemory<T, S>,
    /// `−h²/4ε`, fixed by the parameters.
    gain_s2: T,
    guard: LearningGuard<T>,
}

impl<T: Real, P: LearningParams<T>, S: AsRef<[T]> + AsMut<[T]>> RepetitiveCore<T, P, S> {
    /// The law on parameters already validated, every slot of `storage` at φ̂_d(0).
    pub(crate) fn new(params: P, storage: S) -> Result<Self, ParamError> {
        let memory = PeriodMemory::with_filter(
            storage,
            params.learning_decimation(),
            params.learning().phi_hat0,
            params.taps(),
        )?;
        Ok(Self {
            gain_s2: u_s2(params.h_value(), params.s2_epsilon(), T::one()),
            guard: LearningGuard::new(params.outlier_ratio_value(), memory.samples_per_period()),
            params,
            memory,
        })
    }

    /// One sample, then the memory moves on.
    #[inline]
    pub(crate) fn step(&mut self, input: &<P::Form as Form<T>>::Input) -> ControlOutput<T> {
        let (out, store) = Self::law(
            &self.params,
            &self.memory,
            self.gain_s2,
            &mut self.guard,
            input,
        );
        if let Some(phi_hat) = store {
            self.memory.store(phi_hat);
        }
        self.memory.advance();
        self.guard.advance();
        out
    }

    /// The output [`RepetitiveCore::step`] would give for `input`, changing nothing: the same
    /// law on a copy of the learning guard, the memory only read (no copy of it is made).
    #[inline]
    pub(crate) fn output(&self, input: &<P::Form as Form<T>>::Input) -> ControlOutput<T> {
        let mut guard = self.guard;
        Self::law(&self.params, &self.memory, self.gain_s2, &mut guard, input).0
    }

    /// The law of one sample (5), (52) on the memory as it is: the output, and the value the
    /// current slot is to take (`None`: not written).
    #[inline]
    fn law(
        params: &P,
        memory: &PeriodMemory<T, S>,
        gain_s2: T,
        guard: &mut LearningGuard<T>,
        input: &<P::Form as Form<T>>::Input,
    ) -> (ControlOutput<T>, Option<T>) {
        if !P::Form::is_finite(input) {
            guard.fault();
            return (ControlOutput::held(), None);
        }
        let form = params.form();
        let l = params.learning();
        let (e, s) = form.errors(input);
        let u_s1 = form.u_s1(e, s);
        let u_s2 = gain_s2 * s;
        // Checked before the guard sees the sample; `s` is finite when both parts are.
        if !(finite(u_s1) && finite(u_s2)) {
            guard.fault();
            return (ControlOutput::held(), None);
        }
        let learn = guard.admits(e);
        // The sum of finite parts can still overflow: check `u` with the value the slot is
        // about to take, before the memory is written (a held sample must leave it untouched).
        let phi_hat = if learn {
            memory.next_value(l.gamma * s, l.phi_min, l.phi_max)
        } else {
            memory.current()
        };
        let u_a = P::Form::u_a(-phi_hat, input);
        let u = u_a + u_s1 + u_s2;
        if !finite(u) {
            guard.fault();
            return (ControlOutput::held(), None);
        }
        let (u, status) = saturate(u, l.u_max);
        let out = ControlOutput {
            u,
            u_a,
            u_s1,
            u_s2,
            xi: s,
            status,
        };
        (out, learn.then_some(phi_hat))
    }

    /// Memory back to φ̂_d(0), position back to the start of the period, no learning pause.
    pub(crate) fn reset(&mut self) {
        self.memory.reset(self.params.learning().phi_hat0);
        self.guard.reset();
    }

    pub(crate) fn memory(&self) -> &PeriodMemory<T, S> {
        &self.memory
    }

    pub(crate) fn params(&self) -> &P {
        &self.params
    }

    pub(crate) fn outlier_ratio(&self) -> Option<T> {
        self.guard.ratio()
    }

    pub(crate) fn learning_pause(&self) -> usize {
        self.guard.pause()
    }
}

impl<T: Real, P, S: AsRef<[T]> + AsMut<[T]>> RepetitiveCore<T, P, S> {
    /// The state ([`crate::State`]): the memory, then the learning guard.
    pub(crate) fn visit_state(&mut self, v: &mut dyn crate::state::StateVisitor<T>) {
        crate::State::visit_state(&mut self.memory, v);
        self.guard.visit_state(v);
    }
}
