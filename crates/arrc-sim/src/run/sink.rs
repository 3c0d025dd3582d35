//! Where the samples of a run go: each sample is handed once to every [`Sink`] of the run (the
//! online metrics, the MCAP log, an optional in-memory trace), so that a run keeps nothing it
//! does not need and its memory does not grow with its length.

use crate::controllers::ControllerRef;
use crate::error::Result;
use crate::run::xy_loop::XyControllers;
use crate::scenario::{Scenario, XyScenario};
use crate::signals::{Estimate, Signal};
use crate::world::faults::ActiveFaults;

/// What a sink is told before the first sample.
#[derive(Debug, Clone, Copy)]
pub struct Layout<'a> {
    /// The scenario as run.
    pub scenario: &'a Scenario,
    /// The controller (a built-in kind, or a Python controller by name).
    pub controller: ControllerRef<'a>,
    /// Its settings as run, as JSON.
    pub controller_params: &'a str,
    /// The controller's signals (`u` first), the layout of `control` in [`Sink::sample`].
    pub signals: &'static [Signal],
    /// The controller's estimate, written after its signals in `control`.
    pub estimate: Option<Estimate>,
    /// Number of samples the run will have.
    pub samples: u64,
}

/// A consumer of a run's samples.
pub trait Sink {
    /// Called once before the first sample.
    fn begin(&mut self, _layout: &Layout<'_>) -> Result<()> {
        Ok(())
    }

    /// Sample `k`: the [`LOOP_SIGNALS`](crate::LOOP_SIGNALS) values, the controller's signals
    /// followed by its estimate, and the faults active at this sample (the loop's own state, so
    /// a sink never recomputes it).
    fn sample(
        &mut self,
        k: u64,
        loop_values: &[f64],
        control: &[f64],
        faults: &ActiveFaults,
    ) -> Result<()>;

    /// Called once after the last sample (not after an error).
    fn end(&mut self) -> Result<()> {
        Ok(())
    }
}

/// What an X-Y sink is told before the first sample: the scenario and controllers, and each
/// axis's [`Layout`] (its scenario is [`XyScenario::axis`]).
#[derive(Debug, Clone, Copy)]
pub struct XyLayout<'a> {
    /// The X-Y scenario as run.
    pub scenario: &'a XyScenario,
    /// The controllers.
    pub controllers: XyControllers,
    /// The X axis, then the Y axis.
    pub axes: [Layout<'a>; 2],
}

/// One axis's part of an X-Y sample, as [`Sink::sample`] gets it for a single axis.
#[derive(Debug, Clone, Copy)]
pub struct AxisSample<'a> {
    /// The [`LOOP_SIGNALS`](crate::LOOP_SIGNALS) values.
    pub loop_values: &'a [f64],
    /// The controller's signals followed by its estimate.
    pub control: &'a [f64],
    /// The axis's active faults.
    pub faults: &'a ActiveFaults,
}

/// A consumer of an X-Y run's samples (the X-Y log).
pub trait XySink {
    /// Called once before the first sample.
    fn begin(&mut self, layout: &XyLayout<'_>) -> Result<()>;

    /// Sample `k`: each axis (X, Y) and the [`CONTOUR_SIGNALS`](crate::CONTOUR_SIGNALS) values.
    fn sample(&mut self, k: u64, axes: [AxisSample<'_>; 2], contour: &[f64]) -> Result<()>;

    /// Called once after the last sample (not after an error).
    fn end(&mut self) -> Result<()> {
        Ok(())
    }
}
