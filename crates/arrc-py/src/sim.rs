//! `arrc.simulate` and its result `SimResult`: one run of arrc-sim, arrays out as numpy.

use std::path::PathBuf;

use arrc_sim::{
    apply_override, run, ControllerKind, Hooks, Profile, RunOptions, RunResult, Scenario,
};
use numpy::PyArray1;
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};

use crate::controllers::matrix;
use crate::convert::{arg, opt_f64, path_arg, toml_value};
use crate::error::PySimError;
use crate::mcap_read::py::json;

/// The names of the scenario presets.
#[pyfunction]
fn presets() -> Vec<&'static str> {
    Scenario::preset_names().to_vec()
}

/// A preset name, or a path (str or os.PathLike) of a scenario TOML file.
fn load_scenario(obj: &Bound<'_, PyAny>) -> PyResult<Scenario> {
    let allowed = Scenario::preset_names().join(", ");
    if let Ok(s) = obj.cast::<PyString>() {
        let name: String = s.extract()?;
        if Scenario::preset_names().contains(&name.as_str()) {
            return Ok(Scenario::preset(&name).map_err(PySimError)?);
        }
    }
    let path: PathBuf = obj.extract().map_err(|_| {
        let ty = obj
            .get_type()
            .name()
            .map(|n| n.to_string())
            .unwrap_or_default();
        PyTypeError::new_err(format!(
            "argument `scenario` must be a preset name ({allowed}) or the path of a scenario \
             TOML file (str or os.PathLike), got {ty}"
        ))
    })?;
    if path.is_file() {
        Ok(Scenario::from_file(&path).map_err(PySimError)?)
    } else {
        Err(PyValueError::new_err(format!(
            "argument `scenario`: `{}` is neither a preset (allowed: {allowed}) nor an existing \
             scenario file",
            path.display()
        )))
    }
}

/// `seed` as u64 (`None`: the scenario's own seed).
fn seed_arg(obj: Option<&Bound<'_, PyAny>>) -> PyResult<Option<u64>> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else {
        return Ok(None);
    };
    if obj.is_instance_of::<pyo3::types::PyBool>() || obj.is_instance_of::<pyo3::types::PyFloat>() {
        return Err(PyTypeError::new_err(
            "argument `seed` must be an int in 0..=2**64-1 (or None)",
        ));
    }
    let i: i128 = obj.extract().map_err(|_| {
        PyTypeError::new_err("argument `seed` must be an int in 0..=2**64-1 (or None)")
    })?;
    u64::try_from(i).map(Some).map_err(|_| {
        PyValueError::new_err(format!("argument `seed` must be in 0..=2**64-1, got {i}"))
    })
}

/// Runs one simulation and returns a `SimResult` (numpy arrays, metrics, `to_mcap`).
///
/// `scenario`: a preset name (`presets()`) or the path of a scenario TOML file.
/// `controller`: "arc", "arrc", "dtrc" or "pid". `seed`: the noise seed (None: the scenario's,
/// 0 for every preset). `duration`: seconds, replacing the scenario's. `**overrides`: a
/// parameter of the chosen controller (`k=30`, `gamma=[...]`, `decimation=1`) or a scenario
/// field with levels joined by `__` (`plant__mass=0.03`). The same samples as
/// `arrc-sim run --scenario S --controller C --seed N --duration D --profile P`. `profile`:
/// "ideal" (the scenario as it is) or "paper" (the calibrated cogging and noise of
/// `arrc-sim paper`), applied before the overrides. The GIL is released while it runs.
#[pyfunction]
#[pyo3(signature = (scenario, controller, *, seed=None, duration=None, profile=None, **overrides))]
fn simulate(
    py: Python<'_>,
    scenario: &Bound<'_, PyAny>,
    controller: &Bound<'_, PyAny>,
    seed: Option<&Bound<'_, PyAny>>,
    duration: Option<&Bound<'_, PyAny>>,
    profile: Option<&Bound<'_, PyAny>>,
    overrides: Option<&Bound<'_, PyDict>>,
) -> PyResult<PySimResult> {
    let controller: String = arg(controller, "controller", "a str (arc, arrc, dtrc, pid)")?;
    let duration = opt_f64(duration, "duration")?;
    let profile = match profile {
        None => Profile::Ideal,
        Some(p) if p.is_none() => Profile::Ideal,
        Some(p) => {
            let name: String = arg(p, "profile", "a str (\"ideal\" or \"paper\")")?;
            Profile::from_name(&name).ok_or_else(|| {
                PyValueError::new_err(format!(
                    "argument `profile` must be \"ideal\" or \"paper\", got {name:?}"
                ))
            })?
        }
    };
    let mut sc = profile.apply(load_scenario(scenario)?);
    let kind: ControllerKind = controller
        .parse()
        .map_err(|e: arrc_sim::SimError| PyValueError::new_err(e.to_string()))?;
    if let Some(overrides) = overrides {
        for (key, value) in overrides.iter() {
            let key: String = key.extract()?;
            let value = toml_value(&value, &key)?;
            apply_override(&mut sc, kind, &key, value).map_err(PySimError)?;
        }
    }
    if let Some(d) = duration {
        if !(d.is_finite() && d > 0.0) {
            return Err(PyValueError::new_err(format!(
                "argument `duration` must be finite and > 0 (seconds), got {d}"
            )));
        }
    }
    let options = RunOptions {
        seed: seed_arg(seed)?,
        duration_s: duration,
    };
    // The run is pure Rust and may take seconds: release the GIL so that other Python threads
    // (e.g. more simulations in a ThreadPoolExecutor) run meanwhile.
    let result = py
        .detach(|| run(&sc, kind, &options, Hooks::default()))
        .map_err(PySimError)?;
    PySimResult::new(py, result, options.seed.unwrap_or(sc.seed))
}

