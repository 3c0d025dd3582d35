//! `arrc.simulate` on an X-Y scenario (docs/model.md § X-Y stage): the preset `circle` or
//! `figure8`, or a scenario file with a `[contour]` table, run by `arrc_sim::run_xy`.
//!
//! The result is a `types.SimpleNamespace` of read-only numpy arrays and dicts:
//!
//! * `t`; per axis `x`, `y` (the axes' true positions), `x_d`, `y_d` (desired), `u_x`, `u_y`
//!   (the controllers' outputs), `e_x`, `e_y` (tracking errors `x1 − y_d`);
//! * the contour's columns (`CONTOUR_SIGNALS`): `x_tool`, `y_tool`, `contour_error`, `phase`,
//!   `eps_hat`;
//! * `axes`: `{"x": {signal: array}, "y": {...}}`, every recorded signal of each axis (the
//!   single-axis names: `y_d`, `y`, `x1`, `e1`, `u`, `theta_hat`, ...);
//! * `contour_metrics` (per revolution, the circular test), `metrics` (`{"x": ..., "y": ...}`,
//!   each axis's single-axis metrics), `controllers` (the name run), `seed`;
//! * `to_mcap(path, *, compression=None, precision=None)`: the run's MCAP log, as
//!   `SimResult.to_mcap` writes a single axis's (`/x/loop`, `/y/loop`, `/contour`, the fault
//!   topics of an axis with faults; the file `arrc-sim run --out` writes for the same run).
//!
//! `controller`: a controller name on both axes, `"pid-cc"` (the cross-coupled PD) or `"X/Y"`.

use std::path::PathBuf;

use arrc_sim::{
    run_xy, RunOptions, XyControllers, XyRecording, XyRunResult, XyScenario, CONTOUR_SIGNALS,
};
use numpy::PyArray1;
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};

use crate::convert::json_to_py;
use crate::error::PySimError;

/// The X-Y scenario `obj` names (an X-Y preset, or a TOML file with `[contour]`), if it is one,
/// and the file it was read from (which its log must never replace).
pub(crate) fn xy_scenario(
    obj: &Bound<'_, PyAny>,
) -> PyResult<Option<(XyScenario, Option<PathBuf>)>> {
    // A str that is not UTF-8 (a surrogate-escaped path) is no preset: it is read as a path.
    let name = obj
        .cast::<PyString>()
        .ok()
        .and_then(|s| s.extract::<String>().ok());
    if let Some(name) = name {
        if XyScenario::preset_names().contains(&name.as_str()) {
            return Ok(Some((XyScenario::preset(&name).map_err(PySimError)?, None)));
        }
    }
    let Ok(path) = obj.extract::<PathBuf>() else {
        return Ok(None);
    };
    if XyScenario::is_xy_file(&path) {
        let scenario = XyScenario::from_file(&path).map_err(PySimError)?;
        Ok(Some((scenario, Some(path))))
    } else {
        Ok(None)
    }
}

/// A read-only float64 array.
fn array<'py>(py: Python<'py>, v: &[f64]) -> PyResult<Bound<'py, PyAny>> {
    let a = PyArray1::from_slice(py, v).into_any();
    a.getattr("flags")?.setattr("writeable", false)?;
    Ok(a)
}

/// Runs `scenario` (see the module docs) with its keyword `overrides` applied.
#[allow(clippy::too_many_arguments)]
pub(crate) fn simulate_xy(
    py: Python<'_>,
    scenario: &XyScenario,
    origin: Option<PathBuf>,
    controller: &Bound<'_, PyAny>,
    seed: Option<u64>,
    duration: Option<f64>,
    profile_given: bool,
    keep_every: u64,
    overrides: Option<&Bound<'_, PyDict>>,
) -> PyResult<Py<PyAny>> {
    let controller: String = controller.extract().map_err(|_| {
        PyTypeError::new_err(
            "argument `controller` must be a str (arc, arrc, arrc-q, pid, pid-cc, X/Y)",
        )
    })?;
    let controllers = XyControllers::parse(&controller).map_err(PySimError)?;
    // Keyword overrides: the keys of `arrc-sim run --set` on X-Y scenarios (`x__plant__mass`,
    // `**{"y.sensors.resolution": 0.0}`, `contour__radius`), arrc_sim::apply_xy_override.
    let mut changed = None;
    for (key, value) in overrides
        .map(|o| o.iter().collect::<Vec<_>>())
        .unwrap_or_default()
    {
        let key: String = key.extract()?;
        let value = crate::convert::toml_value(&value, &key)?;
        let s = changed.get_or_insert_with(|| scenario.clone());
        let kinds = [controllers.x, controllers.y];
        arrc_sim::apply_xy_override(s, kinds, &key, value).map_err(PySimError)?;
    }
    let scenario = changed.as_ref().unwrap_or(scenario);
    if profile_given {
        return Err(PyValueError::new_err(
            "argument `profile`: X-Y scenarios run the ideal profile only",
        ));
    }
    if let Some(d) = duration {
        if !(d.is_finite() && d > 0.0) {
            return Err(PyValueError::new_err(format!(
                "argument `duration` must be finite and > 0 (seconds), got {d}"
            )));
        }
    }
    let options = RunOptions {
        seed,
        duration_s: duration,
    };
    let mut interrupt: Option<PyErr> = None;
    let result = py.detach(|| {
        let mut progress = |_done: u64, _total: u64| match Python::attach(|py| py.check_signals()) {
            Ok(()) => true,
            Err(e) => {
                interrupt = Some(e);
                false
            }
        };
        run_xy(
            scenario,
            controllers,
            &options,
            XyRecording {
                trace_every: Some(keep_every),
                progress: Some(&mut progress),
                sinks: Vec::new(),
            },
        )
    });
    if let Some(e) = interrupt {
        return Err(e);
    }
    let result = result.map_err(PySimError)?;
    let d = namespace(py, &result)?;
    let run = Bound::new(py, XyRun { result, origin })?;
    d.set_item("to_mcap", run.getattr("to_mcap")?)?;
    let ns = py.import("types")?.getattr("SimpleNamespace")?;
    Ok(ns.call((), Some(&d))?.unbind())
}

