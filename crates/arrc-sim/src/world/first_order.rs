//! The first-order system (1) of the paper, `ẋ = φ(x) + u + d(x, t)`, for the "first-order"
//! scenario (Theorem 2.1).
//!
//! φ is a trigonometric polynomial in x, `φ(x) = Σ_k (s_k sin(k x) + c_k cos(k x))`; the default
//! is `φ(x) = 0.5 sin(x) + 0.3 cos(2x)`. With the periodic desired trajectory `x_d = sin(2πt)`,
//! `φ_d(t) = φ(x_d(t))` is periodic with the same period (1 s), which is what the repetitive
//! learning law (5) needs. As for the motor, u is saturated and held over the sample (zero-order
//! hold), d is held over the sample, and the state is integrated by RK4 over `substeps` sub-steps.

use serde::{Deserialize, Serialize};

use crate::error::{Result, SimError};
use crate::world::plant::MAX_SUBSTEPS;

/// One harmonic `sin · sin(k x) + cos · cos(k x)` of φ.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PhiTerm {
    /// Order k ≥ 0 (k = 0 with `cos` gives a constant).
    pub order: u32,
    /// Coefficient of sin(k x) (default 0).
    #[serde(default)]
    pub sin: f64,
    /// Coefficient of cos(k x) (default 0).
    #[serde(default)]
    pub cos: f64,
}

/// Parameters of the first-order system (1).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FirstOrderParams {
    /// Terms of φ (default: `0.5 sin(x) + 0.3 cos(2x)`).
    pub phi: Vec<PhiTerm>,
    /// Input saturation |u| ≤ saturation (default 100).
    pub saturation: f64,
    /// RK4 sub-steps per sample, 1..=10 000 (default 4).
    pub substeps: u32,
    /// Initial state x(0) (default 0).
    pub initial_state: f64,
}

impl Default for FirstOrderParams {
    fn default() -> Self {
        Self {
            phi: vec![
                PhiTerm {
                    order: 1,
                    sin: 0.5,
                    cos: 0.0,
                },
                PhiTerm {
                    order: 2,
                    sin: 0.0,
                    cos: 0.3,
                },
            ],
            saturation: 100.0,
            substeps: 4,
            initial_state: 0.0,
        }
    }
}

impl FirstOrderParams {
    /// Checks every field; error field names are prefixed with `first_order.`.
    pub fn validate(&self) -> Result<()> {
        use crate::world::ranges::{check, check_with, Range};
        const COEF: Range = Range::closed(-1e3, 1e3, "1/s");
        for (i, t) in self.phi.iter().enumerate() {
            if t.order > 64 {
                return Err(SimError::InvalidParameter {
                    field: format!("first_order.phi[{i}].order"),
                    value: f64::from(t.order),
                    allowed: "an integer in 0..=64",
                });
            }
            check_with(|| format!("first_order.phi[{i}].sin"), t.sin, COEF)?;
            check_with(|| format!("first_order.phi[{i}].cos"), t.cos, COEF)?;
        }
        check(
            "first_order.saturation",
            self.saturation,
            Range::open_closed(0.0, 1e6, "1/s"),
        )?;
        if self.substeps == 0 || self.substeps > MAX_SUBSTEPS {
            return Err(SimError::InvalidParameter {
                field: "first_order.substeps".into(),
                value: f64::from(self.substeps),
                allowed: "an integer in 1..=10000",
            });
        }
        check(
            "first_order.initial_state",
            self.initial_state,
            Range::closed(-1e3, 1e3, "1"),
        )
    }
}

/// State and applied input of the first-order system after one sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FirstOrderOutput {
    /// State x at the end of the sample.
    pub x: f64,
    /// The saturated input held over the sample.
    pub u_applied: f64,
}
/// What the loop reads of system (1) at one sample, `(y, v)`: y = x (no encoder, no velocity
/// estimate: v = 0), with the reading faults of `faults` on y itself (see [`crate::Fault`]):
/// a stuck reading repeats the one of the fault's first sample (`stuck` keeps it between
/// samples), a glitch adds `offset_m`, a dropout makes y and v NaN.
pub fn first_order_reading(
    x: f64,
    faults: &crate::world::faults::ActiveFaults,
    stuck: &mut Option<f64>,
) -> (f64, f64) {
    let mut y = x;
    if faults.stuck {
        y = *stuck.get_or_insert(y);
    } else {
        *stuck = None;
    }
    if faults.glitch {
        y += faults.offset_m;
    }
    if faults.dropout {
        (f64::NAN, f64::NAN)
    } else {
        (y, 0.0)
    }
}

