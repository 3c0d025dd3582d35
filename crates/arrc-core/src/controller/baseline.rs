//! The baseline feedback DTRC plugs into: a two-degree-of-freedom PD (optionally PID).

use super::output::saturate;
use super::{MotorInput, Status};
use crate::error::{check, ranges, ParamError};
use crate::real::{c, finite, plausible, Real};

/// Gains of the baseline feedback
///
/// ```text
/// u = kp (r − y) + ki ∫(r − y) dt + kd_ref ṙ − kd v
/// ```
///
/// With the plant `M ÿ = u − B ẏ` the nominal closed loop from `r` to `y` is
/// `(kd_ref s + kp) / (M s² + (B + kd) s + kp)` (for `ki = 0`). [`BaselineParams::matched`]
/// places its poles and zero on those of the DTRC's closed-loop model `B(q⁻¹)/A(q⁻¹)` of (53),
/// mapped to continuous time by `s = ln(z)/Ts`; `Default` is that design for the paper's A, B
/// on the default plant of docs/model.md § Plant (M = 0.025, B = 0.1, Ts = 100 µs), where it
/// gives kp ≈ 2040.4, kd ≈ 9.897, kd_ref ≈ 3.797.
///
/// How close the nominal sampled loop (zero-order hold, 10 kHz) is to B/A, as printed (and
/// asserted below 2.5 %, 6 % and 0.45) by
/// `cargo test -p arrc-core --test it dtrc -- --nocapture`: step responses differ by at most
/// 1.95 % of the step (the final values are 1 and B(1)/A(1) = 0.9875, a gap no design removes);
/// the frequency responses by 4.9 % at 100 Hz (the regulation disturbance), growing towards
/// Nyquist; and the DTRC convergence condition `max_ω |Q (1 − H·A/B)| = 0.386 < 1` holds, so
/// the repetitive loop converges on the nominal plant.
///
/// With the `serde` feature: missing fields take the default, unknown ones are refused, `ts`
/// is not serialized.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct BaselineParams<T> {
    /// Proportional gain `kp > 0` (V/m) on `r − y`. Default ≈ 2040.4 (matched to B/A of (53)).
    pub kp: T,
    /// Integral gain `ki ≥ 0` (V/(m·s)) on `∫(r − y) dt`. Default 0 (a PD).
    pub ki: T,
    /// Derivative gain `kd ≥ 0` (V·s/m) on the measured velocity `v`. Default ≈ 9.897.
    pub kd: T,
    /// Derivative gain `kd_ref ≥ 0` (V·s/m) on the reference velocity `ṙ`. Default ≈ 3.797.
    pub kd_ref: T,
    /// Limit `≥ 0` (V) of the integral term's contribution |ki ∫e|, an anti-windup clamp.
    /// Default 10.
    pub integral_limit: T,
    /// Output limit `u_max > 0` (V): `|u|` is clamped to it and the sample reported
    /// [`Status::Saturated`] (the parts stay as computed). `None` (the default): unlimited.
    pub u_max: Option<T>,
    /// Sample period `Ts > 0` (s) of the integral and of DTRC's `ṙ`. Default 100 µs.
    ///
    /// Not serialized (`#[serde(skip)]`): the sample time belongs to the loop, not to the
    /// tuning; a deserialized struct carries the default and the caller sets the loop's `Ts`.
    #[cfg_attr(feature = "serde", serde(skip))]
    pub ts: T,
}

impl<T: Real> Default for BaselineParams<T> {
    fn default() -> Self {
        // Equal (to 1e-9 relative) to `matched(PAPER_A, PAPER_B, 0.025, 0.1, 1e-4)`; a unit test
        // checks it.
        Self {
            kp: c(2_040.394_287_397_837_6),
            ki: T::zero(),
            kd: c(9.897_252_054_090_82),
            kd_ref: c(3.797_060_782_749_663),
            integral_limit: c(10.0),
            u_max: None,
            ts: c(1e-4),
        }
    }
}

