//! The closed loop: a scenario's plant, sensors and disturbances run against one controller.
//!
//! Sample `k` happens at `t_k = k·Ts`: the sensors read the plant, the controller computes `u_k`
//! from that measurement and the reference at `t_k`, the disturbance is evaluated at `t_k`, and
//! the plant integrates `[t_k, t_k+1)` with `u_k` and `d_k` held (zero-order hold). Everything
//! recorded for sample `k` — in particular the tracking error `e1 = x1 − y_d` on the **true**
//! position, which the metrics use — is taken at `t_k`, before the plant moves. No wall clock is
//! read and all noise is seeded, so equal inputs give bit-identical traces.

use arrc_core::{FirstOrderInput, MotorInput, Status};

use crate::controllers::{
    config_json, ControllerKind, FirstOrderController, LoopInfo, MotorController,
};
use crate::error::Result;
use crate::log::{LogMetadata, LogSample, LogWriter};
use crate::metrics::{compute_metrics, Metrics};
use crate::scenario::{Scenario, System};

/// Changes applied to a scenario for one run.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RunOptions {
    /// Replaces the scenario's seed.
    pub seed: Option<u64>,
    /// Replaces the scenario's duration, s.
    pub duration_s: Option<f64>,
}

/// Every recorded series of a run, one entry per sample (at `t_k`).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Trace {
    /// Time, s.
    pub t: Vec<f64>,
    /// Desired position, m.
    pub y_d: Vec<f64>,
    /// Desired velocity, m/s.
    pub v_d: Vec<f64>,
    /// Desired acceleration, m/s².
    pub a_d: Vec<f64>,
    /// Measured position (encoder), m.
    pub y: Vec<f64>,
    /// Estimated velocity, m/s.
    pub v: Vec<f64>,
    /// True position, m.
    pub x1: Vec<f64>,
    /// True velocity, m/s.
    pub x2: Vec<f64>,
    /// Tracking error on the true position, `x1 − y_d`, m.
    pub e1: Vec<f64>,
    /// The controller's error metric (ξ, or z on system (1)).
    pub xi: Vec<f64>,
    /// Controller output, V.
    pub u: Vec<f64>,
    /// Model compensation u_a, V.
    pub u_a: Vec<f64>,
    /// Stabilising feedback u_s1, V (DTRC/PID: proportional + integral).
    pub u_s1: Vec<f64>,
    /// Robust feedback u_s2, V (DTRC/PID: derivative).
    pub u_s2: Vec<f64>,
    /// Saturated input applied to the plant, V.
    pub u_applied: Vec<f64>,
    /// Disturbance, V.
    pub d: Vec<f64>,
    /// Estimates, row-major `samples × estimate_len`.
    pub theta_hat: Vec<f64>,
    /// Entries per estimate row.
    pub estimate_len: usize,
    /// Samples the controller held because of a non-finite input.
    pub held: u64,
}

impl Trace {
    fn with_capacity(n: usize, estimate_len: usize) -> Self {
        let v = || Vec::with_capacity(n);
        Self {
            t: v(),
            y_d: v(),
            v_d: v(),
            a_d: v(),
            y: v(),
            v: v(),
            x1: v(),
            x2: v(),
            e1: v(),
            xi: v(),
            u: v(),
            u_a: v(),
            u_s1: v(),
            u_s2: v(),
            u_applied: v(),
            d: v(),
            theta_hat: Vec::with_capacity(n.saturating_mul(estimate_len)),
            estimate_len,
            held: 0,
        }
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// `true` when no sample was recorded.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    fn push(&mut self, t: f64, s: &LogSample<'_>) {
        self.t.push(t);
        self.y_d.push(s.y_d);
        self.v_d.push(s.v_d);
        self.a_d.push(s.a_d);
        self.y.push(s.y);
        self.v.push(s.v);
        self.x1.push(s.x1);
        self.x2.push(s.x2);
        self.e1.push(s.e1);
        self.xi.push(s.xi);
        self.u.push(s.u);
        self.u_a.push(s.u_a);
        self.u_s1.push(s.u_s1);
        self.u_s2.push(s.u_s2);
        self.u_applied.push(s.u_applied);
        self.d.push(s.d);
        self.theta_hat.extend_from_slice(s.theta_hat);
    }

