//! The smooth-basis ARC law, once for both forms: (38)-(39) on system (1), (48)-(51) for the
//! motor.

use nalgebra::SVector;

use super::form::Form;
use super::output::saturate;
use super::ControlOutput;
use crate::basis::Basis;
use crate::projection::project_step;
use crate::real::{finite, plausible, Real};
use crate::robust::{h_bound, u_s2};

/// The fields of an ARC parameter struct that the law reads, whatever the form.
pub(crate) struct Adaptation<'a, T, const N: usize> {
    pub theta_min: &'a SVector<T, N>,
    pub theta_max: &'a SVector<T, N>,
    pub theta_hat0: &'a SVector<T, N>,
    pub gamma: &'a SVector<T, N>,
    pub epsilon: T,
    pub d_max: T,
    pub h: Option<T>,
    pub u_max: Option<T>,
    pub ts: T,
}

/// An ARC parameter struct: its form and the adaptation law's fields.
pub(crate) trait AdaptiveParams<T: Real, const N: usize> {
    /// The plant's form.
    type Form: Form<T>;
    /// The form's gains.
    fn form(&self) -> Self::Form;
    /// The adaptation law's fields.
    fn adaptation(&self) -> Adaptation<'_, T, N>;
}

/// The ARC law over validated parameters `P` and a basis `B`:
///
/// ```text
/// (e, s) = errors,  u = u_a(−Φᵀθ̂) + u_s1(e, s) − (h²/4ε) s,
/// θ̂ ← clamp(θ̂ + Ts Γ Φ s, θmin, θmax)
/// ```
///
/// The finiteness rule of every law in this crate: a sample whose input, error metric `s`,
/// `u_s1`, `u_s2` or `u` is not finite is held ([`ControlOutput::held`]) and changes nothing.
#[derive(Debug, Clone)]
pub(crate) struct AdaptiveCore<T: Real, P, B, const N: usize> {
    params: P,
    basis: B,
    theta_hat: SVector<T, N>,
    /// ‖θmax − θmin‖, fixed by the parameters.
    range_norm: T,
}

impl<T: Real, P: AdaptiveParams<T, N>, B: Basis<T, N>, const N: usize> AdaptiveCore<T, P, B, N> {
    /// The law on parameters already validated.
    pub(crate) fn new(params: P, basis: B) -> Self {
        let a = params.adaptation();
        let (range_norm, theta_hat) = ((a.theta_max - a.theta_min).norm(), *a.theta_hat0);
        Self {
            params,
            basis,
            theta_hat,
            range_norm,
        }
    }

    /// One sample: `u` and its parts, then the adaptation of θ̂.
    #[inline]
    pub(crate) fn step(&mut self, input: &<P::Form as Form<T>>::Input) -> ControlOutput<T> {
        if !P::Form::is_finite(input) {
            return ControlOutput::held();
        }
        let form = self.params.form();
        let a = self.params.adaptation();
        let (e, s) = form.errors(input);
        let phi = self.basis.eval(&P::Form::basis_input(input));
        let h = match a.h {
            Some(h) => h,
            None => h_bound(self.range_norm, phi.norm(), a.d_max),
        };
        let u_a = P::Form::u_a(-phi.dot(&self.theta_hat), input);
        let u_s1 = form.u_s1(e, s);
        let u_s2 = u_s2(h, a.epsilon, s);
        let u = u_a + u_s1 + u_s2;
        // A finite sum has finite parts, so `u` and `s` cover the whole rule; a `u` beyond
        // `MAX_SIGNAL` is no command (a gain or a reading absurd for the stage).
        if !(plausible(u) && finite(s)) {
            return ControlOutput::held();
        }
        project_step(
            &mut self.theta_hat,
            a.gamma,
            &(phi * s),
            a.ts,
            a.theta_min,
            a.theta_max,
        );
        let (u, status) = saturate(u, a.u_max);
        ControlOutput {
            u,
            u_a,
            u_s1,
            u_s2,
            xi: s,
            status,
        }
    }

    /// θ̂ back to θ̂(0).
    pub(crate) fn reset(&mut self) {
        self.theta_hat = *self.params.adaptation().theta_hat0;
    }

    pub(crate) fn theta_hat(&self) -> &SVector<T, N> {
        &self.theta_hat
    }

    pub(crate) fn params(&self) -> &P {
        &self.params
    }

    pub(crate) fn basis(&self) -> &B {
        &self.basis
    }
}

impl<T: Real, P, B, const N: usize> AdaptiveCore<T, P, B, N> {
    /// The state ([`crate::State`]): θ̂.
    pub(crate) fn visit_state(&mut self, v: &mut dyn crate::state::StateVisitor<T>) {
        crate::state::reals(v, self.theta_hat.as_mut_slice());
    }
}
