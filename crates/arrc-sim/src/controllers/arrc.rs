//! Point-to-point ARRC in the simulator: the motor form (5), (52) and the first-order form
//! (5), (9), each with a heap memory of one period.

use arrc_core::memory::QTaps;
use arrc_core::{
    Arrc, ArrcParams, FirstOrderArrc, FirstOrderArrcParams, MotorInput, ParamError, Status,
};
use serde::{Deserialize, Serialize};

use super::arc::{core_err, first_order_input, write_parts, ARC_SIGNALS, FIRST_ORDER_SIGNALS};
use super::{memory, write_estimate, LoopInfo, Settings, SimController};
use crate::error::{Result, SimError};
use crate::signals::{Estimate, Signal};

/// The motor ARRC's settings (`[controller.arrc]`): [`ArrcParams`] (52).
pub type ArrcSettings = ArrcParams<f64>;

/// The taps of the Q filter of `arrc-q`: ARRC (52) with a zero-phase low-pass Q on the
/// previous period's memory (learning every 4th sample, Γ = 50 as in (52)). A 13-tap moving
/// average with half-weight end taps, `[1/24, 1/12 (×11), 1/24]` (Σ = 1, zero phase): at the
/// learning rate (2.5 kHz) its gain is 1 − 0.0003 at 1 Hz, 0.66 at 100 Hz and at most 0.21 from
/// 200 Hz to the Nyquist rate, where the plain law's learning grows from period to period on the
/// sampled loop.
///
/// Chosen by measurement (docs/long-runs.md, `cargo run --release --example q_study`): of the
/// moving-average, trapezoid, binomial and Hann windows of 3..17 taps, forgetting factors and
/// decimation/Γ variants swept over 100 periods of tracking, regulation and noise (ideal and
/// paper profiles), the only one that converges by period 2 on every run, does not drift, stays
/// at least as accurate as plain ARRC's best period and meets the regulation and chattering
/// criteria; its worst m_50..m_99 is at most 1.34× plain ARRC's best period (the best of the
/// sweep that converged within 3 periods was 1.30×, a moving average of 7, which drifts in
/// regulation). Ideal tracking: max |e1| 3.42 µm over periods 3..99 (plain ARRC: 4.74 at best,
/// 45 µm after 50 periods).
pub const RECOMMENDED_Q: [f64; 13] = [
    1.0 / 24.0,
    1.0 / 12.0,
    1.0 / 12.0,
    1.0 / 12.0,
    1.0 / 12.0,
    1.0 / 12.0,
    1.0 / 12.0,
    1.0 / 12.0,
    1.0 / 12.0,
    1.0 / 12.0,
    1.0 / 12.0,
    1.0 / 12.0,
    1.0 / 24.0,
];

/// `arrc-q`'s settings (`[controller.arrc-q]`): [`ArrcParams`] whose default taps `q` are
/// [`RECOMMENDED_Q`] instead of the paper's `[1]`; every other default is (52)'s.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(transparent)]
pub struct ArrcQSettings(pub ArrcParams<f64>);

impl Settings for ArrcQSettings {
    fn defaults() -> Self {
        let q = QTaps::new(&RECOMMENDED_Q).unwrap_or_else(|_| QTaps::identity());
        ArrcQSettings(ArrcParams {
            q,
            ..ArrcParams::default()
        })
    }
    fn check(&self) -> std::result::Result<(), ParamError> {
        self.0.validate()
    }
    fn build(&self, name: &str, info: &LoopInfo) -> Result<Box<dyn SimController>> {
        self.0.build(name, info)
    }
}

/// The first-order ARRC's settings (`[controller.arrc]` on system (1)):
/// [`FirstOrderArrcParams`].
pub type FirstOrderArrcSettings = FirstOrderArrcParams<f64>;

const PHI_HAT: Estimate = Estimate {
    name: "phi_hat",
    len: 1,
    unit: "V",
    description: "the learned phi_hat_d(t) of the current slot (5), (52)",
};

/// Learning slots per period: period samples / decimation, which must divide evenly.
fn slots(name: &str, info: &LoopInfo, decimation: usize) -> Result<usize> {
    let n = info.period_samples()?;
    if decimation == 0 || n % decimation != 0 {
        return Err(SimError::Inconsistent {
            field: format!("controller.{name}.decimation"),
            reason: format!(
                "must be >= 1 and divide the {n} samples of one period (got {decimation})"
            ),
        });
    }
    Ok(n / decimation)
}

