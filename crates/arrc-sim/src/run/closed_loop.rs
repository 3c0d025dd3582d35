//! The closed loop: a scenario's plant, sensors and disturbances run against one controller,
//! each sample handed once to the run's sinks.
//!
//! Sample `k` happens at `t_k = k·Ts`: the sensors read the plant, the controller computes `u_k`
//! from that measurement and the reference at `t_k`, the disturbance is evaluated at `t_k`, and
//! the plant integrates `[t_k, t_k+1)` with `u_k` and `d_k` held (zero-order hold). Everything
//! recorded for sample `k` — in particular the tracking error `e1 = x1 − y_d` on the **true**
//! position, which the metrics use — is taken at `t_k`, before the plant moves. No wall clock is
//! read and all noise is seeded, so equal inputs give bit-identical samples.
//!
//! A scenario's faults ([`crate::Fault`]) act inside this loop: reading faults on the encoder's
//! count before the velocity estimator, `missed-samples` by not stepping the controller (its
//! output is held), `actuator-limit` by clipping the plant's input; see [`Fault`](crate::Fault) for
//! the exact semantics.
//!
//! The metrics are computed online ([`MetricsAccumulator`]); a trace is kept only when asked
//! for ([`run`] keeps every sample, [`run_with`] what [`Recording`] says), so a run that only
//! logs to disk needs memory independent of its length.

use crate::controllers::{ControllerKind, LoopInfo, RunController, SimController};
use crate::error::{Result, SimError};
use crate::run::axis::{Axis, PlantSide};
use crate::run::metrics::{Metrics, MetricsAccumulator};
use crate::run::sink::{Layout, Sink};
use crate::run::trace::{Trace, TraceSink};
use crate::scenario::Scenario;
use crate::signals::{loop_index as li, LOOP_SIGNALS};
use crate::world::disturbance::DisturbanceSet;
use crate::world::faults::FaultCounts;
use crate::world::xy::EncoderMap;

/// Changes applied to a scenario for one run.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RunOptions {
    /// Replaces the scenario's seed.
    pub seed: Option<u64>,
    /// Replaces the scenario's duration, s.
    pub duration_s: Option<f64>,
}

/// The outcome of one run.
#[derive(Debug, Clone, PartialEq)]
pub struct RunResult {
    /// The scenario as run (options applied).
    pub scenario: Scenario,
    /// The controller: a built-in one with its settings as run (typed;
    /// [`RunController::params_json`] gives the values with the defaults filled in, as the
    /// log's metadata records them), or a Python controller by name.
    pub controller: RunController,
    /// The recorded signals (empty when the run kept no trace).
    pub trace: Trace,
    /// The metrics (docs/model.md § Metrics) of e1 and u over the scenario's period, of every
    /// sample.
    pub metrics: Metrics,
    /// Samples the controller held because of a non-finite input.
    pub held: u64,
    /// Samples whose output the controller clamped to its `u_max`.
    pub saturated: u64,
    /// Samples whose reading the controller rejected as implausible for the stage's top speed
    /// (DTRC's `v_max`, [`arrc_core::Status::Rejected`]): it repeated its last output.
    pub rejected: u64,
    /// Samples affected by each kind of the scenario's faults.
    pub faults: FaultCounts,
    /// Number of samples run.
    pub samples: u64,
    /// The controller's signals (`u` first).
    pub signals: &'static [crate::signals::Signal],
    /// The controller's estimate.
    pub estimate: Option<crate::signals::Estimate>,
}

impl RunResult {
    /// The controller's signals and estimate, as its trace and log lay them out.
    pub fn control_layout(
        &self,
    ) -> (
        &'static [crate::signals::Signal],
        Option<crate::signals::Estimate>,
    ) {
        (self.signals, self.estimate)
    }
}

/// What a run keeps besides its metrics.
#[derive(Default)]
pub struct Recording<'a> {
    /// Keep every n-th sample in the result's trace (`None`: no trace).
    pub trace_every: Option<u64>,
    /// More consumers of every sample (e.g. a log).
    pub sinks: Vec<&'a mut dyn Sink>,
    /// Progress callback, called every 1 000 samples with `(done, total)`; returning `false`
    /// stops the run with [`SimError::Interrupted`] (a Python caller checks for Ctrl-C here).
    pub progress: Option<&'a mut dyn FnMut(u64, u64) -> bool>,
}

/// Per-run hooks of [`run`]: a progress callback called every 1 000 samples with
/// `(done, total)`, returning `false` to stop the run.
#[derive(Default)]
pub struct Hooks<'a> {
    /// Progress callback.
    pub progress: Option<&'a mut dyn FnMut(u64, u64) -> bool>,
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

/// Runs `scenario` with `controller`, keeping every sample in the trace.
///
/// Every parameter (scenario and controller) is validated before the first sample.
pub fn run(
    scenario: &Scenario,
    controller: ControllerKind,
    options: &RunOptions,
    hooks: Hooks<'_>,
) -> Result<RunResult> {
    run_with(
        scenario,
        controller,
        options,
        Recording {
            trace_every: Some(1),
            sinks: Vec::new(),
            progress: hooks.progress,
        },
    )
}

