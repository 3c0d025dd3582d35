//! What a sweep runs: its controller (a name, parsed once) and its base scenario, a
//! single-axis one or an X-Y one (docs/sweeps.md § X-Y sweeps).

use std::fmt;
use std::path::PathBuf;
use std::sync::Arc;

use crate::controllers::ControllerKind;
use crate::error::{one_line, Result, SimError};
use crate::run::closed_loop::{run_with, Recording, RunOptions};
use crate::run::log_sink::{LogSink, XyLogSink};
use crate::run::metrics::RunScalars;
use crate::run::xy_loop::{run_xy, XyControllers, XyRecording, CROSS_COUPLED_PD};
use crate::scenario::overrides::{apply_override, apply_xy_override};
use crate::scenario::profile::Profile;
use crate::scenario::{Scenario, XyScenario};

use super::point::PointRow;
use super::row::{ContourScalars, RowScalars};

/// The controller of a sweep's runs, as a spec names it: a controller (`arc`, on both axes of
/// an X-Y scenario), or, for X-Y scenarios only, `pid-cc` (the cross-coupled PD) or `X/Y` with
/// one for each axis (`arc/pid`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SweepController(XyControllers);

impl SweepController {
    /// Parses a controller name (the error's field is `controller`).
    pub fn parse(name: &str) -> Result<Self> {
        if let Ok(kind) = name.parse::<ControllerKind>() {
            return Ok(kind.into());
        }
        if name == CROSS_COUPLED_PD || name.contains('/') {
            return XyControllers::parse(name).map(Self);
        }
        Err(SimError::Inconsistent {
            field: "controller".into(),
            reason: format!(
                "unknown controller `{}`; allowed: {}, and for X-Y scenarios {CROSS_COUPLED_PD} \
                 or X/Y with one for each axis (arc/pid)",
                crate::error::elide(&one_line(name), 100),
                ControllerKind::ALL
                    .iter()
                    .map(|k| k.name())
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        })
    }

    /// The controller of a single-axis run: `None` for `pid-cc` and `X/Y`.
    pub fn kind(self) -> Option<ControllerKind> {
        (self.0 == XyControllers::both(self.0.x)).then_some(self.0.x)
    }

    /// [`SweepController::kind`], or the error of a single-axis scenario given `pid-cc` or
    /// `X/Y`.
    pub fn axis_kind(self) -> Result<ControllerKind> {
        self.kind().ok_or_else(|| SimError::Inconsistent {
            field: "controller".into(),
            reason: format!("`{self}` runs on X-Y scenarios only"),
        })
    }

    /// The controllers of an X-Y run.
    pub fn xy(self) -> XyControllers {
        self.0
    }
}

impl From<ControllerKind> for SweepController {
    fn from(kind: ControllerKind) -> Self {
        Self(XyControllers::both(kind))
    }
}

impl fmt::Display for SweepController {
    /// The name [`SweepController::parse`] reads back.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        self.0.fmt(f)
    }
}

/// A sweep's base scenario, shared (not copied) by its points until an override changes it.
#[derive(Debug, Clone, PartialEq)]
pub enum SweepScenario {
    /// A single-axis scenario.
    Axis(Arc<Scenario>),
    /// An X-Y scenario.
    Xy(Arc<XyScenario>),
}

impl SweepScenario {
    /// Whether it is an X-Y scenario.
    pub fn is_xy(&self) -> bool {
        matches!(self, SweepScenario::Xy(_))
    }

    /// Its seed.
    pub fn seed(&self) -> u64 {
        match self {
            SweepScenario::Axis(s) => s.seed,
            SweepScenario::Xy(s) => s.seed,
        }
    }

    /// Checks every value.
    pub fn validate(&self) -> Result<()> {
        match self {
            SweepScenario::Axis(s) => s.validate(),
            SweepScenario::Xy(s) => s.validate(),
        }
    }

    /// Replaces the duration and checks the scenario again.
    pub(crate) fn set_duration(&mut self, duration_s: f64) -> Result<()> {
        match self {
            SweepScenario::Axis(s) => Arc::make_mut(s).duration_s = duration_s,
            SweepScenario::Xy(s) => Arc::make_mut(s).duration_s = duration_s,
        }
        self.validate()
    }

