//! Desired trajectories y_d(t) with their first two derivatives, as needed by (44)
//! (`ξ = ė1 + l1 e1`, `x2eq = ẏd − l1 e1`) and by the desired-acceleration regressor of (35).

use serde::{Deserialize, Serialize};

use crate::error::{finite, positive, Result};

/// A desired trajectory; TOML `kind = "constant" | "cosine" | "sine" | "harmonic"`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum Reference {
    /// `y_d = value` (set-point regulation; the paper's regulation experiment uses 0).
    Constant {
        /// The set point.
        #[serde(default)]
        value: f64,
    },
    /// `y_d = amplitude · (1 − cos(2π t / period))`, the paper's tracking trajectory
    /// (amplitude 0.05 m, period 1 s by default).
    Cosine {
        /// Amplitude a, m (default 0.05).
        #[serde(default = "default_cosine_amplitude")]
        amplitude: f64,
        /// Period T, s (default 1).
        #[serde(default = "default_period")]
        period: f64,
    },
    /// `y_d = amplitude · sin(2π t / period)`, used for the first-order system (1)
    /// (`x_d = sin 2πt`: amplitude 1, period 1 s by default).
    Sine {
        /// Amplitude (default 1).
        #[serde(default = "default_sine_amplitude")]
        amplitude: f64,
        /// Period T, s (default 1).
        #[serde(default = "default_period")]
        period: f64,
    },
    /// `y_d = offset + amplitude · cos(phase + θ(t))`, where the angle θ accelerates from rest
    /// to `ω = 2π / period` over `ramp_s` with the cubic smoothstep `θ̇ = ω (3τ² − 2τ³)`,
    /// `τ = t / ramp_s`, then turns at ω (θ = ωt when `ramp_s = 0`): one axis of a circle with
    /// its smooth start. With `phase` the start angle and `offset` the centre's coordinate, it is
    /// the X axis of a CCW `circle` contour of the same radius, period and start, bit for bit
    /// (tested in `tests/sim/xy.rs`): the single-axis loop on the motion of the X-Y loop's X
    /// axis (`benches/xy.rs`).
    Harmonic {
        /// Amplitude a (the circle's radius), m (default 0.01).
        #[serde(default = "default_harmonic_amplitude")]
        amplitude: f64,
        /// Period T, s (default 1).
        #[serde(default = "default_period")]
        period: f64,
        /// Phase φ (the circle's start angle), rad (default 0: start at `offset + amplitude`).
        #[serde(default)]
        phase: f64,
        /// Offset (the circle centre's coordinate), m (default 0).
        #[serde(default)]
        offset: f64,
        /// Duration of the smooth start, s (default 0: full speed from `t = 0`).
        #[serde(default)]
        ramp_s: f64,
    },
}

fn default_harmonic_amplitude() -> f64 {
    0.01
}

/// `(θ, θ̇, θ̈)` of an angle that accelerates from rest to `omega` over `ramp` s with the cubic
/// smoothstep `θ̇ = ω (3τ² − 2τ³)`, `τ = t/ramp`, then turns at `omega`: the smooth start of
/// [`Reference::Harmonic`] and of the contours ([`Contour`](crate::Contour)).
#[inline]
pub(crate) fn smooth_angle(t: f64, omega: f64, ramp: f64) -> (f64, f64, f64) {
    if t >= ramp {
        return (omega * (t - 0.5 * ramp), omega, 0.0);
    }
    let tau = t / ramp;
    let tau2 = tau * tau;
    (
        omega * ramp * (tau2 * tau - 0.5 * tau2 * tau2),
        omega * (3.0 * tau2 - 2.0 * tau2 * tau),
        omega * 6.0 * (tau - tau2) / ramp,
    )
}

fn default_cosine_amplitude() -> f64 {
    0.05
}
fn default_sine_amplitude() -> f64 {
    1.0
}
fn default_period() -> f64 {
    1.0
}

/// The reference and its derivatives at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ReferencePoint {
    /// y_d(t).
    pub y_d: f64,
    /// ẏ_d(t).
    pub v_d: f64,
    /// ÿ_d(t).
    pub a_d: f64,
}

impl Default for Reference {
    fn default() -> Self {
        Reference::Cosine {
            amplitude: default_cosine_amplitude(),
            period: default_period(),
        }
    }
}

