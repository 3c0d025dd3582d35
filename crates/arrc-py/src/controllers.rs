//! The controller classes `ARC`, `ARRC`, `DTRC`, `PID`, `FirstOrderARC` and `FirstOrderARRC`:
//! one implementation ([`PyController`], over arrc-sim's [`SimController`]) and one thin
//! subclass per controller form of arrc-sim's [`FORMS`](arrc_sim::FORMS) (the macro
//! `controller_class!`).
//!
//! A class's keywords are exactly its settings' fields (the arrc-core parameter structs, read
//! by arrc-sim's [`Form`] through serde, defaults filled from their `Default`), plus the few
//! *loop arguments* ([`LoopArg`]) that the simulator takes from the scenario and a standalone
//! controller must be told. Nothing here names a controller parameter or restates a default.
//!
//! Every class steps one sample with `step(t, y, v, y_d, v_d, a_d) -> u`, shows its signals
//! and estimate by their own names with `step_parts`, and runs whole arrays with `step_array`
//! (GIL released, Ctrl-C checked). A held sample (a non-finite input,
//! `arrc_core::Status::HeldNonFinite`) returns `u = 0` and is flagged `held = True`.

use std::sync::{Mutex, MutexGuard, PoisonError, TryLockError};

use arrc_core::{MotorInput, StateVisitor, Status};
use arrc_sim::{
    form, loop_info, ControllerKind, ControllerSettings, Estimate, Form, LoopInfo, Scenario,
    Signal, SimController, SimError, System, MAX_MEMORY,
};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2};
use pyo3::exceptions::{PyAttributeError, PyMemoryError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyTuple, PyType};
use serde_json::Value;

use crate::convert::{f64_arg, json_to_py, parameter_value, vec_f64};
use crate::error::PySimError;

/// Samples `step_array` runs between two checks for Ctrl-C (about 1 ms of work).
const CHECK_EVERY: usize = 4096;

/// Most samples one `step_array` call takes (10⁸: 10⁴ s at 10 kHz, a few GB of arrays): the
/// input arrays' lengths are checked against it before anything is copied or allocated, so a
/// broadcast view claiming 2³³ samples is a `ValueError`, not an allocation.
pub const MAX_STEP_ARRAY: usize = 100_000_000;

/// A loop argument: what the simulator takes from the scenario and a standalone controller is
/// told by keyword. Its default is the value of the class's preset ([`Spec::preset`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LoopArg {
    /// `ts`: sample period Ts, s.
    Ts,
    /// `period`: period of the task, s (ARC: the fundamental ω = 2π/period when `omega` is None).
    Period,
    /// `period_samples`: samples per period (ARRC: memory of period_samples / decimation slots;
    /// DTRC: N when `n` is None); the period is period_samples · ts.
    PeriodSamples,
    /// `nominal_mass`: nominal mass of the motor, V s²/m (DTRC's matched baseline).
    NominalMass,
    /// `nominal_damping`: nominal viscous damping, V s/m (DTRC's matched baseline).
    NominalDamping,
}

impl LoopArg {
    /// The keyword.
    pub fn name(self) -> &'static str {
        match self {
            LoopArg::Ts => "ts",
            LoopArg::Period => "period",
            LoopArg::PeriodSamples => "period_samples",
            LoopArg::NominalMass => "nominal_mass",
            LoopArg::NominalDamping => "nominal_damping",
        }
    }

    /// Its value in `info`.
    fn value<'py>(self, py: Python<'py>, info: &LoopInfo) -> PyResult<Bound<'py, PyAny>> {
        Ok(match self {
            LoopArg::Ts => info.ts.into_pyobject(py)?.into_any(),
            LoopArg::Period => info.period_s.into_pyobject(py)?.into_any(),
            LoopArg::PeriodSamples => {
                let n = info.period_samples().map_err(PySimError)?;
                n.into_pyobject(py)?.into_any()
            }
            LoopArg::NominalMass => info.nominal_mass.into_pyobject(py)?.into_any(),
            LoopArg::NominalDamping => info.nominal_damping.into_pyobject(py)?.into_any(),
        })
    }
}

/// One controller class: its Python name, its arrc-sim form, its loop arguments and the preset
/// whose loop gives their defaults.
#[derive(Debug)]
pub struct Spec {
    /// Python class name.
    pub class: &'static str,
    /// The controller.
    pub kind: ControllerKind,
    /// The plant form.
    pub system: System,
    /// The preset whose sample time, period and nominal plant are the loop defaults.
    pub preset: &'static str,
    /// The loop arguments the class takes besides its settings.
    pub loop_args: &'static [LoopArg],
}

