//! `arrc.Plant` and `arrc.Sensors`: the simulator's stage and its sensors, stepped from
//! Python, so that a controller written in Python (or any loop) runs on the same plant as
//! `simulate`, sample for sample.
//!
//! Both are built from a scenario exactly as `simulate` builds them (preset or file, `profile`,
//! `seed`, scenario overrides `plant__mass=0.03` or `plant="linear"`). One sample of
//! `simulate`'s loop at `t_k = k·Ts` is, in these terms (docs/model.md § Sampling):
//!
//! ```text
//! y, v = sensors.measure(plant.x1)          # what the controller sees at t_k
//! y_d, v_d, a_d = plant.reference(plant.t)  # the reference at t_k
//! if not plant.missed:                     # a missed-samples fault holds the last u
//!     u = controller.step(plant.t, y, v, y_d, v_d, a_d)
//! plant.step(u)                             # d(t_k) and u held over [t_k, t_k+1)
//! ```
//!
//! A scenario's faults act as in `simulate`'s loop, each where it acts there: the reading
//! faults (dropout, glitch, stuck) in `Sensors.measure` at the sensors' sample `k`,
//! `actuator-limit` in `Plant.step` (the input clipped), and `missed-samples` through
//! `Plant.missed`, which says that `simulate` does not step the controller at sample `k` and
//! holds its last `u` (the caller's loop does the same, see the loop of crates/arrc-py/README.md).

use arrc_sim::{
    apply_override, first_order_reading, prepare, ActiveFaults, DisturbanceSet, FaultSchedule,
    FirstOrderPlant, Plant, RunOptions, Scenario, Sensors, System, FORMS,
};
use numpy::{IntoPyArray, PyArray1};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::controllers::MAX_STEP_ARRAY;
use crate::convert::{f64_arg, profile_arg, toml_value, vec_f64};
use crate::error::PySimError;
use crate::sim::{load_scenario, python_kind, seed_arg};

/// Two float64 arrays.
type Pair<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>);

/// The scenario of a `Plant`/`Sensors`: `simulate`'s, with scenario overrides only.
fn world_scenario(
    scenario: &Bound<'_, PyAny>,
    seed: Option<&Bound<'_, PyAny>>,
    profile: Option<&Bound<'_, PyAny>>,
    overrides: Option<&Bound<'_, PyDict>>,
    class: &str,
) -> PyResult<Scenario> {
    let mut sc = profile_arg(profile)?.apply(load_scenario(scenario)?);
    let kind = python_kind(&sc)?;
    // Every controller parameter on this system (none is a scenario field).
    let names: Vec<String> = FORMS
        .iter()
        .filter(|f| f.system == sc.system)
        .flat_map(|f| (f.names)())
        .collect();
    for (key, value) in overrides.into_iter().flat_map(|d| d.iter()) {
        let key: String = key.extract()?;
        if names.contains(&key) {
            return Err(PyTypeError::new_err(format!(
                "{class}: `{key}` is a controller parameter, not a scenario field"
            )));
        }
        if !plant_preset(&mut sc, &key, &value)? {
            apply_override(&mut sc, kind, &key, toml_value(&value, &key)?).map_err(PySimError)?;
        }
    }
    let options = RunOptions {
        seed: seed_arg(seed)?,
        duration_s: None,
    };
    Ok(prepare(&sc, &options).map_err(PySimError)?)
}

/// The plant presets of the `plant` keyword: `plant="linear"` turns the scenario's friction
/// and cogging off (only the mass M and damping B of (43) remain, `PlantParams::linear`).
const PLANT_PRESETS: [&str; 1] = ["linear"];

/// Applies `plant="<preset>"`; `false` when `key`/`value` is not one (an ordinary override).
pub(crate) fn plant_preset(
    sc: &mut Scenario,
    key: &str,
    value: &Bound<'_, PyAny>,
) -> PyResult<bool> {
    if key != "plant" {
        return Ok(false);
    }
    let Ok(name) = value.extract::<String>() else {
        return Ok(false);
    };
    match name.as_str() {
        "linear" => {
            sc.plant = sc.plant.clone().linear();
            Ok(true)
        }
        _ => Err(PyValueError::new_err(format!(
            "`plant` must be a plant preset ({}) or a table of plant fields, got {name:?}",
            PLANT_PRESETS.join(", ")
        ))),
    }
}

