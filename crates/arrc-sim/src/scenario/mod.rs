//! Scenarios: everything a run needs except the controller, as presets (docs/model.md
//! § Scenarios) or loaded from a TOML file.
//!
//! A scenario file is refused before any run if it does not parse (unknown field, unknown
//! `kind`, wrong type: serde's message names the field and lists the allowed values) or if
//! [`Scenario::validate`] finds a value out of range (the message names the field, e.g.
//! `plant.mass`, and the allowed range). See `examples/scenarios/tracking.toml` for the format.
//!
//! Sample times are `t_k = k / sample_rate_hz` ([`Scenario::time`]), computed from the integer
//! sample index so that long runs do not drift and a step at `t = 4.0` lands on sample 40 000.

pub(crate) mod overrides;
pub(crate) mod profile;
pub(crate) mod xy;

pub use overrides::*;
pub use profile::*;
pub use xy::*;

use std::collections::BTreeMap;
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::controllers::{ControllerKind, Controllers};
use crate::error::{positive, ParseDetail, Result, SimError};
use crate::world::disturbance::{Disturbance, DisturbanceSet};
use crate::world::faults::{Fault, MAX_FAULTS};
use crate::world::first_order::{FirstOrderParams, FirstOrderPlant};
use crate::world::plant::{Plant, PlantParams};
use crate::world::reference::Reference;
use crate::world::sensors::{SensorParams, Sensors};
use crate::world::system::System;

/// Largest number of samples a scenario may ask for (`duration_s · sample_rate_hz`): 10¹⁰
/// (about 11.6 days at 10 kHz). A run streams its samples, so its memory does not depend on its
/// length; a run that keeps a trace in memory is limited further by
/// [`MAX_TRACE_SAMPLES`](crate::MAX_TRACE_SAMPLES).
pub const MAX_SAMPLES: f64 = 1e10;

/// The scenario's `[controller.<name>]` tables, as written (sparse: a missing field is the
/// default of the controller's arrc-core parameter struct), before they are read into
/// [`Controllers`].
pub type ControllerTables = BTreeMap<ControllerKind, toml::Table>;

/// What a scenario document says about its controllers: its system and its
/// `[controller.<name>]` tables. Read beside [`Scenario`]'s own fields, because which settings
/// type a table is read into depends on the system.
#[derive(Deserialize)]
struct WrittenControllers {
    #[serde(default)]
    system: System,
    #[serde(default)]
    controller: ControllerTables,
}

/// The `controller` field as [`Scenario`]'s derived `Deserialize` sees it: left empty, for
/// [`Scenario::from_table`] (and the text and file readers) to read with the system known.
fn read_later<'de, D: serde::Deserializer<'de>>(
    d: D,
) -> std::result::Result<Controllers, D::Error> {
    serde::de::IgnoredAny::deserialize(d)?;
    Ok(Controllers::default())
}

fn default_sample_rate() -> f64 {
    10_000.0
}

/// One simulation scenario (docs/model.md § Scenarios).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Short name (the preset's name for presets).
    pub name: String,
    /// One-line description.
    #[serde(default)]
    pub description: String,
    /// Which plant: `"motor"` (default) or `"first-order"`.
    #[serde(default)]
    pub system: System,
    /// Simulated duration, s (> 0).
    pub duration_s: f64,
    /// Sample rate of the controller, sensors and log, Hz (> 0, default 10 000).
    #[serde(default = "default_sample_rate")]
    pub sample_rate_hz: f64,
    /// Seed of every noise source (default 0). TOML integers are signed: at most 2⁶³ − 1.
    #[serde(default)]
    pub seed: u64,
    /// Period used by the metrics, s; when omitted, the reference's period (required when the
    /// reference is constant: for regulation it is the disturbance's period, 0.01 s).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub period_s: Option<f64>,
    /// The desired trajectory.
    pub reference: Reference,
    /// Disturbances, summed (default none).
    #[serde(default)]
    pub disturbances: Vec<Disturbance>,
    /// Motor parameters (used when `system = "motor"`).
    #[serde(default)]
    pub plant: PlantParams,
    /// First-order system parameters (used when `system = "first-order"`).
    #[serde(default)]
    pub first_order: FirstOrderParams,
    /// Sensor parameters.
    #[serde(default)]
    pub sensors: SensorParams,
    /// Faults injected into the loop, `[[faults]]` (default none; see [`Fault`]).
    #[serde(
        default,
        skip_serializing_if = "Vec::is_empty",
        deserialize_with = "crate::world::faults::deserialize_faults"
    )]
    pub faults: Vec<Fault>,
    /// Controller settings, `[controller.<name>]`: typed and checked when the scenario is read,
    /// whichever controller runs, so a bad value is refused with its path
    /// (`controller.arc.k`). serde alone does not read this field (its type depends on
    /// `system`): read scenarios with [`Scenario::from_toml_str`], [`Scenario::from_file`] or
    /// [`Scenario::from_table`].
    #[serde(
        default,
        skip_serializing_if = "Controllers::is_empty",
        deserialize_with = "read_later"
    )]
    pub controller: Controllers,
}

