//! The performance metrics (docs/model.md § Metrics), one definition used by the CLI table,
//! Python and tests.
//!
//! Input: sample times `t` (s), tracking error `e1 = x1 − y_d` on the true position (m) and
//! control `u` (V), all of the
//! same length, and the period `T` (s) of the reference (or of the disturbance for regulation).
//!
//! * Samples are split into periods by time: sample i belongs to period
//!   `j = floor((t_i − t_0)/T)` (with a 1e-9 relative guard against rounding, so `t = 0.7`,
//!   `T = 0.1` falls in period 7).
//! * A period is **complete** when its last sample is within one sample spacing of its end,
//!   i.e. `t_last + dt ≥ t_0 + (j + 1) T − dt/2` with `dt = (t_{n−1} − t_0)/(n − 1)`; a 5 s
//!   run sampled at `k/fs`, k < 5 fs, has 5 complete periods of 1 s.
//! * Per period: max |e1|, RMS e1, and the RMS of the control increment `u_k − u_{k−1}`
//!   (chattering) over the increments whose later sample lies in the period (the very first
//!   sample has no increment).
//! * `transient` = max |e1| over the first period (complete or not).
//! * `final_error` = max |e1| over the last complete period; if no period is complete, over all
//!   samples.
//! * `convergence_time` = the time of the first sample from which on |e1| ≤ 2·final_error at
//!   every later sample (`t_0` if the bound always holds; `t_last` if even the last sample
//!   breaks it, which can happen only when a trailing incomplete period is worse than the last
//!   complete one).
//! * `chattering` = RMS of all control increments (0 with fewer than 2 samples).
//! * `converged` = `final_error ≤ 1.5 · transient` (false when either is NaN): the error did not
//!   grow. The one convergence rule of `arrc-sim run`, `arrc-sim paper` and Python; when it is
//!   false, `convergence_time` (which is `t_0` whenever |e1| never exceeds twice the final value,
//!   e.g. for an error that only grows) must not be read as a convergence.
//!
//! Empty input, slices of unequal length and a period that is not finite and positive are
//! errors; a single sample gives valid metrics (one incomplete period).

use serde::{Deserialize, Serialize};

use crate::error::{positive, Result, SimError};

/// Metrics of one period of the reference.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PeriodMetrics {
    /// Period index j, from 0.
    pub index: usize,
    /// Start time of the period, `t_0 + j T`, s.
    pub start_time: f64,
    /// Number of samples in the period.
    pub samples: usize,
    /// Whether the period is complete (see the module docs).
    pub complete: bool,
    /// max |e1| over the period, m.
    pub max_abs_e1: f64,
    /// RMS of e1 over the period, m.
    pub rms_e1: f64,
    /// RMS of the control increments u_k − u_{k−1} in the period, V (0 if there is none).
    pub rms_du: f64,
}

/// The metrics of one run (docs/model.md § Metrics).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Metrics {
    /// The period used, s.
    pub period_s: f64,
    /// One entry per (possibly incomplete, last) period.
    pub per_period: Vec<PeriodMetrics>,
    /// max |e1| over the first period, m.
    pub transient: f64,
    /// max |e1| over the last complete period, m.
    pub final_error: f64,
    /// First time from which on |e1| ≤ 2 · final_error, s.
    pub convergence_time: f64,
    /// RMS of all control increments, V.
    pub chattering: f64,
    /// Whether the run converged: `final_error ≤ 1.5 · transient` (see the module docs).
    #[serde(default)]
    pub converged: bool,
}

/// The convergence rule (see the module docs): the last complete period's max |e1| is at most
/// 1.5 times the first period's.
pub fn converged(transient: f64, final_error: f64) -> bool {
    final_error <= 1.5 * transient
}

/// Computes the metrics of whole slices (see the module docs for the exact definitions): the
/// slices fed one sample at a time to a [`MetricsAccumulator`].
pub fn compute_metrics(t: &[f64], e1: &[f64], u: &[f64], period_s: f64) -> Result<Metrics> {
    if t.len() != e1.len() || t.len() != u.len() {
        return Err(SimError::LengthMismatch {
            t: t.len(),
            e1: e1.len(),
            u: u.len(),
        });
    }
    let mut acc = MetricsAccumulator::new(period_s)?;
    for ((&ti, &ei), &ui) in t.iter().zip(e1).zip(u) {
        acc.push(ti, ei, ui);
    }
    acc.finish()
}

