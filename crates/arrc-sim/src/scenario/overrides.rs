//! Changing one parameter of a scenario or of its controller by name (Python's `**overrides`,
//! the CLI's `--set key=value`, a sweep's `[set]` and `[grid]`): [`apply_override`] for a
//! single-axis scenario, [`apply_xy_override`] for an X-Y one (the same keys, under `x.` or
//! `y.`, and the X-Y scenario's own fields).

use crate::controllers::{parameter_names, ControllerKind};
use crate::error::{Result, SimError};
use crate::scenario::xy::{on_axis, AxisName, XyScenario, AXIS_TABLES};
use crate::scenario::Scenario;
use crate::world::system::System;

/// The levels of an override key: separated by `.` or `__` (`plant.mass`, `plant__mass`).
pub fn key_levels(key: &str) -> Vec<&str> {
    key.split("__").flat_map(|p| p.split('.')).collect()
}

/// Sets `value` at `path` in `root`, creating the tables on the way; `None` when a level on
/// the way is not a table.
fn insert_at(root: &mut toml::Table, path: &[&str], value: toml::Value) -> Option<()> {
    let (last, on_the_way) = path.split_last()?;
    let mut node = root;
    for level in on_the_way {
        node = node
            .entry((*level).to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()))
            .as_table_mut()?;
    }
    node.insert((*last).to_string(), value);
    Some(())
}

/// Sets `key = value` on `scenario` for a run of `controller`.
///
/// A `key` that names a parameter of `controller` on the scenario's system (`k`, `gamma`,
/// `decimation`, ...: a field of its arrc-core parameter struct) goes to the scenario's
/// `[controller.<name>]` table; any other key is a scenario path whose levels are separated by
/// `.` or `__` (`duration_s`, `plant.mass`, `sensors__position_noise_std`,
/// `controller.arc.k`). A controller parameter edits the scenario's typed settings of
/// `controller` ([`ControllerSettings::with`](crate::ControllerSettings::with): that one table
/// is read and checked again); a scenario path edits the scenario's TOML form, which is read and
/// validated again (the same path as a scenario file). An unknown name or a bad value is refused
/// with a message naming it, and `scenario` is left unchanged on error.
pub fn apply_override(
    scenario: &mut Scenario,
    controller: ControllerKind,
    key: &str,
    value: toml::Value,
) -> Result<()> {
    let names = parameter_names(controller, scenario.system)?;
    if names.iter().any(|n| n == key) {
        return set_parameter(scenario, controller, key, Some(value));
    }
    let path = key_levels(key);
    if path.iter().any(|p| p.is_empty()) {
        return Err(bad_key(key, controller, &names));
    }
    let given = given_value(&value);
    let mut root = toml::Table::try_from(&*scenario)?;
    insert_at(&mut root, &path, value).ok_or_else(|| bad_key(key, controller, &names))?;
    // The controller's parameter names help only when a one-level key is no scenario field
    // (a mistyped parameter), not with a bad value (a fault's type error is about the fault).
    let top_level = path.len() == 1;
    *scenario = Scenario::from_table_with(root, |e| {
        let reason = value_reason(&e, &given);
        SimError::Inconsistent {
            field: shown(key),
            reason: if top_level && e.message().starts_with("unknown field") {
                format!(
                    "{reason}; controller `{controller}` parameters are: {}",
                    names.join(", ")
                )
            } else {
                reason
            },
        }
    })?;
    Ok(())
}

/// The X-Y scenario keys besides the axes' (the fields of [`XyScenario`]), as an error lists
/// them.
const XY_FIELDS: &str = "name, description, duration_s, sample_rate_hz, seed, contour.<field>, \
                         geometry.<field>, cross_coupling.<field>";

/// Sets `key = value` on the X-Y `scenario` whose X and Y axes run the controllers
/// `controllers` (`[x, y]`; docs/sweeps.md § X-Y keys):
///
/// * `x.<key>` or `y.<key>`: `<key>` is a single-axis key of [`apply_override`] on that axis,
///   limited to the axis's tables ([`AXIS_TABLES`]: `x.plant.mass`, `y.sensors.resolution`,
///   `x.faults`, `y.controller.arc.k`) and to the parameters of the axis's controller
///   (`x.k`: the parameter `k` of `controllers[0]`, the X axis's controller);
/// * anything else is a field of the X-Y scenario (`duration_s`, `seed`, `contour.radius`,
///   `geometry.squareness_rad`, `cross_coupling.kp`), edited in its TOML form and read and
///   validated again.
///
/// Levels are separated by `.` or `__` as for a single axis. Errors name the whole key
/// (`x.plant.mass`, `y.faults[0].t_s`) and list what is allowed; `scenario` is left unchanged
/// on error.
pub fn apply_xy_override(
    scenario: &mut XyScenario,
    controllers: [ControllerKind; 2],
    key: &str,
    value: toml::Value,
) -> Result<()> {
    let path = key_levels(key);
    let axis = match path.first() {
        Some(&"x") => Some(AxisName::X),
        Some(&"y") => Some(AxisName::Y),
        _ => None,
    };
    if path.iter().any(|p| p.is_empty()) {
        return Err(bad_xy_key(key));
    }
    if let (Some(axis), Some((_, rest))) = (axis, path.split_first()) {
        if !rest.is_empty() {
            return set_on_axis(scenario, controllers, axis, key, rest, value);
        }
    }
    let given = given_value(&value);
    let mut root = toml::Table::try_from(&*scenario)?;
    insert_at(&mut root, &path, value).ok_or_else(|| bad_xy_key(key))?;
    // The list of X-Y keys helps when the first level is no field (`kp`, `z.plant.mass`).
    let unknown_first = format!(
        "unknown field `{}`",
        path.first().copied().unwrap_or_default()
    );
    *scenario = XyScenario::from_table_with(root, |e| {
        let reason = value_reason(&e, &given);
        SimError::Inconsistent {
            field: shown(key),
            reason: if e.message().starts_with(&unknown_first) {
                format!("{reason}; {}", allowed_xy_keys())
            } else {
                reason
            },
        }
    })?;
    Ok(())
}