impl Reference {
    /// The kinds accepted in TOML.
    pub const KINDS: [&'static str; 4] = ["constant", "cosine", "sine", "harmonic"];

    /// Checks the parameters (errors name `reference.field`).
    pub fn validate(&self) -> Result<()> {
        match *self {
            Reference::Constant { value } => finite("reference.value", value),
            Reference::Cosine { amplitude, period } | Reference::Sine { amplitude, period } => {
                finite("reference.amplitude", amplitude)?;
                positive("reference.period", period)
            }
            Reference::Harmonic {
                amplitude,
                period,
                phase,
                offset,
                ramp_s,
            } => {
                finite("reference.amplitude", amplitude)?;
                positive("reference.period", period)?;
                finite("reference.phase", phase)?;
                finite("reference.offset", offset)?;
                finite("reference.ramp_s", ramp_s)?;
                if !(0.0..=100.0 * period).contains(&ramp_s) {
                    return Err(crate::error::SimError::Inconsistent {
                        field: "reference.ramp_s".into(),
                        reason: format!("{ramp_s} s; allowed [0, 100 periods] s"),
                    });
                }
                Ok(())
            }
        }
    }

    /// `(y_d, ẏ_d, ÿ_d)` at time `t` (s).
    #[inline]
    pub fn eval(&self, t: f64) -> ReferencePoint {
        match *self {
            Reference::Constant { value } => ReferencePoint {
                y_d: value,
                v_d: 0.0,
                a_d: 0.0,
            },
            Reference::Cosine { amplitude, period } => {
                let w = 2.0 * std::f64::consts::PI / period;
                let (s, c) = (w * t).sin_cos();
                ReferencePoint {
                    y_d: amplitude * (1.0 - c),
                    v_d: amplitude * w * s,
                    a_d: amplitude * w * w * c,
                }
            }
            Reference::Sine { amplitude, period } => {
                let w = 2.0 * std::f64::consts::PI / period;
                let (s, c) = (w * t).sin_cos();
                ReferencePoint {
                    y_d: amplitude * s,
                    v_d: amplitude * w * c,
                    a_d: -amplitude * w * w * s,
                }
            }
            Reference::Harmonic {
                amplitude,
                period,
                phase,
                offset,
                ramp_s,
            } => {
                // The expressions of `Contour::Circle`'s X axis, so that the two agree bit for
                // bit.
                let (th, w, al) = smooth_angle(t, std::f64::consts::TAU / period, ramp_s);
                let (s, c) = (phase + th).sin_cos();
                ReferencePoint {
                    y_d: offset + amplitude * c,
                    v_d: -amplitude * s * w,
                    a_d: -amplitude * (c * w * w + s * al),
                }
            }
        }
    }

    /// The period of the trajectory, s; `None` for a constant.
    pub fn period(&self) -> Option<f64> {
        match *self {
            Reference::Constant { .. } => None,
            Reference::Cosine { period, .. }
            | Reference::Sine { period, .. }
            | Reference::Harmonic { period, .. } => Some(period),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cosine_derivatives_match_finite_differences() {
        let r = Reference::default();
        let h = 1e-5;
        for &t in &[0.0, 0.13, 0.5, 0.77] {
            let p = r.eval(t);
            let (a, b) = (r.eval(t - h), r.eval(t + h));
            assert!((p.v_d - (b.y_d - a.y_d) / (2.0 * h)).abs() < 1e-8);
            assert!((p.a_d - (b.v_d - a.v_d) / (2.0 * h)).abs() < 1e-6);
        }
        assert_eq!(r.eval(0.0).y_d, 0.0);
        assert!((r.eval(0.5).y_d - 0.1).abs() < 1e-15);
        assert_eq!(r.period(), Some(1.0));
        assert_eq!(Reference::Constant { value: 0.0 }.period(), None);
    }

    #[test]
    fn sine_derivatives() {
        let r = Reference::Sine {
            amplitude: 1.0,
            period: 1.0,
        };
        let p = r.eval(0.25);
        assert!((p.y_d - 1.0).abs() < 1e-15);
        assert!(p.v_d.abs() < 1e-14);
        let w = 2.0 * std::f64::consts::PI;
        assert!((p.a_d + w * w).abs() < 1e-12);
    }

    #[test]
    fn harmonic_derivatives_and_smooth_start() {
        let r = Reference::Harmonic {
            amplitude: 0.01,
            period: 1.0,
            phase: 0.3,
            offset: -0.002,
            ramp_s: 0.25,
        };
        let h = 1e-6;
        for &t in &[0.01, 0.1, 0.24, 0.26, 0.7, 1.3] {
            let p = r.eval(t);
            let (a, b) = (r.eval(t - h), r.eval(t + h));
            assert!((p.v_d - (b.y_d - a.y_d) / (2.0 * h)).abs() < 1e-7, "{t}");
            assert!((p.a_d - (b.v_d - a.v_d) / (2.0 * h)).abs() < 1e-5, "{t}");
        }
        let p = r.eval(0.0);
        assert_eq!((p.v_d, p.a_d), (0.0, 0.0));
        assert!((p.y_d - (-0.002 + 0.01 * 0.3_f64.cos())).abs() < 1e-17);
        assert_eq!(r.period(), Some(1.0));
        let bad = Reference::Harmonic {
            amplitude: 0.01,
            period: 1.0,
            phase: 0.0,
            offset: 0.0,
            ramp_s: -1.0,
        };
        assert!(bad
            .validate()
            .unwrap_err()
            .to_string()
            .contains("reference.ramp_s"));
    }
}
