//! The controller classes `ARC`, `ARRC` and `DTRC`: thin wrappers of arrc-core's controllers,
//! built from keyword parameters whose defaults are arrc-core's (the paper's) values.
//!
//! Every class steps one sample with `step(t, y, v, y_d, v_d, a_d) -> u`, shows the parts of `u`
//! with `step_parts(...) -> dict`, and runs a whole recorded signal with `step_array(...)`
//! (sequentially, in Rust, with the GIL released). A held sample (a non-finite input, see
//! `arrc_core::Status::HeldNonFinite`) returns `u = 0` and is flagged `held = True`.

use std::f64::consts::PI;

use arrc_core::basis::{motor_regressor_with, MotorRegressor, VelocitySource};
use arrc_core::{
    Arc, ArcParams, Arrc, ArrcParams, BaselineParams, ControlOutput, DtrcLoop, DtrcOutput,
    DtrcParams, MotorInput, SignFn, Status,
};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::{array_f64, f64_arg, opt_f64, opt_int, opt_str, vec_f64};
use crate::error::param_error;

/// The six per-sample input signals of `step_array`, copied out of Python.
pub(crate) struct Signals {
    pub t: Vec<f64>,
    pub y: Vec<f64>,
    pub v: Vec<f64>,
    pub y_d: Vec<f64>,
    pub v_d: Vec<f64>,
    pub a_d: Vec<f64>,
}

impl Signals {
    fn extract(args: [(&Bound<'_, PyAny>, &'static str); 6]) -> PyResult<Self> {
        let mut cols = Vec::with_capacity(6);
        for (obj, name) in args {
            cols.push((vec_f64(obj, name)?, name));
        }
        let n = cols.first().map(|c| c.0.len()).unwrap_or(0);
        if cols.iter().any(|c| c.0.len() != n) {
            let lens: Vec<String> = cols
                .iter()
                .map(|(c, name)| format!("{name} has {}", c.len()))
                .collect();
            return Err(PyValueError::new_err(format!(
                "step_array: the arrays must have equal lengths: {}",
                lens.join(", ")
            )));
        }
        let mut it = cols.into_iter().map(|c| c.0);
        let mut next = || it.next().unwrap_or_default();
        Ok(Self {
            t: next(),
            y: next(),
            v: next(),
            y_d: next(),
            v_d: next(),
            a_d: next(),
        })
    }

    fn len(&self) -> usize {
        self.t.len()
    }

    fn input(&self, k: usize) -> MotorInput<f64> {
        let at = |s: &[f64]| s.get(k).copied().unwrap_or(f64::NAN);
        MotorInput {
            t: at(&self.t),
            y: at(&self.y),
            v: at(&self.v),
            y_d: at(&self.y_d),
            v_d: at(&self.v_d),
            a_d: at(&self.a_d),
        }
    }
}

/// The scalar inputs of `step`/`step_parts`, each checked by name.
fn motor_input(args: [&Bound<'_, PyAny>; 6]) -> PyResult<MotorInput<f64>> {
    let [t, y, v, y_d, v_d, a_d] = args;
    Ok(MotorInput {
        t: f64_arg(t, "t")?,
        y: f64_arg(y, "y")?,
        v: f64_arg(v, "v")?,
        y_d: f64_arg(y_d, "y_d")?,
        v_d: f64_arg(v_d, "v_d")?,
        a_d: f64_arg(a_d, "a_d")?,
    })
}

/// The arrays of `step_array` for the ARC-type controllers (u and its parts).
#[derive(Default)]
struct PartsSeries {
    u: Vec<f64>,
    u_a: Vec<f64>,
    u_s1: Vec<f64>,
    u_s2: Vec<f64>,
    xi: Vec<f64>,
    held: Vec<bool>,
}

impl PartsSeries {
    fn with_capacity(n: usize) -> Self {
        Self {
            u: Vec::with_capacity(n),
            u_a: Vec::with_capacity(n),
            u_s1: Vec::with_capacity(n),
            u_s2: Vec::with_capacity(n),
            xi: Vec::with_capacity(n),
            held: Vec::with_capacity(n),
        }
    }

    fn push(&mut self, o: &ControlOutput<f64>) {
        self.u.push(o.u);
        self.u_a.push(o.u_a);
        self.u_s1.push(o.u_s1);
        self.u_s2.push(o.u_s2);
        self.xi.push(o.xi);
        self.held.push(o.status != Status::Ok);
    }

    fn into_dict(self, py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("u", self.u.into_pyarray(py))?;
        d.set_item("u_a", self.u_a.into_pyarray(py))?;
        d.set_item("u_s1", self.u_s1.into_pyarray(py))?;
        d.set_item("u_s2", self.u_s2.into_pyarray(py))?;
        d.set_item("xi", self.xi.into_pyarray(py))?;
        d.set_item("held", self.held.into_pyarray(py))?;
        Ok(d)
    }
}

fn parts_dict<'py>(py: Python<'py>, o: &ControlOutput<f64>) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("u", o.u)?;
    d.set_item("u_a", o.u_a)?;
    d.set_item("u_s1", o.u_s1)?;
    d.set_item("u_s2", o.u_s2)?;
    d.set_item("xi", o.xi)?;
    d.set_item("held", o.status != Status::Ok)?;
    Ok(d)
}

