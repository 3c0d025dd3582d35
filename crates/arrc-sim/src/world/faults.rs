//! Fault injection: encoder dropouts and glitches, a stuck sensor, a derated amplifier and
//! missed controller samples, scheduled by a scenario's `[[faults]]` list.
//!
//! Each fault acts on the samples `k` of its window, `round(t_s·fs) ≤ k < round(t_s·fs) +
//! round(duration_s·fs)` (integer sample indices, so a run is bit-identical whatever the
//! platform; `duration_s` must cover at least one sample; a window after the end of the run
//! does not act). Where the faults act in the loop of
//! [`crate::run::closed_loop`]:
//!
//! * **Reading faults** act on the encoder's count, *before* the velocity estimator, as on a real
//!   encoder pipeline: the estimator differences the faulty positions.
//!   * `sensor-stuck`: the count freezes at the one read at the window's first sample, so `y`
//!     repeats that value exactly and the velocity estimate falls to 0 once the window of `n`
//!     differences holds only frozen counts.
//!   * `encoder-glitch`: `offset_m` is added to the position reading. The estimator sees the jump:
//!     `v` is off by `offset_m/(n·Ts)` for the `n` samples whose window straddles each edge.
//!   * `encoder-dropout`: the reading is NaN, so `y` and `v` are NaN and the controller holds
//!     (`Status::HeldNonFinite`, `u = 0`). A backward difference over a missing count has no
//!     value either, so `v` stays NaN for the `n` (`sensors.velocity_window`) samples after the
//!     dropout: a dropout of `m` samples holds the controller for `m + n` samples.
//!
//!   Several reading faults at once compose in that order (stuck, then offset, then NaN).
//!   On system (1), which has no encoder (`y = x`, `v = 0`), they act on `y` (and a dropout
//!   makes `v` NaN as well).
//! * `missed-samples`: the controller is not stepped; the previous sample's output (all of its
//!   signals, `u` included) is held. The controller's own sample counter does not advance, so a
//!   repetitive controller's memory is shifted by the missed samples for the rest of the run, as
//!   on firmware that skips an interrupt.
//! * `actuator-limit`: the plant's input is clipped to `|u| ≤ u_max` V (on top of the plant's own
//!   saturation, so the tighter one wins); the controller's `u` (what the metrics use) is not
//!   changed, `u_applied` is.
//!
//! A run counts, per kind, the samples during which a fault of that kind was active
//! ([`FaultCounts`]); the log has a [`FAULT_TOPIC`](crate::FAULT_TOPIC) with the active faults
//! (see [`FAULT_SIGNALS`](crate::FAULT_SIGNALS)) when the scenario has any.

use serde::{Deserialize, Serialize};

/// Most faults one scenario may have: the loop checks every fault at every sample, so their
/// count multiplies the run's time (200 000 faults made 1 s of simulation take 17 s).
pub const MAX_FAULTS: usize = 1000;

use crate::error::Result;
use crate::world::ranges::{check, Range};

/// Reads a list of faults one by one, so that an error names the fault's index
/// (`faults[1]: unknown variant ...`, `faults[0]: invalid type ... in `t_s``); their count is
/// checked by [`Scenario::validate`](crate::Scenario::validate) (at most [`MAX_FAULTS`]).
pub(crate) fn deserialize_faults<'de, D>(
    deserializer: D,
) -> std::result::Result<Vec<Fault>, D::Error>
where
    D: serde::Deserializer<'de>,
{
    struct Faults;
    impl<'de> serde::de::Visitor<'de> for Faults {
        type Value = Vec<Fault>;

        fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
            f.write_str("a list of faults")
        }

        fn visit_seq<A: serde::de::SeqAccess<'de>>(
            self,
            mut seq: A,
        ) -> std::result::Result<Vec<Fault>, A::Error> {
            let mut faults = Vec::new();
            while let Some(value) = seq.next_element::<toml::Value>()? {
                let fault = Fault::deserialize(value.clone()).map_err(|e| {
                    // A type error (serde's "invalid type: ...") is about one of the fields.
                    let (field, e) = match field_error(&value) {
                        Some(found) if e.to_string().starts_with("invalid type") => found,
                        _ => (String::new(), e),
                    };
                    serde::de::Error::custom(format!(
                        "faults[{}]{field}: {}",
                        faults.len(),
                        crate::error::one_line(&e.to_string())
                    ))
                })?;
                faults.push(fault);
            }
            Ok(faults)
        }
    }
    deserializer.deserialize_seq(Faults)
}

/// The field of a fault table whose value is not a number, with its error (`.t_s`, "invalid
/// type: string ..."). Every field of every [`Fault`] but `kind` is an `f64`, and serde's
/// tagged enums lose the field's name in their type errors, so it is found here.
fn field_error(value: &toml::Value) -> Option<(String, toml::de::Error)> {
    value.as_table()?.iter().find_map(|(key, v)| {
        if key == "kind" {
            return None;
        }
        f64::deserialize(v.clone())
            .err()
            .map(|e| (format!(".{}", crate::printable(key)), e))
    })
}

