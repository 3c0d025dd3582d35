//! A Python controller in the simulator's loop: a callable `f(t, y, v, y_d, v_d, a_d) -> u`
//! (or an object with such a `step` method) behind arrc-sim's [`SimController`], called once
//! per sample with the inputs the built-in controllers get (docs/model.md § Signals).
//!
//! The call happens with the GIL held (the run does not release it). An exception, a result
//! that is not a real number, or a non-finite u stops the run at its next progress check (at
//! most 1 000 samples later; the controller outputs u = 0 meanwhile) and is raised by
//! `simulate`.

use std::fmt;
use std::sync::{Arc, Mutex, PoisonError};

use arrc_core::{MotorInput, Status};
use arrc_sim::{Estimate, Signal, SimController};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;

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
}
