//! `SweepPlan` and `SweepPoint`: arrc-sim's sweep planner ([`arrc_sim::sweep`]) and its
//! one-point runs, for `arrc.sweep` (python/arrc/sweep.py keeps only the executor dispatch and
//! the table).
//!
//! The arguments of `arrc.sweep` become an [`SweepSpec`], the value a spec file parses to, and
//! [`Sweep::from_spec`] checks it: the same refusals, seeds, order and columns as
//! `arrc-sim sweep`. Each run is a [`SweepPoint`](PySweepPoint): the plan's self-contained
//! [`Point`] and its index, pickled as the point's TOML text (no file, no shared disk).
//!
//! A Python controller (a callable or an object with `step`, as `simulate` takes) sweeps too
//! ([`SweepController`], crates/arrc-py/src/custom.rs): the same plan, each run stepping a fresh
//! `copy.deepcopy` of it with the GIL held (so its runs go one at a time).

use std::sync::Arc;

// The planner's controller (a name on both axes, `pid-cc` or `X/Y`), beside the Python one.
use arrc_sim::sweep::{
    Point, PointRow, Sweep, SweepController as PlannedController, SweepSpec, MAX_RUNS,
};
use arrc_sim::{Cell, SimError};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyString, PyTuple};

use crate::convert::{arg, opt_f64, path_arg, toml_value, type_name};
use crate::custom::SweepController;
use crate::error::PySimError;

/// The items of a list argument (any iterable but str and dict), each converted by `item`,
/// refused past `MAX_RUNS` items (a sweep cannot use more) before they are all read.
fn list_arg(
    obj: &Bound<'_, PyAny>,
    name: &str,
    item: impl Fn(&Bound<'_, PyAny>, &str) -> PyResult<toml::Value>,
) -> PyResult<toml::Value> {
    let too_long = || {
        PyValueError::new_err(format!(
            "argument `{name}` has more than {MAX_RUNS} values (the most runs of a sweep)"
        ))
    };
    if obj.len().is_ok_and(|n| n > MAX_RUNS) {
        return Err(too_long());
    }
    let mut items = Vec::new();
    for (i, x) in obj.try_iter()?.enumerate() {
        if i == MAX_RUNS {
            return Err(too_long());
        }
        items.push(item(&x?, &format!("{name}[{i}]"))?);
    }
    Ok(toml::Value::Array(items))
}

/// Whether `obj` is taken as a list of values (not a str, bytes, dict or number).
fn is_list(obj: &Bound<'_, PyAny>) -> bool {
    !(obj.is_instance_of::<PyString>()
        || obj.is_instance_of::<pyo3::types::PyBytes>()
        || obj.is_instance_of::<PyDict>())
        && obj.try_iter().is_ok()
}

/// A grid's or `seeds`' list as TOML (anything else as its TOML value, which the planner
/// refuses naming the field).
fn values_arg(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<toml::Value> {
    if is_list(obj) {
        list_arg(obj, name, toml_value)
    } else {
        toml_value(obj, name)
    }
}

/// `seeds`: a count, a list of ints, or None (the scenario's seed).
fn seeds_arg(obj: Option<&Bound<'_, PyAny>>) -> PyResult<Option<toml::Value>> {
    match obj {
        None => Ok(None),
        Some(o) if o.is_none() => Ok(None),
        Some(o) if o.is_instance_of::<PyBool>() => Err(PyTypeError::new_err(
            "argument `seeds` must be a count (int) or a list of ints, got bool",
        )),
        Some(o) if is_list(o) => list_arg(o, "seeds", toml_value).map(Some),
        Some(o) => toml_value(o, "seeds").map(Some),
    }
}

/// A TOML value as Python: float, int, bool, str, tuple (a vector value) or dict.
fn toml_to_py<'py>(py: Python<'py>, v: &toml::Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match v {
        toml::Value::Float(x) => PyFloat::new(py, *x).into_any(),
        toml::Value::Integer(i) => PyInt::new(py, *i).into_any(),
        toml::Value::Boolean(b) => PyBool::new(py, *b).to_owned().into_any(),
        toml::Value::String(s) => PyString::new(py, s).into_any(),
        toml::Value::Datetime(d) => PyString::new(py, &d.to_string()).into_any(),
        toml::Value::Array(xs) => {
            let items = xs
                .iter()
                .map(|x| toml_to_py(py, x))
                .collect::<PyResult<Vec<_>>>()?;
            PyTuple::new(py, items)?.into_any()
        }
        toml::Value::Table(t) => {
            let d = PyDict::new(py);
            for (k, x) in t {
                d.set_item(k, toml_to_py(py, x)?)?;
            }
            d.into_any()
        }
    })
}