impl Spec {
    const fn new(
        class: &'static str,
        kind: ControllerKind,
        system: System,
        preset: &'static str,
        loop_args: &'static [LoopArg],
    ) -> Self {
        Self {
            class,
            kind,
            system,
            preset,
            loop_args,
        }
    }

    fn form(&self) -> PyResult<&'static Form> {
        Ok(form(self.kind, self.system).map_err(PySimError)?)
    }

    fn default_info(&self) -> PyResult<LoopInfo> {
        let s = Scenario::preset(self.preset).map_err(PySimError)?;
        Ok(loop_info(&s))
    }

    /// The settings' field names.
    fn names(&self) -> PyResult<Vec<String>> {
        Ok((self.form()?.names)())
    }

    /// A simulator error about this class's settings, with `controller.<name>.` taken off the
    /// field it names.
    fn error(&self, e: SimError) -> PyErr {
        let prefix = format!("`controller.{}.", self.kind.name());
        let whole = format!("`controller.{}`", self.kind.name());
        let msg = e
            .to_string()
            .replace(&prefix, "`")
            .replace(&whole, "parameters");
        let typed = PyErr::from(PySimError(e));
        let py_msg = format!("{}: {msg}", self.class);
        Python::attach(|py| {
            if typed.is_instance_of::<PyMemoryError>(py) {
                PyMemoryError::new_err(py_msg)
            } else {
                crate::error::parameter_error(py_msg)
            }
        })
    }

    /// The allowed keywords, for error messages.
    fn allowed(&self) -> PyResult<String> {
        let mut all = self.names()?;
        all.extend(self.loop_args.iter().map(|a| a.name().to_string()));
        Ok(all.join(", "))
    }
}

/// `value` as a loop argument of `spec`.
fn loop_value(spec: &Spec, arg: LoopArg, obj: &Bound<'_, PyAny>) -> PyResult<LoopValue> {
    let name = arg.name();
    let class = spec.class;
    if arg == LoopArg::PeriodSamples {
        let what = format!(
            "{class}: `{name}` must be an integer in 1..={MAX_MEMORY} (samples per period; the \
             simulator's memories hold at most {MAX_MEMORY} samples)"
        );
        if obj.is_instance_of::<PyBool>() || obj.is_instance_of::<PyFloat>() {
            return Err(PyTypeError::new_err(format!(
                "{what}, got {}",
                crate::convert::type_name(obj)
            )));
        }
        let n: i128 = obj.extract().map_err(|_| {
            PyTypeError::new_err(format!("{what}, got {}", crate::convert::type_name(obj)))
        })?;
        return match usize::try_from(n) {
            Ok(n) if (1..=MAX_MEMORY).contains(&n) => Ok(LoopValue::Samples(n)),
            _ => Err(PyValueError::new_err(format!("{what}, got {n}"))),
        };
    }
    let x = f64_arg(obj, name)?;
    let ok = match arg {
        LoopArg::NominalDamping => x.is_finite() && x >= 0.0,
        _ => x.is_finite() && x > 0.0,
    };
    if !ok {
        let range = if arg == LoopArg::NominalDamping {
            ">= 0"
        } else {
            "> 0"
        };
        return Err(PyValueError::new_err(format!(
            "{class}: `{name}` must be finite and {range}, got {x}"
        )));
    }
    Ok(LoopValue::Real(x))
}

enum LoopValue {
    Real(f64),
    Samples(usize),
}

/// The keywords of a class split into its settings table and its loop.
fn parse_keywords(
    spec: &Spec,
    kwargs: Option<&Bound<'_, PyDict>>,
) -> PyResult<(toml::Table, LoopInfo)> {
    let names = spec.names()?;
    let mut info = spec.default_info()?;
    let mut samples = None;
    let mut table = toml::Table::new();
    for (key, value) in kwargs.into_iter().flat_map(|d| d.iter()) {
        let key: String = key.extract()?;
        if let Some(&arg) = spec.loop_args.iter().find(|a| a.name() == key) {
            match (arg, loop_value(spec, arg, &value)?) {
                (LoopArg::Ts, LoopValue::Real(x)) => info.ts = x,
                (LoopArg::Period, LoopValue::Real(x)) => info.period_s = x,
                (LoopArg::NominalMass, LoopValue::Real(x)) => info.nominal_mass = x,
                (LoopArg::NominalDamping, LoopValue::Real(x)) => info.nominal_damping = x,
                (_, LoopValue::Samples(n)) => samples = Some(n),
                _ => {}
            }
        } else if names.contains(&key) {
            // None: the arrc-core default (TOML has no null).
            if !value.is_none() {
                table.insert(key.clone(), parameter_value(&value, &key)?);
            }
        } else {
            return Err(PyTypeError::new_err(format!(
                "{}() got an unexpected keyword argument `{key}`; allowed: {}",
                spec.class,
                spec.allowed()?
            )));
        }
    }
    if spec.loop_args.contains(&LoopArg::PeriodSamples) {
        let n = match samples {
            Some(n) => n,
            None => spec.default_info()?.period_samples().map_err(PySimError)?,
        };
        info.period_s = n as f64 * info.ts;
    }
    Ok((table, info))
}