/// The metrics computed online, one sample at a time, in memory that does not grow with the
/// run (one entry per period, plus the few samples that can still decide the convergence
/// time), with the same definitions and the same floating-point operations as a pass over the
/// whole trace.
#[derive(Debug, Clone)]
pub struct MetricsAccumulator {
    period_s: f64,
    t0: Option<f64>,
    t_last: f64,
    n: usize,
    per_period: Vec<PeriodMetrics>,
    sum_e2: f64,
    sum_du2: f64,
    n_du: usize,
    total_du2: f64,
    prev_u: Option<f64>,
    /// max |e1| over every sample so far (the final error when no period is complete).
    max_all: f64,
    /// Candidates for the last sample with |e1| above the convergence bound, oldest first,
    /// none dominated by a later sample (see `push`).
    suffix_max: Vec<Candidate>,
}

impl MetricsAccumulator {
    /// An empty accumulator for metrics over periods of `period_s` (finite, > 0).
    pub fn new(period_s: f64) -> Result<Self> {
        positive("period_s", period_s)?;
        Ok(Self {
            period_s,
            t0: None,
            t_last: 0.0,
            n: 0,
            per_period: Vec::new(),
            sum_e2: 0.0,
            sum_du2: 0.0,
            n_du: 0,
            total_du2: 0.0,
            prev_u: None,
            max_all: 0.0,
            suffix_max: Vec::new(),
        })
    }

    fn close(&mut self) {
        if let Some(pm) = self.per_period.last_mut() {
            pm.rms_e1 = (self.sum_e2 / pm.samples as f64).sqrt();
            pm.rms_du = if self.n_du > 0 {
                (self.sum_du2 / self.n_du as f64).sqrt()
            } else {
                0.0
            };
        }
    }

    /// One sample: time `t` (s, increasing), tracking error `e1` (m) and control `u` (V).
    #[inline]
    pub fn push(&mut self, t: f64, e1: f64, u: f64) {
        let j = self.period_of(t);
        self.push_in(j, t, e1, u);
    }

    /// The period a sample at time `t` falls in (from the first sample's time, or `t` itself
    /// for the first sample).
    #[inline]
    fn period_of(&self, t: f64) -> usize {
        let t0 = self.t0.unwrap_or(t);
        ((t - t0) / self.period_s * (1.0 + 1e-9) + 1e-9)
            .floor()
            .max(0.0) as usize
    }

    /// [`MetricsAccumulator::push`] of a sample in period `j = self.period_of(t)`.
    fn push_in(&mut self, j: usize, t: f64, e1: f64, u: f64) {
        let t0 = *self.t0.get_or_insert(t);
        let k = self.n;
        // The newest candidate is the previous sample: this is the sample after it.
        if let Some(last) = self.suffix_max.last_mut() {
            if last.index + 1 == k {
                last.t_after = Some(t);
            }
        }
        self.n += 1;
        self.t_last = t;
        let new_period = self.per_period.last().is_none_or(|p| p.index != j);
        if new_period {
            self.close();
            self.sum_e2 = 0.0;
            self.sum_du2 = 0.0;
            self.n_du = 0;
            self.per_period.push(PeriodMetrics {
                index: j,
                start_time: t0 + j as f64 * self.period_s,
                samples: 0,
                complete: false,
                max_abs_e1: 0.0,
                rms_e1: 0.0,
                rms_du: 0.0,
            });
        }
        if let Some(pm) = self.per_period.last_mut() {
            pm.samples += 1;
            pm.max_abs_e1 = pm.max_abs_e1.max(e1.abs());
            self.sum_e2 += e1 * e1;
            if let Some(p) = self.prev_u {
                let du = u - p;
                self.sum_du2 += du * du;
                self.total_du2 += du * du;
                self.n_du += 1;
            }
        }
        self.prev_u = Some(u);
        self.max_all = self.max_all.max(e1.abs());
        // A candidate is dropped when a later sample is at least as large (a NaN only by a
        // NaN): whatever the bound, the later one exceeds it whenever the earlier one does.
        let (v, nan) = if e1.is_nan() {
            (f64::INFINITY, true)
        } else {
            (e1.abs(), false)
        };
        while self
            .suffix_max
            .last()
            .is_some_and(|c| c.abs_e1 <= v && (nan || !c.nan))
        {
            self.suffix_max.pop();
        }
        self.suffix_max.push(Candidate {
            index: k,
            abs_e1: v,
            nan,
            t_after: None,
        });
    }

