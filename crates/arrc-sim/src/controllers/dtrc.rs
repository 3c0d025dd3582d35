//! DTRC (53) on its baseline PD loop, and its settings.

use arrc_core::{BaselineParams, DtrcLoop, DtrcParams, MotorInput, ParamError, Status};
use serde::{Deserialize, Serialize};

use super::arc::core_err;
use super::settings::Flat;
use super::{memory, LoopInfo, Settings, SimController};
use crate::error::Result;
use crate::signals::{sig, Estimate, Signal};

/// The loop around DTRC (`[controller.dtrc]` besides the [`DtrcParams`] of (53)): its period
/// and the baseline feedback it plugs into.
///
/// The baseline is designed so that its nominal closed loop matches B/A
/// ([`BaselineParams::matched`] on the scenario's nominal mass and damping); each field below
/// that is set replaces the matched value of the [`BaselineParams`] field of the same name.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DtrcLoopSettings {
    /// Period N of the internal model q⁻ᴺ, samples; `None`: the scenario's period (100 at
    /// 10 kHz for regulation).
    pub n: Option<usize>,
    /// Baseline proportional gain kp, V/m; `None`: matched to B/A.
    pub kp: Option<f64>,
    /// Baseline integral gain ki, V/(m s); `None`: 0.
    pub ki: Option<f64>,
    /// Baseline derivative gain kd on the measured velocity, V s/m; `None`: matched.
    pub kd: Option<f64>,
    /// Baseline derivative gain kd_ref on the reference velocity, V s/m; `None`: matched.
    pub kd_ref: Option<f64>,
    /// Limit of the baseline's integral term, V; `None`: the baseline's default (10 V).
    pub integral_limit: Option<f64>,
}

/// DTRC's settings (`[controller.dtrc]`): [`DtrcParams`] (53) and [`DtrcLoopSettings`].
pub type DtrcSettings = Flat<DtrcParams<f64>, DtrcLoopSettings>;

impl Settings for DtrcSettings {
    fn defaults() -> Self {
        Flat::default()
    }
    fn check(&self) -> std::result::Result<(), ParamError> {
        self.0.validate()
    }
    fn build(&self, name: &str, info: &LoopInfo) -> Result<Box<dyn SimController>> {
        let (p, l) = (&self.0, &self.1);
        let n = match l.n {
            Some(n) => n,
            None => info.period_samples()?,
        };
        let matched =
            BaselineParams::matched(p.a, p.b, info.nominal_mass, info.nominal_damping, info.ts)
                .map_err(|e| core_err(name, e))?;
        let baseline = BaselineParams {
            kp: l.kp.unwrap_or(matched.kp),
            ki: l.ki.unwrap_or(matched.ki),
            kd: l.kd.unwrap_or(matched.kd),
            kd_ref: l.kd_ref.unwrap_or(matched.kd_ref),
            integral_limit: l.integral_limit.unwrap_or(matched.integral_limit),
            ..matched
        };
        let sized_by = match l.n {
            Some(_) => "the `n` given".to_string(),
            None => format!("period_s = {} s at {} Hz", info.period_s, 1.0 / info.ts),
        };
        let storage = memory(&format!("controller.{name}.n"), n, &sized_by)?;
        let c = DtrcLoop::new(baseline, *p, storage).map_err(|e| core_err(name, e))?;
        Ok(Box::new(Dtrc(c)))
    }
}

/// DTRC's signals: its output, the repetitive signal and the baseline's terms.
const DTRC_SIGNALS: [Signal; 5] = [
    sig(
        "u",
        "V",
        "control input u of the baseline loop fed r = y_d + u_r",
    ),
    sig(
        "u_r",
        "m",
        "repetitive signal u_r = Gr(q^-1)(y_d - y) (53), added to the reference",
    ),
    sig("u_p", "V", "baseline proportional term kp (r - y)"),
    sig(
        "u_i",
        "V",
        "baseline integral term ki sum(r - y) Ts (clamped)",
    ),
    sig("u_d", "V", "baseline derivative term kd_ref dr/dt - kd v"),
];

/// DTRC (53) with its baseline.
#[derive(Debug, Clone)]
struct Dtrc(DtrcLoop<f64, Vec<f64>>);

impl SimController for Dtrc {
    fn boxed_clone(&self) -> Option<Box<dyn SimController>> {
        Some(Box::new(self.clone()))
    }

    fn visit_state(&mut self, v: &mut dyn arrc_core::StateVisitor<f64>) {
        arrc_core::State::visit_state(&mut self.0, v);
    }

    fn signals(&self) -> &'static [Signal] {
        &DTRC_SIGNALS
    }
    fn estimate(&self) -> Option<Estimate> {
        None
    }
    fn step(&mut self, input: &MotorInput<f64>, out: &mut [f64]) -> Status {
        let o = self.0.step(input);
        for (d, v) in out.iter_mut().zip([o.u, o.u_r, o.u_p, o.u_i, o.u_d]) {
            *d = v;
        }
        o.status
    }
    fn reset(&mut self) {
        self.0.reset();
    }
    fn memory(&self) -> &[f64] {
        self.0.dtrc().history()
    }
}