/// `e` naming the keyword at fault when it names only `controller.<name>` (a settings type
/// made of two structs reports no field): the first keyword refused on its own.
fn culprit(spec: &Spec, table: &toml::Table, e: SimError) -> SimError {
    let name = spec.kind.name();
    match &e {
        SimError::Inconsistent { field, reason } if *field == format!("controller.{name}") => {
            for (k, v) in table {
                let one = toml::Table::from_iter([(k.clone(), v.clone())]);
                if ControllerSettings::read(spec.kind, spec.system, one).is_err() {
                    return SimError::Inconsistent {
                        field: format!("controller.{name}.{k}"),
                        reason: reason.clone(),
                    };
                }
            }
            e
        }
        _ => e,
    }
}

/// The estimate before the first sample: the settings' initial value `<name>0` (`theta_hat0`,
/// `phi_hat0`), a number repeated or a list; NaN when the settings have none.
fn initial_estimate(params: &Value, name: &str, len: usize) -> Vec<f64> {
    match params.get(format!("{name}0")) {
        Some(Value::Number(x)) => vec![x.as_f64().unwrap_or(f64::NAN); len],
        Some(Value::Array(xs)) if xs.len() == len => {
            xs.iter().map(|x| x.as_f64().unwrap_or(f64::NAN)).collect()
        }
        _ => vec![f64::NAN; len],
    }
}

/// A JSON value in Python syntax (for `repr`).
fn py_repr(v: &Value) -> String {
    match v {
        Value::Null => "None".into(),
        Value::Bool(b) => if *b { "True" } else { "False" }.into(),
        Value::Number(n) => n.to_string(),
        Value::String(s) => format!("{s:?}"),
        Value::Array(xs) => format!(
            "[{}]",
            xs.iter().map(py_repr).collect::<Vec<_>>().join(", ")
        ),
        Value::Object(_) => v.to_string(),
    }
}

/// The common implementation of every controller class (the base class `arrc.Controller`).
#[pyclass(name = "Controller", module = "arrc._arrc", subclass)]
pub struct PyController {
    spec: &'static Spec,
    /// The controller and its last outputs, behind one mutex: a controller shared by threads
    /// runs one call at a time (a call waits for the other with the GIL released).
    state: Mutex<Stepper>,
    signals: &'static [Signal],
    estimate: Option<Estimate>,
    initial: Vec<f64>,
    params: Value,
    /// The keywords as given (the table its settings were read from).
    given: toml::Table,
    info: LoopInfo,
}

/// A controller and its last outputs.
struct Stepper {
    ctrl: Box<dyn SimController>,
    /// The last sample's signals and estimate (the estimate part starts at its initial value).
    out: Vec<f64>,
}

impl Stepper {
    fn step(&mut self, input: &MotorInput<f64>) -> Status {
        self.ctrl.step(input, &mut self.out)
    }

    /// A copy (the controller with its state, and its last outputs).
    fn copy(&self) -> PyResult<Stepper> {
        let ctrl = self.ctrl.boxed_clone().ok_or_else(|| {
            PyTypeError::new_err(format!("cannot copy the controller {:?}", self.ctrl))
        })?;
        Ok(Stepper {
            ctrl,
            out: self.out.clone(),
        })
    }

    /// The state as a flat list ([`arrc_core::State`]).
    fn snapshot(&mut self) -> Vec<f64> {
        let mut r = Reader(Vec::new());
        self.ctrl.visit_state(&mut r);
        r.0
    }
}

/// Reads a state into a list: indices and flags as exact floats.
struct Reader(Vec<f64>);

