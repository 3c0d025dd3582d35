//! Changing one parameter of a scenario or of its controller by name (Python's `**overrides`,
//! the CLI's `--set key=value`).

use serde::Deserialize;

use crate::controllers::{parameter_names, ControllerKind};
use crate::error::{Result, SimError};
use crate::scenario::Scenario;

/// Sets `key = value` on `scenario` for a run of `controller`.
///
/// A `key` that names a parameter of `controller` on the scenario's system (`k`, `gamma`,
/// `decimation`, ...: a field of its arrc-core parameter struct) goes to the scenario's
/// `[controller.<name>]` table; any other key is a scenario path whose levels are separated by
/// `.` or `__` (`duration_s`, `plant.mass`, `sensors__position_noise_std`,
/// `controller.arc.k`). The changed scenario is parsed and validated again (the same path as a
/// scenario file), so an unknown name or a bad value is refused with a message naming it, and
/// `scenario` is left unchanged on error.
pub fn apply_override(
    scenario: &mut Scenario,
    controller: ControllerKind,
    key: &str,
    value: toml::Value,
) -> Result<()> {
    let names = parameter_names(controller, scenario.system)?;
    if names.iter().any(|n| n == key) {
        let mut changed = scenario.clone();
        changed
            .controller
            .entry(controller)
            .or_default()
            .insert(key.to_string(), value);
        changed.validate_controllers()?;
        *scenario = changed;
        return Ok(());
    }
    let path: Vec<&str> = key.split("__").flat_map(|p| p.split('.')).collect();
    if path.iter().any(|p| p.is_empty()) {
        return Err(bad_key(key, controller, &names));
    }
    let mut root = toml::Value::try_from(&*scenario)?;
    let mut node = &mut root;
    for (i, level) in path.iter().enumerate() {
        let table = node
            .as_table_mut()
            .ok_or_else(|| bad_key(key, controller, &names))?;
        if i + 1 == path.len() {
            table.insert((*level).to_string(), value);
            break;
        }
        node = table
            .entry((*level).to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()));
    }
    let changed = Scenario::deserialize(root).map_err(|e| SimError::Inconsistent {
        field: shown(key),
        reason: format!(
            "{}; controller `{controller}` parameters are: {}",
            crate::error::one_line(&e.to_string()),
            names.join(", ")
        ),
    })?;
    changed.validate()?;
    *scenario = changed;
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
