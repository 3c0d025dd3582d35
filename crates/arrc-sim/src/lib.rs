//! # arrc-sim
//!
//! The simulator for the adaptive robust repetitive controllers of Xu & Yao ("On the design of
//! adaptive robust repetitive controllers"): the plant and its sensors, the closed loop that
//! runs an arrc-core controller against them, and what a run produces:
//!
//! * [`Plant`]: the linear motor (43) with friction, Stribeck bump, cogging, saturation and a
//!   zero-order hold, integrated by fixed-step RK4; [`FirstOrderPlant`]: the system (1).
//! * [`Sensors`]: 1 µm encoder quantisation and a backward-difference velocity estimate, with
//!   optional seeded noise.
//! * [`Disturbance`] / [`DisturbanceSet`]: sine, step and band-limited noise disturbances.
//! * [`Reference`]: constant, the paper's `0.05(1 − cos 2πt)` and a sine, with derivatives.
//! * [`Scenario`]: the presets of the experiments (and TOML files), validated before a run.
//! * [`Fault`]: encoder dropouts and glitches, a stuck sensor, a derated amplifier and missed
//!   samples, scheduled by a scenario's `[[faults]]`.
//! * [`SimController`] / [`FORMS`]: the controllers as the simulator runs them, one registration
//!   each, their settings read from `[controller.<name>]` over the arrc-core parameter structs.
//! * [`run`] / [`run_with`]: the closed loop, each sample handed once to its [`Sink`]s (the
//!   online metrics, a [`LogSink`], an optional [`Trace`]); the signals are [`LOOP_SIGNALS`] and
//!   each controller's own table.
//! * [`compute_metrics`] / [`MetricsAccumulator`]: transient, final error, convergence time and
//!   chattering (docs/model.md § Metrics).
//! * [`LogWriter`](mcap_log::LogWriter) / [`read_log`](mcap_log::read_log): deterministic MCAP logs that Foxglove opens as they are.
//! * [`design`]: the bounds (47) of a scenario's stage, the smallest gains of (50), the bound h of
//!   (49) and the verdict on the scenario's own gains (`arrc-sim design`).
//! * [`sweep`]: gain grids and Monte Carlo seeds run in parallel, one table row per run.
//! * [`XyScenario`] / [`run_xy`]: the two-axis X-Y stage on a [`Contour`] (circle, figure-8, a
//!   pair of references), the same per-axis loop twice, with the contour error and the
//!   circular test's figures ([`ContourMetrics`]), logged by an [`XyLogSink`] (each axis's
//!   topics as a single axis's, under its name, and `/contour`).
//!
//! Everything is `f64`, deterministic (seeded ChaCha streams, no wall clock) and allocation-free
//! per sample.
//!
//! ```
//! use arrc_sim::{Plant, PlantParams, Scenario};
//!
//! let scenario = Scenario::preset("tracking")?;
//! let mut plant = Plant::new(scenario.plant.clone())?;
//! let out = plant.step(1.0, 0.0, scenario.sample_time());
//! assert!(out.x2 > 0.0 && out.u_applied == 1.0);
//! # Ok::<(), arrc_sim::SimError>(())
//! ```
#![deny(missing_docs)]
#![cfg_attr(test, allow(clippy::unwrap_used, clippy::expect_used))]

// The files are grouped by what they are (ARCHITECTURE.md): the world the loop acts on, the
// scenarios that describe a run, the controllers, the run itself and its sinks, and sweeps of
// many runs. Everything public is re-exported here, so paths do not change with the layout.
mod contouring;
mod controllers;
pub mod design;
mod error;
mod experiments;
/// The MCAP writer and reader: the crate [`arrc_mcap`], under its former name here.
pub use arrc_mcap as mcap_log;
mod run;
mod scenario;
mod signals;
pub mod sweep;
mod world;

pub use contouring::*;
pub use controllers::*;
pub use error::{compact, one_line, printable, ParseDetail, Result, SimError};
pub use experiments::*;
pub use run::*;
pub use scenario::*;
pub use signals::*;
pub use world::*;
