//! X-Y scenarios: a contour run on the two-axis stage (docs/model.md § X-Y stage), as presets
//! (`circle`, `figure8`) or read from TOML.
//!
//! Each axis is described by the same tables as a single-axis scenario (`plant`, `sensors`,
//! `disturbances`, `faults`, `controller.<name>`), under `[x]` and `[y]`:
//!
//! ```toml
//! name = "my-circle"
//! duration_s = 10.0
//! [contour]
//! kind = "circle"        # or "figure8", "pair" (x = {kind = "cosine", ...}, y = {...})
//! radius = 0.01
//! period = 1.0           # or feed_rate = 0.0628 (m/s)
//! direction = "cw"
//! [geometry]
//! squareness_rad = 1e-4
//! [x.plant]
//! mass = 0.06
//! initial_position = 0.01
//! [x.controller.arrc-q]
//! k = 30.0
//! [[y.faults]]
//! kind = "encoder-glitch"
//! t_s = 2.5
//! duration_s = 1e-4
//! offset_m = 1e-5
//! ```
//!
//! A whole example: `examples/scenarios/circle-cw.toml`.
//!
//! The loop runs each axis as the single-axis [`Scenario`] that [`XyScenario::axis`] builds (so
//! every check and default of a single axis applies to each), with the contour's period as the
//! metrics and learning period. The X axis draws its noise from `seed`, the Y axis from
//! `seed ^ Y_SEED_XOR`, so the two are independent and the X axis is the single-axis run with
//! the same seed.

use std::collections::BTreeMap;
use std::path::Path;

use serde::{Deserialize, Deserializer, Serialize};

use crate::controllers::{ControllerKind, Controllers, CrossCoupling};
use crate::error::{Result, SimError};
use crate::scenario::Scenario;
use crate::world::contour::{Contour, Direction};
use crate::world::disturbance::Disturbance;
use crate::world::faults::Fault;
use crate::world::first_order::FirstOrderParams;
use crate::world::plant::PlantParams;
use crate::world::reference::Reference;
use crate::world::sensors::SensorParams;
use crate::world::system::System;
use crate::world::xy::XyGeometry;

/// XOR applied to the scenario's seed for the Y axis's noise.
pub const Y_SEED_XOR: u64 = 0x9E37_79B9_7F4A_7C15;

/// The names of the X-Y presets.
pub const XY_PRESETS: [&str; 2] = ["circle", "figure8"];

/// The tables of one axis ([`AxisSpec`]'s fields): what an `x.`/`y.` key names (`x.plant.mass`,
/// `y.faults[0].t_s`, [`apply_xy_override`](crate::apply_xy_override)).
pub const AXIS_TABLES: [&str; 5] = ["plant", "sensors", "disturbances", "faults", "controller"];

/// The two axes, by name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum AxisName {
    /// The lower axis (it carries Y).
    X,
    /// The upper axis.
    Y,
}

impl AxisName {
    /// Both, X first.
    pub const BOTH: [AxisName; 2] = [AxisName::X, AxisName::Y];

    /// `"x"` or `"y"`.
    pub fn name(self) -> &'static str {
        match self {
            AxisName::X => "x",
            AxisName::Y => "y",
        }
    }
}

fn motor_controllers<'de, D: Deserializer<'de>>(
    d: D,
) -> std::result::Result<Controllers, D::Error> {
    let tables = BTreeMap::<ControllerKind, toml::Table>::deserialize(d)?;
    Controllers::read(System::Motor, tables).map_err(serde::de::Error::custom)
}

