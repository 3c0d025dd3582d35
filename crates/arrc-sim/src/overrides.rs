//! Changing one parameter of a scenario or of its controller by name (Python's `**overrides`,
//! the CLI's `--set key=value`).

use serde::Deserialize;

use crate::controllers::{config_from_table, parameter_names, ControllerKind};
use crate::controllers::{ArcConfig, ArrcConfig, DtrcConfig, PidConfig};
use crate::error::{Result, SimError};
use crate::scenario::Scenario;

/// Sets `key = value` on `scenario` for a run of `controller`.
///
/// A `key` that names a parameter of `controller` (`k`, `gamma`, `decimation`, ...) goes to the
/// scenario's `[controller.<name>]` table; any other key is a scenario path whose levels are
/// separated by `.` or `__` (`duration_s`, `plant.mass`, `sensors__position_noise_std`). The
/// changed scenario is parsed and validated again, so an unknown name or a bad value is refused
/// with a message naming it, and `scenario` is left unchanged on error.
pub fn apply_override(
    scenario: &mut Scenario,
    controller: ControllerKind,
    key: &str,
    value: toml::Value,
) -> Result<()> {
    let names = parameter_names(controller);
    if names.iter().any(|n| n == key) {
        let mut tables = scenario.controller.clone();
        let table = match controller {
            ControllerKind::Arc => &mut tables.arc,
            ControllerKind::Arrc => &mut tables.arrc,
            ControllerKind::Dtrc => &mut tables.dtrc,
            ControllerKind::Pid => &mut tables.pid,
        };
        table.insert(key.to_string(), value);
        let name = controller.name();
        match controller {
            ControllerKind::Arc => config_from_table::<ArcConfig>(name, table).map(drop)?,
            ControllerKind::Arrc => config_from_table::<ArrcConfig>(name, table).map(drop)?,
            ControllerKind::Dtrc => config_from_table::<DtrcConfig>(name, table).map(drop)?,
            ControllerKind::Pid => config_from_table::<PidConfig>(name, table).map(drop)?,
        }
        scenario.controller = tables;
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
        field: key.to_string(),
        reason: format!(
            "{}; controller `{controller}` parameters are: {}",
            e.to_string().trim(),
            names.join(", ")
        ),
    })?;
    changed.validate()?;
    *scenario = changed;
    Ok(())
}

fn bad_key(key: &str, controller: ControllerKind, names: &[String]) -> SimError {
    SimError::Inconsistent {
        field: key.to_string(),
        reason: format!(
            "not a scenario field or a `{controller}` parameter ({})",
            names.join(", ")
        ),
    }
}