    /// Sample `k` as a log record (`None` past the end).
    pub fn sample(&self, k: usize) -> Option<LogSample<'_>> {
        let n = self.estimate_len;
        Some(LogSample {
            y_d: *self.y_d.get(k)?,
            v_d: *self.v_d.get(k)?,
            a_d: *self.a_d.get(k)?,
            y: *self.y.get(k)?,
            v: *self.v.get(k)?,
            x1: *self.x1.get(k)?,
            x2: *self.x2.get(k)?,
            e1: *self.e1.get(k)?,
            xi: *self.xi.get(k)?,
            u: *self.u.get(k)?,
            u_a: *self.u_a.get(k)?,
            u_s1: *self.u_s1.get(k)?,
            u_s2: *self.u_s2.get(k)?,
            u_applied: *self.u_applied.get(k)?,
            theta_hat: self.theta_hat.get(k * n..(k + 1) * n)?,
            d: *self.d.get(k)?,
        })
    }
}

/// The outcome of one run.
#[derive(Debug, Clone, PartialEq)]
pub struct RunResult {
    /// The scenario as run (options applied).
    pub scenario: Scenario,
    /// The controller.
    pub controller: ControllerKind,
    /// The controller's parameters as run, as text (for the log's metadata).
    pub controller_params: String,
    /// Every recorded series.
    pub trace: Trace,
    /// SPEC §3 metrics of `trace.e1` and `trace.u` over the scenario's period.
    pub metrics: Metrics,
}

impl RunResult {
    /// The metadata record of this run's log.
    pub fn log_metadata(&self) -> Result<LogMetadata> {
        Ok(LogMetadata {
            scenario_toml: self.scenario.to_toml_string()?,
            controller: self.controller.name().to_string(),
            controller_params: self.controller_params.clone(),
            seed: self.scenario.seed,
            sample_rate_hz: self.scenario.sample_rate_hz,
        })
    }

    /// Writes the whole trace as one MCAP file at `path` (atomically: see [`LogWriter`]).
    pub fn write_mcap(&self, path: impl AsRef<std::path::Path>) -> Result<()> {
        let mut w = LogWriter::create(path, &self.log_metadata()?)?;
        let mut k = 0usize;
        while let Some(s) = self.trace.sample(k) {
            w.write(k as u64, &s)?;
            k += 1;
        }
        w.finish()?;
        Ok(())
    }
}

/// Per-run hooks: a progress callback called every 1 000 samples with `(done, total)`.
#[derive(Default)]
pub struct Hooks<'a> {
    /// Progress callback.
    pub progress: Option<&'a mut dyn FnMut(u64, u64)>,
}

/// Applies `options` to `scenario` and validates it.
pub fn prepare(scenario: &Scenario, options: &RunOptions) -> Result<Scenario> {
    let mut s = scenario.clone();
    if let Some(seed) = options.seed {
        s.seed = seed;
    }
    if let Some(d) = options.duration_s {
        s.duration_s = d;
    }
    s.validate()?;
    Ok(s)
}

/// Runs `scenario` with `controller` and returns the trace and its metrics.
///
/// Every parameter (scenario and controller) is validated before the first sample.
pub fn run(
    scenario: &Scenario,
    controller: ControllerKind,
    options: &RunOptions,
    hooks: Hooks<'_>,
) -> Result<RunResult> {
    let scenario = prepare(scenario, options)?;
    let ts = scenario.sample_time();
    let info = LoopInfo {
        ts,
        period_s: scenario.metrics_period(),
        nominal_mass: scenario.plant.mass,
        nominal_damping: scenario.plant.viscous_friction,
    };
    let (trace, controller_params) = match scenario.system {
        System::Motor => run_motor(&scenario, controller, &info, hooks)?,
        System::FirstOrder => run_first_order(&scenario, controller, &info, hooks)?,
    };
    let metrics = compute_metrics(&trace.t, &trace.e1, &trace.u, info.period_s)?;
    Ok(RunResult {
        scenario,
        controller,
        controller_params,
        trace,
        metrics,
    })
}