const PRESETS: [&str; 8] = [
    "regulation",
    "regulation-faults",
    "tracking",
    "tracking-faults",
    "tracking-payload",
    "tracking-step",
    "noise",
    "first-order",
];

/// Controller settings of the `first-order` preset. The motor gains of (51)/(52) are meaningless
/// on system (1), so the preset sets the first-order forms' own: k_s1 = 20 (13), ε = 0.05, a
/// Fourier basis of m = 5 harmonics (N = 11) for ARC (φ_d(t) = φ(sin 2πt) has little content
/// above 5ω) with every amplitude in [−2, 2], starting at 0, Γ = 5000, d_max = 1; and ARRC
/// learning at the full rate with Γ = 1000, φ̂ in [−2, 2] from 0, d_max = 1.
fn first_order_controllers() -> Result<Controllers> {
    fn table(text: &str) -> toml::Table {
        text.parse().unwrap_or_default()
    }
    let n = 11;
    let arc = table(&format!(
        "k_s1 = 20.0\nepsilon = 0.05\nd_max = 1.0\nharmonics = 5\n\
         gamma = {g:?}\ntheta_min = {lo:?}\ntheta_max = {hi:?}\ntheta_hat0 = {z:?}\n",
        g = vec![5000.0; n],
        lo = vec![-2.0; n],
        hi = vec![2.0; n],
        z = vec![0.0; n],
    ));
    let arrc = table(
        "k_s1 = 20.0\nepsilon = 0.05\ngamma = 1000.0\ndecimation = 1\n\
         phi_min = -2.0\nphi_max = 2.0\nphi_hat0 = 0.0\nd_max = 1.0\n",
    );
    Controllers::read(
        System::FirstOrder,
        BTreeMap::from([(ControllerKind::Arc, arc), (ControllerKind::Arrc, arrc)]),
    )
}

/// Largest scenario or sweep spec file read, bytes (16 MiB; a scenario with the most faults
/// allowed, [`MAX_FAULTS`](crate::MAX_FAULTS), is well under 1 MiB).
pub const MAX_INPUT_FILE_BYTES: u64 = 16 << 20;