/// The result of `arrc.simulate`: the recorded signals as numpy arrays, the metrics, and the
/// run itself (for `to_mcap`).
#[pyclass(name = "SimResult", module = "arrc._arrc", frozen)]
pub struct PySimResult {
    result: RunResult,
    arrays: Py<PyDict>,
    metrics: Py<PyDict>,
    scenario_toml: String,
    seed: u64,
}

/// The 1-D signals of the trace, by the name Python sees.
const SIGNALS: [&str; 17] = [
    "t",
    "y_d",
    "v_d",
    "a_d",
    "y",
    "v",
    "x1",
    "x2",
    "e",
    "e1",
    "xi",
    "u",
    "u_a",
    "u_s1",
    "u_s2",
    "u_applied",
    "d",
];

impl PySimResult {
    fn new(py: Python<'_>, result: RunResult, seed: u64) -> PyResult<Self> {
        let tr = &result.trace;
        let arrays = PyDict::new(py);
        let columns: [&Vec<f64>; 17] = [
            &tr.t,
            &tr.y_d,
            &tr.v_d,
            &tr.a_d,
            &tr.y,
            &tr.v,
            &tr.x1,
            &tr.x2,
            &tr.e1,
            &tr.e1,
            &tr.xi,
            &tr.u,
            &tr.u_a,
            &tr.u_s1,
            &tr.u_s2,
            &tr.u_applied,
            &tr.d,
        ];
        // Read-only: `to_mcap` writes the Rust copy, so an edited array would silently not be
        // what the log holds.
        for (name, col) in SIGNALS.iter().zip(columns) {
            let a = PyArray1::from_slice(py, col);
            a.getattr("flags")?.setattr("writeable", false)?;
            arrays.set_item(*name, a)?;
        }
        let n = tr.t.len();
        let width = tr.estimate_len;
        let theta = if width == 0 || tr.theta_hat.len() != n * width {
            matrix(py, n, 0, Vec::new())?
        } else {
            matrix(py, n, width, tr.theta_hat.clone())?
        };
        theta.getattr("flags")?.setattr("writeable", false)?;
        arrays.set_item("theta_hat", theta)?;
        let metrics_json = serde_json::to_value(&result.metrics)
            .map_err(|e| PyValueError::new_err(format!("metrics: {e}")))?;
        let metrics = json(py, &metrics_json)?.cast_into::<PyDict>()?;
        let scenario_toml = result.scenario.to_toml_string().map_err(PySimError)?;
        Ok(Self {
            result,
            arrays: arrays.unbind(),
            metrics: metrics.unbind(),
            scenario_toml,
            seed,
        })
    }

    fn get<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyAny>> {
        match self.arrays.bind(py).get_item(name)? {
            Some(a) => Ok(a),
            None => Err(PyValueError::new_err(format!("no signal `{name}`"))),
        }
    }
}

