//! The MCAP log of a run as a [`Sink`] (one axis) or an [`XySink`] (an X-Y run): protobuf
//! topics whose fields are the signal tables'.
//!
//! Each axis is logged the same way, by one [`AxisTopics`]:
//!
//! * [`LOOP_TOPIC`] (`arrc.Loop`), one message per logged sample: every signal of
//!   [`LOOP_SIGNALS`] except `t` (the message's log time), then the controller's own signals
//!   (`u` first) and its estimate as a repeated field (`theta_hat`, `phi_hat`), with the
//!   controller's names and units. One message rather than a topic each for the loop and the
//!   controller: a message's record header (31 B) and message-index entry (16 B) are paid
//!   once a sample, not twice (178.5 → 155.7 B/sample by default, see `benches/README.md`).
//! * [`FAULT_TOPIC`] (`arrc.Fault`, only when the axis has faults): the active faults
//!   ([`FAULT_SIGNALS`]), at changes only.
//!
//! A single-axis run ([`LogSink`]) has these two topics. An X-Y run ([`XyLogSink`]) has them
//! for each axis under the axis's name ([`axis_topic`]: `/x/loop` (`arrc.x.Loop`), `/x/fault`,
//! `/y/loop`, `/y/fault`), then [`CONTOUR_TOPIC`] (`arrc.Contour`): [`CONTOUR_SIGNALS`] without
//! `t`, the tool's true and desired positions in one message (Foxglove plots the path as
//! `/contour.y_tool` against `/contour.x_tool`) and the contour error.
//!
//! Messages are stamped with simulated time (`log_time = publish_time = round(k·1e9/fs)` ns);
//! `every` > 1 logs samples 0, every, 2·every, ... (the fault topics are written at their
//! changes whatever `every`). A metadata record `"arrc"` holds the scenario (TOML), the
//! controller, its parameters (JSON), the seed, the sample rate and this crate's version; an
//! X-Y log has `stage = "xy"`, the X-Y scenario, `controller` as `arrc-sim run` names it
//! (`arrc-q`, `pid-cc`, `arc/pid`), and `controller_x`, `controller_params_x`,
//! `controller_y`, `controller_params_y`, `cross_coupled` ([`XY_STAGE`]). The log is written to a
//! temporary file beside the target and only persisted by [`LogSink::finish`] /
//! [`XyLogSink::finish`]; a failed write stops the log (the run goes on, so its metrics are not
//! lost) and is returned by `finish`.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use crate::error::{Result, SimError};
use crate::run::sink::{AxisSample, Layout, Sink, XyLayout, XySink};
use crate::run::xy_loop::XyRunResult;
use crate::scenario::AxisName;
use crate::signals::{
    axis_message, axis_topic, Signal, CONTOUR_MESSAGE, CONTOUR_SIGNALS, CONTOUR_TOPIC,
    FAULT_MESSAGE, FAULT_SIGNALS, FAULT_TOPIC, LOOP_MESSAGE, LOOP_SIGNALS, LOOP_TOPIC,
};
use crate::world::faults::{ActiveFaults, FaultSchedule};
use arrc_mcap::{FieldShape, FieldSpec, LogWriter, TopicSpec, WriteOptions};

/// Name of the metadata record of a run's log (the one [`LogWriter`] writes).
pub use arrc_mcap::METADATA_NAME;

/// The Header's `library` of a run's log unless the caller gives one
/// ([`WriteOptions::library`]).
pub const LIBRARY: &str = concat!("arrc-sim/", env!("CARGO_PKG_VERSION"));

/// The metadata value `stage` of an X-Y run's log (a single-axis log has no `stage`).
pub const XY_STAGE: &str = "xy";

/// How a run is logged.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct LogOptions {
    /// Log every n-th sample (0 and 1: every sample).
    pub every: u64,
    /// Compression, precision and protected paths.
    pub write: WriteOptions,
}

fn field(s: &Signal) -> FieldSpec {
    FieldSpec {
        name: s.name.to_string(),
        unit: s.unit.to_string(),
        description: s.description.to_string(),
        shape: FieldShape::Scalar,
    }
}

/// The topic `topic` (message `message`) of one axis: as it is for a single axis, under the
/// axis's name for an X-Y run.
fn named(axis: Option<AxisName>, topic: &str, message: &str, fields: Vec<FieldSpec>) -> TopicSpec {
    let (topic, message) = match axis {
        None => (topic.to_string(), message.to_string()),
        Some(a) => (axis_topic(a.name(), topic), axis_message(a.name(), message)),
    };
    TopicSpec {
        topic,
        message,
        fields,
    }
}