    /// The scenario with `profile`'s unmodelled parts (X-Y scenarios: the ideal profile only).
    pub fn with_profile(self, profile: Profile) -> Result<Self> {
        match self {
            SweepScenario::Axis(s) if profile != Profile::Ideal => Ok(SweepScenario::Axis(
                Arc::new(profile.apply(Arc::unwrap_or_clone(s))),
            )),
            SweepScenario::Xy(_) if profile != Profile::Ideal => Err(SimError::Inconsistent {
                field: "profile".into(),
                reason: format!(
                    "X-Y scenarios run the ideal profile only, got `{}`",
                    profile.name()
                ),
            }),
            same => Ok(same),
        }
    }

    /// Checks that `controller` runs on this scenario (`pid-cc` and `X/Y` need an X-Y one).
    pub(crate) fn check_controller(&self, controller: SweepController) -> Result<()> {
        match self {
            SweepScenario::Axis(_) if controller.kind().is_none() => Err(SimError::Inconsistent {
                field: "controller".into(),
                reason: format!(
                    "`{controller}` runs on X-Y scenarios only (circle, figure8, a file with \
                         [contour]); a single-axis scenario runs one controller"
                ),
            }),
            _ => Ok(()),
        }
    }

    /// Sets `key = value` for a run of `controller`: [`apply_override`] on a single-axis
    /// scenario, [`apply_xy_override`] on an X-Y one (copying the shared scenario first).
    pub fn apply(
        &mut self,
        controller: SweepController,
        key: &str,
        value: toml::Value,
    ) -> Result<()> {
        match self {
            SweepScenario::Axis(s) => {
                let kind = controller.axis_kind()?;
                apply_override(Arc::make_mut(s), kind, key, value)
            }
            SweepScenario::Xy(s) => {
                let c = controller.xy();
                apply_xy_override(Arc::make_mut(s), [c.x, c.y], key, value)
            }
        }
    }

    /// Runs it with `controller` (no trace; `log`: single-axis scenarios only): the row, and
    /// the log's path or error when a log was given.
    pub(crate) fn run(
        &self,
        controller: SweepController,
        options: &RunOptions,
        log: Option<LogSink>,
        progress: Option<&mut dyn FnMut(u64, u64) -> bool>,
    ) -> Result<(PointRow, Option<Result<PathBuf>>)> {
        match self {
            SweepScenario::Axis(s) => {
                let kind = controller.axis_kind()?;
                let mut log = log;
                let mut progress = progress;
                let mut recording = Recording {
                    // A reborrow for this run only (the log is borrowed as long).
                    progress: progress
                        .as_mut()
                        .map(|p| &mut **p as &mut dyn FnMut(u64, u64) -> bool),
                    ..Recording::default()
                };
                if let Some(l) = log.as_mut() {
                    recording.sinks.push(l);
                }
                let r = run_with(s, kind, options, recording)?;
                let row = PointRow {
                    seed: r.scenario.seed,
                    scalars: RowScalars::Axis(RunScalars::new(
                        &r.metrics,
                        r.held,
                        r.saturated,
                        r.rejected,
                    )),
                };
                Ok((row, log.map(LogSink::finish)))
            }
            SweepScenario::Xy(s) => {
                // The run's log file, written as an X-Y log (both axes and the contour).
                let mut log = log.map(XyLogSink::from);
                let mut progress = progress;
                let r = run_xy(
                    s,
                    controller.xy(),
                    options,
                    XyRecording {
                        // A reborrow for this run only (the log is borrowed as long).
                        progress: progress
                            .as_mut()
                            .map(|p| &mut **p as &mut dyn FnMut(u64, u64) -> bool),
                        sinks: log
                            .iter_mut()
                            .map(|l| l as &mut dyn crate::run::sink::XySink)
                            .collect(),
                        ..XyRecording::default()
                    },
                )?;
                let axis = |a: &crate::run::xy_loop::XyAxisResult| {
                    RunScalars::new(
                        &a.metrics,
                        a.counts.held,
                        a.counts.saturated,
                        a.counts.rejected,
                    )
                };
                let row = PointRow {
                    seed: r.scenario.seed,
                    scalars: RowScalars::Xy {
                        contour: ContourScalars::new(&r.contour),
                        x: axis(&r.x),
                        y: axis(&r.y),
                    },
                };
                Ok((row, log.map(XyLogSink::finish)))
            }
        }
    }
}
