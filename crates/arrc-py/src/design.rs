//! `arrc.design`: arrc-sim's design from the bounds (47)-(50) (`arrc_sim::design`) as a dict.

use arrc_sim::design::{
    design as run_design, payload_sweep as run_payload_sweep, DesignOptions, ParamRange,
};
use arrc_sim::{apply_override, ControllerKind, Scenario};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};

use crate::convert::{arg, json_to_py, opt_f64, toml_value, vec_f64};
use crate::error::PySimError;
use crate::sim::load_scenario;

/// The bounds (47) of a scenario's stage, the smallest gains of (50), the bound h of (49) and
/// the verdict on the scenario's own gains, as `arrc-sim design` prints them: a dict with the
/// report's fields (`gammas`, `minimal`, `settings`, `margins`, `holds`, `payload_limits`, ...)
/// and `payload_sweep` (a list of rows, or None).
///
/// `scenario`: a preset name or a scenario TOML file. `controller`: "arc", "arrc" or
/// "arrc-q". `l1`: the l1 of the minimal gains (None: the scenario's). `payload_max_kg`: the
/// largest payload of the mass range. `ranges`: a dict of stage parameter ranges,
/// `{"plant.viscous_friction": (0.05, 0.2), ...}` (names as `arrc-sim design --range`; the
/// design then holds for every plant inside them). `payload_sweep`: largest payloads (kg) to check the
/// scenario's gains at. `**overrides`: controller settings or scenario fields, as for
/// `simulate` (the controller's own l1, which its gains are checked at, is
/// `controller__arc__l1=...`). An unknown scenario raises `arrc.ScenarioError`, a bad setting
/// or a controller without the law (49) `arrc.ParameterError`.
#[pyfunction]
#[pyo3(signature = (scenario, controller="arc", *, l1=None, payload_max_kg=None, ranges=None, payload_sweep=None, **overrides))]
#[allow(clippy::too_many_arguments)] // the Python signature: one argument per keyword
pub fn design<'py>(
    py: Python<'py>,
    scenario: &Bound<'py, PyAny>,
    controller: &str,
    l1: Option<&Bound<'py, PyAny>>,
    payload_max_kg: Option<&Bound<'py, PyAny>>,
    ranges: Option<&Bound<'py, PyDict>>,
    payload_sweep: Option<&Bound<'py, PyAny>>,
    overrides: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyAny>> {
    let kind: ControllerKind = controller.parse().map_err(PySimError)?;
    let mut sc = match scenario.cast::<PyString>() {
        Ok(s) => {
            let name: String = s.extract()?;
            let is_file = std::path::Path::new(&name).is_file();
            if !is_file && !Scenario::preset_names().contains(&name.as_str()) {
                // Not a file either: the unknown-preset error, as arrc.ScenarioError.
                Scenario::preset(&name).map_err(PySimError)?
            } else {
                load_scenario(scenario)?
            }
        }
        Err(_) => load_scenario(scenario)?,
    };
    if let Some(overrides) = overrides {
        for (key, value) in overrides.iter() {
            let key: String = arg(&key, "overrides", "str keys")?;
            apply_override(&mut sc, kind, &key, toml_value(&value, &key)?).map_err(PySimError)?;
        }
    }
    let options = DesignOptions {
        controller: kind,
        l1: opt_f64(l1, "l1")?,
        payload_max_kg: opt_f64(payload_max_kg, "payload_max_kg")?,
        ranges: match ranges {
            Some(r) => param_ranges(r)?,
            None => Vec::new(),
        },
    };
    let payloads = match payload_sweep {
        Some(p) if !p.is_none() => Some(vec_f64(p, "payload_sweep")?),
        _ => None,
    };
    let (report, rows) = py.detach(|| -> Result<_, PySimError> {
        let report = run_design(&sc, &options)?;
        let rows = match &payloads {
            Some(p) => Some(run_payload_sweep(&sc, &options, p)?),
            None => None,
        };
        Ok((report, rows))
    })?;
    let mut value = serde_json::to_value(&report)
        .map_err(|e| pyo3::exceptions::PyValueError::new_err(e.to_string()))?;
    if let serde_json::Value::Object(m) = &mut value {
        let rows = serde_json::to_value(&rows)
            .map_err(|e| pyo3::exceptions::PyValueError::new_err(e.to_string()))?;
        m.insert("payload_sweep".into(), rows);
    }
    json_to_py(py, &value)
}

/// `{name: (lo, hi)}` as [`ParamRange`]s: str keys, two numbers each (`TypeError`/`ValueError`
/// naming the entry otherwise); the names and values are checked by the design.
fn param_ranges(ranges: &Bound<'_, PyDict>) -> PyResult<Vec<ParamRange>> {
    if ranges.len() > arrc_sim::design::RANGED.len() {
        return Err(pyo3::exceptions::PyValueError::new_err(format!(
            "ranges: {} entries; the design takes at most {} parameters as ranges",
            ranges.len(),
            arrc_sim::design::RANGED.len()
        )));
    }
    ranges
        .iter()
        .map(|(key, value)| {
            let name: String = arg(&key, "ranges", "str keys")?;
            let ends = vec_f64(&value, &format!("ranges[{name:?}]"))?;
            match ends[..] {
                [lo, hi] => Ok(ParamRange { name, lo, hi }),
                _ => Err(pyo3::exceptions::PyValueError::new_err(format!(
                    "ranges[{name:?}]: expected (lo, hi), got {} numbers",
                    ends.len()
                ))),
            }
        })
        .collect()
}

/// Adds `design` to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(design, m)?)
}