    /// [`MetricsAccumulator::new`] with room reserved for a run of `samples` samples spaced
    /// `ts` apart, so that the run's loop does not allocate in the usual case: one entry per
    /// period (up to 10⁶) and two periods of convergence candidates (a run whose error keeps
    /// shrinking over a period keeps each of that period's samples as a candidate). More are
    /// still taken if a run needs them.
    pub fn with_capacity(period_s: f64, samples: u64, ts: f64) -> Result<Self> {
        let mut acc = Self::new(period_s)?;
        let per_period = (period_s / ts).clamp(1.0, 1e7) as u64;
        let periods = (samples / per_period + 2).min(1_000_000) as usize;
        acc.per_period.reserve(periods);
        acc.suffix_max
            .reserve(samples.min(2 * per_period).min(1 << 22) as usize);
        Ok(acc)
    }

    /// Number of samples pushed.
    pub fn samples(&self) -> usize {
        self.n
    }

    /// The metrics of every sample pushed; an error when there was none.
    pub fn finish(mut self) -> Result<Metrics> {
        let Some(t0) = self.t0 else {
            return Err(SimError::EmptyInput);
        };
        self.close();
        let (n, t_last, period_s) = (self.n, self.t_last, self.period_s);
        let dt = if n > 1 {
            (t_last - t0) / (n - 1) as f64
        } else {
            0.0
        };
        for pm in &mut self.per_period {
            let end = t0 + (pm.index as f64 + 1.0) * period_s;
            pm.complete = dt > 0.0 && t_last + dt >= end - 0.5 * dt;
        }
        let transient = self.per_period.first().map_or(0.0, |p| p.max_abs_e1);
        let final_error = match self.per_period.iter().rev().find(|p| p.complete) {
            Some(p) => p.max_abs_e1,
            None => self.max_all,
        };
        let bound = 2.0 * final_error;
        // The latest sample above the bound is a candidate: only a later sample at least as
        // large (so also above the bound) removes one.
        let last_above = self
            .suffix_max
            .iter()
            .rev()
            .find(|c| c.nan || c.abs_e1 > bound);
        let convergence_time = match last_above {
            None => t0,
            Some(c) => c.t_after.unwrap_or(t_last),
        };
        let chattering = if n > 1 {
            (self.total_du2 / (n - 1) as f64).sqrt()
        } else {
            0.0
        };
        Ok(Metrics {
            period_s,
            per_period: self.per_period,
            transient,
            final_error,
            convergence_time,
            chattering,
            converged: converged(transient, final_error),
        })
    }
}

/// The accumulators of the X-Y loop's two axes, fed the same sample times: the period of a
/// sample is computed once for both (their first samples, and so their periods, are the
/// same), and each axis's metrics are those of its own [`MetricsAccumulator`], bit for bit.
#[derive(Debug, Clone)]
pub struct MetricsPair([MetricsAccumulator; 2]);

impl MetricsPair {
    /// Two [`MetricsAccumulator::with_capacity`].
    pub fn with_capacity(period_s: f64, samples: u64, ts: f64) -> Result<Self> {
        Ok(Self([
            MetricsAccumulator::with_capacity(period_s, samples, ts)?,
            MetricsAccumulator::with_capacity(period_s, samples, ts)?,
        ]))
    }

    /// One sample at time `t` of both axes: their tracking errors `e1` and controls `u`.
    #[inline]
    pub fn push(&mut self, t: f64, e1: [f64; 2], u: [f64; 2]) {
        let j = self.0[0].period_of(t);
        for ((acc, e), u) in self.0.iter_mut().zip(e1).zip(u) {
            acc.push_in(j, t, e, u);
        }
    }

    /// Both axes' metrics.
    pub fn finish(self) -> Result<[Metrics; 2]> {
        let [a, b] = self.0;
        Ok([a.finish()?, b.finish()?])
    }
}

/// A sample that may still turn out to be the last one above the convergence bound.
#[derive(Debug, Clone, Copy)]
struct Candidate {
    index: usize,
    /// |e1|, +∞ for NaN.
    abs_e1: f64,
    nan: bool,
    /// Time of the next sample, once it has come.
    t_after: Option<f64>,
}

/// One cell of a table of runs (a sweep's CSV row, a column of Python's `SweepResult`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Cell {
    /// A real number (the CSV writes the shortest decimal that reads back to the same `f64`).
    Real(f64),
    /// `true` or `false`.
    Flag(bool),
    /// A count of samples.
    Count(u64),
}

impl From<f64> for Cell {
    fn from(x: f64) -> Self {
        Cell::Real(x)
    }
}

impl From<bool> for Cell {
    fn from(b: bool) -> Self {
        Cell::Flag(b)
    }
}

impl From<u64> for Cell {
    fn from(n: u64) -> Self {
        Cell::Count(n)
    }
}