/// An array argument, its length checked before it is copied.
fn samples(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<f64>> {
    if let Ok(n) = obj.len() {
        if n > MAX_STEP_ARRAY {
            return Err(PyValueError::new_err(format!(
                "`{name}` has {n} samples; at most {MAX_STEP_ARRAY} per call (split it)"
            )));
        }
    }
    vec_f64(obj, name)
}

/// A finite real argument.
fn finite_arg(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<f64> {
    let x = f64_arg(obj, name)?;
    if !x.is_finite() {
        return Err(PyValueError::new_err(format!(
            "argument `{name}` must be finite, got {x}"
        )));
    }
    Ok(x)
}

enum Stage {
    Motor(Box<Plant>),
    FirstOrder(FirstOrderPlant),
}

/// The plant of a scenario ((43) on the motor, (1) on the first-order system) with its
/// disturbances, stepped one sample at a time with the simulator's integrator and zero-order
/// hold.
///
/// `Plant(scenario, *, seed=None, profile=None, **overrides)`: `scenario` a preset name or a
/// scenario file; overrides are scenario fields (`plant__mass=0.03`, `plant="linear"`).
/// Units: position m, velocity m/s, the input u in V (the force is u times the force constant,
/// docs/model.md § Parameters).
#[pyclass(name = "Plant", module = "arrc._arrc")]
pub struct PyPlant {
    sc: Scenario,
    stage: Stage,
    dist: DisturbanceSet,
    k: u64,
    /// The scenario's faults, and those active at sample `k`.
    schedule: FaultSchedule,
    now: ActiveFaults,
}

impl PyPlant {
    fn build(sc: Scenario) -> PyResult<Self> {
        let stage = match sc.system {
            System::Motor => Stage::Motor(Box::new(sc.build_plant().map_err(PySimError)?)),
            System::FirstOrder => Stage::FirstOrder(sc.build_first_order().map_err(PySimError)?),
        };
        let dist = sc.build_disturbances().map_err(PySimError)?;
        let schedule = FaultSchedule::new(&sc.faults, sc.sample_rate_hz);
        let mut me = Self {
            sc,
            stage,
            dist,
            k: 0,
            schedule,
            now: ActiveFaults::default(),
        };
        me.go_to(0);
        Ok(me)
    }

    /// Sample `k` next, with its faults.
    fn go_to(&mut self, k: u64) {
        self.k = k;
        if !self.schedule.is_empty() {
            self.now = self.schedule.at(k);
        }
    }

    fn state(&self) -> (f64, f64) {
        match &self.stage {
            Stage::Motor(p) => (p.x1(), p.x2()),
            Stage::FirstOrder(p) => (p.x(), 0.0),
        }
    }

    /// One sample with `u` (clipped to an active `actuator-limit`, as `simulate`'s loop
    /// does); returns `(d, u_applied)`.
    fn advance(&mut self, u: f64) -> (f64, f64) {
        let ts = self.sc.sample_time();
        let d = self.dist.value(self.sc.time(self.k));
        let u = match self.now.u_max {
            Some(m) if u > m => m,
            Some(m) if u < -m => -m,
            _ => u,
        };
        let applied = match &mut self.stage {
            Stage::Motor(p) => p.step(u, d, ts).u_applied,
            Stage::FirstOrder(p) => p.step(u, d, ts).u_applied,
        };
        self.go_to(self.k + 1);
        (d, applied)
    }
}

#[pymethods]
impl PyPlant {
    #[new]
    #[pyo3(signature = (scenario, *, seed=None, profile=None, **overrides))]
    fn new(
        scenario: &Bound<'_, PyAny>,
        seed: Option<&Bound<'_, PyAny>>,
        profile: Option<&Bound<'_, PyAny>>,
        overrides: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        Self::build(world_scenario(scenario, seed, profile, overrides, "Plant")?)
    }

    /// Sample period Ts, s.
    #[getter]
    fn ts(&self) -> f64 {
        self.sc.sample_time()
    }

    /// Samples of the scenario's duration (`simulate` runs this many).
    #[getter]
    fn samples(&self) -> u64 {
        self.sc.samples()
    }

    /// The index k of the next sample.
    #[getter]
    fn k(&self) -> u64 {
        self.k
    }

    /// Sets the index of the next sample (its time t_k = k·Ts is where the disturbance and the
    /// reference are read).
    #[setter(k)]
    fn set_k(&mut self, k: u64) {
        self.go_to(k);
    }

    /// Whether a `missed-samples` fault is active at sample `k`: `simulate` then does not step
    /// the controller and holds its last `u` (do the same in your loop).
    #[getter]
    fn missed(&self) -> bool {
        self.now.missed
    }

    /// The active `actuator-limit` at sample `k` (V; `None`: none): `step` clips `u` to it.
    #[getter]
    fn u_limit(&self) -> Option<f64> {
        self.now.u_max
    }

    /// Time of the next sample, t_k = k·Ts, s.
    #[getter]
    fn t(&self) -> f64 {
        self.sc.time(self.k)
    }

    /// True position x1, m.
    #[getter]
    fn x1(&self) -> f64 {
        self.state().0
    }

    /// True velocity x2, m/s (0 on the first-order system).
    #[getter]
    fn x2(&self) -> f64 {
        self.state().1
    }

    /// The true state `(x1, x2)`; assignable (the first-order system takes `x2 = 0`).
    #[getter(state)]
    fn get_state(&self) -> (f64, f64) {
        self.state()
    }

    #[setter(state)]
    fn set_state(&mut self, state: &Bound<'_, PyAny>) -> PyResult<()> {
        let (a, b): (Bound<'_, PyAny>, Bound<'_, PyAny>) = state
            .extract()
            .map_err(|_| PyTypeError::new_err("Plant.state must be a pair (x1 m, x2 m/s)"))?;
        let (x1, x2) = (finite_arg(&a, "x1")?, finite_arg(&b, "x2")?);
        match &mut self.stage {
            Stage::Motor(p) => p.set_state(x1, x2),
            Stage::FirstOrder(p) => p.set_state(x1),
        }
        Ok(())
    }

    /// Advances one sample with the input u (V) held (clipped to an active `actuator-limit`),
    /// and the disturbance d(t_k); returns the true state `(x1, x2)` at t_k+1.
    fn step(&mut self, u: &Bound<'_, PyAny>) -> PyResult<(f64, f64)> {
        let u = finite_arg(u, "u")?;
        self.advance(u);
        Ok(self.state())
    }

    /// Advances one sample per entry of `u` (a 1-D array known in advance); returns, per
    /// sample, what `simulate` records at its start: `t`, `x1`, `x2`, and the disturbance `d`
    /// and input `u_applied` (after the saturation) held over it. The plant is left after the
    /// last sample.
    fn step_array<'py>(
        &mut self,
        py: Python<'py>,
        u: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let u = samples(u, "u")?;
        if let Some(i) = u.iter().position(|x| !x.is_finite()) {
            return Err(PyValueError::new_err(format!(
                "argument `u` must be finite, got {} at index {i}",
                u[i]
            )));
        }
        let n = u.len();
        let mut cols: [Vec<f64>; 5] = Default::default();
        for c in cols.iter_mut() {
            c.try_reserve_exact(n).map_err(|_| {
                pyo3::exceptions::PyMemoryError::new_err(format!(
                    "Plant.step_array: cannot allocate {n} samples"
                ))
            })?;
        }
        for &ui in &u {
            let t = self.t();
            let (x1, x2) = self.state();
            let (d, applied) = self.advance(ui);
            for (c, x) in cols.iter_mut().zip([t, x1, x2, d, applied]) {
                c.push(x);
            }
        }
        let out = PyDict::new(py);
        for (name, c) in ["t", "x1", "x2", "d", "u_applied"].into_iter().zip(cols) {
            out.set_item(name, c.into_pyarray(py))?;
        }
        Ok(out)
    }

    /// The times of samples 0..n, t_k = k / sample rate (s), as `simulate` computes them (the
    /// controllers read t; `k * ts` can differ in the last bits).
    fn sample_times<'py>(&self, py: Python<'py>, n: u64) -> PyResult<Bound<'py, PyArray1<f64>>> {
        if n > MAX_STEP_ARRAY as u64 {
            return Err(PyValueError::new_err(format!(
                "sample_times: {n} samples; at most {MAX_STEP_ARRAY}"
            )));
        }
        Ok(PyArray1::from_iter(py, (0..n).map(|k| self.sc.time(k))))
    }

    /// The scenario's reference at t (s): `(y_d, v_d, a_d)` in m, m/s, m/s².
    fn reference(&self, t: &Bound<'_, PyAny>) -> PyResult<(f64, f64, f64)> {
        let r = self.sc.reference.eval(f64_arg(t, "t")?);
        Ok((r.y_d, r.v_d, r.a_d))
    }

    /// The reference at every time of a 1-D array: `{"y_d", "v_d", "a_d"}` arrays.
    fn reference_array<'py>(
        &self,
        py: Python<'py>,
        t: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let t = samples(t, "t")?;
        let r: Vec<_> = t.iter().map(|&t| self.sc.reference.eval(t)).collect();
        let out = PyDict::new(py);
        out.set_item("y_d", PyArray1::from_iter(py, r.iter().map(|p| p.y_d)))?;
        out.set_item("v_d", PyArray1::from_iter(py, r.iter().map(|p| p.v_d)))?;
        out.set_item("a_d", PyArray1::from_iter(py, r.iter().map(|p| p.a_d)))?;
        Ok(out)
    }

    /// Back to the initial state and sample 0 (the disturbances restart too).
    fn reset(&mut self) -> PyResult<()> {
        *self = Self::build(self.sc.clone())?;
        Ok(())
    }

    /// The scenario as TOML text.
    #[getter]
    fn scenario(&self) -> PyResult<String> {
        Ok(self.sc.to_toml_string().map_err(PySimError)?)
    }

    fn __repr__(&self) -> String {
        let (x1, x2) = self.state();
        format!(
            "Plant(scenario={:?}, k={}, x1={x1:e} m, x2={x2:e} m/s)",
            self.sc.name, self.k
        )
    }
}

