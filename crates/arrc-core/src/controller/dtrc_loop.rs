//! DTRC plugged into its baseline loop: the DTRC output is added to the loop's reference.

use super::baseline::{Baseline, BaselineParams};
use super::dtrc::{Dtrc, DtrcParams};
use super::output::saturate;
use super::{MotorInput, Status};
use crate::error::ParamError;
use crate::real::{c, Real};

/// The parts of a DTRC loop's output (`u` is the sum of the baseline's parts unless it was
/// limited: [`Status::Saturated`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DtrcOutput<T> {
    /// Total `u` (V), within `±u_max` when a limit is set.
    pub u: T,
    /// The repetitive reference offset `u_r` (m) added to `y_d`.
    pub u_r: T,
    /// The baseline's `kp (r − y)` part (V).
    pub u_p: T,
    /// The baseline's integral part (V).
    pub u_i: T,
    /// The baseline's derivative part `kd_ref ṙ − kd v` (V).
    pub u_d: T,
    /// Normal, saturated, held or rejected ([`DtrcParams::v_max`]) sample.
    pub status: Status,
}

impl<T: Real> DtrcOutput<T> {
    /// Every part zero, status [`Status::Ok`] (the output before the first sample).
    fn zero() -> Self {
        Self {
            u: T::zero(),
            u_r: T::zero(),
            u_p: T::zero(),
            u_i: T::zero(),
            u_d: T::zero(),
            status: Status::Ok,
        }
    }
}

/// DTRC (53) around the baseline feedback: `r = y_d + u_r`, `ṙ = ẏ_d + (u_r(k) − u_r(k−1))/Ts`,
/// `u = baseline(y, v, r, ṙ)`, with `u_r = Gr(q⁻¹)(y_d − y)`.
///
/// Gr inverts the closed-loop model B/A, which is why the baseline is designed so that its
/// nominal closed loop is close to B/A ([`BaselineParams::matched`]).
///
/// Limits: `u` is clamped to the smaller of [`DtrcParams::u_max`] and
/// [`BaselineParams::u_max`] (either may be set); with a limit, the DTRC's learning guard
/// ([`DtrcParams::outlier_ratio`]) is on, with ratio 4 unless given. With the stage's top
/// speed [`DtrcParams::v_max`], readings it cannot produce are rejected ([`Status::Rejected`]).
#[derive(Debug, Clone)]
pub struct DtrcLoop<T: Real, S> {
    baseline: Baseline<T>,
    dtrc: Dtrc<T, S>,
    u_r_prev: T,
    u_max: Option<T>,
    /// The last computed output, returned again for a rejected sample.
    last: DtrcOutput<T>,
    /// `y_d − y` of the previous finite sample (`None` at the start and after a held one).
    e_last: Option<T>,
    /// Consecutive rejected samples.
    rejected_run: u8,
    /// `(v_max, 2 v_max T_s)` of [`DtrcParams::v_max`], fixed by the parameters.
    plausible: Option<(T, T)>,
}

/// The most consecutive samples the loop rejects ([`DtrcParams::v_max`]).
const MAX_REJECTED_RUN: u8 = 2;

impl<T: Real, S: AsRef<[T]> + AsMut<[T]>> DtrcLoop<T, S> {
    /// Builds the loop; `storage` has length N (the period in samples). The DTRC keeps its
    /// parameters with the loop's limit ([`DtrcLoop::u_max`]) as its `u_max`.
    pub fn new(
        baseline: BaselineParams<T>,
        dtrc: DtrcParams<T>,
        storage: S,
    ) -> Result<Self, ParamError> {
        let baseline = Baseline::new(baseline)?;
        dtrc.validate()?;
        let u_max = match (dtrc.u_max, baseline.params().u_max) {
            (Some(a), Some(b)) => Some(a.min(b)),
            (a, b) => a.or(b),
        };
        let ts = baseline.params().ts;
        let plausible = dtrc.v_max.map(|v| (v, c::<T>(2.0) * v * ts));
        Ok(Self {
            baseline,
            dtrc: Dtrc::new(DtrcParams { u_max, ..dtrc }, storage)?,
            u_r_prev: T::zero(),
            u_max,
            last: DtrcOutput::zero(),
            e_last: None,
            rejected_run: 0,
            plausible,
        })
    }

    /// The output limit in use: the smaller of [`DtrcParams::u_max`] and
    /// [`BaselineParams::u_max`], if any.
    pub fn u_max(&self) -> Option<T> {
        self.u_max
    }