/// One scheduled fault; TOML `[[faults]]` with `kind = "encoder-dropout" | "encoder-glitch" |
/// "sensor-stuck" | "actuator-limit" | "missed-samples"`, its window `t_s` and `duration_s`
/// (s) and the kind's own field.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum Fault {
    /// The position and velocity readings are NaN.
    EncoderDropout {
        /// Start, s.
        t_s: f64,
        /// Length, s.
        duration_s: f64,
    },
    /// The position reading is offset by `offset_m`.
    EncoderGlitch {
        /// Start, s.
        t_s: f64,
        /// Length, s.
        duration_s: f64,
        /// Offset added to the position reading, m.
        offset_m: f64,
    },
    /// The readings repeat the value read at `t_s`.
    SensorStuck {
        /// Start, s.
        t_s: f64,
        /// Length, s.
        duration_s: f64,
    },
    /// The amplifier saturates at `u_max` volts.
    ActuatorLimit {
        /// Start, s.
        t_s: f64,
        /// Length, s.
        duration_s: f64,
        /// Output limit of the amplifier during the window, V.
        u_max: f64,
    },
    /// The controller is not stepped and its output is held.
    MissedSamples {
        /// Start, s.
        t_s: f64,
        /// Length, s.
        duration_s: f64,
    },
}

/// The kinds of [`Fault`], in the order of [`FaultCounts`] and of the log's flags.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum FaultKind {
    /// [`Fault::EncoderDropout`].
    EncoderDropout,
    /// [`Fault::EncoderGlitch`].
    EncoderGlitch,
    /// [`Fault::SensorStuck`].
    SensorStuck,
    /// [`Fault::ActuatorLimit`].
    ActuatorLimit,
    /// [`Fault::MissedSamples`].
    MissedSamples,
}

impl FaultKind {
    /// Every kind.
    pub const ALL: [FaultKind; 5] = [
        FaultKind::EncoderDropout,
        FaultKind::EncoderGlitch,
        FaultKind::SensorStuck,
        FaultKind::ActuatorLimit,
        FaultKind::MissedSamples,
    ];

    /// The TOML `kind` (`encoder-dropout`, ...).
    pub fn name(self) -> &'static str {
        match self {
            FaultKind::EncoderDropout => "encoder-dropout",
            FaultKind::EncoderGlitch => "encoder-glitch",
            FaultKind::SensorStuck => "sensor-stuck",
            FaultKind::ActuatorLimit => "actuator-limit",
            FaultKind::MissedSamples => "missed-samples",
        }
    }
}

impl Fault {
    /// Its kind.
    pub fn kind(&self) -> FaultKind {
        match self {
            Fault::EncoderDropout { .. } => FaultKind::EncoderDropout,
            Fault::EncoderGlitch { .. } => FaultKind::EncoderGlitch,
            Fault::SensorStuck { .. } => FaultKind::SensorStuck,
            Fault::ActuatorLimit { .. } => FaultKind::ActuatorLimit,
            Fault::MissedSamples { .. } => FaultKind::MissedSamples,
        }
    }

    /// `(t_s, duration_s)`.
    pub fn window(&self) -> (f64, f64) {
        match *self {
            Fault::EncoderDropout { t_s, duration_s }
            | Fault::EncoderGlitch {
                t_s, duration_s, ..
            }
            | Fault::SensorStuck { t_s, duration_s }
            | Fault::ActuatorLimit {
                t_s, duration_s, ..
            }
            | Fault::MissedSamples { t_s, duration_s } => (t_s, duration_s),
        }
    }

    /// The samples `[first, end)` it covers at `sample_rate_hz` (see the module docs).
    pub fn samples(&self, sample_rate_hz: f64) -> (u64, u64) {
        let (t, d) = self.window();
        let first = (t * sample_rate_hz).round().max(0.0) as u64;
        let len = (d * sample_rate_hz).round().max(0.0) as u64;
        (first, first.saturating_add(len))
    }

    /// Checks it for a run at `sample_rate_hz`; `prefix` is its path (`faults[1]`).
    pub fn validate(&self, prefix: &str, sample_rate_hz: f64) -> Result<()> {
        let (t, d) = self.window();
        // A window past the end of the run is allowed (it does not act, its count stays 0), so
        // that a faulty preset can be run shorter (`--duration`, Python's `duration=`).
        check(&format!("{prefix}.t_s"), t, Range::closed(0.0, 1e7, "s"))?;
        check(
            &format!("{prefix}.duration_s"),
            d,
            Range::closed(
                0.5 / sample_rate_hz,
                1e7,
                "s (at least one sample: 0.5/sample_rate_hz)",
            ),
        )?;
        match *self {
            Fault::EncoderGlitch { offset_m, .. } => check(
                &format!("{prefix}.offset_m"),
                offset_m,
                Range::closed(-1e4, 1e4, "m"),
            ),
            Fault::ActuatorLimit { u_max, .. } => check(
                &format!("{prefix}.u_max"),
                u_max,
                Range::closed(0.0, 1e3, "V"),
            ),
            _ => Ok(()),
        }
    }
}

