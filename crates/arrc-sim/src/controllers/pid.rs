//! The baseline PD/PID loop alone (the inner loop of DTRC), and its settings.

use arrc_core::{Baseline, BaselineParams, MotorInput, ParamError, Status};

use super::arc::core_err;
use super::{LoopInfo, Settings, SimController};
use crate::error::Result;
use crate::signals::{sig, Estimate, Signal};

/// The baseline's settings (`[controller.pid]`): [`BaselineParams`] (the sample time is the
/// scenario's).
pub type PidSettings = BaselineParams<f64>;

impl Settings for PidSettings {
    fn defaults() -> Self {
        BaselineParams::default()
    }
    fn check(&self) -> std::result::Result<(), ParamError> {
        self.validate()
    }
    fn build(&self, name: &str, info: &LoopInfo) -> Result<Box<dyn SimController>> {
        let params = BaselineParams {
            ts: info.ts,
            ..*self
        };
        let c = Baseline::new(params).map_err(|e| core_err(name, e))?;
        Ok(Box::new(Pid(c)))
    }
}

/// The PID's signals.
const PID_SIGNALS: [Signal; 4] = [
    sig("u", "V", "control input u = u_p + u_i + u_d"),
    sig("u_p", "V", "proportional term kp (y_d - y)"),
    sig("u_i", "V", "integral term ki sum(y_d - y) Ts (clamped)"),
    sig("u_d", "V", "derivative term kd_ref dy_d/dt - kd v"),
];

/// The baseline PD/PID alone.
#[derive(Debug, Clone)]
struct Pid(Baseline<f64>);

impl SimController for Pid {
    fn boxed_clone(&self) -> Option<Box<dyn SimController>> {
        Some(Box::new(self.clone()))
    }

    fn visit_state(&mut self, v: &mut dyn arrc_core::StateVisitor<f64>) {
        arrc_core::State::visit_state(&mut self.0, v);
    }

    fn signals(&self) -> &'static [Signal] {
        &PID_SIGNALS
    }
    fn estimate(&self) -> Option<Estimate> {
        None
    }
    fn step(&mut self, input: &MotorInput<f64>, out: &mut [f64]) -> Status {
        let o = self.0.step(input);
        for (d, v) in out.iter_mut().zip([o.u, o.u_p, o.u_i, o.u_d]) {
            *d = v;
        }
        o.status
    }
    fn reset(&mut self) {
        self.0.reset();
    }
}
