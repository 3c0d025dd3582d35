//! Smooth-basis ARC for the first-order system (1): (36)-(39).

use nalgebra::SVector;

use super::arc::{check_adaptation, check_h};
use super::{ControlOutput, FirstOrderInput, Status};
use crate::basis::Basis;
use crate::error::{check, ParamError};
use crate::projection::project_step;
use crate::real::{finite, Real};
use crate::robust::{h_bound, u_s1_first_order, u_s2};

/// Parameters of the first-order ARC (38)-(39).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FirstOrderArcParams<T, const N: usize> {
    /// `k_s1 > 0` of (12), chosen `≥ k + p_φ` (13).
    pub k_s1: T,
    /// `ε > 0` of condition i (42).
    pub epsilon: T,
    /// `d_max ≥ 0` of (3).
    pub d_max: T,
    /// θmin (37).
    pub theta_min: SVector<T, N>,
    /// θmax (37).
    pub theta_max: SVector<T, N>,
    /// θ̂(0) inside the bounds.
    pub theta_hat0: SVector<T, N>,
    /// Diagonal of Γ ≥ 0.
    pub gamma: SVector<T, N>,
    /// Override of `h`; `None` uses `‖θmax−θmin‖·‖Φ‖ + d_max` each sample.
    pub h: Option<T>,
    /// Sample period `Ts > 0` (s).
    pub ts: T,
}

impl<T: Real, const N: usize> FirstOrderArcParams<T, N> {
    /// Checks every field; the error names the first offending one.
    pub fn validate(&self) -> Result<(), ParamError> {
        check::positive("k_s1", self.k_s1)?;
        check::positive("epsilon", self.epsilon)?;
        check::non_negative("d_max", self.d_max)?;
        check::positive("ts", self.ts)?;
        check_h(self.h)?;
        check_adaptation(
            &self.theta_min,
            &self.theta_max,
            &self.theta_hat0,
            &self.gamma,
        )
    }
}

/// ARC for `ẋ = φ(x) + u + d` (1) with `φ_d(t) = Φᵀθ` (34), law (38)-(39):
///
/// ```text
/// z = x − x_d,  u = −Φᵀθ̂ + ẋ_d − k_s1 z − (h²/4ε) z,
/// θ̂ ← clamp(θ̂ + Ts Γ Φ z, θmin, θmax)
/// ```
///
/// The basis sees `v = x`, `v_d = x_d`, `a_d = ẋ_d` ([`FirstOrderInput::basis_input`]).
#[derive(Debug, Clone)]
pub struct FirstOrderArc<T: Real, B, const N: usize> {
    params: FirstOrderArcParams<T, N>,
    basis: B,
    theta_hat: SVector<T, N>,
    range_norm: T,
}

impl<T: Real, B: Basis<T, N>, const N: usize> FirstOrderArc<T, B, N> {
    /// Builds the controller after validating `params`.
    pub fn new(params: FirstOrderArcParams<T, N>, basis: B) -> Result<Self, ParamError> {
        params.validate()?;
        basis.validate()?;
        Ok(Self {
            range_norm: (params.theta_max - params.theta_min).norm(),
            theta_hat: params.theta_hat0,
            params,
            basis,
        })
    }

    /// One sample; non-finite input returns [`ControlOutput::held`] and keeps θ̂.
    pub fn step(&mut self, input: &FirstOrderInput<T>) -> ControlOutput<T> {
        if !input.is_finite() {
            return ControlOutput::held();
        }
        let p = &self.params;
        let z = input.x - input.x_d;
        let phi = self.basis.eval(&input.basis_input());
        let h = match p.h {
            Some(h) => h,
            None => h_bound(self.range_norm, phi.norm(), p.d_max),
        };
        let u_a = -phi.dot(&self.theta_hat) + input.x_d_dot;
        let u_s1 = u_s1_first_order(p.k_s1, z);
        let u_s2 = u_s2(h, p.epsilon, z);
        let u = u_a + u_s1 + u_s2;
        if !finite(u) {
            return ControlOutput::held();
        }
        project_step(
            &mut self.theta_hat,
            &p.gamma,
            &(phi * z),
            p.ts,
            &p.theta_min,
            &p.theta_max,
        );
        ControlOutput {
            u,
            u_a,
            u_s1,
            u_s2,
            xi: z,
            status: Status::Ok,
        }
    }

    /// Returns θ̂ to θ̂(0).
    pub fn reset(&mut self) {
        self.theta_hat = self.params.theta_hat0;
    }

    /// The current estimate θ̂.
    pub fn theta_hat(&self) -> &SVector<T, N> {
        &self.theta_hat
    }

    /// The validated parameters.
    pub fn params(&self) -> &FirstOrderArcParams<T, N> {
        &self.params
    }
}