/// The sensors of a scenario: the encoder's quantised position with its noise, and the
/// velocity estimate (the scenario's window of differences), seeded by the scenario's seed
/// as in `simulate`. On the first-order system they read y = x and v = 0.
///
/// `Sensors(scenario, *, seed=None, profile=None, **overrides)`, as `Plant`. The scenario's
/// reading faults (`encoder-dropout`, `encoder-glitch`, `sensor-stuck`) act at the sensors'
/// own sample count `k` (one per `measure`), as in `simulate`.
#[pyclass(name = "Sensors", module = "arrc._arrc")]
pub struct PySensors {
    sc: Scenario,
    sensors: Option<Box<Sensors>>,
    schedule: FaultSchedule,
    /// The first-order system's stuck reading.
    stuck: Option<f64>,
    k: u64,
}

impl PySensors {
    fn build(sc: Scenario) -> PyResult<Self> {
        let sensors = match sc.system {
            System::Motor => Some(Box::new(sc.build_sensors().map_err(PySimError)?)),
            System::FirstOrder => None,
        };
        let schedule = FaultSchedule::new(&sc.faults, sc.sample_rate_hz);
        Ok(Self {
            sc,
            sensors,
            schedule,
            stuck: None,
            k: 0,
        })
    }

    /// Sample `k`'s reading of `x1`, with its reading faults (`simulate`'s
    /// `Axis::measure`).
    fn read(&mut self, x1: f64) -> (f64, f64) {
        let faults = if self.schedule.is_empty() {
            ActiveFaults::default()
        } else {
            self.schedule.at(self.k)
        };
        self.k += 1;
        match self.sensors.as_mut() {
            Some(s) => {
                let m = s.measure_faulty(x1, &faults);
                (m.y, m.v)
            }
            None => first_order_reading(x1, &faults, &mut self.stuck),
        }
    }
}

