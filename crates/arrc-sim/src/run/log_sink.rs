//! The MCAP log of a run as a [`Sink`]: protobuf topics whose fields are the signal table's.
//!
//! * [`LOOP_TOPIC`] (`arrc.Loop`), one message per logged sample: every signal of
//!   [`LOOP_SIGNALS`] except `t` (the message's log time), then the controller's own signals
//!   (`u` first) and its estimate as a repeated field (`theta_hat`, `phi_hat`), with the
//!   controller's names and units. One message rather than a topic each for the loop and the
//!   controller: a message's record header (31 B) and message-index entry (16 B) are paid
//!   once a sample, not twice (178.5 → 155.7 B/sample by default, see `benches/README.md`).
//! * [`FAULT_TOPIC`] (`arrc.Fault`, only when the scenario has faults): the active faults
//!   ([`FAULT_SIGNALS`]), at changes only.
//!
//! Messages are stamped with simulated time (`log_time = publish_time = round(k·1e9/fs)` ns);
//! `every` > 1 logs samples 0, every, 2·every, ... A metadata record `"arrc"` holds the scenario
//! (TOML), the controller, its parameters (JSON), the seed, the sample rate and this crate's
//! version. The log is written to a temporary file beside the target and only persisted by
//! [`LogSink::finish`]; a failed write stops the log (the run goes on, so its metrics are not
//! lost) and is returned by `finish`.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use crate::error::{Result, SimError};
use crate::run::sink::{Layout, Sink};
use crate::signals::{
    Signal, FAULT_MESSAGE, FAULT_SIGNALS, FAULT_TOPIC, LOOP_MESSAGE, LOOP_SIGNALS, LOOP_TOPIC,
};
use crate::world::faults::ActiveFaults;
use arrc_mcap::{FieldShape, FieldSpec, LogWriter, TopicSpec, WriteOptions};

/// Name of the metadata record of a run's log (the one [`LogWriter`] writes).
pub use arrc_mcap::METADATA_NAME;

/// The Header's `library` of a run's log unless the caller gives one
/// ([`WriteOptions::library`]).
pub const LIBRARY: &str = concat!("arrc-sim/", env!("CARGO_PKG_VERSION"));

/// How a run is logged.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct LogOptions {
    /// Log every n-th sample (0 and 1: every sample).
    pub every: u64,
    /// Compression, precision and protected paths.
    pub write: WriteOptions,
}

/// A run's MCAP log, written as the samples come.
#[derive(Debug)]
pub struct LogSink {
    path: PathBuf,
    options: LogOptions,
    writer: Option<LogWriter>,
    error: Option<SimError>,
    rate: f64,
    control_width: usize,
    /// Whether the scenario has faults (else no fault topic), and the state last logged.
    has_faults: bool,
    last_faults: Option<ActiveFaults>,
}

fn field(s: &Signal) -> FieldSpec {
    FieldSpec {
        name: s.name.to_string(),
        unit: s.unit.to_string(),
        description: s.description.to_string(),
        shape: FieldShape::Scalar,
    }
}

/// The topics of a run's log for a controller with `layout`'s signals: [`LOOP_TOPIC`] (the
/// loop's signals without `t`, the controller's signals, its estimate), and [`FAULT_TOPIC`] when
/// the scenario has faults.
pub fn log_topics(layout: &Layout<'_>) -> Vec<TopicSpec> {
    let mut fields: Vec<FieldSpec> = LOOP_SIGNALS
        .iter()
        .skip(1)
        .chain(layout.signals)
        .map(field)
        .collect();
    if let Some(e) = layout.estimate {
        fields.push(FieldSpec {
            name: e.name.to_string(),
            unit: e.unit.to_string(),
            description: e.description.to_string(),
            shape: FieldShape::Vector(e.len),
        });
    }
    let mut topics = vec![TopicSpec {
        topic: LOOP_TOPIC.to_string(),
        message: LOOP_MESSAGE.to_string(),
        fields,
    }];
    if !layout.scenario.faults.is_empty() {
        topics.push(TopicSpec {
            topic: FAULT_TOPIC.to_string(),
            message: FAULT_MESSAGE.to_string(),
            fields: FAULT_SIGNALS.iter().map(field).collect(),
        });
    }
    topics
}

/// Log time in ns of sample `k` at `rate` Hz: `round(k·1e9/rate)`, in integer arithmetic when
/// the rate is a whole number of hertz (no drift over long runs).
pub fn sample_time_ns(k: u64, rate: f64) -> u64 {
    if rate.fract() == 0.0 && rate >= 1.0 && rate <= u64::MAX as f64 {
        let r = rate as u128;
        let ns = (u128::from(k) * 1_000_000_000 + r / 2) / r;
        u64::try_from(ns).unwrap_or(u64::MAX)
    } else {
        (k as f64 * 1e9 / rate).round() as u64
    }
}