/// The first-order system (1) with its state x.
#[derive(Debug, Clone)]
pub struct FirstOrderPlant {
    params: FirstOrderParams,
    x: f64,
}

impl FirstOrderPlant {
    /// Builds the system after validating its parameters; x starts at `initial_state`.
    pub fn new(params: FirstOrderParams) -> Result<Self> {
        params.validate()?;
        Ok(Self {
            x: params.initial_state,
            params,
        })
    }

    /// The validated parameters.
    pub fn params(&self) -> &FirstOrderParams {
        &self.params
    }

    /// The state x.
    pub fn x(&self) -> f64 {
        self.x
    }

    /// Overwrites the state.
    pub fn set_state(&mut self, x: f64) {
        self.x = x;
    }

    /// Returns the state to `initial_state`.
    pub fn reset(&mut self) {
        self.x = self.params.initial_state;
    }

    /// The unknown nonlinearity φ(x) of (1).
    #[inline]
    pub fn phi(&self, x: f64) -> f64 {
        self.params
            .phi
            .iter()
            .map(|t| {
                let (s, c) = (f64::from(t.order) * x).sin_cos();
                t.sin * s + t.cos * c
            })
            .sum()
    }

    /// Advances one sample of length `ts` with input `u` (saturated, held) and disturbance `d`
    /// (held), by RK4 over `substeps` sub-steps.
    pub fn step(&mut self, u: f64, d: f64, ts: f64) -> FirstOrderOutput {
        self.step_with(u, 0.0, ts, |_, _| d)
    }

    /// Like [`FirstOrderPlant::step`] with a disturbance `d(t, x)` evaluated at every RK4 stage;
    /// `t0` is the time at the start of the sample.
    pub fn step_with<F>(&mut self, u: f64, t0: f64, ts: f64, d: F) -> FirstOrderOutput
    where
        F: Fn(f64, f64) -> f64,
    {
        let s = self.params.saturation;
        let u_applied = u.clamp(-s, s);
        let n = self.params.substeps;
        let h = ts / f64::from(n);
        let f = |t: f64, x: f64| self.phi(x) + u_applied + d(t, x);
        let mut x = self.x;
        for i in 0..n {
            let t = t0 + f64::from(i) * h;
            let k1 = f(t, x);
            let k2 = f(t + 0.5 * h, x + 0.5 * h * k1);
            let k3 = f(t + 0.5 * h, x + 0.5 * h * k2);
            let k4 = f(t + h, x + h * k3);
            x += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
        }
        self.x = x;
        FirstOrderOutput { x, u_applied }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_phi() {
        let p = FirstOrderPlant::new(FirstOrderParams::default()).unwrap();
        let x = 0.7_f64;
        assert!((p.phi(x) - (0.5 * x.sin() + 0.3 * (2.0 * x).cos())).abs() < 1e-15);
    }

    #[test]
    fn linear_response_matches_exponential() {
        // φ = 0 would be trivial; use ẋ = u + d with φ = constant c: x(t) = x0 + (c + u + d) t.
        let params = FirstOrderParams {
            phi: vec![PhiTerm {
                order: 0,
                sin: 0.0,
                cos: 0.25,
            }],
            ..Default::default()
        };
        let mut p = FirstOrderPlant::new(params).unwrap();
        for _ in 0..1000 {
            p.step(1.0, -0.5, 1e-3);
        }
        assert!((p.x() - 0.75).abs() < 1e-12);
    }

    #[test]
    fn saturation_and_validation() {
        let mut p = FirstOrderPlant::new(FirstOrderParams {
            phi: vec![],
            saturation: 2.0,
            ..Default::default()
        })
        .unwrap();
        assert_eq!(p.step(5.0, 0.0, 0.1).u_applied, 2.0);
        let err = FirstOrderPlant::new(FirstOrderParams {
            substeps: 0,
            ..Default::default()
        })
        .unwrap_err();
        assert!(err.to_string().contains("first_order.substeps"));
    }
}