impl StateVisitor<f64> for Reader {
    fn real(&mut self, x: &mut f64) {
        self.0.push(*x);
    }
    fn index(&mut self, i: &mut usize, _bound: usize) {
        self.0.push(*i as f64);
    }
    fn flag(&mut self, b: &mut bool) {
        self.0.push(if *b { 1.0 } else { 0.0 });
    }
}

/// Writes a list back into a state, checking every index against its bound and every flag.
struct Writer<'a> {
    values: &'a [f64],
    at: usize,
    error: Option<String>,
}

impl Writer<'_> {
    fn next(&mut self) -> Option<f64> {
        let x = self.values.get(self.at).copied();
        self.at += 1;
        if x.is_none() && self.error.is_none() {
            self.error = Some(format!(
                "the state has too few values ({})",
                self.values.len()
            ));
        }
        x
    }
    fn refuse(&mut self, what: String) {
        if self.error.is_none() {
            self.error = Some(format!("value {} of the state: {what}", self.at - 1));
        }
    }
}

impl StateVisitor<f64> for Writer<'_> {
    fn real(&mut self, x: &mut f64) {
        if let Some(v) = self.next() {
            *x = v;
        }
    }
    fn index(&mut self, i: &mut usize, bound: usize) {
        if let Some(v) = self.next() {
            if v >= 0.0 && v.fract() == 0.0 && v < bound as f64 && v < 2f64.powi(53) {
                *i = v as usize;
            } else {
                self.refuse(format!("an index in 0..{bound}, got {v}"));
            }
        }
    }
    fn flag(&mut self, b: &mut bool) {
        match self.next() {
            Some(v) if v == 0.0 || v == 1.0 => *b = v == 1.0,
            Some(v) => self.refuse(format!("a flag (0 or 1), got {v}")),
            None => {}
        }
    }
}

impl PyController {
    /// Builds `spec`'s controller from its keywords.
    pub fn build(spec: &'static Spec, kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let (table, info) = parse_keywords(spec, kwargs)?;
        let settings = ControllerSettings::read(spec.kind, spec.system, table.clone())
            .map_err(|e| spec.error(culprit(spec, &table, e)))?;
        let params = settings.to_json().map_err(|e| spec.error(e))?;
        let inner = settings.build(&info).map_err(|e| spec.error(e))?;
        let n_signals = inner.signals().len();
        let initial = inner
            .estimate()
            .map(|e| initial_estimate(&params, e.name, e.len))
            .unwrap_or_default();
        let mut out = vec![0.0; n_signals];
        out.extend_from_slice(&initial);
        Ok(Self {
            spec,
            signals: inner.signals(),
            estimate: inner.estimate(),
            state: Mutex::new(Stepper { ctrl: inner, out }),
            initial,
            params,
            given: table,
            info,
        })
    }