/// One axis of an X-Y scenario: the tables of a single-axis motor scenario.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct AxisSpec {
    /// The axis's motor (43).
    pub plant: PlantParams,
    /// Its encoder and velocity estimate.
    pub sensors: SensorParams,
    /// Disturbances on this axis, summed.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub disturbances: Vec<Disturbance>,
    /// Faults of this axis (`[[x.faults]]`: a fault names its axis by where it is written),
    /// read one by one as a single axis's (an error names `x.faults[1].t_s`).
    #[serde(
        skip_serializing_if = "Vec::is_empty",
        deserialize_with = "crate::world::faults::deserialize_faults"
    )]
    pub faults: Vec<Fault>,
    /// This axis's controller settings, `[x.controller.<name>]`.
    #[serde(
        skip_serializing_if = "Controllers::is_empty",
        deserialize_with = "motor_controllers"
    )]
    pub controller: Controllers,
}

fn default_sample_rate() -> f64 {
    10_000.0
}

/// An X-Y scenario (see the module docs).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct XyScenario {
    /// Short name.
    pub name: String,
    /// One-line description.
    #[serde(default)]
    pub description: String,
    /// Simulated duration, s.
    pub duration_s: f64,
    /// Sample rate, Hz (default 10 000).
    #[serde(default = "default_sample_rate")]
    pub sample_rate_hz: f64,
    /// Seed (the X axis's; the Y axis uses `seed ^ Y_SEED_XOR`).
    #[serde(default)]
    pub seed: u64,
    /// The path.
    pub contour: Contour,
    /// The stage's imperfections.
    #[serde(default)]
    pub geometry: XyGeometry,
    /// The X axis.
    #[serde(default)]
    pub x: AxisSpec,
    /// The Y axis.
    #[serde(default)]
    pub y: AxisSpec,
    /// Gains of the cross-coupled PD (`pid-cc`; unused by the other controllers).
    #[serde(default)]
    pub cross_coupling: CrossCoupling,
}

/// The X axis's plant (docs/model.md § X-Y stage): it carries the Y axis, so its moving mass is
/// 0.06 V·s²/m (Y's 0.025 plus 0.035 for Y's stator and the cross slide, ≈ 5.5 kg at 91 N/V),
/// with larger bearings: B = 0.15 V·s/m, A_f = 0.15 V, A_s = 0.03 V; the cogging and the rest as
/// the Y axis (docs/model.md § Plant).
pub fn x_axis_plant() -> PlantParams {
    PlantParams {
        mass: 0.06,
        viscous_friction: 0.15,
        coulomb_friction: 0.15,
        stribeck_friction: 0.03,
        ..PlantParams::default()
    }
}