    /// One sample. Non-finite input returns `u = 0` flagged [`Status::HeldNonFinite`]; the
    /// DTRC memory then records a zero error (it must advance to stay aligned with its period)
    /// and the baseline is not stepped, so its integral is not written. `u` is limited to
    /// [`DtrcLoop::u_max`] ([`Status::Saturated`]). With [`DtrcParams::v_max`] set, a reading
    /// implausible for the stage's top speed is [`Status::Rejected`]: the last output is
    /// returned again (the safe `u = 0` after a held sample) and the baseline is not stepped.
    pub fn step(&mut self, input: &MotorInput<T>) -> DtrcOutput<T> {
        let held = DtrcOutput {
            status: Status::HeldNonFinite,
            ..DtrcOutput::zero()
        };
        let ok = input.is_finite();
        let e = input.y_d - input.y;
        let rejected = ok && self.rejects(e, input.v);
        let u_r = if !ok {
            self.e_last = None;
            self.dtrc.step_held()
        } else if rejected {
            self.dtrc.step_rejected()
        } else {
            self.dtrc.step(e)
        };
        let r_dot = input.v_d + (u_r - self.u_r_prev) / self.baseline.params().ts;
        self.u_r_prev = u_r;
        if !ok {
            self.hold();
            return held;
        }
        if rejected {
            return DtrcOutput {
                status: Status::Rejected,
                ..self.last
            };
        }
        let b = self
            .baseline
            .step_reference(input.y, input.v, input.y_d + u_r, r_dot);
        // `step_reference` already returns a held output for a non-finite `u`.
        let status = b.status;
        if status == Status::HeldNonFinite {
            self.hold();
            return held;
        }
        let (u, limited) = saturate(b.u, self.u_max);
        let status = if limited == Status::Saturated {
            limited
        } else {
            status
        };
        self.last = DtrcOutput {
            u,
            u_r,
            u_p: b.u_p,
            u_i: b.u_i,
            u_d: b.u_d,
            status,
        };
        self.last
    }

    /// A held sample: what a later rejected sample repeats is the safe output `u = 0`, not
    /// the output from before the fault, and the rejection count starts again.
    fn hold(&mut self) {
        self.last = DtrcOutput::zero();
        self.rejected_run = 0;
    }

    /// The plausibility test of [`DtrcParams::v_max`] on a finite reading. After
    /// [`MAX_REJECTED_RUN`] rejections in a row, implausible readings are acted on until a
    /// plausible one arrives (a real overspeed, or a `v_max` set too low, must not make the
    /// loop hold its output two samples in three).
    fn rejects(&mut self, e: T, v: T) -> bool {
        let Some((v_max, step_max)) = self.plausible else {
            return false;
        };
        let jumped = self.e_last.is_some_and(|l| (e - l).abs() > step_max);
        self.e_last = Some(e);
        if !(jumped || v.abs() > v_max) {
            self.rejected_run = 0;
            return false;
        }
        if self.rejected_run < MAX_REJECTED_RUN {
            self.rejected_run += 1;
            return true;
        }
        false
    }

    /// Clears the DTRC memory and the baseline's integral.
    pub fn reset(&mut self) {
        self.baseline.reset();
        self.dtrc.reset();
        self.u_r_prev = T::zero();
        self.last = DtrcOutput::zero();
        self.e_last = None;
        self.rejected_run = 0;
    }

    /// The repetitive filter.
    pub fn dtrc(&self) -> &Dtrc<T, S> {
        &self.dtrc
    }

    /// The baseline feedback.
    pub fn baseline(&self) -> &Baseline<T> {
        &self.baseline
    }
}

/// The state: the baseline's integral, DTRC's, the previous u_r, the last output (returned
/// again for a rejected sample), the previous error and the run of rejected samples.
impl<T: Real, S: AsRef<[T]> + AsMut<[T]>> crate::state::State<T> for DtrcLoop<T, S> {
    fn visit_state(&mut self, v: &mut dyn crate::state::StateVisitor<T>) {
        self.baseline.visit_state(v);
        self.dtrc.visit_state(v);
        v.real(&mut self.u_r_prev);
        let l = &mut self.last;
        for x in [&mut l.u, &mut l.u_r, &mut l.u_p, &mut l.u_i, &mut l.u_d] {
            v.real(x);
        }
        const STATUS: [Status; 4] = [
            Status::Ok,
            Status::Saturated,
            Status::HeldNonFinite,
            Status::Rejected,
        ];
        let mut s = STATUS.iter().position(|&x| x == l.status).unwrap_or(0);
        v.index(&mut s, STATUS.len());
        l.status = STATUS.get(s).copied().unwrap_or_default();
        crate::state::optional(v, &mut self.e_last);
        let mut run = usize::from(self.rejected_run);
        v.index(&mut run, usize::from(MAX_REJECTED_RUN) + 1);
        self.rejected_run = u8::try_from(run).unwrap_or(MAX_REJECTED_RUN);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A NaN in a field the baseline does not read still holds the sample with `u = 0`.
    #[test]
    fn held_sample_outputs_zero() {
        let Ok(mut l) = DtrcLoop::new(
            BaselineParams::<f64>::default(),
            DtrcParams::default(),
            [0.0; 10],
        ) else {
            panic!("loop refused")
        };
        let input = MotorInput {
            t: 0.0,
            y: 1e-3,
            v: 0.0,
            y_d: 0.0,
            v_d: 0.0,
            a_d: f64::NAN,
        };
        let out = l.step(&input);
        assert_eq!(out.status, Status::HeldNonFinite);
        assert_eq!(
            (out.u, out.u_r, out.u_p, out.u_i, out.u_d),
            (0.0, 0.0, 0.0, 0.0, 0.0)
        );
        let ok = l.step(&MotorInput { a_d: 0.0, ..input });
        assert_eq!(ok.status, Status::Ok);
        assert!(ok.u < 0.0, "positive error, negative push: {}", ok.u);
    }
}