    /// The controller, waiting (GIL released) while another thread's call holds it.
    fn lock(&self, py: Python<'_>) -> MutexGuard<'_, Stepper> {
        loop {
            match self.state.try_lock() {
                Ok(g) => return g,
                Err(TryLockError::Poisoned(p)) => return p.into_inner(),
                Err(TryLockError::WouldBlock) => py.detach(|| {
                    drop(self.state.lock().unwrap_or_else(PoisonError::into_inner));
                }),
            }
        }
    }

    fn n_signals(&self) -> usize {
        self.signals.len()
    }

    /// The controller kind of its settings.
    pub(crate) fn settings_kind(&self) -> ControllerKind {
        self.spec.kind
    }

    /// The loop this controller was built for.
    pub(crate) fn info(&self) -> LoopInfo {
        self.info
    }

    /// Its settings (what a run and its log record).
    pub(crate) fn settings(&self) -> PyResult<ControllerSettings> {
        ControllerSettings::read(self.spec.kind, self.spec.system, self.given.clone())
            .map_err(|e| self.spec.error(e))
    }

    /// A copy of the controller in its current state (for a run that leaves this one as it is).
    pub(crate) fn boxed_copy(&self, py: Python<'_>) -> PyResult<Box<dyn SimController>> {
        Ok(self.lock(py).copy()?.ctrl)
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

/// The six equal-length input arrays of `step_array`, copied out of Python (so that the GIL
/// can be released while they are read).
fn input_arrays(args: [(&Bound<'_, PyAny>, &'static str); 6]) -> PyResult<[Vec<f64>; 6]> {
    let mut cols: [Vec<f64>; 6] = Default::default();
    for (dst, (obj, name)) in cols.iter_mut().zip(args) {
        *dst = vec_f64(obj, name)?;
    }
    let n = cols[0].len();
    if cols.iter().any(|c| c.len() != n) {
        let lens: Vec<String> = cols
            .iter()
            .zip(args)
            .map(|(c, (_, name))| format!("{name} has {}", c.len()))
            .collect();
        return Err(PyValueError::new_err(format!(
            "step_array: the arrays must have equal lengths: {}",
            lens.join(", ")
        )));
    }
    Ok(cols)
}

/// A vector of `len` values, or `MemoryError`.
fn buffer<T>(len: usize, what: &str) -> PyResult<Vec<T>> {
    let mut v = Vec::new();
    v.try_reserve_exact(len).map_err(|_| {
        PyMemoryError::new_err(format!("step_array: cannot allocate {what} ({len} values)"))
    })?;
    Ok(v)
}

/// A (rows × width) float64 array from row-major data.
pub(crate) fn matrix(
    py: Python<'_>,
    rows: usize,
    width: usize,
    data: Vec<f64>,
) -> PyResult<Bound<'_, PyArray2<f64>>> {
    let a = Array2::from_shape_vec((rows, width), data)
        .map_err(|e| PyValueError::new_err(format!("internal shape error: {e}")))?;
    Ok(a.into_pyarray(py))
}

#[pymethods]
impl PyController {
    /// One sample (time s, measured position m and velocity m/s, desired position, velocity,
    /// acceleration); returns u.
    #[allow(clippy::too_many_arguments)]
    fn step(
        &self,
        py: Python<'_>,
        t: &Bound<'_, PyAny>,
        y: &Bound<'_, PyAny>,
        v: &Bound<'_, PyAny>,
        y_d: &Bound<'_, PyAny>,
        v_d: &Bound<'_, PyAny>,
        a_d: &Bound<'_, PyAny>,
    ) -> PyResult<f64> {
        let input = motor_input([t, y, v, y_d, v_d, a_d])?;
        let mut st = self.lock(py);
        st.step(&input);
        Ok(st.out.first().copied().unwrap_or(f64::NAN))
    }

    /// The output u the next `step` with these inputs would return, without changing the
    /// state (ARRC forms compute it on their state as it is; the others step a copy): what a simulator that evaluates outputs several times per
    /// sample (python-control) calls; `step` then updates.
    #[allow(clippy::too_many_arguments)]
    fn output(
        &self,
        py: Python<'_>,
        t: &Bound<'_, PyAny>,
        y: &Bound<'_, PyAny>,
        v: &Bound<'_, PyAny>,
        y_d: &Bound<'_, PyAny>,
        v_d: &Bound<'_, PyAny>,
        a_d: &Bound<'_, PyAny>,
    ) -> PyResult<f64> {
        let input = motor_input([t, y, v, y_d, v_d, a_d])?;
        let st = self.lock(py);
        // The repetitive controllers compute it on their state as it is (no copy of their
        // one-period memory); the others step a copy.
        if let Some(u) = st.ctrl.output(&input) {
            return Ok(u);
        }
        let mut copy = st.copy()?;
        copy.step(&input);
        Ok(copy.out.first().copied().unwrap_or(f64::NAN))
    }

    /// The state as a 1-D float64 array (estimates, memories, integrators, indices; not the
    /// parameters): `set_state` of a controller built from the same `params` continues
    /// exactly from here.
    fn get_state<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let v = self.lock(py).snapshot();
        PyArray1::from_vec(py, v)
    }

    /// Restores a state from `get_state` (checked: a wrong length, an index out of range or a
    /// flag other than 0/1 is a `ValueError` and leaves the controller unchanged).
    fn set_state(&self, py: Python<'_>, state: &Bound<'_, PyAny>) -> PyResult<()> {
        let values = vec_f64(state, "state")?;
        let mut st = self.lock(py);
        let mut copy = st.copy()?;
        let mut w = Writer {
            values: &values,
            at: 0,
            error: None,
        };
        copy.ctrl.visit_state(&mut w);
        if w.error.is_none() && w.at != values.len() {
            w.error = Some(format!(
                "the state has {} values, this controller's has {}",
                values.len(),
                w.at
            ));
        }
        if let Some(e) = w.error {
            return Err(PyValueError::new_err(format!(
                "{}.set_state: {e}",
                self.spec.class
            )));
        }
        st.ctrl = copy.ctrl;
        Ok(())
    }

    /// Pickle and `copy`: the class is rebuilt from `params` (keywords to `__new__`) ...
    fn __getnewargs_ex__<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, PyTuple>, Bound<'py, PyDict>)> {
        Ok((PyTuple::empty(py), self.params(py)?))
    }