impl XyScenario {
    /// The names accepted by [`XyScenario::preset`].
    pub fn preset_names() -> &'static [&'static str] {
        &XY_PRESETS
    }

    /// The X-Y preset `name` (docs/model.md § X-Y stage):
    ///
    /// | name | contour | duration |
    /// |---|---|---|
    /// | `circle` | R = 10 mm about the origin, 1 rev/s, CCW from (R, 0), 0.25 s smooth start | 10 s |
    /// | `figure8` | x = 10 mm sin θ, y = 5 mm sin 2θ, 1 figure/s, 0.25 s smooth start | 10 s |
    ///
    /// Both at 10 kHz, seed 0, the X plant of [`x_axis_plant`], the default plant as Y, the
    /// stage starting at the contour's start point, no imperfection.
    pub fn preset(name: &str) -> Result<XyScenario> {
        let base = |name: &str, description: &str, contour: Contour, x0: f64| XyScenario {
            name: name.into(),
            description: description.into(),
            duration_s: 10.0,
            sample_rate_hz: default_sample_rate(),
            seed: 0,
            contour,
            geometry: XyGeometry::default(),
            x: AxisSpec {
                plant: PlantParams {
                    initial_position: x0,
                    ..x_axis_plant()
                },
                ..AxisSpec::default()
            },
            y: AxisSpec::default(),
            cross_coupling: CrossCoupling::default(),
        };
        match name {
            "circle" => Ok(base(
                "circle",
                "X-Y stage: circle of radius 10 mm at 1 rev/s, CCW, 10 revolutions \
                 (the circular test)",
                Contour::Circle {
                    centre: [0.0; 2],
                    radius: 0.01,
                    period: Some(1.0),
                    feed_rate: None,
                    direction: Direction::Ccw,
                    start_angle: 0.0,
                    ramp_s: 0.25,
                },
                0.01,
            )),
            "figure8" => Ok(base(
                "figure8",
                "X-Y stage: Lissajous figure-8, x = 10 mm sin t, y = 5 mm sin 2t, 1 figure/s",
                Contour::Figure8 {
                    centre: [0.0; 2],
                    amplitude_x: 0.01,
                    amplitude_y: 0.005,
                    period: 1.0,
                    ramp_s: 0.25,
                },
                0.0,
            )),
            _ => Err(SimError::UnknownPreset {
                name: name.into(),
                allowed: XY_PRESETS.join(", "),
            }),
        }
    }

    /// Parses an X-Y scenario from TOML text and validates it.
    pub fn from_toml_str(text: &str) -> Result<XyScenario> {
        let s: XyScenario = toml::from_str(text).map_err(|e| SimError::Inconsistent {
            field: "scenario".into(),
            reason: match crate::scenario::parse_reason(&e, text) {
                // toml's own message says where; a better reason in front of it.
                Some(reason) => format!("{reason}: {}", crate::error::one_line(&e.to_string())),
                None => crate::error::one_line(&e.to_string()),
            },
        })?;
        s.validate()?;
        Ok(s)
    }

    /// Reads an X-Y scenario from a TOML table (one written by [`toml::Table::try_from`] and
    /// edited) and validates it; `parse_error` is the error a field that does not deserialise
    /// becomes.
    pub(crate) fn from_table_with(
        table: toml::Table,
        parse_error: impl Fn(toml::de::Error) -> SimError,
    ) -> Result<XyScenario> {
        let s = XyScenario::deserialize(toml::Value::Table(table)).map_err(parse_error)?;
        s.validate()?;
        Ok(s)
    }

    /// Reads an X-Y scenario from a TOML table and validates it.
    pub fn from_table(table: toml::Table) -> Result<XyScenario> {
        Self::from_table_with(table, |e| SimError::Inconsistent {
            field: "scenario".into(),
            reason: crate::error::one_line(&e.to_string()),
        })
    }

    /// The tables of `axis`.
    pub fn axis_spec(&self, axis: AxisName) -> &AxisSpec {
        match axis {
            AxisName::X => &self.x,
            AxisName::Y => &self.y,
        }
    }

    /// The tables of `axis`, to edit.
    pub fn axis_spec_mut(&mut self, axis: AxisName) -> &mut AxisSpec {
        match axis {
            AxisName::X => &mut self.x,
            AxisName::Y => &mut self.y,
        }
    }

    /// Reads, parses and validates an X-Y scenario file (a regular file of at most
    /// [`MAX_INPUT_FILE_BYTES`](crate::scenario::MAX_INPUT_FILE_BYTES), as a single-axis one).
    pub fn from_file(path: impl AsRef<Path>) -> Result<XyScenario> {
        let text = crate::scenario::read_input_file(path.as_ref(), "cannot read scenario file")?;
        Self::from_toml_str(&text)
    }

    /// Whether the file at `path` is an X-Y scenario: a readable scenario file (regular, of
    /// bounded size) with a `[contour]` table. Anything else is left to the single-axis
    /// reader, which names what is wrong with it.
    pub fn is_xy_file(path: &Path) -> bool {
        crate::scenario::read_input_file(path, "cannot read scenario file")
            .is_ok_and(|t| Self::is_xy_text(&t))
    }

    /// Whether TOML `text` is an X-Y scenario (it has a `[contour]` table).
    pub fn is_xy_text(text: &str) -> bool {
        text.parse::<toml::Table>()
            .map(|t| t.contains_key("contour"))
            .unwrap_or(false)
    }

    /// The scenario as TOML text.
    pub fn to_toml_string(&self) -> Result<String> {
        Ok(toml::to_string(self)?)
    }

    /// The single-axis scenario of `axis` (see the module docs): its tables, the run's timing,
    /// its seed, and the contour's period as the metrics period (its `reference` is unused:
    /// the contour gives each sample's desired point).
    pub fn axis(&self, axis: AxisName) -> Scenario {
        let spec = self.axis_spec(axis);
        Scenario {
            name: format!("{}.{}", self.name, axis.name()),
            description: String::new(),
            system: System::Motor,
            duration_s: self.duration_s,
            sample_rate_hz: self.sample_rate_hz,
            seed: match axis {
                AxisName::X => self.seed,
                AxisName::Y => self.seed ^ Y_SEED_XOR,
            },
            period_s: Some(self.contour.period()),
            reference: Reference::Constant { value: 0.0 },
            disturbances: spec.disturbances.clone(),
            plant: spec.plant.clone(),
            first_order: FirstOrderParams::default(),
            sensors: spec.sensors.clone(),
            faults: spec.faults.clone(),
            controller: spec.controller.clone(),
        }
    }

    /// Checks every value: the contour, the geometry, and each axis as a single-axis scenario
    /// (an error names its axis: `x.plant.mass`, `y.faults[0].t_s`).
    pub fn validate(&self) -> Result<()> {
        self.contour.validate()?;
        self.geometry.validate()?;
        self.cross_coupling.validate()?;
        for axis in AxisName::BOTH {
            self.axis(axis).validate().map_err(|e| on_axis(e, axis))?;
        }
        Ok(())
    }

    /// Number of samples.
    pub fn samples(&self) -> u64 {
        (self.duration_s * self.sample_rate_hz).round().max(0.0) as u64
    }

    /// Time of sample `k`, s.
    #[inline]
    pub fn time(&self, k: u64) -> f64 {
        k as f64 / self.sample_rate_hz
    }

    /// Sample time, s.
    pub fn sample_time(&self) -> f64 {
        1.0 / self.sample_rate_hz
    }
}