/// The text of a scenario or sweep spec file: a regular file (checked before it is opened, so a
/// FIFO does not block and `/dev/zero` is not read) of at most [`MAX_INPUT_FILE_BYTES`],
/// read with that bound whatever its size claims. Errors are [`SimError::Io`] with `action`.
pub fn read_input_file(path: &Path, action: &'static str) -> Result<String> {
    use std::io::Read;
    let io = |source| SimError::Io {
        action,
        path: path.to_path_buf(),
        source,
    };
    let refuse = |what: String| io(std::io::Error::new(std::io::ErrorKind::InvalidInput, what));
    let meta = std::fs::metadata(path).map_err(io)?;
    if !meta.is_file() {
        return Err(refuse(format!(
            "not a regular file ({}); a scenario or spec is a TOML file",
            if meta.is_dir() {
                "a directory"
            } else {
                "a FIFO, socket or device"
            }
        )));
    }
    let too_big = |n: u64| {
        refuse(format!(
            "{n} bytes or more; at most {MAX_INPUT_FILE_BYTES} bytes are read"
        ))
    };
    if meta.len() > MAX_INPUT_FILE_BYTES {
        return Err(too_big(meta.len()));
    }
    let file = std::fs::File::open(path).map_err(io)?;
    let mut bytes = Vec::new();
    file.take(MAX_INPUT_FILE_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(io)?;
    if bytes.len() as u64 > MAX_INPUT_FILE_BYTES {
        return Err(too_big(bytes.len() as u64));
    }
    String::from_utf8(bytes).map_err(|e| {
        refuse(format!(
            "not UTF-8 text (invalid byte at offset {})",
            e.utf8_error().valid_up_to()
        ))
    })
}

impl Scenario {
    /// The names accepted by [`Scenario::preset`].
    pub fn preset_names() -> &'static [&'static str] {
        &PRESETS
    }

    /// The preset of docs/model.md § Scenarios called `name`:
    ///
    /// | name | reference | disturbance | other | duration |
    /// |---|---|---|---|---|
    /// | `regulation` | y_d = 0 | 0.2 sin(200πt) V | metrics period 0.01 s | 0.3 s |
    /// | `regulation-faults` | as regulation | as regulation | 1 mm glitch (1 sample) at 0.1 s, 10 ms encoder dropout at 0.2 s | 0.3 s |
    /// | `tracking` | 0.05(1 − cos 2πt) m | none | | 5 s |
    /// | `tracking-faults` | as tracking | none | 1 mm glitch (1 sample) at 1.5 s, 10 ms encoder dropout at 2.5 s | 5 s |
    /// | `tracking-payload` | as tracking | none | payload 9.1 kg: `payload_mass` 0.1 | 5 s |
    /// | `tracking-step` | as tracking | 0.5 V step at 4.0 s | | 6 s |
    /// | `noise` | as tracking | none | position noise 1 µm std, velocity noise 1 mm/s std | 5 s |
    /// | `first-order` | x_d = sin 2πt | none | system (1), φ = 0.5 sin x + 0.3 cos 2x | 10 s |
    ///
    /// All at 10 kHz with seed 0 and the default plant and sensors.
    pub fn preset(name: &str) -> Result<Scenario> {
        let tracking = Scenario {
            name: "tracking".into(),
            description: "Tracking of y_d = 0.05(1 - cos 2 pi t) m, no load, no disturbance \
                          (paper Fig. 5)"
                .into(),
            system: System::Motor,
            duration_s: 5.0,
            sample_rate_hz: default_sample_rate(),
            seed: 0,
            period_s: None,
            reference: Reference::Cosine {
                amplitude: 0.05,
                period: 1.0,
            },
            disturbances: Vec::new(),
            plant: PlantParams::default(),
            first_order: FirstOrderParams::default(),
            sensors: SensorParams::default(),
            faults: Vec::new(),
            controller: Controllers::default(),
        };
        let regulation = Scenario {
            name: "regulation".into(),
            description: "Set-point regulation at y_d = 0 against d = 0.2 sin(200 pi t) V \
                          (paper Figs. 2-4)"
                .into(),
            duration_s: 0.3,
            period_s: Some(0.01),
            reference: Reference::Constant { value: 0.0 },
            disturbances: vec![Disturbance::Sine {
                amplitude: 0.2,
                frequency_hz: 100.0,
                phase: 0.0,
            }],
            ..tracking.clone()
        };
        let scenario = match name {
            "regulation" => regulation,
            "regulation-faults" => Scenario {
                name: "regulation-faults".into(),
                description: "Regulation as `regulation` with a 1 mm one-sample encoder glitch \
                              at 0.1 s and a 10 ms encoder dropout at 0.2 s"
                    .into(),
                faults: vec![
                    Fault::EncoderGlitch {
                        t_s: 0.1,
                        duration_s: 1e-4,
                        offset_m: 1e-3,
                    },
                    Fault::EncoderDropout {
                        t_s: 0.2,
                        duration_s: 0.01,
                    },
                ],
                ..regulation
            },
            "tracking-faults" => Scenario {
                name: "tracking-faults".into(),
                description: "Tracking as `tracking` with a 1 mm one-sample encoder glitch at \
                              1.5 s and a 10 ms encoder dropout at 2.5 s"
                    .into(),
                faults: vec![
                    Fault::EncoderGlitch {
                        t_s: 1.5,
                        duration_s: 1e-4,
                        offset_m: 1e-3,
                    },
                    Fault::EncoderDropout {
                        t_s: 2.5,
                        duration_s: 0.01,
                    },
                ],
                ..tracking.clone()
            },
            "tracking" => tracking,
            "tracking-payload" => Scenario {
                name: "tracking-payload".into(),
                description: "Tracking as `tracking` with a 9.1 kg payload, M = 0.125 V s^2/m \
                              (paper Fig. 6)"
                    .into(),
                plant: PlantParams {
                    payload_mass: 0.1,
                    ..PlantParams::default()
                },
                ..tracking
            },
            "tracking-step" => Scenario {
                name: "tracking-step".into(),
                description: "Tracking as `tracking` with a 0.5 V step disturbance at t = 4 s \
                              (paper Figs. 7-8)"
                    .into(),
                duration_s: 6.0,
                disturbances: vec![Disturbance::Step {
                    amplitude: 0.5,
                    time: 4.0,
                }],
                ..tracking
            },
            "noise" => Scenario {
                name: "noise".into(),
                description: "Tracking as `tracking` with 1 um position and 1 mm/s velocity \
                              measurement noise (std)"
                    .into(),
                sensors: SensorParams {
                    position_noise_std: 1e-6,
                    velocity_noise_std: 1e-3,
                    ..SensorParams::default()
                },
                ..tracking
            },
            "first-order" => Scenario {
                name: "first-order".into(),
                description: "First-order system (1), x' = phi(x) + u + d, tracking \
                              x_d = sin 2 pi t (Theorem 2.1)"
                    .into(),
                system: System::FirstOrder,
                reference: Reference::Sine {
                    amplitude: 1.0,
                    period: 1.0,
                },
                duration_s: 10.0,
                controller: first_order_controllers()?,
                ..tracking
            },
            _ => {
                return Err(SimError::UnknownPreset {
                    name: name.into(),
                    allowed: PRESETS.join(", "),
                })
            }
        };
        Ok(scenario)
    }

    /// Parses a scenario from TOML text and validates it.
    pub fn from_toml_str(text: &str) -> Result<Scenario> {
        Self::parse(text, None)
    }

    fn parse(text: &str, origin: Option<&Path>) -> Result<Scenario> {
        let parse_error = |source: toml::de::Error| {
            let start = source.span().map(|span| span.start);
            SimError::ScenarioParse {
                origin: origin.map(Path::to_path_buf),
                detail: Box::new(ParseDetail {
                    reason: parse_reason(&source, text)
                        .unwrap_or_else(|| source.message().to_string()),
                    line: start.and_then(|at| line_column(text, at)),
                    key: start.and_then(|at| key_before(text, at)),
                    table: start.and_then(|at| enclosing_table(text, at)),
                }),
                source: Box::new(source),
            }
        };
        // The scenario's fields, then its controller tables for its system (both from the text,
        // so that an error points at its line).
        let mut scenario: Scenario = toml::from_str(text).map_err(parse_error)?;
        let written: WrittenControllers = toml::from_str(text).map_err(parse_error)?;
        scenario.controller = Controllers::read(written.system, written.controller)?;
        scenario.validate()?;
        Ok(scenario)
    }

    /// Reads a scenario from a TOML table (a scenario document already parsed, or one written
    /// by [`toml::Value::try_from`] and edited) and validates it.
    pub fn from_table(table: toml::Table) -> Result<Scenario> {
        Self::from_table_with(table, |e| SimError::Inconsistent {
            field: "scenario".into(),
            reason: crate::error::one_line(&e.to_string()),
        })
    }

    /// [`Scenario::from_table`] with the error a field that does not deserialise becomes.
    pub(crate) fn from_table_with(
        table: toml::Table,
        parse_error: impl Fn(toml::de::Error) -> SimError,
    ) -> Result<Scenario> {
        let value = toml::Value::Table(table);
        let written = WrittenControllers::deserialize(value.clone()).map_err(&parse_error)?;
        let mut scenario = Scenario::deserialize(value).map_err(&parse_error)?;
        scenario.controller = Controllers::read(written.system, written.controller)?;
        scenario.validate()?;
        Ok(scenario)
    }

    /// Reads, parses and validates a scenario file (a regular file of at most
    /// [`MAX_INPUT_FILE_BYTES`]).
    pub fn from_file(path: impl AsRef<Path>) -> Result<Scenario> {
        let path = path.as_ref();
        let text = read_input_file(path, "cannot read scenario file")?;
        Self::parse(&text, Some(path))
    }

    /// The scenario as TOML text (parsed back by [`Scenario::from_toml_str`] to an equal value).
    pub fn to_toml_string(&self) -> Result<String> {
        Ok(toml::to_string(self)?)
    }

    /// Checks every value range; the error names the field (`plant.mass`, `duration_s`,
    /// `faults[1].duration_s`, ...) and its allowed range. Besides the physical constraints
    /// (positive masses, ...) every value must be plausible: see the table of ranges in
    /// `src/world/ranges.rs` (`plant.mass` in (0, 1e3] V·s²/m, `sample_rate_hz` in [1, 1e7] Hz, a
    /// metrics period of at least 2 samples and at most 1e6 periods per run, ...).
    pub fn validate(&self) -> Result<()> {
        positive("duration_s", self.duration_s)?;
        positive("sample_rate_hz", self.sample_rate_hz)?;
        let samples = (self.duration_s * self.sample_rate_hz).round();
        if !(1.0..=MAX_SAMPLES).contains(&samples) {
            return Err(SimError::Inconsistent {
                field: "duration_s".into(),
                reason: format!(
                    "duration_s * sample_rate_hz = {samples:e} samples; allowed 1..={MAX_SAMPLES:e} \
                     samples"
                ),
            });
        }
        if let Some(p) = self.period_s {
            positive("period_s", p)?;
        } else if self.reference.period().is_none() {
            return Err(SimError::Inconsistent {
                field: "period_s".into(),
                reason: "required (finite and > 0) when reference.kind = \"constant\"; \
                         give the disturbance's period, e.g. 0.01 for 100 Hz"
                    .into(),
            });
        }
        self.reference.validate()?;
        crate::world::ranges::check_reference(&self.reference)?;
        let period_field = if self.period_s.is_some() {
            "period_s"
        } else {
            "reference.period"
        };
        crate::world::ranges::check_timing(
            self.sample_rate_hz,
            self.duration_s,
            period_field,
            self.metrics_period(),
        )?;
        for (i, d) in self.disturbances.iter().enumerate() {
            let prefix = format!("disturbances[{i}]");
            d.validate(&prefix)?;
            crate::world::ranges::check_disturbance(&prefix, d)?;
        }
        if self.faults.len() > MAX_FAULTS {
            return Err(SimError::Inconsistent {
                field: "faults".into(),
                reason: format!(
                    "{} faults; at most {MAX_FAULTS} in one scenario (each is checked every \
                     sample)",
                    self.faults.len()
                ),
            });
        }
        for (i, f) in self.faults.iter().enumerate() {
            f.validate(&format!("faults[{i}]"), self.sample_rate_hz)?;
        }
        // Both plants' tables are checked whichever runs (found by fuzzing: a motor scenario
        // with `first_order.saturation = nan` was accepted, and its TOML did not read back
        // equal); the sample-time check only matters for the one that runs.
        self.plant.validate()?;
        self.first_order.validate()?;
        if self.system == System::Motor {
            self.plant.check_sample_time(self.sample_time())?;
        }
        self.sensors.validate()?;
        self.validate_controllers()
    }

    /// Checks that every controller's settings are for this scenario's system (they were read
    /// and checked when they were set).
    pub fn validate_controllers(&self) -> Result<()> {
        match self.controller.iter().find(|c| c.system() != self.system) {
            Some(c) => Err(SimError::Inconsistent {
                field: format!("controller.{}", c.kind()),
                reason: format!(
                    "settings read for system `{}`, but the scenario's system is `{}`",
                    c.system().name(),
                    self.system.name()
                ),
            }),
            None => Ok(()),
        }
    }

    /// Sample time `1 / sample_rate_hz`, s.
    pub fn sample_time(&self) -> f64 {
        1.0 / self.sample_rate_hz
    }

    /// Number of samples, `round(duration_s · sample_rate_hz)`.
    pub fn samples(&self) -> u64 {
        (self.duration_s * self.sample_rate_hz).round().max(0.0) as u64
    }

    /// Time of sample `k`, `k / sample_rate_hz`, s (no accumulated rounding).
    #[inline]
    pub fn time(&self, k: u64) -> f64 {
        k as f64 / self.sample_rate_hz
    }

    /// The period used by the metrics: `period_s`, else the reference's period, else 0.01 s
    /// (unreachable for a validated scenario).
    pub fn metrics_period(&self) -> f64 {
        self.period_s.or(self.reference.period()).unwrap_or(0.01)
    }

    /// The motor plant of this scenario.
    pub fn build_plant(&self) -> Result<Plant> {
        Plant::new(self.plant.clone())
    }

    /// The first-order system of this scenario.
    pub fn build_first_order(&self) -> Result<FirstOrderPlant> {
        FirstOrderPlant::new(self.first_order.clone())
    }

    /// The sensors of this scenario, seeded with `seed`.
    pub fn build_sensors(&self) -> Result<Sensors> {
        Sensors::new(self.sensors.clone(), self.sample_time(), self.seed)
    }

    /// The disturbances of this scenario, seeded with `seed`.
    pub fn build_disturbances(&self) -> Result<DisturbanceSet> {
        DisturbanceSet::new(&self.disturbances, self.sample_time(), self.seed)
    }
}