impl<T: Real> BaselineParams<T> {
    /// Checks every field; the error names the first offending one.
    pub fn validate(&self) -> Result<(), ParamError> {
        check::in_range("kp", self.kp, ranges::GAIN)?;
        check::in_range("ki", self.ki, ranges::GAIN0)?;
        check::in_range("kd", self.kd, ranges::GAIN0)?;
        check::in_range("kd_ref", self.kd_ref, ranges::GAIN0)?;
        check::in_range("integral_limit", self.integral_limit, ranges::GAIN0)?;
        check::optional_in_range("u_max", self.u_max, ranges::U_MAX)?;
        check::in_range("ts", self.ts, ranges::TS)
    }

    /// Designs the PD so that its nominal closed loop on `M ÿ = u − B ẏ` has the poles and zero
    /// of `B(q⁻¹)/A(q⁻¹)` mapped by `s = ln(z)/Ts`:
    /// `A = 1 + a1 q⁻¹ + a2 q⁻²` must have two stable poles not on the negative real axis,
    /// `B = b1 q⁻¹ + b2 q⁻²` its zero `−b2/b1` in (0, 1) (or `b2 = 0`: no zero, `kd_ref = 0`).
    pub fn matched(a: [T; 3], b: [T; 2], mass: T, damping: T, ts: T) -> Result<Self, ParamError> {
        check::positive("mass", mass)?;
        check::non_negative("damping", damping)?;
        check::in_range("ts", ts, ranges::TS)?;
        let [a0, a1, a2] = a;
        check::positive("a[0]", a0)?;
        let (a1, a2) = (a1 / a0, a2 / a0);
        check::positive("a[2]", a2)?;
        let two = c::<T>(2.0);
        let disc = a1 * a1 - c::<T>(4.0) * a2;
        // z² + a1 z + a2 = 0; s1 + s2 = ln(z1 z2)/Ts = ln(a2)/Ts, s1 s2 from the roots.
        let sum = a2.ln() / ts;
        let prod = if disc < T::zero() {
            let re = -a1 / two;
            let im = (-disc).sqrt() / two;
            let ln_r = a2.ln() / two;
            let ang = im.atan2(re);
            (ln_r * ln_r + ang * ang) / (ts * ts)
        } else {
            let z1 = (-a1 + disc.sqrt()) / two;
            let z2 = (-a1 - disc.sqrt()) / two;
            if z1 <= T::zero() || z2 <= T::zero() || !finite(z1 * z2) {
                return Err(ParamError::Invalid {
                    name: "a",
                    reason: "A(q^-1) needs poles off the negative real axis",
                });
            }
            z1.ln() * z2.ln() / (ts * ts)
        };
        if sum >= T::zero() || !finite(sum) {
            return Err(ParamError::Invalid {
                name: "a",
                reason: "A(q^-1) must have its poles inside the unit circle",
            });
        }
        let kp = mass * prod;
        let kd = -mass * sum - damping;
        if kd < T::zero() || !finite(kd) {
            return Err(ParamError::Invalid {
                name: "a",
                reason: "the plant's damping alone exceeds the damping A(q^-1) asks for",
            });
        }
        let [b1, b2] = b;
        check::finite_val("b[0]", b1)?;
        check::finite_val("b[1]", b2)?;
        let kd_ref = if b2 == T::zero() {
            T::zero()
        } else {
            let zero = -b2 / b1;
            if zero <= T::zero() || zero >= T::one() || !finite(zero) {
                return Err(ParamError::Invalid {
                    name: "b",
                    reason: "the zero -b2/b1 of B(q^-1) must lie in (0, 1)",
                });
            }
            -kp * ts / zero.ln()
        };
        let p = Self {
            kp,
            ki: T::zero(),
            kd,
            kd_ref,
            integral_limit: c(10.0),
            u_max: None,
            ts,
        };
        p.validate()?;
        Ok(p)
    }
}