    /// ... and its state and last outputs restored: `(state, last outputs)`.
    fn __getstate__<'py>(&self, py: Python<'py>) -> PyResult<Pair<'py>> {
        let mut st = self.lock(py);
        let state = st.snapshot();
        let out = st.out.clone();
        Ok((PyArray1::from_vec(py, state), PyArray1::from_vec(py, out)))
    }

    fn __setstate__(&self, py: Python<'_>, state: &Bound<'_, PyAny>) -> PyResult<()> {
        let (values, out): (Bound<'_, PyAny>, Bound<'_, PyAny>) =
            state.extract().map_err(|_| {
                PyTypeError::new_err(format!(
                    "{}.__setstate__: expected (state, outputs) as from __getstate__",
                    self.spec.class
                ))
            })?;
        let out = vec_f64(&out, "outputs")?;
        let width = self.lock(py).out.len();
        if out.len() != width {
            return Err(PyValueError::new_err(format!(
                "{}.__setstate__: {} outputs, this controller has {width}",
                self.spec.class,
                out.len()
            )));
        }
        self.set_state(py, &values)?;
        self.lock(py).out = out;
        Ok(())
    }

    /// One sample; returns every signal by its name (`u` first), the estimate by its name (a
    /// 1-D array) and `held`.
    #[allow(clippy::too_many_arguments)]
    fn step_parts<'py>(
        &self,
        py: Python<'py>,
        t: &Bound<'py, PyAny>,
        y: &Bound<'py, PyAny>,
        v: &Bound<'py, PyAny>,
        y_d: &Bound<'py, PyAny>,
        v_d: &Bound<'py, PyAny>,
        a_d: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let input = motor_input([t, y, v, y_d, v_d, a_d])?;
        let mut st = self.lock(py);
        let status = st.step(&input);
        let d = PyDict::new(py);
        for (s, &x) in self.signals.iter().zip(&st.out) {
            d.set_item(s.name, x)?;
        }
        if let Some(e) = self.estimate {
            let values = st.out.get(self.signals.len()..).unwrap_or(&[]);
            d.set_item(e.name, PyArray1::from_slice(py, values))?;
        }
        d.set_item("held", status == Status::HeldNonFinite)?;
        d.set_item("rejected", status == Status::Rejected)?;
        Ok(d)
    }

    /// Steps every sample of equal-length 1-D arrays in order (GIL released, Ctrl-C checked
    /// every few thousand samples); returns every signal as a float64 array, the estimate by
    /// its name (samples × N, the value after each sample), `held` and `rejected` (bool).
    #[allow(clippy::too_many_arguments)]
    fn step_array<'py>(
        &self,
        py: Python<'py>,
        t: &Bound<'py, PyAny>,
        y: &Bound<'py, PyAny>,
        v: &Bound<'py, PyAny>,
        y_d: &Bound<'py, PyAny>,
        v_d: &Bound<'py, PyAny>,
        a_d: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyDict>> {
        for (obj, name) in [
            (t, "t"),
            (y, "y"),
            (v, "v"),
            (y_d, "y_d"),
            (v_d, "v_d"),
            (a_d, "a_d"),
        ] {
            if let Ok(n) = obj.len() {
                if n > MAX_STEP_ARRAY {
                    return Err(PyValueError::new_err(format!(
                        "step_array: `{name}` has {n} samples; at most {MAX_STEP_ARRAY} per call \
                         (split the arrays; the controller keeps its state between calls)"
                    )));
                }
            }
        }
        let [t, y, v, y_d, v_d, a_d] = input_arrays([
            (t, "t"),
            (y, "y"),
            (v, "v"),
            (y_d, "y_d"),
            (v_d, "v_d"),
            (a_d, "a_d"),
        ])?;
        let n = t.len();
        let n_signals = self.n_signals();
        let mut st = self.lock(py);
        let est_len = st.out.len() - n_signals;
        let mut columns = Vec::with_capacity(n_signals);
        for _ in 0..n_signals {
            columns.push(buffer::<f64>(n, "a signal")?);
        }
        let mut estimate = buffer::<f64>(n.saturating_mul(est_len), "the estimate")?;
        let mut held = buffer::<bool>(n, "held")?;
        let mut rejected = buffer::<bool>(n, "rejected")?;
        let Stepper { ctrl: inner, out } = &mut *st;
        // Pure Rust from here on: release the GIL, re-taking it briefly to check for Ctrl-C.
        py.detach(|| -> PyResult<()> {
            for k in 0..n {
                if k % CHECK_EVERY == CHECK_EVERY - 1 {
                    Python::attach(|py| py.check_signals())?;
                }
                let input = MotorInput {
                    t: t[k],
                    y: y[k],
                    v: v[k],
                    y_d: y_d[k],
                    v_d: v_d[k],
                    a_d: a_d[k],
                };
                let status = inner.step(&input, out);
                for (col, &x) in columns.iter_mut().zip(out.iter()) {
                    col.push(x);
                }
                estimate.extend_from_slice(out.get(n_signals..).unwrap_or(&[]));
                held.push(status == Status::HeldNonFinite);
                rejected.push(status == Status::Rejected);
            }
            Ok(())
        })?;
        let d = PyDict::new(py);
        for (s, col) in self.signals.iter().zip(columns) {
            d.set_item(s.name, col.into_pyarray(py))?;
        }
        if let Some(e) = self.estimate {
            d.set_item(e.name, matrix(py, n, est_len, estimate)?)?;
        }
        d.set_item("held", held.into_pyarray(py))?;
        d.set_item("rejected", rejected.into_pyarray(py))?;
        Ok(d)
    }

    /// Back to the initial state (estimates, memories, integrators).
    fn reset(&self, py: Python<'_>) {
        let n = self.n_signals();
        let mut st = self.lock(py);
        st.ctrl.reset();
        st.out.truncate(n);
        st.out.iter_mut().for_each(|x| *x = 0.0);
        st.out.extend_from_slice(&self.initial);
    }

    /// The current estimate (a copy, shape (N,)): after the last sample, the initial value
    /// before the first; empty for a controller without one (DTRC, PID).
    #[getter]
    fn estimate<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let st = self.lock(py);
        PyArray1::from_slice(py, st.out.get(self.n_signals()..).unwrap_or(&[]))
    }

    /// A copy of the repetitive memory (ARRC's φ̂_d slots, DTRC's history); empty when there is
    /// none.
    #[getter]
    fn memory<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let st = self.lock(py);
        PyArray1::from_slice(py, st.ctrl.memory())
    }

    /// The settings as built (every field, defaults filled in) and the loop arguments:
    /// `type(c)(**c.params)` builds an equal controller.
    #[getter]
    fn params<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = json_to_py(py, &self.params)?.cast_into::<PyDict>()?;
        for a in self.spec.loop_args {
            d.set_item(a.name(), a.value(py, &self.info)?)?;
        }
        Ok(d)
    }

    /// The names `step_parts` returns besides `held`: the signals (`u` first), then the
    /// estimate's.
    #[getter]
    fn signals<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let names: Vec<&str> = self
            .signals
            .iter()
            .map(|s| s.name)
            .chain(self.estimate.map(|e| e.name))
            .collect();
        PyTuple::new(py, names)
    }

    /// The estimate by its own name (`theta_hat`, `phi_hat`).
    fn __getattr__<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyAny>> {
        match self.estimate {
            Some(e) if e.name == name => Ok(self.estimate(py).into_any()),
            _ => Err(PyAttributeError::new_err(format!(
                "'{}' object has no attribute '{name}'",
                self.spec.class
            ))),
        }
    }

    fn __repr__(&self) -> String {
        let mut parts: Vec<String> = match &self.params {
            Value::Object(m) => m
                .iter()
                .map(|(k, v)| format!("{k}={}", py_repr(v)))
                .collect(),
            _ => Vec::new(),
        };
        for a in self.spec.loop_args {
            let v = match a {
                LoopArg::Ts => format!("{:?}", self.info.ts),
                LoopArg::Period => format!("{:?}", self.info.period_s),
                LoopArg::PeriodSamples => self
                    .info
                    .period_samples()
                    .map_or_else(|_| "?".into(), |n| n.to_string()),
                LoopArg::NominalMass => format!("{:?}", self.info.nominal_mass),
                LoopArg::NominalDamping => format!("{:?}", self.info.nominal_damping),
            };
            parts.push(format!("{}={v}", a.name()));
        }
        format!("{}({})", self.spec.class, parts.join(", "))
    }
}

