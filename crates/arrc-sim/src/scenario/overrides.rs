//! Changing one parameter of a scenario or of its controller by name (Python's `**overrides`,
//! the CLI's `--set key=value`).

use crate::controllers::{parameter_names, ControllerKind};
use crate::error::{Result, SimError};
use crate::scenario::Scenario;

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
    let path: Vec<&str> = key.split("__").flat_map(|p| p.split('.')).collect();
    if path.iter().any(|p| p.is_empty()) {
        return Err(bad_key(key, controller, &names));
    }
    let mut root = toml::Table::try_from(&*scenario)?;
    let mut node = &mut root;
    for (i, level) in path.iter().enumerate() {
        if i + 1 == path.len() {
            node.insert((*level).to_string(), value);
            break;
        }
        node = node
            .entry((*level).to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()))
            .as_table_mut()
            .ok_or_else(|| bad_key(key, controller, &names))?;
    }
    // The controller's parameter names help only when a one-level key is no scenario field
    // (a mistyped parameter), not with a bad value (a fault's type error is about the fault).
    let top_level = path.len() == 1;
    *scenario = Scenario::from_table_with(root, |e| {
        let reason = crate::error::one_line(&e.to_string());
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