/// A (samples × width) float64 array from row-major data.
pub(crate) fn matrix<'py>(
    py: Python<'py>,
    rows: usize,
    width: usize,
    data: Vec<f64>,
) -> PyResult<Bound<'py, numpy::PyArray2<f64>>> {
    let a = Array2::from_shape_vec((rows, width), data)
        .map_err(|e| PyValueError::new_err(format!("internal shape error: {e}")))?;
    Ok(a.into_pyarray(py))
}

/// Repr of an `Option<f64>` in Python syntax.
fn opt(x: Option<f64>) -> String {
    x.map_or_else(|| "None".to_string(), |v| format!("{v:?}"))
}

fn list(xs: &[f64]) -> String {
    let items: Vec<String> = xs.iter().map(|x| format!("{x:?}")).collect();
    format!("[{}]", items.join(", "))
}

/// A count parameter given as a Python int, `>= min`.
/// A memory length or count in `min..=MAX_MEMORY` (the simulator's cap: larger memories are
/// refused rather than exhausting the machine's memory).
fn count(class: &str, name: &str, value: i64, min: i64) -> PyResult<usize> {
    if value < min {
        return Err(PyValueError::new_err(format!(
            "{class}: parameter `{name}` must be an integer >= {min}, got {value}"
        )));
    }
    if value > arrc_sim::MAX_MEMORY as i64 {
        return Err(PyValueError::new_err(format!(
            "{class}: parameter `{name}` must be at most {}, got {value}",
            arrc_sim::MAX_MEMORY
        )));
    }
    usize::try_from(value).map_err(|_| {
        PyValueError::new_err(format!("{class}: parameter `{name}` is too large: {value}"))
    })
}

fn positive(class: &str, name: &str, value: f64) -> PyResult<f64> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(PyValueError::new_err(format!(
            "{class}: parameter `{name}` must be finite and > 0, got {value}"
        )))
    }
}

// ---------------------------------------------------------------------------------------------
// ARC

/// Smooth-basis adaptive robust controller for the linear motor, paper (48)-(51):
/// `u = -Φᵀθ̂ + u_s1 + u_s2`, `θ̂ ← clamp(θ̂ + Ts Γ Φ ξ, θmin, θmax)` with the regressor
/// `Φ = [1, cos ωt, sin ωt, -sgn(v)]`. Keyword parameters; defaults are the paper's (51).
#[pyclass(name = "ARC", module = "arrc._arrc")]
pub struct PyArc {
    inner: Arc<f64, MotorRegressor<f64>, 4>,
    omega: f64,
    sign: &'static str,
    sign_velocity: &'static str,
    sign_velocity_scale: f64,
}

const ARC: &str = "ARC";