/// One `#[pymethods]` block (PyO3 allows one per class without `multiple-pymethods`): a getter
/// per signal, then the methods given after the list.
macro_rules! sim_result_methods {
    ([$($name:ident: $doc:literal),* $(,)?] $($rest:tt)*) => {
        #[pymethods]
        impl PySimResult {
            $(
                #[doc = $doc]
                #[getter]
                fn $name<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
                    self.get(py, stringify!($name))
                }
            )*
            $($rest)*
        }
    };
}

sim_result_methods! {[
    t: "Sample times, s.",
    y_d: "Desired position, m.",
    v_d: "Desired velocity, m/s.",
    a_d: "Desired acceleration, m/s².",
    y: "Measured (quantised, possibly noisy) position, m.",
    v: "Estimated (measured) velocity, m/s.",
    x1: "True position, m.",
    x2: "True velocity, m/s.",
    e: "Tracking error on the true position, e1 = x1 - y_d, m (what the metrics use).",
    e1: "Same array as `e`.",
    xi: "Error metric ξ = ė1 + l1 e1 (44), m/s.",
    u: "Controller output u, V.",
    u_a: "Model compensation u_a, V.",
    u_s1: "Robust feedback u_s1, V.",
    u_s2: "Robust term u_s2, V.",
    u_applied: "Saturated input applied to the plant, V.",
    d: "Disturbance, V.",
    theta_hat: "Estimates, samples × N: θ̂ (N = 4) for ARC, φ̂_d for ARRC and u_r for DTRC \
                 (N = 1), none for PID (N = 0).",
]
    /// The SPEC §3 metrics: transient, final_error, convergence_time, chattering, period_s,
    /// per_period (list of dicts).
    #[getter]
    fn metrics<'py>(&self, py: Python<'py>) -> Bound<'py, PyDict> {
        self.metrics.bind(py).clone()
    }

    /// Every array by name (a new dict of the same arrays).
    fn arrays<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        self.arrays.bind(py).copy()
    }

    /// The scenario that ran (with the overrides and duration applied), as TOML text.
    #[getter]
    fn scenario(&self) -> &str {
        &self.scenario_toml
    }

    /// The scenario's name.
    #[getter]
    fn scenario_name(&self) -> &str {
        &self.result.scenario.name
    }

    /// The controller's name (`arc`, `arrc`, `dtrc`, `pid`).
    #[getter]
    fn controller(&self) -> &'static str {
        self.result.controller.name()
    }

    /// The controller's parameters, as text (as written in the MCAP metadata).
    #[getter]
    fn controller_params(&self) -> &str {
        &self.result.controller_params
    }

    /// The noise seed used.
    #[getter]
    fn seed(&self) -> u64 {
        self.seed
    }

    /// Number of samples held because of a non-finite value.
    #[getter]
    fn held(&self) -> u64 {
        self.result.trace.held
    }

    /// Writes the run as an MCAP log (the same file `arrc-sim run --out` writes).
    fn to_mcap(&self, py: Python<'_>, path: &Bound<'_, PyAny>) -> PyResult<()> {
        let path = path_arg(path, "path")?;
        // Encoding and compressing the log is pure Rust: release the GIL meanwhile.
        py.detach(|| self.result.write_mcap(&path))
            .map_err(PySimError)?;
        Ok(())
    }

    fn __len__(&self) -> usize {
        self.result.trace.t.len()
    }

    fn __repr__(&self) -> String {
        let m = &self.result.metrics;
        format!(
            "SimResult(scenario={:?}, controller={:?}, seed={}, samples={}, transient={:.3e} m, \
             final_error={:.3e} m, convergence_time={:.4} s)",
            self.result.scenario.name,
            self.result.controller.name(),
            self.seed,
            self.result.trace.t.len(),
            m.transient,
            m.final_error,
            m.convergence_time,
        )
    }
}

/// Adds `simulate`, `presets` and `SimResult` to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PySimResult>()?;
    let names: Vec<&'static str> = ControllerKind::ALL.iter().map(|k| k.name()).collect();
    m.add("CONTROLLERS", pyo3::types::PyTuple::new(m.py(), names)?)?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(presets, m)?)?;
    Ok(())
}