/// The parts of the baseline output (`u` is their sum unless it was limited:
/// [`Status::Saturated`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BaselineOutput<T> {
    /// Total `u` (V), within `±u_max` when a limit is set.
    pub u: T,
    /// `kp (r − y)`.
    pub u_p: T,
    /// `ki ∫(r − y)` (clamped).
    pub u_i: T,
    /// `kd_ref ṙ − kd v`.
    pub u_d: T,
    /// Normal or held sample.
    pub status: Status,
}

impl<T: Real> BaselineOutput<T> {
    fn held() -> Self {
        Self {
            u: T::zero(),
            u_p: T::zero(),
            u_i: T::zero(),
            u_d: T::zero(),
            status: Status::HeldNonFinite,
        }
    }
}

/// Two-degree-of-freedom PID baseline (see [`BaselineParams`]); also the plain comparison
/// controller of the simulator.
#[derive(Debug, Clone)]
pub struct Baseline<T: Real> {
    params: BaselineParams<T>,
    integral: T,
}

impl<T: Real> Baseline<T> {
    /// Builds the controller after validating `params`.
    pub fn new(params: BaselineParams<T>) -> Result<Self, ParamError> {
        params.validate()?;
        Ok(Self {
            params,
            integral: T::zero(),
        })
    }

    /// One sample tracking `r = y_d`, `ṙ = v_d` of `input`.
    pub fn step(&mut self, input: &MotorInput<T>) -> BaselineOutput<T> {
        self.step_reference(input.y, input.v, input.y_d, input.v_d)
    }

    /// One sample with an explicit reference `r`, `ṙ` (used by DTRC, which modifies `r`).
    /// Non-finite input returns `u = 0` flagged [`Status::HeldNonFinite`]; the integral is kept.
    /// `u` is limited to `±u_max` when set.
    pub fn step_reference(&mut self, y: T, v: T, r: T, r_dot: T) -> BaselineOutput<T> {
        if !(plausible(y) && plausible(v) && plausible(r) && plausible(r_dot)) {
            return BaselineOutput::held();
        }
        let p = &self.params;
        let e = r - y;
        let u_p = p.kp * e;
        let u_d = p.kd_ref * r_dot - p.kd * v;
        let mut u_i = T::zero();
        if p.ki > T::zero() {
            let lim = p.integral_limit / p.ki;
            let next = self.integral + p.ts * e;
            if finite(next) {
                self.integral = next.max(-lim).min(lim);
            }
            u_i = p.ki * self.integral;
        }
        let u = u_p + u_i + u_d;
        if !plausible(u) {
            return BaselineOutput::held();
        }
        let (u, status) = saturate(u, p.u_max);
        BaselineOutput {
            u,
            u_p,
            u_i,
            u_d,
            status,
        }
    }

    /// Integral back to zero.
    pub fn reset(&mut self) {
        self.integral = T::zero();
    }

    /// The validated parameters.
    pub fn params(&self) -> &BaselineParams<T> {
        &self.params
    }
}

/// The state: the integral of the error.
impl<T: Real> crate::state::State<T> for Baseline<T> {
    fn visit_state(&mut self, v: &mut dyn crate::state::StateVisitor<T>) {
        v.real(&mut self.integral);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `Default` is `matched(A, B)` of the paper on the default plant, to 1e-9 relative.
    #[test]
    fn default_is_matched_design() {
        let m = BaselineParams::matched([1.0, -1.96, 0.9608], [0.0151, -0.01431], 0.025, 0.1, 1e-4);
        let Ok(m) = m else {
            panic!("matched design refused: {m:?}")
        };
        let d = BaselineParams::<f64>::default();
        for (a, b) in [(d.kp, m.kp), (d.kd, m.kd), (d.kd_ref, m.kd_ref)] {
            assert!((a - b).abs() <= 1e-9 * b.abs(), "{a} vs {b}");
        }
        assert_eq!(
            (d.ki, d.ts, d.integral_limit),
            (m.ki, m.ts, m.integral_limit)
        );
    }
}
