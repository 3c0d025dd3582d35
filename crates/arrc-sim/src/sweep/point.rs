//! One point of a sweep: a scenario with overrides and a seed, run with no trace, reduced to a
//! row of scalars; and its TOML form, what a Python worker is sent.

use std::sync::Arc;

use serde::{Deserialize, Serialize};

use crate::controllers::ControllerKind;
use crate::error::{one_line, Result, SimError};
use crate::run::closed_loop::RunOptions;
use crate::run::log_sink::LogSink;
use crate::scenario::profile::Profile;
use crate::scenario::{Scenario, XyScenario};

use super::row::RowScalars;
use super::spec::ScenarioSource;
use super::subject::{SweepController, SweepScenario};

/// One row of a sweep's table without its grid values: the seed the run used and its
/// [`RowScalars`] (the columns of [`RowScalars::column_names`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointRow {
    /// The seed the run used.
    pub seed: u64,
    /// The run's metrics and counts.
    pub scalars: RowScalars,
}

/// Everything one run of a sweep needs, owned: what [`Sweep::task`](super::Sweep::task) hands
/// a worker, and what [`Point::to_toml_string`] sends to another process.
#[derive(Debug, Clone, PartialEq)]
pub struct Point {
    /// The base scenario.
    pub scenario: ScenarioSource,
    /// The controller.
    pub controller: SweepController,
    /// Unmodelled parts, applied to the base scenario before the overrides.
    pub profile: Profile,
    /// `(key, value)` overrides, any key `--set` accepts, applied in order.
    pub overrides: Vec<(String, toml::Value)>,
    /// Replaces the scenario's seed.
    pub seed: Option<u64>,
    /// Replaces the scenario's duration, s.
    pub duration_s: Option<f64>,
}

/// The TOML form of a [`Point`]: the values first, the scenario (a name or a table) last.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct PointToml {
    /// A [`SweepController`] name.
    controller: String,
    #[serde(default)]
    profile: Profile,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    seed: Option<u64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    duration_s: Option<f64>,
    /// `[[key, value], ...]`, in order.
    #[serde(default)]
    overrides: Vec<(String, toml::Value)>,
    /// A preset name or file path (string), or the scenario itself (table).
    scenario: toml::Value,
}

fn point_err(reason: impl std::fmt::Display) -> SimError {
    SimError::sweep_spec(None, "point", one_line(&reason.to_string()))
}

impl Point {
    /// The point as TOML text, read back by [`Point::from_toml_str`] to an equal point (floats
    /// are written as their shortest round-trip decimal, so the run is bit-identical).
    pub fn to_toml_string(&self) -> Result<String> {
        let scenario = match &self.scenario {
            ScenarioSource::Preset(name) => toml::Value::String(name.clone()),
            ScenarioSource::File(path) => toml::Value::String(
                path.to_str()
                    .ok_or_else(|| point_err("the scenario's path is not UTF-8"))?
                    .to_string(),
            ),
            ScenarioSource::Scenario(s) => toml::Value::try_from(&**s)?,
            ScenarioSource::Xy(s) => toml::Value::try_from(&**s)?,
        };
        let t = PointToml {
            controller: self.controller.to_string(),
            profile: self.profile,
            seed: self.seed,
            duration_s: self.duration_s,
            overrides: self.overrides.clone(),
            scenario,
        };
        toml::to_string(&t).map_err(point_err)
    }

    /// Parses the text of [`Point::to_toml_string`]; a scenario table is validated.
    pub fn from_toml_str(text: &str) -> Result<Point> {
        let t: PointToml = toml::from_str(text).map_err(point_err)?;
        let scenario = match t.scenario {
            toml::Value::String(name) => ScenarioSource::from_name(&name, None),
            // An X-Y scenario (it has a contour), validated.
            toml::Value::Table(table) if table.contains_key("contour") => {
                ScenarioSource::Xy(Arc::new(XyScenario::from_table(table)?))
            }
            // The scenario's fields and its controller settings for its system, validated.
            toml::Value::Table(table) => {
                ScenarioSource::Scenario(Arc::new(Scenario::from_table(table)?))
            }
            other => {
                return Err(point_err(format!(
                    "`scenario` is a name or a table, got the {}",
                    other.type_str()
                )))
            }
        };
        Ok(Point {
            scenario,
            controller: SweepController::parse(&t.controller)?,
            profile: t.profile,
            overrides: t.overrides,
            seed: t.seed,
            duration_s: t.duration_s,
        })
    }

    /// `k = 10.0, seed = 3`: the point in words (errors).
    pub fn label(&self) -> String {
        let mut parts: Vec<String> = self
            .overrides
            .iter()
            .map(|(k, v)| format!("{k} = {v}"))
            .collect();
        if let Some(seed) = self.seed {
            parts.push(format!("seed = {seed}"));
        }
        parts.join(", ")
    }
}

/// Runs one point: loads its scenario, applies its profile and overrides
/// ([`apply_override`](crate::apply_override) or, on an X-Y scenario,
/// [`apply_xy_override`](crate::apply_xy_override): the path of `--set`), and runs it with no
/// trace. Equal points give bit-identical rows, in any process. `progress` is called every
/// 1 000 samples; returning `false` stops the run ([`SimError::Interrupted`]).
pub fn run_point(
    point: &Point,
    progress: Option<&mut dyn FnMut(u64, u64) -> bool>,
) -> Result<PointRow> {
    // A scenario in memory is shared, not copied, until an override or a profile changes it.
    let base = point.scenario.load()?.with_profile(point.profile)?;
    base.check_controller(point.controller)?;
    let (row, _) = run_point_logged(
        &base,
        point.controller,
        &point.overrides,
        point.seed,
        point.duration_s,
        None,
        progress,
    )?;
    Ok(row)
}

/// [`run_point`] on an already loaded single-axis base scenario (profile applied). When `log`
/// is given, the run streams to it and the log is completed before the row is returned.
pub fn run_point_on(
    base: &Scenario,
    controller: ControllerKind,
    overrides: &[(String, toml::Value)],
    seed: Option<u64>,
    duration_s: Option<f64>,
    log: Option<LogSink>,
    progress: Option<&mut dyn FnMut(u64, u64) -> bool>,
) -> Result<PointRow> {
    let base = SweepScenario::Axis(Arc::new(base.clone()));
    let (row, logged) = run_point_logged(
        &base,
        controller.into(),
        overrides,
        seed,
        duration_s,
        log,
        progress,
    )?;
    match logged {
        Some(Err(e)) => Err(e),
        _ => Ok(row),
    }
}

/// Runs `base` with its `overrides` (what the sweep driver calls for every run), keeping the
/// row of a run whose log failed: the row, and the log's path or error when a log was given.
pub(crate) fn run_point_logged(
    base: &SweepScenario,
    controller: SweepController,
    overrides: &[(String, toml::Value)],
    seed: Option<u64>,
    duration_s: Option<f64>,
    log: Option<LogSink>,
    progress: Option<&mut dyn FnMut(u64, u64) -> bool>,
) -> Result<(PointRow, Option<Result<std::path::PathBuf>>)> {
    let options = RunOptions { seed, duration_s };
    let mut scenario = base.clone();
    for (k, v) in overrides {
        scenario.apply(controller, k, v.clone())?;
    }
    scenario.run(controller, &options, log, progress)
}
