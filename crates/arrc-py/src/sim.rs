//! `arrc.simulate` and its result `SimResult`: one run of arrc-sim, arrays out as numpy.

use std::path::PathBuf;

use arrc_sim::{
    apply_override, parameter_names, run_controller, set_parameter, ControllerKind, Recording,
    RunController, RunOptions, RunResult, Scenario, SimController, FORMS,
};
use numpy::PyArray1;
use pyo3::exceptions::{PyAttributeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{IntoPyDict, PyDict, PyModule, PyString};

use crate::controllers::{matrix, PyController};
use crate::convert::{json_to_py, opt_f64, parameter_value, profile_arg, toml_value};
use crate::custom::{python_controller, FirstError, PyStepper};
use crate::error::PySimError;

/// The names of the single-axis scenario presets (`simulate` returns a `SimResult`).
#[pyfunction]
fn presets() -> Vec<&'static str> {
    Scenario::preset_names().to_vec()
}

/// The names of the X-Y scenario presets (`simulate` returns a namespace of both axes), kept
/// apart from `presets()` so that code running each of those on a single axis keeps working.
#[pyfunction]
fn xy_presets() -> Vec<&'static str> {
    arrc_sim::XyScenario::preset_names().to_vec()
}

/// The scenario file `obj` names, if it is one (not a preset): the file a log must not
/// replace.
fn scenario_file(obj: &Bound<'_, PyAny>) -> Option<PathBuf> {
    if let Ok(name) = obj.extract::<String>() {
        if Scenario::preset_names().contains(&name.as_str()) {
            return None;
        }
    }
    obj.extract::<PathBuf>().ok().filter(|p| p.is_file())
}