/// `{name: default}` of `spec`'s settings.
fn defaults<'py>(py: Python<'py>, spec: &Spec) -> PyResult<Bound<'py, PyDict>> {
    let v = (spec.form()?.defaults)(spec.kind.name()).map_err(PySimError)?;
    json_to_py(py, &v)?
        .cast_into::<PyDict>()
        .map_err(Into::into)
}

/// `{name: default}` of `spec`'s loop arguments.
fn loop_defaults<'py>(py: Python<'py>, spec: &Spec) -> PyResult<Bound<'py, PyDict>> {
    let info = spec.default_info()?;
    let d = PyDict::new(py);
    for a in spec.loop_args {
        d.set_item(a.name(), a.value(py, &info)?)?;
    }
    Ok(d)
}

/// One thin subclass of [`PyController`] per controller form.
macro_rules! controller_class {
    ($ty:ident, $spec:ident, $name:literal, $doc:literal) => {
        #[doc = $doc]
        #[pyclass(name = $name, module = "arrc._arrc", extends = PyController)]
        pub struct $ty;

        #[pymethods]
        impl $ty {
            #[new]
            #[pyo3(signature = (**kwargs))]
            fn new(kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<PyClassInitializer<Self>> {
                Ok(
                    PyClassInitializer::from(PyController::build(&$spec, kwargs)?)
                        .add_subclass($ty),
                )
            }

            /// `{name: default}` of the settings (the arrc-core defaults, the paper's values).
            #[classmethod]
            fn defaults<'py>(cls: &Bound<'py, PyType>) -> PyResult<Bound<'py, PyDict>> {
                defaults(cls.py(), &$spec)
            }

            /// `{name: default}` of the loop arguments (from the class's preset).
            #[classmethod]
            fn loop_defaults<'py>(cls: &Bound<'py, PyType>) -> PyResult<Bound<'py, PyDict>> {
                loop_defaults(cls.py(), &$spec)
            }
        }
    };
}