/// A cell of a run's row as Python: float, bool or int.
fn cell_to_py<'py>(py: Python<'py>, c: Cell) -> Bound<'py, PyAny> {
    match c {
        Cell::Real(x) => PyFloat::new(py, x).into_any(),
        Cell::Flag(b) => PyBool::new(py, b).to_owned().into_any(),
        Cell::Count(n) => PyInt::new(py, n).into_any(),
    }
}

/// A checked sweep: `SweepPlan(scenario, controller, grid=None, seeds=None, *, duration=None,
/// profile=None, fixed=None)` checks every grid point as a whole before returning (the checks
/// of `arrc-sim sweep`; a refused spec raises `arrc.ScenarioError` naming the field:
/// `grid.k[2]`, `set.plant.mass`, `seeds[1]`). `task(i)` is run `i` in grid order.
#[pyclass(name = "SweepPlan", module = "arrc._arrc", frozen)]
pub struct PySweepPlan {
    sweep: Arc<Sweep>,
    /// A Python controller (the plan's controller kind is then
    /// [`SweepController::PLACEHOLDER`]).
    python: Option<SweepController>,
}

#[pymethods]
impl PySweepPlan {
    #[new]
    #[pyo3(signature = (scenario, controller, grid=None, seeds=None, *, duration=None, profile=None, fixed=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        scenario: &Bound<'_, PyAny>,
        controller: &Bound<'_, PyAny>,
        grid: Option<&Bound<'_, PyAny>>,
        seeds: Option<&Bound<'_, PyAny>>,
        duration: Option<&Bound<'_, PyAny>>,
        profile: Option<&Bound<'_, PyAny>>,
        fixed: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let what = "a preset name or the path of a scenario TOML file (str or os.PathLike)";
        let scenario = path_arg(scenario, "scenario")
            .map_err(|_| {
                PyTypeError::new_err(format!(
                    "argument `scenario` must be {what}, got {}",
                    type_name(scenario)
                ))
            })?
            .to_str()
            .ok_or_else(|| PyValueError::new_err("argument `scenario`: the path is not UTF-8"))?
            .to_string();
        let python = SweepController::read(controller)?;
        let controller: PlannedController = match &python {
            Some(_) => SweepController::PLACEHOLDER.into(),
            None => {
                let name: String = arg(controller, "controller", SweepController::ARG)?;
                PlannedController::parse(&name).map_err(PySimError)?
            }
        };
        let profile = crate::convert::profile_arg(profile)?;
        let mut spec_grid = Vec::new();
        if let Some(g) = grid.filter(|g| !g.is_none()) {
            let g = g.cast::<PyDict>().map_err(|_| {
                PyTypeError::new_err(format!(
                    "argument `grid` must be a dict of key -> list of values, got {}",
                    type_name(g)
                ))
            })?;
            for (k, v) in g.iter() {
                let key: String = arg(&k, "grid", "a dict with str keys")?;
                let values = values_arg(&v, &format!("grid.{key}"))?;
                spec_grid.push((key, values));
            }
        }
        let mut set = Vec::new();
        for (k, v) in fixed
            .map(|f| f.iter().collect::<Vec<_>>())
            .unwrap_or_default()
        {
            let key: String = k.extract()?;
            set.push((key.clone(), toml_value(&v, &key)?));
        }
        if python.is_some() {
            let keys = spec_grid.iter().chain(&set).map(|(k, _)| k.as_str());
            SweepController::check_keys(keys)?;
        }
        let spec = SweepSpec {
            scenario,
            controller,
            profile,
            duration_s: opt_f64(duration, "duration")?,
            seeds: seeds_arg(seeds)?,
            set,
            grid: spec_grid,
        };
        let sweep = py
            .detach(|| Sweep::from_spec(&spec, None))
            .map_err(PySimError)?;
        Ok(Self {
            sweep: Arc::new(sweep),
            python,
        })
    }

    /// The controller's name: `arc`, ..., or `python:<module>.<qualname>` (a Python
    /// controller, whose runs hold the GIL).
    #[getter]
    fn controller(&self, py: Python<'_>) -> String {
        match &self.python {
            Some(c) => c.name(py),
            None => self.sweep.controller().to_string(),
        }
    }

    /// Whether the controller is a Python one (its runs hold the GIL: `arrc.sweep` runs them
    /// one after the other unless given an executor).
    #[getter]
    fn python(&self) -> bool {
        self.python.is_some()
    }

    fn __len__(&self) -> usize {
        self.sweep.len()
    }

    /// The grid keys, in grid order (the first varies slowest).
    #[getter]
    fn keys(&self) -> Vec<String> {
        self.sweep.keys().to_vec()
    }

    /// Each grid key's values (float, int, bool, str, tuple), in the order of `keys`.
    #[getter]
    fn values<'py>(&self, py: Python<'py>) -> PyResult<Vec<Vec<Bound<'py, PyAny>>>> {
        self.sweep
            .values()
            .iter()
            .map(|list| list.iter().map(|v| toml_to_py(py, v)).collect())
            .collect()
    }

    /// The seeds, in order (the fastest-varying part of the run index).
    #[getter]
    fn seeds(&self) -> Vec<u64> {
        self.sweep.seeds().to_vec()
    }

    /// The table's column names, those of `arrc-sim sweep`'s CSV: `run`, the grid keys,
    /// `seed`, then the metrics and counts (`SweepPoint.run()` gives `seed` onwards).
    #[getter]
    fn columns(&self) -> Vec<String> {
        self.sweep.header()
    }

    /// Run `run` (0 ≤ run < len), a picklable `SweepPoint`.
    fn task(&self, py: Python<'_>, run: usize) -> PyResult<PySweepPoint> {
        let point = self.sweep.task(run).ok_or_else(|| {
            PyValueError::new_err(format!(
                "argument `run` must be < {} (the runs of the sweep), got {run}",
                self.sweep.len()
            ))
        })?;
        Ok(PySweepPoint {
            index: run,
            point,
            python: self.python.as_ref().map(|c| c.clone_ref(py)),
        })
    }

    fn __repr__(&self, py: Python<'_>) -> String {
        format!(
            "SweepPlan(controller={:?}, runs={}, keys={:?}, seeds={})",
            self.controller(py),
            self.sweep.len(),
            self.sweep.keys(),
            self.sweep.seeds().len()
        )
    }
}