/// A preset name, or a path (str or os.PathLike) of a scenario TOML file.
pub(crate) fn load_scenario(obj: &Bound<'_, PyAny>) -> PyResult<Scenario> {
    let allowed = Scenario::preset_names().join(", ");
    // A str that is not valid UTF-8 (a surrogate-escaped file name) is no preset: it is read
    // as a path below (os.fsencode), not refused with a UnicodeEncodeError naming nothing.
    if let Ok(s) = obj.cast::<PyString>() {
        if let Some(name) = s
            .extract::<String>()
            .ok()
            .filter(|n| Scenario::preset_names().contains(&n.as_str()))
        {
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
pub(crate) fn seed_arg(obj: Option<&Bound<'_, PyAny>>) -> PyResult<Option<u64>> {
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

/// `keep_every` as a count >= 1.
fn keep_every_arg(obj: Option<&Bound<'_, PyAny>>) -> PyResult<u64> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else {
        return Ok(1);
    };
    let what = "argument `keep_every` must be an int >= 1 (1 keeps every sample)";
    if obj.is_instance_of::<pyo3::types::PyBool>() || obj.is_instance_of::<pyo3::types::PyFloat>() {
        return Err(PyTypeError::new_err(what));
    }
    let i: i128 = obj.extract().map_err(|_| PyTypeError::new_err(what))?;
    match u64::try_from(i) {
        Ok(n) if n >= 1 => Ok(n),
        _ => Err(PyValueError::new_err(format!("{what}, got {i}"))),
    }
}

/// Runs one simulation and returns a `SimResult` (numpy arrays, metrics, `to_mcap`).
///
/// `scenario`: a preset name (`presets()`) or the path of a scenario TOML file.
/// `controller`: "arc", "arrc", "dtrc" or "pid"; or a controller object (`arrc.ARC(k=30)`:
/// a copy of it runs from its current state, at the speed of the named form, the object is left
/// as it is); or your own controller: a callable `f(t, y, v, y_d, v_d, a_d) -> u` or an object
/// with such a `step` method, called once per sample with the inputs the built-in controllers
/// get (time s, measured position m and velocity m/s, desired position, velocity,
/// acceleration) and returning u in V (its result's `controller` is
/// `python:<module>.<qualname>`, it has the one signal `u` and no `controller_params`, and its
/// log is written like any other; an exception stops the run at that sample and is raised as
/// it is; a small Python PD costs about 1.1 µs per sample more than the built-in `pid`,
/// benches/README.md § Python loop routes).
/// `seed`: the noise seed (None: the scenario's,
/// 0 for every preset). `duration`: seconds, replacing the scenario's. `profile`: "ideal" (the
/// scenario as it is) or "paper" (the calibrated cogging and noise of `arrc-sim paper`), applied
/// before the overrides. `keep_every`: keep every n-th sample in the result (the metrics use
/// every sample). `**overrides`: a field of the chosen controller's settings (the keywords of
/// its class, `k=30`, `gamma=[...]`, `decimation=1`; None: its default) or a scenario field
/// with levels joined by `__` or `.` (`plant__mass=0.03`; `plant="linear"`: friction and
/// cogging off, only the mass and damping of (43) remain), through `arrc_sim::apply_override`
/// (the path of the CLI's `--set`). The same samples as `arrc-sim run`. The GIL is released
/// while it runs; Ctrl-C raises KeyboardInterrupt.
///
/// An X-Y scenario (`circle`, `figure8`, a file with `[contour]`) returns a
/// `types.SimpleNamespace` of both axes' arrays (`x`, `y`, `x_d`, `y_d`, `u_x`, `u_y`, ...) and
/// `contour_error` instead (crates/arrc-py/src/xy.rs).
#[pyfunction]
#[pyo3(signature = (scenario, controller, *, seed=None, duration=None, profile=None, keep_every=None, **overrides))]
#[allow(clippy::too_many_arguments)]
fn simulate(
    py: Python<'_>,
    scenario: &Bound<'_, PyAny>,
    controller: &Bound<'_, PyAny>,
    seed: Option<&Bound<'_, PyAny>>,
    duration: Option<&Bound<'_, PyAny>>,
    profile: Option<&Bound<'_, PyAny>>,
    keep_every: Option<&Bound<'_, PyAny>>,
    overrides: Option<&Bound<'_, PyDict>>,
) -> PyResult<Py<PyAny>> {
    // X-Y scenarios (`circle`, `figure8`, a file with `[contour]`): crates/arrc-py/src/xy.rs.
    if let Some((xy, origin)) = crate::xy::xy_scenario(scenario)? {
        let profile = profile_arg(profile)? != arrc_sim::Profile::Ideal;
        let (seed, duration) = (seed_arg(seed)?, opt_f64(duration, "duration")?);
        let every = keep_every_arg(keep_every)?;
        return crate::xy::simulate_xy(
            py, &xy, origin, controller, seed, duration, profile, every, overrides,
        );
    }
    let duration = opt_f64(duration, "duration")?;
    let keep_every = keep_every_arg(keep_every)?;
    let profile = profile_arg(profile)?;
    let origin = scenario_file(scenario);
    let mut sc = profile.apply(load_scenario(scenario)?);
    let chosen = Chosen::read(controller)?;
    let kind = chosen.kind(&sc)?;
    if let Some(overrides) = overrides {
        let names = parameter_names(kind, sc.system).map_err(PySimError)?;
        for (key, value) in overrides.iter() {
            let key: String = key.extract()?;
            if !matches!(chosen, Chosen::Kind(_)) && names.contains(&key) {
                return Err(PyTypeError::new_err(format!(
                    "simulate: `{key}` is a controller parameter; with a controller object, \
                     set it on the object"
                )));
            }
            if value.is_none() && names.contains(&key) {
                // None: the controller's default.
                set_parameter(&mut sc, kind, &key, None).map_err(PySimError)?;
                continue;
            }
            if crate::plant::plant_preset(&mut sc, &key, &value)? {
                continue;
            }
            // A controller parameter is never a table; a scenario field may be (`faults`).
            let value = if names.contains(&key) {
                parameter_value(&value, &key)?
            } else {
                toml_value(&value, &key)?
            };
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
    let (controller, ctrl, first_error) = chosen.build(py, &sc, &options)?;
    let python = first_error.is_some();
    // The run is pure Rust and may take seconds: release the GIL so that other Python threads
    // run meanwhile, re-taking it every 1000 samples to check for Ctrl-C.
    let mut interrupt: Option<PyErr> = None;
    let stop = |first_error: &Option<FirstError>| {
        first_error.as_ref().and_then(|e| {
            e.lock()
                .unwrap_or_else(std::sync::PoisonError::into_inner)
                .take()
        })
    };
    let run = |interrupt: &mut Option<PyErr>| {
        let mut progress = |_done: u64, _total: u64| {
            let e = match stop(&first_error) {
                Some(e) => Some(e),
                None => Python::attach(|py| py.check_signals()).err(),
            };
            match e {
                None => true,
                Some(e) => {
                    *interrupt = Some(e);
                    false
                }
            }
        };
        run_controller(
            &sc,
            controller,
            ctrl,
            &options,
            Recording {
                trace_every: Some(keep_every),
                sinks: Vec::new(),
                progress: Some(&mut progress),
            },
        )
    };
    // A Python controller needs the GIL at every sample: its run keeps it.
    let result = if python {
        run(&mut interrupt)
    } else {
        py.detach(|| run(&mut interrupt))
    };
    if let Some(e) = interrupt.or_else(|| stop(&first_error)) {
        return Err(e);
    }
    let result = result.map_err(PySimError)?;
    let r = PySimResult::new(py, result, options.seed.unwrap_or(sc.seed), origin)?;
    Ok(Py::new(py, r)?.into_any())
}

/// The `controller` argument of `simulate`.
enum Chosen {
    /// A built-in controller by name, with the scenario's settings.
    Kind(ControllerKind),
    /// A controller object of this module (run as a copy).
    Object(Py<PyController>),
    /// A Python callable (or an object's `step`).
    Python(Py<PyAny>),
}

impl Chosen {
    fn read(obj: &Bound<'_, PyAny>) -> PyResult<Self> {
        if let Ok(name) = obj.cast::<PyString>() {
            let name: String = name.extract()?;
            return Ok(Chosen::Kind(name.parse().map_err(PySimError)?));
        }
        if let Ok(c) = obj.cast::<PyController>() {
            return Ok(Chosen::Object(c.clone().unbind()));
        }
        let f = match crate::custom::step_callable(obj) {
            Some(f) => f,
            None => {
                return Err(PyTypeError::new_err(format!(
                    "argument `controller` must be a controller name ({}), a controller object \
                     (arrc.ARC(), ...), a callable f(t, y, v, y_d, v_d, a_d) -> u or an object \
                     with such a `step` method, got {}",
                    ControllerKind::ALL.map(|k| k.name()).join(", "),
                    crate::convert::type_name(obj)
                )))
            }
        };
        Ok(Chosen::Python(f.unbind()))
    }

    /// The kind whose settings the overrides are read against.
    fn kind(&self, sc: &Scenario) -> PyResult<ControllerKind> {
        Ok(match self {
            Chosen::Kind(k) => *k,
            Chosen::Object(c) => Python::attach(|py| c.borrow(py).settings_kind()),
            Chosen::Python(_) => python_kind(sc)?,
        })
    }

    /// What the result records as the controller, the controller, and for a Python
    /// controller its error slot.
    fn build(
        &self,
        py: Python<'_>,
        sc: &Scenario,
        options: &RunOptions,
    ) -> PyResult<(RunController, Box<dyn SimController>, Option<FirstError>)> {
        let prepared = arrc_sim::prepare(sc, options).map_err(PySimError)?;
        match self {
            Chosen::Kind(kind) => {
                let settings = prepared
                    .controller
                    .settings(*kind, prepared.system)
                    .map_err(PySimError)?;
                let ctrl = settings
                    .build(&arrc_sim::loop_info(&prepared))
                    .map_err(PySimError)?;
                Ok((settings.into(), ctrl, None))
            }
            Chosen::Object(c) => {
                let c = c.borrow(py);
                let (ts, own) = (prepared.sample_time(), c.info().ts);
                if (ts - own).abs() > 1e-12 * ts {
                    return Err(PyValueError::new_err(format!(
                        "simulate: the controller was built for ts = {own} s, the scenario \
                         samples every {ts} s (build it with ts={ts})"
                    )));
                }
                let settings = c.settings()?;
                if settings.system() != prepared.system {
                    return Err(PyValueError::new_err(format!(
                        "simulate: the controller runs on the {} system, the scenario is {}",
                        settings.system().name(),
                        prepared.system.name()
                    )));
                }
                Ok((settings.into(), c.boxed_copy(py)?, None))
            }
            Chosen::Python(f) => {
                let name = python_controller(f.bind(py));
                let error = FirstError::default();
                let ctrl = Box::new(PyStepper::new(f.clone_ref(py), error.clone()));
                Ok((RunController::Python(name), ctrl, Some(error)))
            }
        }
    }
}

/// The form whose parameter names a Python controller's overrides are checked against (a
/// Python controller has none of them: `simulate` refuses them): the first registered on the
/// scenario's system.
pub(crate) fn python_kind(sc: &Scenario) -> PyResult<ControllerKind> {
    FORMS
        .iter()
        .find(|f| f.system == sc.system)
        .map(|f| f.kind)
        .ok_or_else(|| PyValueError::new_err("simulate: no controller runs on this system"))
}

/// The result of `arrc.simulate`: every recorded signal by its name (numpy, read-only, built on
/// first use), the metrics, and the run itself (for `to_mcap`).
#[pyclass(name = "SimResult", module = "arrc._arrc", frozen)]
pub struct PySimResult {
    result: RunResult,
    arrays: Py<PyDict>,
    metrics: Py<PyDict>,
    scenario_toml: String,
    seed: u64,
    /// The scenario file the run was loaded from: `to_mcap` refuses to replace it.
    origin: Option<PathBuf>,
}

/// Aliases of trace columns: the Python result's `e` is the signal table's `e1`
/// (docs/model.md § Signals).
const ALIASES: [(&str, &str); 1] = [("e", "e1")];

impl PySimResult {
    fn new(
        py: Python<'_>,
        result: RunResult,
        seed: u64,
        origin: Option<PathBuf>,
    ) -> PyResult<Self> {
        let metrics_json = serde_json::to_value(&result.metrics)
            .map_err(|e| PyValueError::new_err(format!("metrics: {e}")))?;
        let metrics = json_to_py(py, &metrics_json)?.cast_into::<PyDict>()?;
        let scenario_toml = result.scenario.to_toml_string().map_err(PySimError)?;
        Ok(Self {
            result,
            arrays: PyDict::new(py).unbind(),
            metrics: metrics.unbind(),
            scenario_toml,
            seed,
            origin,
        })
    }

    /// Every name an array is available under: the signals, the aliases, the estimate's name
    /// and `estimate`.
    fn names(&self) -> Vec<&str> {
        let tr = &self.result.trace;
        let mut names: Vec<&str> = tr.signals().iter().map(|s| s.name).collect();
        names.extend(ALIASES.iter().map(|a| a.0));
        if let Some(e) = self.result.estimate {
            names.push(e.name);
        }
        names.push("estimate");
        names
    }

    /// The array `name` (built once, read-only: `to_mcap` writes the Rust copy, so an edited
    /// array would silently not be what the log holds).
    fn get<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Option<Bound<'py, PyAny>>> {
        let cache = self.arrays.bind(py);
        if let Some(a) = cache.get_item(name)? {
            return Ok(Some(a));
        }
        let column = ALIASES.iter().find(|a| a.0 == name).map_or(name, |a| a.1);
        let tr = &self.result.trace;
        let array = if let Some(col) = tr.column(column) {
            PyArray1::from_slice(py, col).into_any()
        } else if name == "estimate" || self.result.estimate.is_some_and(|e| e.name == name) {
            let (width, rows) = tr.estimate().map_or((0, &[][..]), |(e, r)| (e.len, r));
            matrix(py, tr.len(), width, rows.to_vec())?.into_any()
        } else {
            return Ok(None);
        };
        array.getattr("flags")?.setattr("writeable", false)?;
        // One array per name (`r.e is r.e1`).
        if column != name {
            if let Some(a) = self.get(py, column)? {
                cache.set_item(name, &a)?;
                return Ok(Some(a));
            }
        }
        cache.set_item(name, &array)?;
        Ok(Some(array))
    }
}

/// `module`, or an ImportError saying which method needs it.
fn import_optional<'py>(
    py: Python<'py>,
    module: &str,
    method: &str,
) -> PyResult<Bound<'py, PyModule>> {
    py.import(module).map_err(|_| {
        pyo3::exceptions::PyImportError::new_err(format!(
            "SimResult.{method} needs {module} (pip install {module})"
        ))
    })
}

impl PySimResult {
    /// `({column: array}, {column: unit}, t)` of the kept samples, for the tables.
    #[allow(clippy::type_complexity)]
    fn columns<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, PyDict>, Bound<'py, PyDict>, Bound<'py, PyAny>)> {
        let cols = PyDict::new(py);
        let units = PyDict::new(py);
        let t = self
            .get(py, "t")?
            .ok_or_else(|| PyValueError::new_err("no time column"))?;
        for s in self.result.trace.signals() {
            if s.name == "t" {
                continue;
            }
            if let Some(a) = self.get(py, s.name)? {
                cols.set_item(s.name, a)?;
                units.set_item(s.name, s.unit)?;
            }
        }
        if let Some((e, rows)) = self.result.trace.estimate() {
            let n = self.result.trace.len();
            for j in 0..e.len {
                let col: Vec<f64> = (0..n)
                    .map(|i| rows.get(i * e.len + j).copied().unwrap_or(f64::NAN))
                    .collect();
                let name = format!("{}_{j}", e.name);
                cols.set_item(&name, PyArray1::from_vec(py, col))?;
                units.set_item(&name, e.unit)?;
            }
        }
        Ok((cols, units, t))
    }
}

#[pymethods]
impl PySimResult {
    /// Every recorded signal by its name (`r.e1`, `r.u`, `r.theta_hat`, `r.u_r`, ...).
    fn __getattr__<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyAny>> {
        self.get(py, name)?.ok_or_else(|| {
            PyAttributeError::new_err(format!(
                "SimResult of `{}` has no signal `{name}`; it has {}",
                self.result.controller.name(),
                self.names().join(", ")
            ))
        })
    }

    fn __dir__(&self) -> Vec<String> {
        let mut names: Vec<String> = self.names().iter().map(|s| s.to_string()).collect();
        names.extend(
            [
                "metrics",
                "arrays",
                "signals",
                "scenario",
                "scenario_name",
                "controller",
                "controller_params",
                "seed",
                "held",
                "saturated",
                "rejected",
                "samples",
                "keep_every",
                "to_mcap",
                "to_pandas",
                "to_xarray",
            ]
            .map(String::from),
        );
        names
    }

    /// Every array by name (a new dict of the same arrays): the signals, `e`, the estimate by
    /// its name and `estimate`.
    fn arrays<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for name in self.names() {
            if let Some(a) = self.get(py, name)? {
                d.set_item(name, a)?;
            }
        }
        Ok(d)
    }

    /// `{name: {"unit": ..., "description": ...}}` of every recorded signal and the estimate.
    #[getter]
    fn signals<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        let entry = |unit: &str, description: &str| -> PyResult<Bound<'py, PyDict>> {
            let e = PyDict::new(py);
            e.set_item("unit", unit)?;
            e.set_item("description", description)?;
            Ok(e)
        };
        for s in self.result.trace.signals() {
            d.set_item(s.name, entry(s.unit, s.description)?)?;
        }
        if let Some(e) = self.result.estimate {
            d.set_item(e.name, entry(e.unit, e.description)?)?;
        }
        Ok(d)
    }

    /// The metrics of docs/model.md § Metrics (of every sample, whatever `keep_every`):
    /// transient, final_error, convergence_time, chattering, period_s, per_period (list of
    /// dicts).
    #[getter]
    fn metrics<'py>(&self, py: Python<'py>) -> Bound<'py, PyDict> {
        self.metrics.bind(py).clone()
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

    /// The controller's name (`arc`, `arrc`, `dtrc`, `pid`, ...; a Python controller:
    /// `python:<module>.<qualname>`), as the log's metadata `controller` records it.
    #[getter]
    fn controller(&self) -> &str {
        self.result.controller.name()
    }

    /// The controller's settings as run (defaults filled in), as a dict `{field: value}` (the
    /// log's metadata records the same values as JSON text); `{}` for a Python controller.
    #[getter]
    fn controller_params<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let Some(settings) = self.result.controller.settings() else {
            return Ok(PyDict::new(py).into_any());
        };
        let params = settings.to_json().map_err(PySimError)?;
        json_to_py(py, &params)
    }

    /// The noise seed used.
    #[getter]
    fn seed(&self) -> u64 {
        self.seed
    }

    /// Number of samples the controller held because of a non-finite value.
    #[getter]
    fn held(&self) -> u64 {
        self.result.held
    }

    /// Number of samples whose output the controller clamped.
    #[getter]
    fn saturated(&self) -> u64 {
        self.result.saturated
    }

    /// Number of samples whose reading the controller rejected as implausible (DTRC's
    /// `v_max`): it repeated its last output.
    #[getter]
    fn rejected(&self) -> u64 {
        self.result.rejected
    }

    /// Samples affected by each kind of injected fault (`{"encoder-glitch": 1, ...}`, every
    /// kind, 0 when the scenario has none of it).
    #[getter]
    fn faults<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for kind in arrc_sim::FaultKind::ALL {
            d.set_item(kind.name(), self.result.faults.get(kind))?;
        }
        Ok(d)
    }

    /// Number of samples run (`len(r)` is the number kept).
    #[getter]
    fn samples(&self) -> u64 {
        self.result.samples
    }

    /// The spacing of the kept samples (row i is sample i · keep_every).
    #[getter]
    fn keep_every(&self) -> u64 {
        self.result.trace.every()
    }

    /// Writes the kept samples as the run's MCAP log (the file `arrc-sim run --out` writes when
    /// every sample is kept; a Python controller's log names it `python:<module>.<qualname>`
    /// with `controller_params` `{}`). `compression`: "zstd" (default), "lz4" or "none";
    /// `precision`: "f64" (default) or "f32".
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

    /// The kept samples as a pandas DataFrame indexed by time `t` (s): one column per signal
    /// (`e` is `e1`), the estimate as `<name>_0`, `<name>_1`, ...; units in `df.attrs["units"]`.
    /// Needs pandas.
    fn to_pandas<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let pd = import_optional(py, "pandas", "to_pandas")?;
        let (cols, units, t) = self.columns(py)?;
        let index = pd.call_method("Index", (t,), Some(&[("name", "t")].into_py_dict(py)?))?;
        let kwargs = PyDict::new(py);
        kwargs.set_item("index", index)?;
        let df = pd.call_method("DataFrame", (cols,), Some(&kwargs))?;
        df.getattr("attrs")?.set_item("units", units)?;
        Ok(df)
    }

    /// The kept samples as an xarray Dataset on the coordinate `t` (s): one variable per
    /// signal with its `units` and `description` attributes, the estimate as a 2-D variable
    /// (`t` × `<name>_index`). Needs xarray.
    fn to_xarray<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let xr = import_optional(py, "xarray", "to_xarray")?;
        let t = self
            .get(py, "t")?
            .ok_or_else(|| PyValueError::new_err("no time column"))?;
        let data = PyDict::new(py);
        let info = self.signals(py)?;
        for s in self.result.trace.signals() {
            if s.name == "t" {
                continue;
            }
            if let Some(a) = self.get(py, s.name)? {
                let attrs = info.get_item(s.name)?;
                data.set_item(s.name, ("t", a, attrs))?;
            }
        }
        if let Some(e) = self.result.estimate {
            if let Some(a) = self.get(py, e.name)? {
                let dim = format!("{}_index", e.name);
                data.set_item(e.name, (("t", dim), a, info.get_item(e.name)?))?;
            }
        }
        let coords = PyDict::new(py);
        coords.set_item("t", t)?;
        let kwargs = PyDict::new(py);
        kwargs.set_item("coords", coords)?;
        xr.call_method("Dataset", (data,), Some(&kwargs))
    }

    fn __len__(&self) -> usize {
        self.result.trace.len()
    }

    fn __repr__(&self) -> String {
        let m = &self.result.metrics;
        format!(
            "SimResult(scenario={:?}, controller={:?}, seed={}, samples={}, kept={}, \
             transient={:.3e} m, final_error={:.3e} m, convergence_time={:.4} s)",
            self.result.scenario.name,
            self.controller(),
            self.seed,
            self.result.samples,
            self.result.trace.len(),
            m.transient,
            m.final_error,
            m.convergence_time,
        )
    }
}

/// Adds `simulate`, `presets`, `xy_presets` and `SimResult` to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PySimResult>()?;
    m.add_class::<crate::xy::XyRun>()?;
    let names: Vec<&'static str> = ControllerKind::ALL.iter().map(|k| k.name()).collect();
    m.add("CONTROLLERS", pyo3::types::PyTuple::new(m.py(), names)?)?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(presets, m)?)?;
    m.add_function(wrap_pyfunction!(xy_presets, m)?)?;
    Ok(())
}