/// The loop information of a prepared scenario.
pub fn loop_info(scenario: &Scenario) -> LoopInfo {
    LoopInfo {
        ts: scenario.sample_time(),
        period_s: scenario.metrics_period(),
        nominal_mass: scenario.plant.mass,
        nominal_damping: scenario.plant.viscous_friction,
    }
}

/// Runs `scenario` with `controller`, handing every sample to the online metrics, to
/// `recording.sinks`, and to a trace if `recording.trace_every` asks for one.
pub fn run_with(
    scenario: &Scenario,
    kind: ControllerKind,
    options: &RunOptions,
    recording: Recording<'_>,
) -> Result<RunResult> {
    let prepared = prepare(scenario, options)?;
    let settings = prepared.controller.settings(kind, prepared.system)?;
    let ctrl = settings.build(&loop_info(&prepared))?;
    run_controller(scenario, settings.into(), ctrl, options, recording)
}

/// Runs `scenario` with `ctrl`, a controller the caller built (a copy of one mid-run, a
/// Python object), as [`run_with`] runs the one it builds; `controller` is what the result and
/// a log record as the controller (a built-in kind and its parameters, or a Python
/// controller's name). `ctrl` is stepped as it is, from its current state, on the scenario's
/// loop ([`loop_info`]); when it fails ([`SimController::failed`]) the run stops at that
/// sample with [`SimError::ControllerFailed`].
pub fn run_controller(
    scenario: &Scenario,
    controller: RunController,
    mut ctrl: Box<dyn SimController>,
    options: &RunOptions,
    mut recording: Recording<'_>,
) -> Result<RunResult> {
    let scenario = prepare(scenario, options)?;
    let info = loop_info(&scenario);
    let controller_params = controller.params_json()?;
    let mut plant = PlantSide::new(&scenario)?;
    let mut dist = scenario.build_disturbances()?;
    let mut trace = match recording.trace_every {
        Some(every) => Some(TraceSink::new(every)?),
        None => None,
    };
    let n = scenario.samples();
    // A validated scenario has at least one sample; refuse before any sink (a log) begins.
    if n == 0 {
        return Err(SimError::EmptyInput);
    }
    let layout = Layout {
        scenario: &scenario,
        controller: controller.as_ref(),
        controller_params: &controller_params,
        signals: ctrl.signals(),
        estimate: ctrl.estimate(),
        samples: n,
    };
    if let Some(t) = trace.as_mut() {
        t.begin(&layout)?;
    }
    for s in recording.sinks.iter_mut() {
        s.begin(&layout)?;
    }
    let mut metrics = MetricsAccumulator::with_capacity(info.period_s, n, info.ts)?;
    let counts = run_samples(
        &scenario,
        &info,
        ctrl.as_mut(),
        &mut plant,
        &mut dist,
        &mut metrics,
        trace.as_mut(),
        &mut recording,
    )?;
    for s in recording.sinks.iter_mut() {
        s.end()?;
    }
    Ok(RunResult {
        controller,
        trace: trace.map(TraceSink::into_trace).unwrap_or_default(),
        metrics: metrics.finish()?,
        held: counts.held,
        saturated: counts.saturated,
        rejected: counts.rejected,
        faults: counts.faults,
        samples: n,
        signals: ctrl.signals(),
        estimate: ctrl.estimate(),
        scenario,
    })
}

#[derive(Default)]
struct Counts {
    held: u64,
    saturated: u64,
    rejected: u64,
    faults: FaultCounts,
}

/// The sample loop of [`run_with`]: one [`Axis`] stepped `n` times.
#[allow(clippy::too_many_arguments)] // the parts of one loop, borrowed separately
fn run_samples(
    scenario: &Scenario,
    info: &LoopInfo,
    ctrl: &mut dyn SimController,
    plant: &mut PlantSide,
    dist: &mut DisturbanceSet,
    metrics: &mut MetricsAccumulator,
    mut trace: Option<&mut TraceSink>,
    recording: &mut Recording<'_>,
) -> Result<Counts> {
    let n = scenario.samples();
    let mut axis = Axis::new(scenario, plant, dist, ctrl.width(), EncoderMap::IDENTITY);
    let mut lv = [0.0_f64; LOOP_SIGNALS.len()];
    let mut held = 0;
    for k in 0..n {
        let t = scenario.time(k);
        let r = scenario.reference.eval(t);
        let u = axis.step(ctrl, k, t, &r, info.ts, &mut lv);
        // A failed controller holds its sample: ask it only then.
        if axis.counts.held != held {
            held = axis.counts.held;
            if ctrl.failed() {
                return Err(SimError::ControllerFailed { at_sample: k });
            }
        }
        metrics.push(t, lv[li::E1], u);
        if let Some(tr) = trace.as_deref_mut() {
            tr.sample(k, &lv, &axis.control, &axis.faults)?;
        }
        for s in recording.sinks.iter_mut() {
            s.sample(k, &lv, &axis.control, &axis.faults)?;
        }
        if k % 1000 == 999 {
            if let Some(p) = recording.progress.as_mut() {
                if !p(k + 1, n) {
                    return Err(SimError::Interrupted { at_sample: k + 1 });
                }
            }
        }
    }
    Ok(Counts {
        held: axis.counts.held,
        saturated: axis.counts.saturated,
        rejected: axis.counts.rejected,
        faults: axis.fault_counts(),
    })
}