/// The key of a `key = value` line holding byte `offset` of `text`, when `offset` is in its
/// value (so an error about a value names its key: the parser's message does not).
fn key_before(text: &str, offset: usize) -> Option<String> {
    let before = text.get(..offset)?;
    let line = before.get(before.rfind('\n').map_or(0, |i| i + 1)..)?;
    let (key, _) = line.split_once('=')?;
    let key = key.trim().trim_start_matches('{').trim();
    (!key.is_empty() && !key.starts_with('[')).then(|| key.to_string())
}

/// The reason of a scenario file's parse error (single-axis or X-Y). toml reads a non-string
/// where a name is wanted (`integrator = 4`, `system = 4.5`) as "wanted string or table",
/// which does not say what was given: the value as written in the file (control characters
/// escaped, elided) is said instead.
pub(crate) fn parse_reason(e: &toml::de::Error, text: &str) -> Option<String> {
    let given = e.span().and_then(|span| text.get(span))?;
    (e.message() == "wanted string or table").then(|| {
        let given = crate::error::one_line(&crate::error::elide(given.trim(), 100));
        name_expected(&format!("`{given}`"))
    })
}

/// The reason given where a name is wanted and `given` (as the error shows it) is not one:
/// the same words for a scenario file and an override.
pub(crate) fn name_expected(given: &str) -> String {
    format!("expected a name (a string), got {given}")
}

/// Line and column (from 1, the column in characters) of byte `offset` of `text`.
fn line_column(text: &str, offset: usize) -> Option<(usize, usize)> {
    let before = text.get(..offset)?;
    let line = before.bytes().filter(|&b| b == b'\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    let column = before.get(line_start..)?.chars().count() + 1;
    Some((line, column))
}

/// The table header (`[reference]`, `[[disturbances]]`) of the line holding byte `offset` of
/// `text`, or the last one before it, so that a parse error inside a table names the table as
/// well as the key.
fn enclosing_table(text: &str, offset: usize) -> Option<String> {
    let line_start = text.get(..offset)?.rfind('\n').map_or(0, |i| i + 1);
    let line_end = text
        .get(line_start..)?
        .find('\n')
        .map_or(text.len(), |i| line_start + i);
    let header = |l: &str| {
        let l = l.trim();
        l.starts_with('[')
            .then(|| l.split('#').next().unwrap_or(l).trim().to_string())
    };
    text.get(..line_end)?.lines().rev().find_map(header)
}