/// Samples affected by each kind of fault in one run (a sample counts once per kind, however
/// many faults of that kind overlap on it).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct FaultCounts {
    /// Samples with an `encoder-dropout`.
    pub encoder_dropout: u64,
    /// Samples with an `encoder-glitch`.
    pub encoder_glitch: u64,
    /// Samples with a `sensor-stuck`.
    pub sensor_stuck: u64,
    /// Samples with an `actuator-limit`.
    pub actuator_limit: u64,
    /// Samples with `missed-samples` (the controller was not stepped).
    pub missed_samples: u64,
}

impl FaultCounts {
    /// The count of `kind`.
    pub fn get(&self, kind: FaultKind) -> u64 {
        match kind {
            FaultKind::EncoderDropout => self.encoder_dropout,
            FaultKind::EncoderGlitch => self.encoder_glitch,
            FaultKind::SensorStuck => self.sensor_stuck,
            FaultKind::ActuatorLimit => self.actuator_limit,
            FaultKind::MissedSamples => self.missed_samples,
        }
    }

    /// Samples with at least one fault of some kind, summed over the kinds.
    pub fn total(&self) -> u64 {
        FaultKind::ALL.iter().map(|&k| self.get(k)).sum()
    }

    fn add(&mut self, a: &ActiveFaults) {
        self.encoder_dropout += u64::from(a.dropout);
        self.encoder_glitch += u64::from(a.glitch);
        self.sensor_stuck += u64::from(a.stuck);
        self.actuator_limit += u64::from(a.u_max.is_some());
        self.missed_samples += u64::from(a.missed);
    }
}

/// The faults active at one sample.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ActiveFaults {
    /// An `encoder-dropout` is active.
    pub dropout: bool,
    /// An `encoder-glitch` is active.
    pub glitch: bool,
    /// Sum of the active glitches' offsets, m.
    pub offset_m: f64,
    /// A `sensor-stuck` is active.
    pub stuck: bool,
    /// The tightest active `actuator-limit`, V.
    pub u_max: Option<f64>,
    /// `missed-samples` is active.
    pub missed: bool,
}

impl ActiveFaults {
    /// Whether any fault is active.
    pub fn any(&self) -> bool {
        self.dropout || self.glitch || self.stuck || self.u_max.is_some() || self.missed
    }

    /// The values of [`FAULT_SIGNALS`](crate::FAULT_SIGNALS): the five flags (0 or 1), the
    /// offset (m) and the limit (V, 0 when none).
    pub fn values(&self) -> [f64; 7] {
        let f = |b: bool| if b { 1.0 } else { 0.0 };
        [
            f(self.dropout),
            f(self.glitch),
            f(self.stuck),
            f(self.u_max.is_some()),
            f(self.missed),
            self.offset_m,
            self.u_max.unwrap_or(0.0),
        ]
    }
}

/// A scenario's faults as sample windows, queried once per sample (no allocation per sample).
#[derive(Debug, Clone, Default)]
pub struct FaultSchedule {
    windows: Vec<(u64, u64, Fault)>,
    counts: FaultCounts,
}

impl FaultSchedule {
    /// The schedule of `faults` at `sample_rate_hz`.
    pub fn new(faults: &[Fault], sample_rate_hz: f64) -> Self {
        Self {
            windows: faults
                .iter()
                .map(|f| {
                    let (a, b) = f.samples(sample_rate_hz);
                    (a, b, *f)
                })
                .collect(),
            counts: FaultCounts::default(),
        }
    }

    /// Whether there is no fault at all.
    pub fn is_empty(&self) -> bool {
        self.windows.is_empty()
    }

    /// The faults active at sample `k` (counted: call once per sample).
    pub fn at(&mut self, k: u64) -> ActiveFaults {
        let mut a = ActiveFaults::default();
        for &(first, end, f) in &self.windows {
            if k < first || k >= end {
                continue;
            }
            match f {
                Fault::EncoderDropout { .. } => a.dropout = true,
                Fault::EncoderGlitch { offset_m, .. } => {
                    a.glitch = true;
                    a.offset_m += offset_m;
                }
                Fault::SensorStuck { .. } => a.stuck = true,
                Fault::ActuatorLimit { u_max, .. } => {
                    a.u_max = Some(a.u_max.map_or(u_max, |m: f64| m.min(u_max)));
                }
                Fault::MissedSamples { .. } => a.missed = true,
            }
        }
        self.counts.add(&a);
        a
    }

    /// The samples counted so far.
    pub fn counts(&self) -> FaultCounts {
        self.counts
    }
}