#[pymethods]
impl PySensors {
    #[new]
    #[pyo3(signature = (scenario, *, seed=None, profile=None, **overrides))]
    fn new(
        scenario: &Bound<'_, PyAny>,
        seed: Option<&Bound<'_, PyAny>>,
        profile: Option<&Bound<'_, PyAny>>,
        overrides: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        Self::build(world_scenario(
            scenario, seed, profile, overrides, "Sensors",
        )?)
    }

    /// The index k of the next reading (the sample whose reading faults it gets).
    #[getter]
    fn k(&self) -> u64 {
        self.k
    }

    /// The reading of the true position x1 (m) at sample `k` (then `k` + 1): `(y, v)`, the
    /// measured position (m) and velocity (m/s) a controller sees. Call once per sample
    /// period.
    fn measure(&mut self, x1: &Bound<'_, PyAny>) -> PyResult<(f64, f64)> {
        let x1 = f64_arg(x1, "x1")?;
        Ok(self.read(x1))
    }

    /// One sample per entry of `x1` (a 1-D array of true positions): `(y, v)` arrays.
    fn measure_array<'py>(
        &mut self,
        py: Python<'py>,
        x1: &Bound<'py, PyAny>,
    ) -> PyResult<Pair<'py>> {
        let x1 = samples(x1, "x1")?;
        let (y, v): (Vec<f64>, Vec<f64>) = x1.iter().map(|&x| self.read(x)).unzip();
        Ok((y.into_pyarray(py), v.into_pyarray(py)))
    }

    /// Back to the first sample (the velocity window empties, the noise restarts from the
    /// seed).
    fn reset(&mut self) -> PyResult<()> {
        *self = Self::build(self.sc.clone())?;
        Ok(())
    }

    fn __repr__(&self) -> String {
        format!(
            "Sensors(scenario={:?}, seed={})",
            self.sc.name, self.sc.seed
        )
    }
}

/// Adds `Plant` and `Sensors` to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyPlant>()?;
    m.add_class::<PySensors>()?;
    Ok(())
}