#[pymethods]
impl PyArc {
    #[new]
    #[pyo3(
        text_signature = "(*, l1=400.0, k=25.0, k_e=25.0, k_a=25.0, epsilon=500.0, d_max=1.0, \
        theta_min=(-2.0, -2.0, -2.0, 0.0), theta_max=(2.0, 2.0, 2.0, 0.15), \
        theta_hat0=(0.0, 0.0, 0.0, 0.1), gamma=(1000.0, 1000.0, 1000.0, 0.0), h=None, ts=1e-4, \
        omega=6.283185307179586, sign='smooth', sign_velocity='desired', sign_velocity_scale=1e-3)"
    )]
    #[pyo3(signature = (*, l1=None, k=None, k_e=None, k_a=None, epsilon=None, d_max=None,
        theta_min=None, theta_max=None, theta_hat0=None, gamma=None, h=None, ts=None,
        omega=None, sign=None, sign_velocity=None, sign_velocity_scale=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        l1: Option<&Bound<'_, PyAny>>,
        k: Option<&Bound<'_, PyAny>>,
        k_e: Option<&Bound<'_, PyAny>>,
        k_a: Option<&Bound<'_, PyAny>>,
        epsilon: Option<&Bound<'_, PyAny>>,
        d_max: Option<&Bound<'_, PyAny>>,
        theta_min: Option<&Bound<'_, PyAny>>,
        theta_max: Option<&Bound<'_, PyAny>>,
        theta_hat0: Option<&Bound<'_, PyAny>>,
        gamma: Option<&Bound<'_, PyAny>>,
        h: Option<&Bound<'_, PyAny>>,
        ts: Option<&Bound<'_, PyAny>>,
        omega: Option<&Bound<'_, PyAny>>,
        sign: Option<&Bound<'_, PyAny>>,
        sign_velocity: Option<&Bound<'_, PyAny>>,
        sign_velocity_scale: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let [l1, k, k_e, k_a, epsilon, d_max, h, ts] = [
            (l1, "l1"),
            (k, "k"),
            (k_e, "k_e"),
            (k_a, "k_a"),
            (epsilon, "epsilon"),
            (d_max, "d_max"),
            (h, "h"),
            (ts, "ts"),
        ]
        .map(|(o, n)| opt_f64(o, n));
        let (l1, k, k_e, k_a, epsilon, d_max, h, ts) =
            (l1?, k?, k_e?, k_a?, epsilon?, d_max?, h?, ts?);
        let omega = opt_f64(omega, "omega")?.unwrap_or(2.0 * PI);
        let sign = opt_str(sign, "sign", "smooth")?;
        let sign_velocity = opt_str(sign_velocity, "sign_velocity", "desired")?;
        let sign_velocity_scale =
            opt_f64(sign_velocity_scale, "sign_velocity_scale")?.unwrap_or(1e-3);
        let mut p = ArcParams::<f64, 4>::default();
        let set = |dst: &mut f64, v: Option<f64>| {
            if let Some(v) = v {
                *dst = v;
            }
        };
        set(&mut p.l1, l1);
        set(&mut p.k, k);
        set(&mut p.k_e, k_e);
        set(&mut p.k_a, k_a);
        set(&mut p.epsilon, epsilon);
        set(&mut p.d_max, d_max);
        set(&mut p.ts, ts);
        p.h = h;
        let vectors = [
            (theta_min, "theta_min", &mut p.theta_min),
            (theta_max, "theta_max", &mut p.theta_max),
            (theta_hat0, "theta_hat0", &mut p.theta_hat0),
            (gamma, "gamma", &mut p.gamma),
        ];
        for (obj, name, dst) in vectors {
            if let Some(obj) = obj {
                let a = array_f64::<4>(obj, name)?;
                dst.copy_from_slice(&a);
            }
        }
        let omega = positive(ARC, "omega", omega)?;
        let sign_velocity_scale = positive(ARC, "sign_velocity_scale", sign_velocity_scale)?;
        let (sign, sign_fn) = match sign.as_str() {
            "smooth" => ("smooth", SignFn::Smooth(sign_velocity_scale)),
            "exact" => ("exact", SignFn::Exact),
            other => {
                return Err(PyValueError::new_err(format!(
                    "ARC: parameter `sign` must be 'smooth' or 'exact', got {other:?}"
                )))
            }
        };
        let (sign_velocity, source) = match sign_velocity.as_str() {
            "desired" => ("desired", VelocitySource::Desired),
            "measured" => ("measured", VelocitySource::Measured),
            other => {
                return Err(PyValueError::new_err(format!(
                    "ARC: parameter `sign_velocity` must be 'desired' or 'measured', got {other:?}"
                )))
            }
        };
        let inner = Arc::new(p, motor_regressor_with(omega, sign_fn, source))
            .map_err(|e| param_error(ARC, e))?;
        Ok(Self {
            inner,
            omega,
            sign,
            sign_velocity,
            sign_velocity_scale,
        })
    }

    /// One sample; returns u (V).
    #[allow(clippy::too_many_arguments)]
    fn step(
        &mut self,
        t: &Bound<'_, PyAny>,
        y: &Bound<'_, PyAny>,
        v: &Bound<'_, PyAny>,
        y_d: &Bound<'_, PyAny>,
        v_d: &Bound<'_, PyAny>,
        a_d: &Bound<'_, PyAny>,
    ) -> PyResult<f64> {
        let input = motor_input([t, y, v, y_d, v_d, a_d])?;
        Ok(self.inner.step(&input).u)
    }

    /// One sample; returns {u, u_a, u_s1, u_s2, xi, held}.
    #[allow(clippy::too_many_arguments)]
    fn step_parts<'py>(
        &mut self,
        py: Python<'py>,
        t: &Bound<'py, PyAny>,
        y: &Bound<'py, PyAny>,
        v: &Bound<'py, PyAny>,
        y_d: &Bound<'py, PyAny>,
        v_d: &Bound<'py, PyAny>,
        a_d: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let input = motor_input([t, y, v, y_d, v_d, a_d])?;
        let o = self.inner.step(&input);
        parts_dict(py, &o)
    }

    /// Steps every sample of equal-length 1-D arrays in order (GIL released); returns a dict of
    /// arrays u, u_a, u_s1, u_s2, xi, held and theta_hat (samples × 4, the estimate after each
    /// sample's update).
    #[allow(clippy::too_many_arguments)]
    fn step_array<'py>(
        &mut self,
        py: Python<'py>,
        t: &Bound<'py, PyAny>,
        y: &Bound<'py, PyAny>,
        v: &Bound<'py, PyAny>,
        y_d: &Bound<'py, PyAny>,
        v_d: &Bound<'py, PyAny>,
        a_d: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let s = Signals::extract([
            (t, "t"),
            (y, "y"),
            (v, "v"),
            (y_d, "y_d"),
            (v_d, "v_d"),
            (a_d, "a_d"),
        ])?;
        let n = s.len();
        let inner = &mut self.inner;
        // Pure Rust from here on: release the GIL so other Python threads run meanwhile.
        let (parts, theta) = py.detach(|| {
            let mut parts = PartsSeries::with_capacity(n);
            let mut theta = Vec::with_capacity(4 * n);
            for k in 0..n {
                parts.push(&inner.step(&s.input(k)));
                theta.extend(inner.theta_hat().iter());
            }
            (parts, theta)
        });
        let d = parts.into_dict(py)?;
        d.set_item("theta_hat", matrix(py, n, 4, theta)?)?;
        Ok(d)
    }

    /// θ̂ back to θ̂(0).
    fn reset(&mut self) {
        self.inner.reset();
    }

    /// The current estimate θ̂ (a copy), shape (4,).
    #[getter]
    fn theta_hat<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.inner.theta_hat().as_slice())
    }

    /// The regressor Φ(t, v, v_d, a_d) at one sample, shape (4,).
    #[pyo3(signature = (t, v=None, v_d=None, a_d=None))]
    fn regressor<'py>(
        &self,
        py: Python<'py>,
        t: &Bound<'py, PyAny>,
        v: Option<&Bound<'py, PyAny>>,
        v_d: Option<&Bound<'py, PyAny>>,
        a_d: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let t = f64_arg(t, "t")?;
        let v = opt_f64(v, "v")?.unwrap_or(0.0);
        let v_d = opt_f64(v_d, "v_d")?.unwrap_or(0.0);
        let a_d = opt_f64(a_d, "a_d")?.unwrap_or(0.0);
        use arrc_core::basis::{Basis, BasisInput};
        let phi = Basis::<f64, 4>::eval(self.inner.basis(), &BasisInput { t, v, v_d, a_d });
        Ok(PyArray1::from_slice(py, phi.as_slice()))
    }

    /// The parameters as a dict (`ARC(**arc.params)` builds an equal controller).
    #[getter]
    fn params<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let p = self.inner.params();
        let d = PyDict::new(py);
        d.set_item("l1", p.l1)?;
        d.set_item("k", p.k)?;
        d.set_item("k_e", p.k_e)?;
        d.set_item("k_a", p.k_a)?;
        d.set_item("epsilon", p.epsilon)?;
        d.set_item("d_max", p.d_max)?;
        d.set_item("theta_min", p.theta_min.as_slice().to_vec())?;
        d.set_item("theta_max", p.theta_max.as_slice().to_vec())?;
        d.set_item("theta_hat0", p.theta_hat0.as_slice().to_vec())?;
        d.set_item("gamma", p.gamma.as_slice().to_vec())?;
        d.set_item("h", p.h)?;
        d.set_item("ts", p.ts)?;
        d.set_item("omega", self.omega)?;
        d.set_item("sign", self.sign)?;
        d.set_item("sign_velocity", self.sign_velocity)?;
        d.set_item("sign_velocity_scale", self.sign_velocity_scale)?;
        Ok(d)
    }

    fn __repr__(&self) -> String {
        let p = self.inner.params();
        format!(
            "ARC(l1={:?}, k={:?}, k_e={:?}, k_a={:?}, epsilon={:?}, d_max={:?}, theta_min={}, \
             theta_max={}, gamma={}, h={}, ts={:?}, omega={:?}, sign={:?}, sign_velocity={:?}; \
             theta_hat={})",
            p.l1,
            p.k,
            p.k_e,
            p.k_a,
            p.epsilon,
            p.d_max,
            list(p.theta_min.as_slice()),
            list(p.theta_max.as_slice()),
            list(p.gamma.as_slice()),
            opt(p.h),
            p.ts,
            self.omega,
            self.sign,
            self.sign_velocity,
            list(self.inner.theta_hat().as_slice()),
        )
    }
}