/// `err` of an axis's single-axis scenario, its field named on the X-Y scenario.
pub(crate) fn on_axis(err: SimError, axis: AxisName) -> SimError {
    let rename = |field: String| -> String {
        if AXIS_TABLES.iter().any(|p| field.starts_with(p)) {
            format!("{}.{field}", axis.name())
        } else if field == "period_s" {
            "contour.period".into()
        } else {
            field
        }
    };
    match err {
        SimError::Inconsistent { field, reason } => SimError::Inconsistent {
            field: rename(field),
            reason,
        },
        SimError::InvalidParameter {
            field,
            value,
            allowed,
        } => SimError::InvalidParameter {
            field: rename(field),
            value,
            allowed,
        },
        SimError::OutOfRange {
            field,
            value,
            range,
        } => SimError::OutOfRange {
            field: rename(field),
            value,
            range,
        },
        other => other,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn presets_validate_and_round_trip() {
        for name in XY_PRESETS {
            let s = XyScenario::preset(name).unwrap();
            s.validate().unwrap();
            let back = XyScenario::from_toml_str(&s.to_toml_string().unwrap()).unwrap();
            assert_eq!(back, s);
        }
        assert!(XyScenario::preset("nope").is_err());
    }

    #[test]
    fn errors_name_the_axis() {
        let mut s = XyScenario::preset("circle").unwrap();
        s.y.plant.mass = -1.0;
        let e = s.validate().unwrap_err().to_string();
        assert!(e.contains("y.plant.mass"), "{e}");
        let text = "name = \"c\"\nduration_s = 1.0\n[contour]\nkind = \"circle\"\n\
                    [x.controller.arc]\nk_s1 = -1.0\n";
        let e = XyScenario::from_toml_str(text).unwrap_err().to_string();
        assert!(e.contains("k_s1"), "{e}");
        assert!(XyScenario::is_xy_text(text));
    }
}