/// `x.<rest> = value`: the single-axis override `rest` on the axis's own scenario, its tables
/// written back.
fn set_on_axis(
    scenario: &mut XyScenario,
    controllers: [ControllerKind; 2],
    axis: AxisName,
    key: &str,
    rest: &[&str],
    value: toml::Value,
) -> Result<()> {
    let [x, y] = controllers;
    let kind = match axis {
        AxisName::X => x,
        AxisName::Y => y,
    };
    let names = parameter_names(kind, System::Motor)?;
    let first = rest.first().copied().unwrap_or_default();
    if !(AXIS_TABLES.contains(&first) || names.iter().any(|n| n == first)) {
        return Err(SimError::Inconsistent {
            field: shown(key),
            reason: format!(
                "`{}` is not a table of an axis ({}) or a parameter of the controller \
                 `{kind}` the {} axis runs ({})",
                shown(first),
                AXIS_TABLES.join(", "),
                axis.name().to_uppercase(),
                names.join(", ")
            ),
        });
    }
    let rest = rest.join(".");
    let mut single = scenario.axis(axis);
    // The axis's tables only are written back; the Y axis's derived seed (`seed ^ Y_SEED_XOR`)
    // may be past TOML's integers, and its TOML form is what a path override edits.
    single.seed = 0;
    apply_override(&mut single, kind, &rest, value).map_err(|e| match e {
        // An error naming the axis's key names the X-Y key; a deeper field gets the axis.
        SimError::Inconsistent { field, reason } if field == shown(&rest) => {
            SimError::Inconsistent {
                field: shown(key),
                reason,
            }
        }
        other => on_axis(other, axis),
    })?;
    let spec = scenario.axis_spec_mut(axis);
    spec.plant = single.plant;
    spec.sensors = single.sensors;
    spec.disturbances = single.disturbances;
    spec.faults = single.faults;
    spec.controller = single.controller;
    Ok(())
}

fn allowed_xy_keys() -> String {
    format!(
        "X-Y scenario keys are: {XY_FIELDS}, and x.<key> or y.<key> with <key> in an axis's \
         tables ({}) or a parameter of the axis's controller",
        AXIS_TABLES.join(", ")
    )
}

fn bad_xy_key(key: &str) -> SimError {
    SimError::Inconsistent {
        field: shown(key),
        reason: format!("not an X-Y scenario key; {}", allowed_xy_keys()),
    }
}

/// Sets the parameter `key` of `controller`'s settings on `scenario` to `value` (`None`: back
/// to its default), reading and checking those settings again; `scenario` is unchanged on
/// error.
pub fn set_parameter(
    scenario: &mut Scenario,
    controller: ControllerKind,
    key: &str,
    value: Option<toml::Value>,
) -> Result<()> {
    let changed = scenario
        .controller
        .settings(controller, scenario.system)?
        .with(key, value)?;
    scenario.controller.insert(changed);
    Ok(())
}

/// The value given to an override, as an error shows it (`integer 4`).
fn given_value(value: &toml::Value) -> String {
    crate::error::elide(&format!("{} {value}", value.type_str()), 100)
}

/// The reason of a parse error of an override's value. toml reads a non-string where a name
/// (`plant.integrator`, `system`) is wanted as "invalid type: unit variant, expected string
/// only", which names neither what was given nor what is wanted: that one is said again.
fn value_reason(e: &toml::de::Error, given: &str) -> String {
    if e.message().contains("unit variant, expected string only") {
        crate::scenario::name_expected(given)
    } else {
        crate::error::one_line(&e.to_string())
    }
}

/// `key` as an error shows it: on one line (a key with a line break, found by fuzzing, made
/// the message two lines) and elided past 100 characters.
fn shown(key: &str) -> String {
    crate::error::elide(key, 100)
}

fn bad_key(key: &str, controller: ControllerKind, names: &[String]) -> SimError {
    SimError::Inconsistent {
        field: shown(key),
        reason: format!(
            "not a scenario field or a `{controller}` parameter ({})",
            names.join(", ")
        ),
    }
}
