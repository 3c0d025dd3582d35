//! Point-to-point ARRC for the first-order system (1): learning law (5) and control law (9).

use super::arrc::check_learning;
use super::{ControlOutput, FirstOrderInput, Status};
use crate::error::{check, ParamError};
use crate::memory::PeriodMemory;
use crate::real::{c, finite, Real};
use crate::robust::{u_s1_first_order, u_s2};

/// Parameters of the first-order ARRC (5), (9), (12)-(14).
///
/// Units follow the state `x` of system (1): z = x − x_d, u and φ in units of x per second.
/// The paper gives no numbers for system (1); `Default` is the simulator's `first-order`
/// preset: k_s1 = 20, ε = 0.05, Γ = 1000, learning at every sample, φ within ±2, d_max = 1.
/// With the `serde` feature: missing fields take the default, unknown ones are refused.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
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
        check::positive("k_s1", self.k_s1)?;
        check::positive("epsilon", self.epsilon)?;
        check::non_negative("d_max", self.d_max)?;
        check_learning(
            self.gamma,
            self.phi_min,
            self.phi_max,
            self.phi_hat0,
            self.h,
            self.decimation,
        )
    }
}

/// ARRC for `ẋ = φ(x) + u + d` (1):
///
/// ```text
/// z = x − x_d,  φ̂_d(t) = Proj(φ̂_d(t − T) + Γ z)   (5)
/// u = −φ̂_d(t) + ẋ_d − k_s1 z − (h²/4ε) z           (9), (12)
/// ```
#[derive(Debug, Clone)]
pub struct FirstOrderArrc<T: Real, S> {
    params: FirstOrderArrcParams<T>,
    memory: PeriodMemory<T, S>,
    gain_s2: T,
}

impl<T: Real, S: AsRef<[T]> + AsMut<[T]>> FirstOrderArrc<T, S> {
    /// Builds the controller on `storage` after validating `params`.
    pub fn new(params: FirstOrderArrcParams<T>, storage: S) -> Result<Self, ParamError> {
        params.validate()?;
        let memory = PeriodMemory::new(storage, params.decimation, params.phi_hat0)?;
        Ok(Self {
            gain_s2: u_s2(params.h_value(), params.epsilon, T::one()),
            params,
            memory,
        })
    }

    /// One sample; non-finite input returns [`ControlOutput::held`] and leaves the memory
    /// unwritten (it still advances).
    pub fn step(&mut self, input: &FirstOrderInput<T>) -> ControlOutput<T> {
        let out = self.compute(input);
        self.memory.advance();
        out
    }

    fn compute(&mut self, input: &FirstOrderInput<T>) -> ControlOutput<T> {
        if !input.is_finite() {
            return ControlOutput::held();
        }
        let p = &self.params;
        let z = input.x - input.x_d;
        let u_s1 = u_s1_first_order(p.k_s1, z);
        let u_s2 = self.gain_s2 * z;
        if !(finite(u_s1) && finite(u_s2)) {
            return ControlOutput::held();
        }
        // Check the (possibly overflowing) sum before the memory is written.
        let u_a = -self.memory.next_value(p.gamma * z, p.phi_min, p.phi_max) + input.x_d_dot;
        let u = u_a + u_s1 + u_s2;
        if !finite(u) {
            return ControlOutput::held();
        }
        self.memory.learn(p.gamma * z, p.phi_min, p.phi_max);
        ControlOutput {
            u,
            u_a,
            u_s1,
            u_s2,
            xi: z,
            status: Status::Ok,
        }
    }

    /// Memory back to φ̂_d(0).
    pub fn reset(&mut self) {
        self.memory.reset(self.params.phi_hat0);
    }

    /// The one-period memory.
    pub fn memory(&self) -> &PeriodMemory<T, S> {
        &self.memory
    }

    /// The validated parameters.
    pub fn params(&self) -> &FirstOrderArrcParams<T> {
        &self.params
    }
}