/// The run behind an X-Y result, for its `to_mcap` (the namespace holds the bound method).
#[pyclass(name = "XyRun", module = "arrc._arrc", frozen)]
pub struct XyRun {
    result: XyRunResult,
    /// The scenario file the run was loaded from: `to_mcap` refuses to replace it.
    origin: Option<PathBuf>,
}

#[pymethods]
impl XyRun {
    /// Writes the kept samples of both axes and the contour as the run's MCAP log (the file
    /// `arrc-sim run --out` writes when every sample is kept). `compression`: "zstd"
    /// (default), "lz4" or "none"; `precision`: "f64" (default) or "f32".
    #[pyo3(signature = (path, *, compression=None, precision=None))]
    fn to_mcap(
        &self,
        py: Python<'_>,
        path: &Bound<'_, PyAny>,
        compression: Option<&Bound<'_, PyAny>>,
        precision: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        let origin = self.origin.as_ref();
        crate::log::to_mcap(py, path, compression, precision, origin, |path, options| {
            self.result.write_mcap(path, options)
        })
    }
}

/// The arrays, dicts and names of an X-Y result (see the module docs).
fn namespace<'py>(py: Python<'py>, r: &XyRunResult) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let column = |axis: &arrc_sim::XyAxisResult, name: &str| -> PyResult<Vec<f64>> {
        Ok(axis.trace.signal(name).map_err(PySimError)?.to_vec())
    };
    d.set_item("t", array(py, &column(&r.x, "t")?)?)?;
    for (suffix, axis) in [("x", &r.x), ("y", &r.y)] {
        d.set_item(suffix, array(py, &column(axis, "x1")?)?)?;
        d.set_item(format!("{suffix}_d"), array(py, &column(axis, "y_d")?)?)?;
        d.set_item(format!("u_{suffix}"), array(py, &column(axis, "u")?)?)?;
        d.set_item(format!("e_{suffix}"), array(py, &column(axis, "e1")?)?)?;
    }
    for s in &CONTOUR_SIGNALS {
        if matches!(s.name, "t" | "x_d" | "y_d") {
            continue;
        }
        let col = r.contour_column(s.name).unwrap_or(&[]);
        d.set_item(s.name, array(py, col)?)?;
    }
    let axes = PyDict::new(py);
    let metrics = PyDict::new(py);
    for (name, axis) in [("x", &r.x), ("y", &r.y)] {
        let signals = PyDict::new(py);
        for s in axis.trace.signals() {
            signals.set_item(s.name, array(py, &column(axis, s.name)?)?)?;
        }
        if let Some((e, rows)) = axis.trace.estimate() {
            let m = crate::controllers::matrix(py, axis.trace.len(), e.len, rows.to_vec())?;
            m.getattr("flags")?.setattr("writeable", false)?;
            signals.set_item(e.name, m)?;
        }
        axes.set_item(name, signals)?;
        let m = serde_json::to_value(&axis.metrics)
            .map_err(|e| PyValueError::new_err(format!("metrics: {e}")))?;
        metrics.set_item(name, json_to_py(py, &m)?)?;
    }
    d.set_item("axes", axes)?;
    d.set_item("metrics", metrics)?;
    let cm = serde_json::to_value(&r.contour)
        .map_err(|e| PyValueError::new_err(format!("contour metrics: {e}")))?;
    d.set_item("contour_metrics", json_to_py(py, &cm)?)?;
    d.set_item("controllers", r.controllers.to_string())?;
    d.set_item("seed", r.scenario.seed)?;
    Ok(d)
}
