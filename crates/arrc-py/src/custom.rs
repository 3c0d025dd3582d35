//! A Python controller in the simulator's loop: a callable `f(t, y, v, y_d, v_d, a_d) -> u`
//! (or an object with such a `step` method) behind arrc-sim's [`SimController`], called once
//! per sample with the inputs the built-in controllers get (docs/model.md § Signals).
//!
//! The call happens with the GIL held (the run does not release it). An exception, a result
//! that is not a real number, or a non-finite u stops the run at that sample
//! ([`SimController::failed`]: the controller is not called again) and is raised by
//! `simulate` as it is.
//!
//! The run's result and log name the controller `python:<module>.<qualname>`
//! ([`arrc_sim::PythonController`], [`python_controller`]), with no parameters.

use std::fmt;
use std::sync::{Arc, Mutex, PoisonError};

use arrc_core::{MotorInput, Status};
use arrc_sim::sweep::{Point, PointRow, RowScalars, SweepScenario};
use arrc_sim::{ControllerKind, Estimate, PythonController, Signal, SimController};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyString;

/// The one signal of a Python controller.
static SIGNALS: [Signal; 1] = [Signal {
    name: "u",
    unit: "V",
    description: "control input returned by the Python controller",
}];

/// The first error a Python controller raised in a run, shared with `simulate`.
pub type FirstError = Arc<Mutex<Option<PyErr>>>;

/// A Python callable as a controller.
pub struct PyStepper {
    f: Py<PyAny>,
    error: FirstError,
}

impl PyStepper {
    /// `f` called per sample; its first error goes to `error`.
    pub fn new(f: Py<PyAny>, error: FirstError) -> Self {
        Self { f, error }
    }

    fn fail(&self, e: PyErr) {
        let mut slot = self.error.lock().unwrap_or_else(PoisonError::into_inner);
        if slot.is_none() {
            *slot = Some(e);
        }
    }
}

impl fmt::Debug for PyStepper {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("PyStepper")
    }
}

impl SimController for PyStepper {
    fn signals(&self) -> &'static [Signal] {
        &SIGNALS
    }

    fn estimate(&self) -> Option<Estimate> {
        None
    }

    fn step(&mut self, input: &MotorInput<f64>, out: &mut [f64]) -> Status {
        let failed = self
            .error
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .is_some();
        let u = if failed {
            None
        } else {
            Python::attach(|py| {
                let i = input;
                let r = match self.f.call1(py, (i.t, i.y, i.v, i.y_d, i.v_d, i.a_d)) {
                    Ok(r) => r,
                    Err(e) => {
                        self.fail(e);
                        return None;
                    }
                };
                let r = r.bind(py);
                let u = if r.is_instance_of::<pyo3::types::PyBool>() {
                    None
                } else {
                    r.extract::<f64>().ok()
                };
                match u {
                    Some(u) if u.is_finite() => Some(u),
                    Some(u) => {
                        self.fail(PyValueError::new_err(format!(
                            "the controller returned u = {u} at t = {} s; u must be finite (V)",
                            i.t
                        )));
                        None
                    }
                    None => {
                        self.fail(PyTypeError::new_err(format!(
                            "the controller must return a real number u (V), got {} at t = {} s",
                            crate::convert::type_name(r),
                            i.t
                        )));
                        None
                    }
                }
            })
        };
        if let Some(x) = out.first_mut() {
            *x = u.unwrap_or(0.0);
        }
        if u.is_some() {
            Status::Ok
        } else {
            Status::HeldNonFinite
        }
    }

    fn reset(&mut self) {}

    fn failed(&self) -> bool {
        self.error
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .is_some()
    }
}

/// What a run calls each sample for the Python controller `obj`: its `step` method if it has
/// a callable one, else `obj` itself if it is callable (`None`: `obj` is no controller).
pub fn step_callable<'py>(obj: &Bound<'py, PyAny>) -> Option<Bound<'py, PyAny>> {
    match obj.getattr("step") {
        Ok(step) if step.is_callable() => Some(step),
        _ if obj.is_callable() => Some(obj.clone()),
        _ => None,
    }
}

/// The name a run gives the Python callable `f` (what `simulate` calls each sample):
/// `python:<module>.<qualname>` of `f` (a function, a bound method `PD.step`), or of its type
/// when it has no `__qualname__` (an instance with `__call__`, a `functools.partial`). Not its
/// `repr`, which holds an address (two equal runs would log different bytes).
pub fn python_controller(f: &Bound<'_, PyAny>) -> PythonController {
    let text = |o: &Bound<'_, PyAny>, attr: &str| -> Option<String> {
        o.getattr(attr).ok()?.extract::<String>().ok()
    };
    let ty = f.get_type().into_any();
    let (qual, owner) = match text(f, "__qualname__") {
        Some(q) => (q, f.clone()),
        None => (text(&ty, "__qualname__").unwrap_or_default(), ty),
    };
    let name = match text(&owner, "__module__") {
        Some(m) if !qual.is_empty() => format!("{m}.{qual}"),
        _ => qual,
    };
    PythonController::new(&name)
}

/// A Python controller of a sweep: the user's object (or callable), copied with
/// `copy.deepcopy` for every run, so each grid point starts from the state it was given.
pub struct SweepController {
    /// The object given (never stepped itself).
    pub obj: Py<PyAny>,
}

impl SweepController {
    /// The controller kind a Python controller's sweep plan is checked with: its grid and
    /// fixed keys are scenario fields only ([`SweepController::check_keys`]), so no parameter
    /// of it is read.
    pub const PLACEHOLDER: ControllerKind = ControllerKind::Arc;