// ---------------------------------------------------------------------------------------------
// ARRC

/// Point-to-point adaptive robust repetitive controller for the linear motor, (49) with
/// `u_a = -φ̂_d(t)` and the learning law (5), parameters (52). The memory holds
/// `period_samples / decimation` estimates (one per learning instant of a period).
#[pyclass(name = "ARRC", module = "arrc._arrc")]
pub struct PyArrc {
    inner: Arrc<f64, Vec<f64>>,
    period_samples: usize,
}

const ARRC: &str = "ARRC";

#[pymethods]
impl PyArrc {
    #[new]
    #[pyo3(
        text_signature = "(*, l1=200.0, k=20.0, k_e=20.0, k_a=20.0, epsilon=1.0, gamma=50.0, \
        phi_min=-2.0, phi_max=2.0, phi_hat0=0.0, d_max=1.0, h=None, decimation=4, \
        period_samples=10000)"
    )]
    #[pyo3(signature = (*, l1=None, k=None, k_e=None, k_a=None, epsilon=None, gamma=None,
        phi_min=None, phi_max=None, phi_hat0=None, d_max=None, h=None, decimation=None,
        period_samples=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        l1: Option<&Bound<'_, PyAny>>,
        k: Option<&Bound<'_, PyAny>>,
        k_e: Option<&Bound<'_, PyAny>>,
        k_a: Option<&Bound<'_, PyAny>>,
        epsilon: Option<&Bound<'_, PyAny>>,
        gamma: Option<&Bound<'_, PyAny>>,
        phi_min: Option<&Bound<'_, PyAny>>,
        phi_max: Option<&Bound<'_, PyAny>>,
        phi_hat0: Option<&Bound<'_, PyAny>>,
        d_max: Option<&Bound<'_, PyAny>>,
        h: Option<&Bound<'_, PyAny>>,
        decimation: Option<&Bound<'_, PyAny>>,
        period_samples: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let [l1, k, k_e, k_a, epsilon, gamma, phi_min, phi_max, phi_hat0, d_max, h] = [
            (l1, "l1"),
            (k, "k"),
            (k_e, "k_e"),
            (k_a, "k_a"),
            (epsilon, "epsilon"),
            (gamma, "gamma"),
            (phi_min, "phi_min"),
            (phi_max, "phi_max"),
            (phi_hat0, "phi_hat0"),
            (d_max, "d_max"),
            (h, "h"),
        ]
        .map(|(o, n)| opt_f64(o, n));
        let (l1, k, k_e, k_a, epsilon, gamma) = (l1?, k?, k_e?, k_a?, epsilon?, gamma?);
        let (phi_min, phi_max, phi_hat0, d_max, h) = (phi_min?, phi_max?, phi_hat0?, d_max?, h?);
        let decimation = opt_int(decimation, "decimation", 4)?;
        let period_samples = opt_int(period_samples, "period_samples", 10_000)?;
        let mut p = ArrcParams::<f64>::default();
        let set = |dst: &mut f64, v: Option<f64>| {
            if let Some(v) = v {
                *dst = v;
            }
        };
        set(&mut p.l1, l1);
        set(&mut p.k, k);
        set(&mut p.k_e, k_e);
        set(&mut p.k_a, k_a);
        set(&mut p.epsilon, epsilon);
        set(&mut p.gamma, gamma);
        set(&mut p.phi_min, phi_min);
        set(&mut p.phi_max, phi_max);
        set(&mut p.phi_hat0, phi_hat0);
        set(&mut p.d_max, d_max);
        p.h = h;
        p.decimation = count(ARRC, "decimation", decimation, 1)?;
        let period_samples = count(ARRC, "period_samples", period_samples, 1)?;
        if period_samples % p.decimation != 0 {
            return Err(PyValueError::new_err(format!(
                "ARRC: parameter `period_samples` ({period_samples}) must be a multiple of \
                 `decimation` ({})",
                p.decimation
            )));
        }
        let memory = vec![0.0; period_samples / p.decimation];
        let inner = Arrc::new(p, memory).map_err(|e| param_error(ARRC, e))?;
        Ok(Self {
            inner,
            period_samples,
        })
    }

    /// One sample; returns u (V).
    #[allow(clippy::too_many_arguments)]
    fn step(
        &mut self,
        t: &Bound<'_, PyAny>,
        y: &Bound<'_, PyAny>,
        v: &Bound<'_, PyAny>,
        y_d: &Bound<'_, PyAny>,
        v_d: &Bound<'_, PyAny>,
        a_d: &Bound<'_, PyAny>,
    ) -> PyResult<f64> {
        let input = motor_input([t, y, v, y_d, v_d, a_d])?;
        Ok(self.inner.step(&input).u)
    }

    /// One sample; returns {u, u_a, u_s1, u_s2, xi, held}.
    #[allow(clippy::too_many_arguments)]
    fn step_parts<'py>(
        &mut self,
        py: Python<'py>,
        t: &Bound<'py, PyAny>,
        y: &Bound<'py, PyAny>,
        v: &Bound<'py, PyAny>,
        y_d: &Bound<'py, PyAny>,
        v_d: &Bound<'py, PyAny>,
        a_d: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let input = motor_input([t, y, v, y_d, v_d, a_d])?;
        let o = self.inner.step(&input);
        parts_dict(py, &o)
    }

    /// Steps every sample of equal-length 1-D arrays in order (GIL released); returns a dict of
    /// arrays u, u_a, u_s1, u_s2, xi, held and phi_hat (the φ̂_d used at each sample, = -u_a).
    #[allow(clippy::too_many_arguments)]
    fn step_array<'py>(
        &mut self,
        py: Python<'py>,
        t: &Bound<'py, PyAny>,
        y: &Bound<'py, PyAny>,
        v: &Bound<'py, PyAny>,
        y_d: &Bound<'py, PyAny>,
        v_d: &Bound<'py, PyAny>,
        a_d: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let s = Signals::extract([
            (t, "t"),
            (y, "y"),
            (v, "v"),
            (y_d, "y_d"),
            (v_d, "v_d"),
            (a_d, "a_d"),
        ])?;
        let n = s.len();
        let inner = &mut self.inner;
        // Pure Rust from here on: release the GIL so other Python threads run meanwhile.
        let (parts, phi) = py.detach(|| {
            let mut parts = PartsSeries::with_capacity(n);
            let mut phi = Vec::with_capacity(n);
            for k in 0..n {
                let before = inner.phi_hat();
                let o = inner.step(&s.input(k));
                phi.push(if o.status == Status::Ok {
                    -o.u_a
                } else {
                    before
                });
                parts.push(&o);
            }
            (parts, phi)
        });
        let d = parts.into_dict(py)?;
        d.set_item("phi_hat", phi.into_pyarray(py))?;
        Ok(d)
    }

    /// Memory back to φ̂_d(0), position back to the start of the period.
    fn reset(&mut self) {
        self.inner.reset();
    }

    /// A copy of the one-period memory φ̂_d (slot 0 first), shape (period_samples/decimation,).
    #[getter]
    fn memory<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.inner.memory().values())
    }

    /// φ̂_d of the slot the next sample uses.
    #[getter]
    fn phi_hat(&self) -> f64 {
        self.inner.phi_hat()
    }

    /// Index of the slot the next sample uses.
    #[getter]
    fn index(&self) -> usize {
        self.inner.memory().index()
    }

    /// The parameters as a dict (`ARRC(**arrc.params)` builds an equal controller).
    #[getter]
    fn params<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let p = self.inner.params();
        let d = PyDict::new(py);
        d.set_item("l1", p.l1)?;
        d.set_item("k", p.k)?;
        d.set_item("k_e", p.k_e)?;
        d.set_item("k_a", p.k_a)?;
        d.set_item("epsilon", p.epsilon)?;
        d.set_item("gamma", p.gamma)?;
        d.set_item("phi_min", p.phi_min)?;
        d.set_item("phi_max", p.phi_max)?;
        d.set_item("phi_hat0", p.phi_hat0)?;
        d.set_item("d_max", p.d_max)?;
        d.set_item("h", p.h)?;
        d.set_item("decimation", p.decimation)?;
        d.set_item("period_samples", self.period_samples)?;
        Ok(d)
    }

    fn __repr__(&self) -> String {
        let p = self.inner.params();
        format!(
            "ARRC(l1={:?}, k={:?}, k_e={:?}, k_a={:?}, epsilon={:?}, gamma={:?}, phi_min={:?}, \
             phi_max={:?}, d_max={:?}, h={}, decimation={}, period_samples={}; memory of {} slots)",
            p.l1,
            p.k,
            p.k_e,
            p.k_a,
            p.epsilon,
            p.gamma,
            p.phi_min,
            p.phi_max,
            p.d_max,
            opt(p.h),
            p.decimation,
            self.period_samples,
            self.inner.memory().len(),
        )
    }
}

