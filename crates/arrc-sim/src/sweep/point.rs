//! One point of a sweep: a scenario with overrides and a seed, run with no trace, reduced to a
//! row of scalars.

use crate::controllers::ControllerKind;
use crate::error::Result;
use crate::experiments::diverges;
use crate::run::closed_loop::{run_with, Recording, RunOptions, RunResult};
use crate::run::log_sink::LogSink;
use crate::scenario::overrides::apply_override;
use crate::scenario::profile::Profile;
use crate::scenario::Scenario;

use super::spec::ScenarioSource;

/// The scalars of one run: the metrics (docs/model.md § Metrics) of
/// [`Metrics`](crate::Metrics) and the controller's counts. One row of a sweep's table (with the
/// run's grid values).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointRow {
    /// The seed the run used.
    pub seed: u64,
    /// max |e1| over the first period, m.
    pub transient: f64,
    /// max |e1| over the last complete period, m.
    pub final_error: f64,
    /// First time from which on |e1| ≤ 2 · final_error, s.
    pub convergence_time: f64,
    /// RMS of all control increments, V.
    pub chattering: f64,
    /// `!diverges(run)`: the last period's error is at most 1.5× the first's.
    pub converged: bool,
    /// Samples the controller held because of a non-finite input.
    pub held: u64,
    /// Samples whose output the controller clamped to its `u_max`.
    pub saturated: u64,
}

impl PointRow {
    /// The scalar column names, in the order of the table.
    pub const COLUMNS: [&'static str; 7] = [
        "transient",
        "final_error",
        "convergence_time",
        "chattering",
        "converged",
        "held",
        "saturated",
    ];

    /// The row of a finished run.
    pub fn from_result(r: &RunResult) -> PointRow {
        let m = &r.metrics;
        PointRow {
            seed: r.scenario.seed,
            transient: m.transient,
            final_error: m.final_error,
            convergence_time: m.convergence_time,
            chattering: m.chattering,
            converged: !diverges(r),
            held: r.held,
            saturated: r.saturated,
        }
    }
}

/// Everything one run of a sweep needs, owned (what a Python worker is handed).
#[derive(Debug, Clone, PartialEq)]
pub struct Point {
    /// The base scenario.
    pub scenario: ScenarioSource,
    /// The controller.
    pub controller: ControllerKind,
    /// Unmodelled parts, applied to the base scenario before the overrides.
    pub profile: Profile,
    /// `(key, value)` overrides, any key `--set` accepts, applied in order.
    pub overrides: Vec<(String, toml::Value)>,
    /// Replaces the scenario's seed.
    pub seed: Option<u64>,
    /// Replaces the scenario's duration, s.
    pub duration_s: Option<f64>,
}

/// Runs one point: loads its scenario, applies its profile and overrides
/// ([`apply_override`], the path of `--set`), and runs it with no trace. Equal points give
/// bit-identical rows, in any process.
pub fn run_point(point: &Point) -> Result<PointRow> {
    let base = point.profile.apply(point.scenario.load()?);
    run_point_on(
        &base,
        point.controller,
        &point.overrides,
        point.seed,
        point.duration_s,
        None,
    )
}

/// [`run_point`] on an already loaded base scenario (profile applied): what the sweep driver
/// calls for every run. When `log` is given, the run streams to it and the log is completed
/// before the row is returned.
pub fn run_point_on(
    base: &Scenario,
    controller: ControllerKind,
    overrides: &[(String, toml::Value)],
    seed: Option<u64>,
    duration_s: Option<f64>,
    log: Option<LogSink>,
) -> Result<PointRow> {
    let options = RunOptions { seed, duration_s };
    let changed;
    let scenario = if overrides.is_empty() {
        base
    } else {
        let mut s = base.clone();
        for (k, v) in overrides {
            apply_override(&mut s, controller, k, v.clone())?;
        }
        changed = s;
        &changed
    };
    let mut log = log;
    let mut recording = Recording::default();
    if let Some(l) = log.as_mut() {
        recording.sinks.push(l);
    }
    let result = run_with(scenario, controller, &options, recording)?;
    if let Some(l) = log {
        l.finish()?;
    }
    Ok(PointRow::from_result(&result))
}