use LoopArg::{NominalDamping, NominalMass, Period, PeriodSamples, Ts};

use ControllerKind::{Arc, Arrc, Dtrc, Pid};
use System::{FirstOrder, Motor};

/// Two float64 arrays.
type Pair<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>);

static ARC: Spec = Spec::new("ARC", Arc, Motor, "tracking", &[Ts, Period]);
static ARRC: Spec = Spec::new("ARRC", Arrc, Motor, "tracking", &[Ts, PeriodSamples]);
static DTRC: Spec = Spec::new(
    "DTRC",
    Dtrc,
    Motor,
    "regulation",
    &[Ts, PeriodSamples, NominalMass, NominalDamping],
);
static PID: Spec = Spec::new("PID", Pid, Motor, "tracking", &[Ts]);
static FO_ARC: Spec = Spec::new(
    "FirstOrderARC",
    Arc,
    FirstOrder,
    "first-order",
    &[Ts, Period],
);
static FO_ARRC: Spec = Spec::new(
    "FirstOrderARRC",
    Arrc,
    FirstOrder,
    "first-order",
    &[Ts, PeriodSamples],
);

controller_class!(
    PyArc,
    ARC,
    "ARC",
    "Smooth-basis ARC for the linear motor, (48)-(51). Loop arguments: ts, period."
);
controller_class!(
    PyArrc,
    ARRC,
    "ARRC",
    "Point-to-point ARRC for the linear motor, (5), (52). Loop arguments: ts, period_samples."
);
controller_class!(
    PyDtrc,
    DTRC,
    "DTRC",
    "DTRC (53) on its baseline PD loop. Loop arguments: ts, period_samples, nominal_mass, \
     nominal_damping."
);
controller_class!(
    PyPid,
    PID,
    "PID",
    "The baseline PD/PID loop alone. Loop argument: ts."
);
controller_class!(
    PyFirstOrderArc,
    FO_ARC,
    "FirstOrderARC",
    "First-order ARC (38)-(39) on system (1) with a Fourier basis (33). Loop arguments: ts, \
     period."
);
controller_class!(
    PyFirstOrderArrc,
    FO_ARRC,
    "FirstOrderARRC",
    "First-order ARRC (5), (9) on system (1). Loop arguments: ts, period_samples."
);

/// Adds the controller classes to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyController>()?;
    m.add_class::<PyArc>()?;
    m.add_class::<PyArrc>()?;
    m.add_class::<PyDtrc>()?;
    m.add_class::<PyPid>()?;
    m.add_class::<PyFirstOrderArc>()?;
    m.add_class::<PyFirstOrderArrc>()?;
    Ok(())
}