fn run_motor(
    scenario: &Scenario,
    kind: ControllerKind,
    info: &LoopInfo,
    mut hooks: Hooks<'_>,
) -> Result<(Trace, String)> {
    let ts = info.ts;
    let mut ctrl = MotorController::build(kind, &scenario.controller, info)?;
    let mut plant = scenario.build_plant()?;
    let mut sensors = scenario.build_sensors()?;
    let mut dist = scenario.build_disturbances()?;
    let n = scenario.samples();
    let mut est = [0.0_f64; 4];
    let est_len = ctrl.estimate_len().min(est.len());
    let mut trace = Trace::with_capacity(n as usize, est_len);
    for k in 0..n {
        let t = scenario.time(k);
        let r = scenario.reference.eval(t);
        let (x1, x2) = (plant.x1(), plant.x2());
        let m = sensors.measure(x1);
        let input = MotorInput {
            t,
            y: m.y,
            v: m.v,
            y_d: r.y_d,
            v_d: r.v_d,
            a_d: r.a_d,
        };
        let out = ctrl.step(&input, &mut est);
        if out.status == Status::HeldNonFinite {
            trace.held += 1;
        }
        let d = dist.value(t);
        let po = plant.step(out.u, d, ts);
        let sample = LogSample {
            y_d: r.y_d,
            v_d: r.v_d,
            a_d: r.a_d,
            y: m.y,
            v: m.v,
            x1,
            x2,
            e1: x1 - r.y_d,
            xi: out.xi,
            u: out.u,
            u_a: out.u_a,
            u_s1: out.u_s1,
            u_s2: out.u_s2,
            u_applied: po.u_applied,
            theta_hat: est.get(..est_len).unwrap_or(&[]),
            d,
        };
        trace.push(t, &sample);
        if k % 1000 == 999 {
            if let Some(p) = hooks.progress.as_mut() {
                p(k + 1, n);
            }
        }
    }
    Ok((trace, config_json(kind, &scenario.controller)?))
}

fn run_first_order(
    scenario: &Scenario,
    kind: ControllerKind,
    info: &LoopInfo,
    mut hooks: Hooks<'_>,
) -> Result<(Trace, String)> {
    let mut ctrl = FirstOrderController::build(kind, &scenario.controller, info)?;
    let mut plant = scenario.build_first_order()?;
    let mut dist = scenario.build_disturbances()?;
    let n = scenario.samples();
    let est_len = ctrl.estimate_len();
    let mut est = vec![0.0_f64; est_len];
    let mut trace = Trace::with_capacity(n as usize, est_len);
    for k in 0..n {
        let t = scenario.time(k);
        let r = scenario.reference.eval(t);
        let x = plant.x();
        let input = FirstOrderInput {
            t,
            x,
            x_d: r.y_d,
            x_d_dot: r.v_d,
        };
        let out = ctrl.step(&input, &mut est);
        if out.status == Status::HeldNonFinite {
            trace.held += 1;
        }
        let d = dist.value(t);
        let po = plant.step(out.u, d, info.ts);
        let sample = LogSample {
            y_d: r.y_d,
            v_d: r.v_d,
            a_d: r.a_d,
            y: x,
            v: 0.0,
            x1: x,
            x2: 0.0,
            e1: x - r.y_d,
            xi: out.xi,
            u: out.u,
            u_a: out.u_a,
            u_s1: out.u_s1,
            u_s2: out.u_s2,
            u_applied: po.u_applied,
            theta_hat: &est,
            d,
        };
        trace.push(t, &sample);
        if k % 1000 == 999 {
            if let Some(p) = hooks.progress.as_mut() {
                p(k + 1, n);
            }
        }
    }
    Ok((trace, config_json(kind, &scenario.controller)?))
}
