//! The in-memory trace of a run: one column per signal of the signal table, kept only when the
//! caller asks for it (every sample, or every n-th).

use crate::error::{Result, SimError};
use crate::run::sink::{Layout, Sink};
use crate::signals::{Estimate, Signal, LOOP_SIGNALS};
use crate::world::faults::{ActiveFaults, FaultSchedule};

/// Largest number of trace rows a run may keep: 5·10⁷ (5 000 s at 10 kHz at every sample);
/// a longer run keeps every n-th sample, or none, and streams the rest to its log.
pub const MAX_TRACE_SAMPLES: u64 = 50_000_000;

/// Every recorded signal of a run, columnar: [`LOOP_SIGNALS`], then the controller's signals,
/// then its estimate (row-major, `len` entries per row). Row `i` is sample `i · every`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Trace {
    signals: Vec<Signal>,
    columns: Vec<Vec<f64>>,
    estimate: Option<Estimate>,
    estimate_rows: Vec<f64>,
    every: u64,
}

impl Trace {
    /// Number of rows.
    pub fn len(&self) -> usize {
        self.columns.first().map_or(0, Vec::len)
    }

    /// `true` when no row was kept.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The sample spacing of the rows (1: every sample).
    pub fn every(&self) -> u64 {
        self.every
    }

    /// The scalar signals, in column order.
    pub fn signals(&self) -> &[Signal] {
        &self.signals
    }

    /// The column of signal `name`.
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        let i = crate::signals::position(&self.signals, name)?;
        self.columns.get(i).map(Vec::as_slice)
    }

    /// The column of signal `name`, or an error naming the signals there are.
    pub fn signal(&self, name: &str) -> Result<&[f64]> {
        self.column(name).ok_or_else(|| SimError::Inconsistent {
            field: name.to_string(),
            reason: format!(
                "no such signal in this trace; it has {}",
                self.signals
                    .iter()
                    .map(|s| s.name)
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        })
    }

    /// Replays the rows into `sink` as the run handed them out: sample index, the loop's
    /// values, the controller's values (signals then estimate). `layout` must be the run's.
    pub fn replay(&self, sink: &mut dyn Sink, layout: &Layout<'_>) -> Result<()> {
        sink.begin(layout)?;
        // The trace keeps no fault state: the schedule is the loop's, so the states agree.
        let scenario = layout.scenario;
        let mut schedule = FaultSchedule::new(&scenario.faults, scenario.sample_rate_hz);
        let (mut lv, mut control) = self.row_buffers();
        for row in 0..self.len() {
            self.row_into(row, &mut lv, &mut control);
            let k = row as u64 * self.every;
            let faults = if schedule.is_empty() {
                ActiveFaults::default()
            } else {
                schedule.at(k)
            };
            sink.sample(k, &lv, &control, &faults)?;
        }
        sink.end()
    }

    /// Buffers for [`Trace::row_into`]: the loop's values and the controller's (signals, then
    /// estimate).
    pub(crate) fn row_buffers(&self) -> (Vec<f64>, Vec<f64>) {
        let n_loop = LOOP_SIGNALS.len();
        let est_len = self.estimate.map_or(0, |e| e.len);
        (
            vec![0.0; n_loop],
            vec![0.0; self.signals.len().saturating_sub(n_loop) + est_len],
        )
    }

    /// Row `row` as the run handed it to its sinks: the loop's values into `lv`, the
    /// controller's signals then its estimate into `control` (buffers of [`Trace::row_buffers`]).
    pub(crate) fn row_into(&self, row: usize, lv: &mut [f64], control: &mut [f64]) {
        let n_loop = LOOP_SIGNALS.len();
        let est_len = self.estimate.map_or(0, |e| e.len);
        for (i, col) in self.columns.iter().enumerate() {
            let v = col.get(row).copied().unwrap_or(f64::NAN);
            let slot = match i.checked_sub(n_loop) {
                None => lv.get_mut(i),
                Some(j) => control.get_mut(j),
            };
            if let Some(slot) = slot {
                *slot = v;
            }
        }
        let c0 = self.signals.len().saturating_sub(n_loop);
        if let (Some(src), Some(dst)) = (
            self.estimate_rows.get(row * est_len..(row + 1) * est_len),
            control.get_mut(c0..c0 + est_len),
        ) {
            dst.copy_from_slice(src);
        }
    }

    /// The estimate's description and its rows (row-major, `len` per row), if the controller
    /// has one.
    pub fn estimate(&self) -> Option<(&Estimate, &[f64])> {
        self.estimate
            .as_ref()
            .map(|e| (e, self.estimate_rows.as_slice()))
    }
}

/// A [`Sink`] that keeps every `every`-th sample in a [`Trace`].
#[derive(Debug)]
pub struct TraceSink {
    every: u64,
    trace: Trace,
}

impl TraceSink {
    /// Keeps samples 0, every, 2·every, ... (`every ≥ 1`).
    pub fn new(every: u64) -> Result<Self> {
        if every == 0 {
            return Err(SimError::Inconsistent {
                field: "keep_every".into(),
                reason: "must be >= 1 (1 keeps every sample)".into(),
            });
        }
        Ok(Self {
            every,
            trace: Trace::default(),
        })
    }

    /// The trace kept.
    pub fn into_trace(self) -> Trace {
        self.trace
    }
}

/// `Vec::with_capacity` that reports a refused allocation as an error instead of aborting.
fn column(rows: usize, what: &str) -> Result<Vec<f64>> {
    let mut v = Vec::new();
    v.try_reserve_exact(rows)
        .map_err(|_| SimError::OutOfMemory {
            what: format!("the trace ({what}: {rows} rows)"),
        })?;
    Ok(v)
}

impl Sink for TraceSink {
    fn begin(&mut self, layout: &Layout<'_>) -> Result<()> {
        let rows = layout.samples.div_ceil(self.every);
        if rows > MAX_TRACE_SAMPLES {
            return Err(SimError::Inconsistent {
                field: "duration_s".into(),
                reason: format!(
                    "a trace of {rows} rows; at most {MAX_TRACE_SAMPLES} are kept in memory: keep \
                     every n-th sample, or run without a trace (the log streams to disk)"
                ),
            });
        }
        let rows = rows as usize;
        let signals: Vec<Signal> = LOOP_SIGNALS.iter().chain(layout.signals).copied().collect();
        let mut columns = Vec::with_capacity(signals.len());
        for s in &signals {
            columns.push(column(rows, s.name)?);
        }
        let est_len = layout.estimate.map_or(0, |e| e.len);
        self.trace = Trace {
            signals,
            columns,
            estimate: layout.estimate,
            estimate_rows: column(rows.saturating_mul(est_len), "estimate")?,
            every: self.every,
        };
        Ok(())
    }

    fn sample(
        &mut self,
        k: u64,
        loop_values: &[f64],
        control: &[f64],
        _faults: &ActiveFaults,
    ) -> Result<()> {
        if k % self.every != 0 {
            return Ok(());
        }
        // Signals of the controller (a sink not begun has none: nothing is kept).
        let n_signals = self.trace.signals.len().saturating_sub(loop_values.len());
        let values = loop_values.iter().chain(control.iter().take(n_signals));
        for (col, &v) in self.trace.columns.iter_mut().zip(values) {
            col.push(v);
        }
        if let Some(rest) = control.get(n_signals..) {
            self.trace.estimate_rows.extend_from_slice(rest);
        }
        Ok(())
    }
}