impl LogSink {
    /// A log to be written at `path` (created when the run begins, before its first sample).
    pub fn new(path: impl AsRef<Path>, mut options: LogOptions) -> Self {
        // 0 and 1 both mean every sample.
        options.every = options.every.max(1);
        options
            .write
            .library
            .get_or_insert_with(|| LIBRARY.to_string());
        Self {
            path: path.as_ref().to_path_buf(),
            options,
            writer: None,
            error: None,
            rate: 1.0,
            control_width: 0,
            has_faults: false,
            last_faults: None,
        }
    }

    /// The target path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Completes the log (atomically, see the module docs) and returns its path; the first
    /// write error of the run, if there was one (the temporary file is then removed).
    pub fn finish(mut self) -> Result<PathBuf> {
        if let Some(e) = self.error.take() {
            return Err(e);
        }
        match self.writer.take() {
            Some(w) => Ok(w.finish()?),
            None => Err(SimError::Inconsistent {
                field: "log".into(),
                reason: format!(
                    "the run never started, nothing written to {}",
                    self.path.display()
                ),
            }),
        }
    }

    /// The fault topic at sample `k`, from the loop's fault state `now`.
    fn log_faults(&mut self, k: u64, now: ActiveFaults) {
        if !self.has_faults {
            return;
        }
        let last = self.last_faults.replace(now);
        if last == Some(now) {
            return;
        }
        let Some(w) = self.writer.as_mut() else {
            return;
        };
        let mut r = Ok(());
        if let (Some(old), Some(prev)) = (last, k.checked_sub(1)) {
            r = w.write(1, sample_time_ns(prev, self.rate), &old.values());
        }
        let r = r.and_then(|()| w.write(1, sample_time_ns(k, self.rate), &now.values()));
        if let Err(e) = r {
            self.fail(e.into());
        }
    }

    fn fail(&mut self, e: SimError) {
        // Dropping the writer removes its temporary file.
        self.writer = None;
        if self.error.is_none() {
            self.error = Some(e);
        }
    }
}

impl Sink for LogSink {
    fn begin(&mut self, layout: &Layout<'_>) -> Result<()> {
        let s = layout.scenario;
        let metadata = BTreeMap::from([
            ("scenario".to_string(), s.to_toml_string()?),
            (
                "controller".to_string(),
                layout.controller.name().to_string(),
            ),
            (
                "controller_params".to_string(),
                layout.controller_params.to_string(),
            ),
            ("seed".to_string(), s.seed.to_string()),
            ("sample_rate_hz".to_string(), s.sample_rate_hz.to_string()),
            ("version".to_string(), env!("CARGO_PKG_VERSION").to_string()),
        ]);
        self.rate = s.sample_rate_hz;
        self.has_faults = !s.faults.is_empty();
        self.last_faults = None;
        self.control_width = layout.signals.len() + layout.estimate.map_or(0, |e| e.len);
        self.writer = Some(LogWriter::create(
            &self.path,
            &log_topics(layout),
            &metadata,
            &self.options.write,
        )?);
        Ok(())
    }

    fn sample(
        &mut self,
        k: u64,
        loop_values: &[f64],
        control: &[f64],
        faults: &ActiveFaults,
    ) -> Result<()> {
        self.log_faults(k, *faults);
        if k % self.options.every != 0 {
            return Ok(());
        }
        let Some(w) = self.writer.as_mut() else {
            return Ok(());
        };
        let time = sample_time_ns(k, self.rate);
        // One `/loop` message: the loop's values without `t` (the log time), then the
        // controller's; written from both slices, no per-sample copy.
        let control = control.get(..self.control_width).unwrap_or(control);
        let r = w.write_parts(0, time, &[loop_values.get(1..).unwrap_or(&[]), control]);
        if let Err(e) = r {
            self.fail(e.into());
        }
        Ok(())
    }
}

impl crate::run::closed_loop::RunResult {
    /// Writes the run's kept trace as its MCAP log at `path` (the file `arrc-sim run --out`
    /// writes when the trace holds every sample; every n-th sample when it holds those).
    pub fn write_mcap(&self, path: impl AsRef<Path>, options: &WriteOptions) -> Result<PathBuf> {
        let (signals, estimate) = self.control_layout();
        let controller_params = self.controller.params_json()?;
        let layout = Layout {
            scenario: &self.scenario,
            controller: self.controller.as_ref(),
            controller_params: &controller_params,
            signals,
            estimate,
            samples: self.samples,
        };
        let mut sink = LogSink::new(
            path,
            LogOptions {
                every: 1,
                write: options.clone(),
            },
        );
        self.trace.replay(&mut sink, &layout)?;
        sink.finish()
    }
}