impl std::fmt::Display for Cell {
    /// `1.5e-6` (shortest round trip), `true`, `42`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Cell::Real(x) => write!(f, "{x:?}"),
            Cell::Flag(b) => write!(f, "{b}"),
            Cell::Count(n) => write!(f, "{n}"),
        }
    }
}

/// A column of the table of runs: its name, unit and meaning.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Column {
    /// The column's name (a CSV header, a key of `SweepResult.columns`).
    pub name: &'static str,
    /// Its unit (`""` for a flag).
    pub unit: &'static str,
    /// What it holds.
    pub description: &'static str,
}

/// Declares a struct of scalars and its column table `COLUMNS` from one list, so that the
/// fields, the CSV header and the Python columns cannot drift apart ([`RunScalars`], and the
/// contour columns of an X-Y sweep, `sweep::ContourScalars`).
macro_rules! scalar_columns {
    ($(#[doc = $sdoc:literal])+ $struct:ident { $( $(#[doc = $doc:literal])+ $name:ident: $ty:ty, $unit:literal; )+ }) => {
        $(#[doc = $sdoc])+
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub struct $struct {
            $( $(#[doc = $doc])+ pub $name: $ty, )+
        }

        impl $struct {
            /// The columns, in the order of the fields (the one list the CLI's CSV header and
            /// Python's `SweepResult` columns are derived from).
            pub const COLUMNS: &'static [$crate::run::metrics::Column] = &[
                $( $crate::run::metrics::Column { name: stringify!($name), unit: $unit, description: concat!($($doc),+) }, )+
            ];

            /// The cells, in the order of `COLUMNS`.
            pub fn cells(&self) -> Vec<$crate::run::metrics::Cell> {
                vec![ $( $crate::run::metrics::Cell::from(self.$name), )+ ]
            }
        }
    };
}
pub(crate) use scalar_columns;

scalar_columns! {
    /// The scalars of one run, one per column of a sweep's table
    /// ([`RunScalars::COLUMNS`], in this order): every metric of [`Metrics`] that is a
    /// number (all but `per_period`) and the controller's sample counts.
    RunScalars {
    /// max |e1| over the first period, m.
    transient: f64, "m";
    /// max |e1| over the last complete period, m.
    final_error: f64, "m";
    /// First time from which on |e1| ≤ 2 · final_error, s.
    convergence_time: f64, "s";
    /// RMS of all control increments, V.
    chattering: f64, "V";
    /// `final_error ≤ 1.5 · transient` (see the module docs).
    converged: bool, "";
    /// The period the metrics split the run by, s.
    period_s: f64, "s";
    /// Samples the controller held because of a non-finite input.
    held: u64, "samples";
    /// Samples whose output the controller clamped to its `u_max`.
    saturated: u64, "samples";
    /// Samples whose reading the controller rejected as implausible (DTRC's `v_max`).
    rejected: u64, "samples";
    }
}

impl RunScalars {
    /// The scalars of a run's `metrics` and its controller's counts.
    pub fn new(metrics: &Metrics, held: u64, saturated: u64, rejected: u64) -> RunScalars {
        RunScalars {
            transient: metrics.transient,
            final_error: metrics.final_error,
            convergence_time: metrics.convergence_time,
            chattering: metrics.chattering,
            converged: metrics.converged,
            period_s: metrics.period_s,
            held,
            saturated,
            rejected,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each axis of a [`MetricsPair`] has the metrics of its own accumulator, bit for bit.
    #[test]
    fn a_pair_is_two_accumulators() {
        let (period, ts, n) = (0.37, 1e-3, 2000_u64);
        let mut pair = MetricsPair::with_capacity(period, n, ts).unwrap();
        let mut alone = [
            MetricsAccumulator::with_capacity(period, n, ts).unwrap(),
            MetricsAccumulator::with_capacity(period, n, ts).unwrap(),
        ];
        for k in 0..n {
            let t = 0.25 + k as f64 * ts;
            let e = [1e-6 * (7.0 * t).sin(), 2e-6 * (3.0 * t).cos() * (-t).exp()];
            let u = [(11.0 * t).sin(), 0.1 * k as f64 % 0.7];
            pair.push(t, e, u);
            for ((a, e), u) in alone.iter_mut().zip(e).zip(u) {
                a.push(t, e, u);
            }
        }
        let [a, b] = alone;
        let (a, b) = (a.finish().unwrap(), b.finish().unwrap());
        let [pa, pb] = pair.finish().unwrap();
        assert_eq!(format!("{pa:?}"), format!("{a:?}"));
        assert_eq!(format!("{pb:?}"), format!("{b:?}"));
        assert!(a.per_period.len() > 4 && a != b);
    }
}