/// One run of a sweep: `run()` runs it (GIL released, Ctrl-C checked) and returns its row from
/// `seed` on, in the order of `SweepPlan.columns`. Pickles as `SweepPoint(index, toml)`, the
/// self-contained point (its scenario inline), so any process with `arrc` runs it.
#[pyclass(name = "SweepPoint", module = "arrc._arrc", frozen)]
pub struct PySweepPoint {
    index: usize,
    point: Point,
    /// A Python controller, copied for the run.
    python: Option<SweepController>,
}

#[pymethods]
impl PySweepPoint {
    /// The point of `toml` (the text `__reduce__` writes), run `index` of its sweep, with its
    /// Python controller if it has one.
    #[new]
    #[pyo3(signature = (index, toml, controller=None))]
    fn new(index: usize, toml: &str, controller: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        let point = Point::from_toml_str(toml).map_err(PySimError)?;
        let python = match controller.filter(|c| !c.is_none()) {
            Some(c) => SweepController::read(c)?,
            None => None,
        };
        Ok(Self {
            index,
            point,
            python,
        })
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let me = slf.get();
        let text = me.point.to_toml_string().map_err(PySimError)?;
        let py = slf.py();
        let controller = me.python.as_ref().map(|c| c.obj.clone_ref(py));
        let args = (me.index, text, controller).into_pyobject(py)?;
        PyTuple::new(slf.py(), [slf.get_type().into_any(), args.into_any()])
    }

    /// The run's index in grid order.
    #[getter]
    fn index(&self) -> usize {
        self.index
    }

    /// Runs the point: `(seed, *metrics)` in the order of `SweepPlan.columns`. A failure
    /// raises naming the run and its point; Ctrl-C raises KeyboardInterrupt.
    fn run<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let mut interrupt: Option<PyErr> = None;
        if let Some(c) = &self.python {
            let result = c.run_point(py, &self.point, &mut interrupt)?;
            return self.finish(py, interrupt, result);
        }
        let result = py.detach(|| {
            let mut progress = |_: u64, _: u64| match Python::attach(|py| py.check_signals()) {
                Ok(()) => true,
                Err(e) => {
                    interrupt = Some(e);
                    false
                }
            };
            arrc_sim::sweep::run_point(&self.point, Some(&mut progress))
        });
        self.finish(py, interrupt, result)
    }

    fn __repr__(&self) -> String {
        format!("SweepPoint(run={}: {})", self.index, self.point.label())
    }
}

impl PySweepPoint {
    /// The row of a run that ended with `result` (`interrupt`: the Ctrl-C that stopped it).
    fn finish<'py>(
        &self,
        py: Python<'py>,
        interrupt: Option<PyErr>,
        result: arrc_sim::Result<PointRow>,
    ) -> PyResult<Bound<'py, PyTuple>> {
        if let Some(e) = interrupt {
            return Err(e);
        }
        let row = result.map_err(|source| {
            PySimError(SimError::SweepRun {
                run: self.index,
                point: self.point.label(),
                source: Box::new(source),
            })
        })?;
        let mut cells = vec![PyInt::new(py, row.seed).into_any()];
        cells.extend(row.scalars.cells().into_iter().map(|c| cell_to_py(py, c)));
        PyTuple::new(py, cells)
    }
}

/// Adds `SweepPlan` and `SweepPoint` to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PySweepPlan>()?;
    m.add_class::<PySweepPoint>()?;
    Ok(())
}