/// The topics of one axis (`axis`: `None` for a single-axis run) for a controller with
/// `layout`'s signals: [`LOOP_TOPIC`] (the loop's signals without `t`, the controller's
/// signals, its estimate), and [`FAULT_TOPIC`] when the axis has faults.
fn axis_topics(layout: &Layout<'_>, axis: Option<AxisName>) -> Vec<TopicSpec> {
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
    let mut topics = vec![named(axis, LOOP_TOPIC, LOOP_MESSAGE, fields)];
    if !layout.scenario.faults.is_empty() {
        let fields = FAULT_SIGNALS.iter().map(field).collect();
        topics.push(named(axis, FAULT_TOPIC, FAULT_MESSAGE, fields));
    }
    topics
}

/// The topics of a single-axis run's log for a controller with `layout`'s signals:
/// [`LOOP_TOPIC`] (the loop's signals without `t`, the controller's signals, its estimate), and
/// [`FAULT_TOPIC`] when the scenario has faults.
pub fn log_topics(layout: &Layout<'_>) -> Vec<TopicSpec> {
    axis_topics(layout, None)
}

/// The topics of an X-Y run's log: the X axis's, the Y axis's (as [`log_topics`], under the
/// axis's name), then [`CONTOUR_TOPIC`].
pub fn xy_log_topics(layout: &XyLayout<'_>) -> Vec<TopicSpec> {
    let mut topics: Vec<TopicSpec> = layout
        .axes
        .iter()
        .zip(AxisName::BOTH)
        .flat_map(|(l, a)| axis_topics(l, Some(a)))
        .collect();
    topics.push(TopicSpec {
        topic: CONTOUR_TOPIC.to_string(),
        message: CONTOUR_MESSAGE.to_string(),
        fields: CONTOUR_SIGNALS.iter().skip(1).map(field).collect(),
    });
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

/// The file of a log: its writer (from the run's start), the sample rate and the run's first
/// write error; shared by every topic of the log.
#[derive(Debug)]
struct LogFile {
    path: PathBuf,
    options: LogOptions,
    writer: Option<LogWriter>,
    error: Option<SimError>,
    rate: f64,
}

impl LogFile {
    fn new(path: &Path, mut options: LogOptions) -> Self {
        // 0 and 1 both mean every sample.
        options.every = options.every.max(1);
        options
            .write
            .library
            .get_or_insert_with(|| LIBRARY.to_string());
        Self {
            path: path.to_path_buf(),
            options,
            writer: None,
            error: None,
            rate: 1.0,
        }
    }

    /// Creates the (temporary) file with `topics` and the metadata record.
    fn create(
        &mut self,
        topics: &[TopicSpec],
        metadata: &BTreeMap<String, String>,
        rate: f64,
    ) -> Result<()> {
        self.rate = rate;
        self.writer = Some(LogWriter::create(
            &self.path,
            topics,
            metadata,
            &self.options.write,
        )?);
        Ok(())
    }

    /// Whether sample `k` is logged (every `every`-th).
    fn logs(&self, k: u64) -> bool {
        k % self.options.every == 0
    }

    /// One message of `parts` on topic number `topic`, stamped with sample `k`'s time.
    fn write(&mut self, topic: usize, k: u64, parts: &[&[f64]]) {
        let Some(w) = self.writer.as_mut() else {
            return;
        };
        if let Err(e) = w.write_parts(topic, sample_time_ns(k, self.rate), parts) {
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

    fn finish(mut self) -> Result<PathBuf> {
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
}

/// One axis's topics in a log ([`axis_topics`]): where they are in the log and the axis's
/// fault state last logged.
#[derive(Debug, Default)]
struct AxisTopics {
    /// Topic number of the axis's [`LOOP_TOPIC`].
    loop_topic: usize,
    /// Topic number of its [`FAULT_TOPIC`], when it has faults.
    fault_topic: Option<usize>,
    last_faults: Option<ActiveFaults>,
    /// Values of the controller a message holds (its signals and estimate).
    control_width: usize,
}

impl AxisTopics {
    /// The axis of `layout` whose topics start at topic number `first`.
    fn new(layout: &Layout<'_>, first: usize) -> Self {
        Self {
            loop_topic: first,
            fault_topic: (!layout.scenario.faults.is_empty()).then_some(first + 1),
            last_faults: None,
            control_width: layout.signals.len() + layout.estimate.map_or(0, |e| e.len),
        }
    }

    /// Number of topics of the axis.
    fn topics(&self) -> usize {
        1 + usize::from(self.fault_topic.is_some())
    }

    /// The fault topic at sample `k`, from the loop's fault state `now`: at sample 0 and at
    /// each change, the old state at `t_{k−1}` and the new one at `t_k`.
    fn log_faults(&mut self, file: &mut LogFile, k: u64, now: ActiveFaults) {
        let Some(topic) = self.fault_topic else {
            return;
        };
        let last = self.last_faults.replace(now);
        if last == Some(now) {
            return;
        }
        if let (Some(old), Some(prev)) = (last, k.checked_sub(1)) {
            file.write(topic, prev, &[&old.values()]);
        }
        file.write(topic, k, &[&now.values()]);
    }

    /// Sample `k` of the axis: its faults, then (when `k` is logged) its loop message.
    fn sample(&mut self, file: &mut LogFile, k: u64, s: AxisSample<'_>) {
        self.log_faults(file, k, *s.faults);
        if !file.logs(k) {
            return;
        }
        // One message: the loop's values without `t` (the log time), then the controller's;
        // written from both slices, no per-sample copy.
        let control = s.control.get(..self.control_width).unwrap_or(s.control);
        let loop_values = s.loop_values.get(1..).unwrap_or(&[]);
        file.write(self.loop_topic, k, &[loop_values, control]);
    }
}

/// The metadata every run's log has: the scenario (TOML), the seed, the sample rate and this
/// crate's version, with `entries` (the controller's).
fn metadata(
    scenario_toml: String,
    seed: u64,
    rate: f64,
    entries: impl IntoIterator<Item = (&'static str, String)>,
) -> BTreeMap<String, String> {
    let mut m = BTreeMap::from([
        ("scenario".to_string(), scenario_toml),
        ("seed".to_string(), seed.to_string()),
        ("sample_rate_hz".to_string(), rate.to_string()),
        ("version".to_string(), env!("CARGO_PKG_VERSION").to_string()),
    ]);
    m.extend(entries.into_iter().map(|(k, v)| (k.to_string(), v)));
    m
}

/// A single-axis run's MCAP log, written as the samples come (see the module docs).
#[derive(Debug)]
pub struct LogSink {
    file: LogFile,
    axis: AxisTopics,
}

impl LogSink {
    /// A log to be written at `path` (created when the run begins, before its first sample).
    pub fn new(path: impl AsRef<Path>, options: LogOptions) -> Self {
        Self {
            file: LogFile::new(path.as_ref(), options),
            axis: AxisTopics::default(),
        }
    }

    /// The target path.
    pub fn path(&self) -> &Path {
        &self.file.path
    }

    /// Completes the log (atomically, see the module docs) and returns its path; the first
    /// write error of the run, if there was one (the temporary file is then removed).
    pub fn finish(self) -> Result<PathBuf> {
        self.file.finish()
    }
}

impl Sink for LogSink {
    fn begin(&mut self, layout: &Layout<'_>) -> Result<()> {
        let s = layout.scenario;
        let metadata = metadata(
            s.to_toml_string()?,
            s.seed,
            s.sample_rate_hz,
            [
                ("controller", layout.controller.name().to_string()),
                ("controller_params", layout.controller_params.to_string()),
            ],
        );
        self.axis = AxisTopics::new(layout, 0);
        self.file
            .create(&log_topics(layout), &metadata, s.sample_rate_hz)
    }

    fn sample(
        &mut self,
        k: u64,
        loop_values: &[f64],
        control: &[f64],
        faults: &ActiveFaults,
    ) -> Result<()> {
        let s = AxisSample {
            loop_values,
            control,
            faults,
        };
        self.axis.sample(&mut self.file, k, s);
        Ok(())
    }
}

/// An X-Y run's MCAP log, written as the samples come: each axis's topics under its name, and
/// the contour (see the module docs).
#[derive(Debug)]
pub struct XyLogSink {
    file: LogFile,
    axes: [AxisTopics; 2],
    contour_topic: usize,
}

impl XyLogSink {
    /// A log to be written at `path` (created when the run begins, before its first sample).
    pub fn new(path: impl AsRef<Path>, options: LogOptions) -> Self {
        Self {
            file: LogFile::new(path.as_ref(), options),
            axes: Default::default(),
            contour_topic: 0,
        }
    }

    /// The target path.
    pub fn path(&self) -> &Path {
        &self.file.path
    }

    /// Completes the log (atomically) and returns its path; the first write error of the run,
    /// if there was one (the temporary file is then removed).
    pub fn finish(self) -> Result<PathBuf> {
        self.file.finish()
    }
}

impl From<LogSink> for XyLogSink {
    /// The same file and options, for an X-Y run (a sink is only given its layout, and its
    /// file created, when the run begins).
    fn from(sink: LogSink) -> Self {
        Self {
            file: sink.file,
            axes: Default::default(),
            contour_topic: 0,
        }
    }
}

impl XySink for XyLogSink {
    fn begin(&mut self, layout: &XyLayout<'_>) -> Result<()> {
        let s = layout.scenario;
        let [lx, ly] = &layout.axes;
        let metadata = metadata(
            s.to_toml_string()?,
            s.seed,
            s.sample_rate_hz,
            [
                ("stage", XY_STAGE.to_string()),
                ("controller", layout.controllers.to_string()),
                ("controller_x", lx.controller.name().to_string()),
                ("controller_params_x", lx.controller_params.to_string()),
                ("controller_y", ly.controller.name().to_string()),
                ("controller_params_y", ly.controller_params.to_string()),
                (
                    "cross_coupled",
                    layout.controllers.cross_coupled.to_string(),
                ),
            ],
        );
        let x = AxisTopics::new(lx, 0);
        let y = AxisTopics::new(ly, x.topics());
        self.contour_topic = x.topics() + y.topics();
        self.axes = [x, y];
        self.file
            .create(&xy_log_topics(layout), &metadata, s.sample_rate_hz)
    }

    fn sample(&mut self, k: u64, axes: [AxisSample<'_>; 2], contour: &[f64]) -> Result<()> {
        for (topics, s) in self.axes.iter_mut().zip(axes) {
            topics.sample(&mut self.file, k, s);
        }
        if self.file.logs(k) {
            let values = contour.get(1..).unwrap_or(&[]);
            self.file.write(self.contour_topic, k, &[values]);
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

impl XyRunResult {
    /// Writes the run's kept traces (both axes and the contour) as its MCAP log at `path`: the
    /// file `arrc-sim run --out` writes for an X-Y scenario when the traces hold every sample
    /// (every n-th sample when they hold those). An error when the run kept no trace.
    pub fn write_mcap(&self, path: impl AsRef<Path>, options: &WriteOptions) -> Result<PathBuf> {
        let rows = self.x.trace.len();
        let every = self.x.trace.every();
        let consistent = self.y.trace.len() == rows
            && self.contour_trace.len() == CONTOUR_SIGNALS.len()
            && self.contour_trace.iter().all(|c| c.len() == rows);
        if rows == 0 || !consistent {
            return Err(SimError::Inconsistent {
                field: "trace".into(),
                reason: "the run kept no trace of every axis and the contour: run it with a \
                         trace (XyRecording::trace_every) to write its log"
                    .into(),
            });
        }
        let scenarios = [
            self.scenario.axis(AxisName::X),
            self.scenario.axis(AxisName::Y),
        ];
        let params = [
            self.x.settings.to_json()?.to_string(),
            self.y.settings.to_json()?.to_string(),
        ];
        let [ax, ay] = [&self.x, &self.y];
        let layout = |a: &'_ crate::run::xy_loop::XyAxisResult, i: usize| Layout {
            scenario: &scenarios[i],
            controller: a.settings.kind().into(),
            controller_params: &params[i],
            signals: a.signals,
            estimate: a.estimate,
            samples: self.samples,
        };
        let layout = XyLayout {
            scenario: &self.scenario,
            controllers: self.controllers,
            axes: [layout(ax, 0), layout(ay, 1)],
        };
        let mut sink = XyLogSink::new(
            path,
            LogOptions {
                every: 1,
                write: options.clone(),
            },
        );
        sink.begin(&layout)?;
        // The traces keep no fault state: the schedules are the loop's, so the states agree.
        let mut schedules = scenarios
            .each_ref()
            .map(|s| FaultSchedule::new(&s.faults, s.sample_rate_hz));
        let mut rows_of = [ax.trace.row_buffers(), ay.trace.row_buffers()];
        let mut contour = [0.0_f64; CONTOUR_SIGNALS.len()];
        for row in 0..rows {
            let k = row as u64 * every;
            for (a, (lv, control)) in [ax, ay].iter().zip(rows_of.iter_mut()) {
                a.trace.row_into(row, lv, control);
            }
            for (v, col) in contour.iter_mut().zip(&self.contour_trace) {
                *v = col.get(row).copied().unwrap_or(f64::NAN);
            }
            let faults = schedules.each_mut().map(|s| {
                if s.is_empty() {
                    ActiveFaults::default()
                } else {
                    s.at(k)
                }
            });
            let [(lx, cx), (ly, cy)] = &rows_of;
            let axes = [
                AxisSample {
                    loop_values: lx,
                    control: cx,
                    faults: &faults[0],
                },
                AxisSample {
                    loop_values: ly,
                    control: cy,
                    faults: &faults[1],
                },
            ];
            sink.sample(k, axes, &contour)?;
        }
        sink.end()?;
        sink.finish()
    }
}