// ---------------------------------------------------------------------------------------------
// DTRC

/// Discrete-time repetitive controller (53) plugged into its baseline PD loop: the DTRC output
/// `u_r` is added to the loop's reference. Unless the gains `kp`, `kd`, `kd_ref` are all given,
/// the baseline is `BaselineParams.matched(a, b, mass, damping, ts)` (its nominal closed loop has
/// the poles and zero of B/A); a gain that is given replaces the matched one.
#[pyclass(name = "DTRC", module = "arrc._arrc")]
pub struct PyDtrc {
    inner: DtrcLoop<f64, Vec<f64>>,
    baseline: BaselineParams<f64>,
    dtrc: DtrcParams<f64>,
    mass: f64,
    damping: f64,
    u_r: f64,
}

const DTRC: &str = "DTRC";

fn dtrc_dict<'py>(py: Python<'py>, o: &DtrcOutput<f64>) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("u", o.u)?;
    d.set_item("u_r", o.u_r)?;
    d.set_item("u_p", o.u_p)?;
    d.set_item("u_i", o.u_i)?;
    d.set_item("u_d", o.u_d)?;
    d.set_item("held", o.status != Status::Ok)?;
    Ok(d)
}

impl PyDtrc {
    fn step_input(&mut self, input: &MotorInput<f64>) -> DtrcOutput<f64> {
        let o = self.inner.step(input);
        self.u_r = o.u_r;
        o
    }
}

