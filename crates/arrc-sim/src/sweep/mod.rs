//! Sweeps: many runs of one controller over a grid of parameters and a set of seeds, in
//! parallel, reduced to one table row per run (`arrc-sim sweep sweep.toml`).
//!
//! # The spec
//!
//! ```toml
//! scenario = "tracking"     # a preset, or a scenario file (relative to the spec's folder)
//! controller = "arc"
//! profile = "ideal"         # optional: "ideal" (default) or "paper"
//! duration_s = 1.0          # optional: replaces the scenario's duration
//! seeds = 4                 # optional: a count (0, 1, 2, 3) or a list of distinct seeds
//!                           # [0, 7, 9] in [0, 2^63 - 1]; default: the scenario's seed alone
//!
//! [set]                     # optional: overrides of every run, any key `--set` accepts
//! k_e = 30.0
//! "sensors.position_noise_std" = 1e-6   # dotted keys are quoted
//!
//! [grid]                    # optional: key = [values], any key `--set` accepts
//! k = [10.0, 25.0, 50.0]
//! gamma = [[500.0, 500.0, 500.0, 0.0], [1000.0, 1000.0, 1000.0, 0.0]]
//! ```
//!
//! Overrides go through [`apply_override`](crate::apply_override), the path of `--set` and of
//! Python's `**overrides`: the profile first, then the spec's `duration_s`, then `[set]` in
//! file order, then the run's grid values, then its seed.
//!
//! # Order of the runs
//!
//! The runs are the Cartesian product of the grid's lists times the seeds, numbered from 0 in
//! **grid order**: the grid keys in the order the file writes them, the first varying slowest
//! and the last fastest (row-major, like nested `for` loops), and the seeds innermost. With the
//! spec above run 0 is `(k = 10, gamma = [500...], seed 0)`, run 1 the same with seed 1, run 4
//! `(k = 10, gamma = [1000...], seed 0)`.
//!
//! # Checked before any run
//!
//! [`Sweep::from_spec`] refuses a spec before the first run, naming the field: an unknown field
//! of the spec, a scenario that does not load (`scenario`), a bad `duration_s`, a `[set]` or
//! grid key that is not a scenario field or a parameter of the controller (`grid.kk`), a grid
//! value out of range or of the wrong type (`grid.k[2]`), a grid that is not a list or is empty,
//! a value repeated in one key's list (`grid.k[3]`), values that clash only together (every grid
//! point is applied as a whole: `grid`), a field edited twice (by `[set]` and the grid, or under
//! two spellings such as `plant__mass` and `"plant.mass"`), `seed` in the grid, `duration_s` in
//! `[set]` or the grid when the spec gives it, and seeds that are negative, not integers, or
//! repeated (`seeds[1]`). Every check is linear in the number of values and points (a hash for
//! the repeated values): `benches/sweep.rs`, group `plan`, has a grid of 10⁴ values.
//!
//! The spec's `duration_s` is set on the base scenario before `[set]`, so every check sees the
//! duration the runs have.
//!
//! # Running
//!
//! [`Sweep::run`] runs the points on a rayon pool of `jobs` threads, each run streaming with no
//! trace (only the online metrics and, with [`SweepOptions::logs`], an MCAP log): memory is one
//! run per job plus one row per run. Every run is seeded and reads no clock, so the rows are
//! bit-identical whatever `jobs` is and come back in grid order. [`write_csv`] writes them.
//!
//! One run alone is [`Sweep::task`], a self-contained [`Point`] run by [`run_point`]: what
//! Python's `arrc.sweep` (planned by this module through `arrc._arrc.SweepPlan`) hands its
//! executor, sent to another process as [`Point::to_toml_string`]. Equal points give
//! bit-identical rows in any process, equal to the rows of [`Sweep::run`].
//!
//! # X-Y sweeps
//!
//! A spec whose scenario is an X-Y one (`circle`, `figure8`, a file with `[contour]`) runs
//! [`run_xy`](crate::run_xy) for every point: `controller` may also be `pid-cc` or `X/Y`
//! ([`SweepController`]), the keys are those of [`apply_xy_override`](crate::apply_xy_override)
//! (`x.plant.mass`, `y.k`, `contour.radius`), the profile is the ideal one, and a per-run log
//! (`--logs`) is the run's X-Y log ([`XyLogSink`](crate::XyLogSink): both axes and the contour).
//!
//! # The table
//!
//! One row per run: [`Sweep::header`]: `run`, the grid values, `seed`, then the columns of
//! [`RunScalars::COLUMNS`](crate::RunScalars::COLUMNS) (the metrics and the controller's counts)
//! or, for an X-Y sweep, those of [`ContourScalars::COLUMNS`] and each axis's
//! `RunScalars::COLUMNS` under `x.` and `y.` ([`RowScalars`]): the lists the CSV of
//! [`write_csv`] and Python's `SweepResult` are both derived from.

mod driver;
mod plan;
mod point;
mod row;
mod spec;
mod subject;
mod table;

pub use driver::{log_file_name, SweepOptions, SweepRow, MAX_JOBS};
pub use plan::{row_bytes, Sweep, MAX_RUNS};
pub use point::{run_point, run_point_on, Point, PointRow};
pub use row::{ContourScalars, RowScalars};
pub use spec::{ScenarioSource, SweepSpec};
pub use subject::{SweepController, SweepScenario};
pub use table::{value_cell, write_csv, write_csv_file};
