//! The scalars of one run of a sweep: [`RunScalars`] for a single-axis run; for an X-Y run the
//! contour's [`ContourScalars`], then each axis's [`RunScalars`] under `x.` and `y.`
//! (docs/sweeps.md § X-Y sweeps).

use crate::run::contour_metrics::{ContourMetrics, RevolutionMetrics};
use crate::run::metrics::{scalar_columns, Cell, RunScalars};

scalar_columns! {
    /// The contour columns of an X-Y sweep's row ([`ContourScalars::COLUMNS`], in this order),
    /// from the run's [`ContourMetrics`] (docs/model.md § Contour metrics): "first" is
    /// revolution 0 (the start, with its smooth ramp), "final" the last complete revolution
    /// (NaN when there is none); the circular-test figures are NaN unless the contour is a
    /// circle.
    ContourScalars {
    /// Number of complete revolutions.
    revolutions: u64, "revolutions";
    /// max |ε| (contour error) over revolution 0, m.
    first_max_contour_error: f64, "m";
    /// max |ε| over the last complete revolution, m.
    final_max_contour_error: f64, "m";
    /// RMS ε over the last complete revolution, m.
    final_rms_contour_error: f64, "m";
    /// The largest reversal spike (signed, against the revolution's median ε) of revolution 0, m.
    first_reversal_spike: f64, "m";
    /// The largest reversal spike of the last complete revolution, m.
    final_reversal_spike: f64, "m";
    /// Circular deviation (radial range about the least-squares centre) of the last complete revolution, m.
    final_circular_deviation: f64, "m";
    }
}

impl ContourScalars {
    /// The scalars of a run's contour metrics.
    pub fn new(m: &ContourMetrics) -> ContourScalars {
        let first = m.per_revolution.first();
        let last = m.per_revolution.iter().rev().find(|r| r.complete);
        let of = |r: Option<&RevolutionMetrics>, f: fn(&RevolutionMetrics) -> Option<f64>| {
            r.and_then(f).unwrap_or(f64::NAN)
        };
        ContourScalars {
            revolutions: m.per_revolution.iter().filter(|r| r.complete).count() as u64,
            first_max_contour_error: of(first, |r| Some(r.max_contour_error)),
            final_max_contour_error: of(last, |r| Some(r.max_contour_error)),
            final_rms_contour_error: of(last, |r| Some(r.rms_contour_error)),
            first_reversal_spike: of(first, |r| r.circle.map(|c| c.largest_spike())),
            final_reversal_spike: of(last, |r| r.circle.map(|c| c.largest_spike())),
            final_circular_deviation: of(last, |r| r.circle.map(|c| c.circular_deviation)),
        }
    }
}

/// The scalars of one run: a single-axis run's, or an X-Y run's.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RowScalars {
    /// A single-axis run: the columns of [`RunScalars::COLUMNS`].
    Axis(RunScalars),
    /// An X-Y run: [`ContourScalars::COLUMNS`], then [`RunScalars::COLUMNS`] of the X axis
    /// (`x.final_error`, ...), then of the Y axis.
    Xy {
        /// The contour's.
        contour: ContourScalars,
        /// The X axis's.
        x: RunScalars,
        /// The Y axis's.
        y: RunScalars,
    },
}

impl RowScalars {
    /// The column names of a run's scalars: those of [`RowScalars::Axis`], or with `xy` those
    /// of [`RowScalars::Xy`].
    pub fn column_names(xy: bool) -> Vec<String> {
        let names = |cols: &[crate::run::metrics::Column], prefix: &str| -> Vec<String> {
            cols.iter().map(|c| format!("{prefix}{}", c.name)).collect()
        };
        if xy {
            let mut v = names(ContourScalars::COLUMNS, "");
            v.extend(names(RunScalars::COLUMNS, "x."));
            v.extend(names(RunScalars::COLUMNS, "y."));
            v
        } else {
            names(RunScalars::COLUMNS, "")
        }
    }

    /// The cells, in the order of [`RowScalars::column_names`].
    pub fn cells(&self) -> Vec<Cell> {
        match self {
            RowScalars::Axis(s) => s.cells(),
            RowScalars::Xy { contour, x, y } => {
                let mut v = contour.cells();
                v.extend(x.cells());
                v.extend(y.cells());
                v
            }
        }
    }

    /// The single-axis scalars, if it is a single-axis run's.
    pub fn axis(&self) -> Option<&RunScalars> {
        match self {
            RowScalars::Axis(s) => Some(s),
            RowScalars::Xy { .. } => None,
        }
    }
}