/// Where an ARRC memory's length comes from, as a refusal says it.
fn sized_by(info: &LoopInfo, decimation: usize) -> String {
    format!(
        "period_s = {} s at {} Hz / decimation = {decimation}",
        info.period_s,
        1.0 / info.ts
    )
}

impl Settings for ArrcSettings {
    fn defaults() -> Self {
        ArrcParams::default()
    }
    fn check(&self) -> std::result::Result<(), ParamError> {
        self.validate()
    }
    fn build(&self, name: &str, info: &LoopInfo) -> Result<Box<dyn SimController>> {
        let len = self.storage_len(slots(name, info, self.decimation)?);
        let storage = memory(
            &format!("controller.{name}.decimation"),
            len,
            &sized_by(info, self.decimation),
        )?;
        let c = Arrc::new(*self, storage).map_err(|e| core_err(name, e))?;
        Ok(Box::new(MotorArrc(c)))
    }
}

/// The motor ARRC (52).
#[derive(Debug, Clone)]
struct MotorArrc(Arrc<f64, Vec<f64>>);

impl SimController for MotorArrc {
    fn boxed_clone(&self) -> Option<Box<dyn SimController>> {
        Some(Box::new(self.clone()))
    }

    fn visit_state(&mut self, v: &mut dyn arrc_core::StateVisitor<f64>) {
        arrc_core::State::visit_state(&mut self.0, v);
    }

    fn signals(&self) -> &'static [Signal] {
        &ARC_SIGNALS
    }
    fn estimate(&self) -> Option<Estimate> {
        Some(PHI_HAT)
    }
    fn step(&mut self, input: &MotorInput<f64>, out: &mut [f64]) -> Status {
        let o = self.0.step(input);
        write_parts(out, &o);
        write_estimate(out, ARC_SIGNALS.len(), o.status, &[-o.u_a]);
        o.status
    }
    fn output(&self, input: &MotorInput<f64>) -> Option<f64> {
        Some(self.0.output(input).u)
    }
    fn reset(&mut self) {
        self.0.reset();
    }
    fn memory(&self) -> &[f64] {
        self.0.memory().values()
    }
}

impl Settings for FirstOrderArrcSettings {
    fn defaults() -> Self {
        FirstOrderArrcParams::default()
    }
    fn check(&self) -> std::result::Result<(), ParamError> {
        self.validate()
    }
    fn build(&self, name: &str, info: &LoopInfo) -> Result<Box<dyn SimController>> {
        let len = self.storage_len(slots(name, info, self.decimation)?);
        let storage = memory(
            &format!("controller.{name}.decimation"),
            len,
            &sized_by(info, self.decimation),
        )?;
        let c = FirstOrderArrc::new(*self, storage).map_err(|e| core_err(name, e))?;
        Ok(Box::new(FoArrc(c)))
    }
}

/// The first-order ARRC (5), (9).
#[derive(Debug, Clone)]
struct FoArrc(FirstOrderArrc<f64, Vec<f64>>);

impl SimController for FoArrc {
    fn boxed_clone(&self) -> Option<Box<dyn SimController>> {
        Some(Box::new(self.clone()))
    }

    fn visit_state(&mut self, v: &mut dyn arrc_core::StateVisitor<f64>) {
        arrc_core::State::visit_state(&mut self.0, v);
    }

    fn signals(&self) -> &'static [Signal] {
        &FIRST_ORDER_SIGNALS
    }
    fn estimate(&self) -> Option<Estimate> {
        Some(Estimate {
            unit: "1",
            description: "the learned phi_hat_d(t) of the current slot (5)",
            ..PHI_HAT
        })
    }
    fn step(&mut self, input: &MotorInput<f64>, out: &mut [f64]) -> Status {
        let fo = first_order_input(input);
        // The slot this sample uses; read back after the step, it holds the φ̂_d that went
        // into u_a = −φ̂_d + ẋ_d (recovering it as ẋ_d − u_a would cancel at huge ẋ_d).
        let slot = self.0.memory().index();
        let o = self.0.step(&fo);
        write_parts(out, &o);
        let phi_hat = self.0.memory().values().get(slot).copied().unwrap_or(0.0);
        write_estimate(out, FIRST_ORDER_SIGNALS.len(), o.status, &[phi_hat]);
        o.status
    }
    fn output(&self, input: &MotorInput<f64>) -> Option<f64> {
        Some(self.0.output(&first_order_input(input)).u)
    }
    fn reset(&mut self) {
        self.0.reset();
    }
    fn memory(&self) -> &[f64] {
        self.0.memory().values()
    }
}