#[pymethods]
impl PyDtrc {
    #[new]
    #[pyo3(text_signature = "(*, a=(1.0, -1.96, 0.9608), b=(0.0151, -0.01431), \
        q=(0.25, 0.5, 0.25), k_r=1.0, n=100, kp=None, kd=None, kd_ref=None, ki=0.0, \
        integral_limit=10.0, mass=0.025, damping=0.1, ts=1e-4)")]
    #[pyo3(signature = (*, a=None, b=None, q=None, k_r=None, n=None, kp=None, kd=None,
        kd_ref=None, ki=None, integral_limit=None, mass=None, damping=None, ts=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        a: Option<&Bound<'_, PyAny>>,
        b: Option<&Bound<'_, PyAny>>,
        q: Option<&Bound<'_, PyAny>>,
        k_r: Option<&Bound<'_, PyAny>>,
        n: Option<&Bound<'_, PyAny>>,
        kp: Option<&Bound<'_, PyAny>>,
        kd: Option<&Bound<'_, PyAny>>,
        kd_ref: Option<&Bound<'_, PyAny>>,
        ki: Option<&Bound<'_, PyAny>>,
        integral_limit: Option<&Bound<'_, PyAny>>,
        mass: Option<&Bound<'_, PyAny>>,
        damping: Option<&Bound<'_, PyAny>>,
        ts: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let k_r = opt_f64(k_r, "k_r")?;
        let n = opt_int(n, "n", 100)?;
        let (kp, kd, kd_ref) = (
            opt_f64(kp, "kp")?,
            opt_f64(kd, "kd")?,
            opt_f64(kd_ref, "kd_ref")?,
        );
        let ki = opt_f64(ki, "ki")?.unwrap_or(0.0);
        let integral_limit = opt_f64(integral_limit, "integral_limit")?;
        let mass = opt_f64(mass, "mass")?.unwrap_or(0.025);
        let damping = opt_f64(damping, "damping")?.unwrap_or(0.1);
        let ts = opt_f64(ts, "ts")?.unwrap_or(1e-4);
        let mut dp = DtrcParams::<f64>::default();
        if let Some(a) = a {
            dp.a = array_f64::<3>(a, "a")?;
        }
        if let Some(b) = b {
            dp.b = array_f64::<2>(b, "b")?;
        }
        if let Some(q) = q {
            dp.q = array_f64::<3>(q, "q")?;
        }
        if let Some(k_r) = k_r {
            dp.k_r = k_r;
        }
        let mut bp = match (kp, kd, kd_ref) {
            (Some(kp), Some(kd), Some(kd_ref)) => BaselineParams {
                kp,
                kd,
                kd_ref,
                ts,
                ..BaselineParams::default()
            },
            _ => BaselineParams::matched(dp.a, dp.b, mass, damping, ts)
                .map_err(|e| param_error(DTRC, e))?,
        };
        bp.kp = kp.unwrap_or(bp.kp);
        bp.kd = kd.unwrap_or(bp.kd);
        bp.kd_ref = kd_ref.unwrap_or(bp.kd_ref);
        bp.ki = ki;
        bp.integral_limit = integral_limit.unwrap_or(bp.integral_limit);
        let n = count(DTRC, "n", n, 3)?;
        let inner = DtrcLoop::new(bp, dp, vec![0.0; n]).map_err(|e| param_error(DTRC, e))?;
        Ok(Self {
            inner,
            baseline: bp,
            dtrc: dp,
            mass,
            damping,
            u_r: 0.0,
        })
    }

    /// One sample; returns u (V).
    #[allow(clippy::too_many_arguments)]
    fn step(
        &mut self,
        t: &Bound<'_, PyAny>,
        y: &Bound<'_, PyAny>,
        v: &Bound<'_, PyAny>,
        y_d: &Bound<'_, PyAny>,
        v_d: &Bound<'_, PyAny>,
        a_d: &Bound<'_, PyAny>,
    ) -> PyResult<f64> {
        let input = motor_input([t, y, v, y_d, v_d, a_d])?;
        Ok(self.step_input(&input).u)
    }

    /// One sample; returns {u, u_r, u_p, u_i, u_d, held}.
    #[allow(clippy::too_many_arguments)]
    fn step_parts<'py>(
        &mut self,
        py: Python<'py>,
        t: &Bound<'py, PyAny>,
        y: &Bound<'py, PyAny>,
        v: &Bound<'py, PyAny>,
        y_d: &Bound<'py, PyAny>,
        v_d: &Bound<'py, PyAny>,
        a_d: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let input = motor_input([t, y, v, y_d, v_d, a_d])?;
        let o = self.step_input(&input);
        dtrc_dict(py, &o)
    }

    /// Steps every sample of equal-length 1-D arrays in order (GIL released); returns a dict of
    /// arrays u, u_r, u_p, u_i, u_d, held.
    #[allow(clippy::too_many_arguments)]
    fn step_array<'py>(
        &mut self,
        py: Python<'py>,
        t: &Bound<'py, PyAny>,
        y: &Bound<'py, PyAny>,
        v: &Bound<'py, PyAny>,
        y_d: &Bound<'py, PyAny>,
        v_d: &Bound<'py, PyAny>,
        a_d: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let s = Signals::extract([
            (t, "t"),
            (y, "y"),
            (v, "v"),
            (y_d, "y_d"),
            (v_d, "v_d"),
            (a_d, "a_d"),
        ])?;
        let n = s.len();
        // Pure Rust from here on: release the GIL so other Python threads run meanwhile.
        let cols = py.detach(|| {
            let mut cols: [Vec<f64>; 5] = Default::default();
            let mut held = Vec::with_capacity(n);
            for k in 0..n {
                let o = self.step_input(&s.input(k));
                for (c, x) in cols.iter_mut().zip([o.u, o.u_r, o.u_p, o.u_i, o.u_d]) {
                    c.push(x);
                }
                held.push(o.status != Status::Ok);
            }
            (cols, held)
        });
        let d = PyDict::new(py);
        let (cols, held) = cols;
        for (name, c) in ["u", "u_r", "u_p", "u_i", "u_d"].into_iter().zip(cols) {
            d.set_item(name, c.into_pyarray(py))?;
        }
        d.set_item("held", held.into_pyarray(py))?;
        Ok(d)
    }

    /// DTRC memory, filter states and the baseline's integral back to zero.
    fn reset(&mut self) {
        self.inner.reset();
        self.u_r = 0.0;
    }

    /// The last repetitive reference offset u_r (m).
    #[getter]
    fn u_r(&self) -> f64 {
        self.u_r
    }

    /// A copy of the internal-model memory `s = m + e` over the last N samples (ring order).
    #[getter]
    fn history<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.inner.dtrc().history())
    }

    /// The parameters as a dict, with the baseline gains in use (`DTRC(**dtrc.params)` builds
    /// an equal controller).
    #[getter]
    fn params<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("a", self.dtrc.a.to_vec())?;
        d.set_item("b", self.dtrc.b.to_vec())?;
        d.set_item("q", self.dtrc.q.to_vec())?;
        d.set_item("k_r", self.dtrc.k_r)?;
        d.set_item("n", self.inner.dtrc().period())?;
        d.set_item("kp", self.baseline.kp)?;
        d.set_item("kd", self.baseline.kd)?;
        d.set_item("kd_ref", self.baseline.kd_ref)?;
        d.set_item("ki", self.baseline.ki)?;
        d.set_item("integral_limit", self.baseline.integral_limit)?;
        d.set_item("mass", self.mass)?;
        d.set_item("damping", self.damping)?;
        d.set_item("ts", self.baseline.ts)?;
        Ok(d)
    }

    fn __repr__(&self) -> String {
        let b = &self.baseline;
        format!(
            "DTRC(a={}, b={}, q={}, k_r={:?}, n={}, kp={:?}, kd={:?}, kd_ref={:?}, ki={:?}, ts={:?})",
            list(&self.dtrc.a),
            list(&self.dtrc.b),
            list(&self.dtrc.q),
            self.dtrc.k_r,
            self.inner.dtrc().period(),
            b.kp,
            b.kd,
            b.kd_ref,
            b.ki,
            b.ts,
        )
    }
}