    /// What `arrc.sweep`'s `controller` argument may be.
    pub const ARG: &'static str =
        "a controller name (arc, arrc, arrc-q, dtrc, pid; X-Y: pid-cc, X/Y), a \
         callable f(t, y, v, y_d, v_d, a_d) -> u or an object with such a `step` method";

    /// `obj` as a Python controller (`None`: a str, the name of a built-in one). An arrc
    /// controller object, or an object that `copy.deepcopy` refuses, is a `TypeError`.
    pub fn read(obj: &Bound<'_, PyAny>) -> PyResult<Option<Self>> {
        if obj.is_instance_of::<PyString>() {
            return Ok(None);
        }
        if obj.cast::<crate::controllers::PyController>().is_ok() {
            return Err(PyTypeError::new_err(
                "argument `controller`: an arrc controller object sweeps by its name and \
                 keywords (arrc.sweep(scenario, \"arc\", grid, k=30)), which runs it natively",
            ));
        }
        if step_callable(obj).is_none() {
            return Err(PyTypeError::new_err(format!(
                "argument `controller` must be {}, got {}",
                Self::ARG,
                crate::convert::type_name(obj)
            )));
        }
        let me = Self {
            obj: obj.clone().unbind(),
        };
        me.fresh(obj.py())?;
        Ok(Some(me))
    }

    pub fn clone_ref(&self, py: Python<'_>) -> Self {
        Self {
            obj: self.obj.clone_ref(py),
        }
    }

    /// A fresh copy for one run (`copy.deepcopy`; a function is its own copy).
    pub fn fresh<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let copy = py.import("copy")?.getattr("deepcopy")?;
        copy.call1((self.obj.bind(py),)).map_err(|e| {
            let err = PyTypeError::new_err(format!(
                "argument `controller`: arrc.sweep runs a copy.deepcopy of the controller at \
                 every grid point, and {} cannot be copied ({e}); make it deep-copyable \
                 (__deepcopy__) or keep its state in one that is",
                crate::convert::type_name(self.obj.bind(py))
            ));
            err.set_cause(py, Some(e));
            err
        })
    }

    /// `python:<module>.<qualname>` of what a run calls.
    pub fn name(&self, py: Python<'_>) -> String {
        let obj = self.obj.bind(py);
        let f = step_callable(obj).unwrap_or_else(|| obj.clone());
        python_controller(&f).name().to_string()
    }

    /// Refuses keys that would set a built-in controller's parameter (`k`,
    /// `controller.arc.k`): nothing of them reaches a Python controller.
    pub fn check_keys<'a>(keys: impl Iterator<Item = &'a str>) -> PyResult<()> {
        let names: std::collections::BTreeSet<String> =
            arrc_sim::FORMS.iter().flat_map(|f| (f.names)()).collect();
        for key in keys {
            let top = key.split("__").flat_map(|p| p.split('.')).next();
            if names.contains(key) || top == Some("controller") {
                return Err(PyTypeError::new_err(format!(
                    "arrc.sweep: `{key}` is a parameter of a built-in controller, which a \
                     Python controller does not read; sweep scenario fields (plant.mass, ...) \
                     and seeds, and give your controller its gains yourself"
                )));
            }
        }
        Ok(())
    }

    /// Runs `point` with a fresh copy of the controller, the GIL held (Ctrl-C checked every
    /// 1 000 samples into `interrupt`); the controller's own exception is raised as it is.
    pub fn run_point(
        &self,
        py: Python<'_>,
        point: &Point,
        interrupt: &mut Option<PyErr>,
    ) -> PyResult<arrc_sim::Result<PointRow>> {
        let copy = self.fresh(py)?;
        let f = step_callable(&copy).unwrap_or_else(|| copy.clone());
        let name = python_controller(&f);
        let error = FirstError::default();
        let ctrl = Box::new(PyStepper::new(f.unbind(), error.clone()));
        let run = || -> arrc_sim::Result<PointRow> {
            // The point's scenario as `run_point` makes it: the (shared) base, then the grid's
            // overrides, in order.
            let mut scenario = match point.scenario.load()?.with_profile(point.profile)? {
                SweepScenario::Axis(s) => (*s).clone(),
                SweepScenario::Xy(_) => {
                    return Err(arrc_sim::SimError::Inconsistent {
                        field: "controller".into(),
                        reason: "a Python controller sweeps single-axis scenarios only (an \
                                 X-Y scenario takes controller names: arc, ..., pid-cc, X/Y)"
                            .into(),
                    })
                }
            };
            for (k, v) in &point.overrides {
                arrc_sim::apply_override(&mut scenario, Self::PLACEHOLDER, k, v.clone())?;
            }
            let options = arrc_sim::RunOptions {
                seed: point.seed,
                duration_s: point.duration_s,
            };
            let mut progress = |_: u64, _: u64| match py.check_signals() {
                Ok(()) => true,
                Err(e) => {
                    *interrupt = Some(e);
                    false
                }
            };
            let recording = arrc_sim::Recording {
                progress: Some(&mut progress),
                ..arrc_sim::Recording::default()
            };
            let r = arrc_sim::run_controller(
                &scenario,
                arrc_sim::RunController::Python(name),
                ctrl,
                &options,
                recording,
            )?;
            Ok(PointRow {
                seed: r.scenario.seed,
                scalars: RowScalars::Axis(arrc_sim::RunScalars::new(
                    &r.metrics,
                    r.held,
                    r.saturated,
                    r.rejected,
                )),
            })
        };
        let result = run();
        let raised = error
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
            .take();
        match raised {
            Some(e) => Err(e),
            None => Ok(result),
        }
    }
}
