"""The loop open to Python: your own controller in `simulate`, `arrc.Plant` / `arrc.Sensors`
stepped from a Python loop, and the conveniences (plant="linear", to_pandas, to_xarray)."""

from __future__ import annotations

import numpy as np
import pytest

import arrc

SIGNALS = ("t", "y_d", "y", "v", "x1", "x2", "e1", "u", "u_applied")


def python_pd(**gains):
    """The built-in baseline PD (arrc-core's Baseline with ki = 0), in Python, operation for
    operation: u = kp (y_d - y) + 0 + (kd_ref v_d - kd v)."""
    p = {**arrc.PID.defaults(), **gains}
    kp, kd, kd_ref = p["kp"], p["kd"], p["kd_ref"]

    def pd(t, y, v, y_d, v_d, a_d):
        return kp * (y_d - y) + 0.0 + (kd_ref * v_d - kd * v)

    return pd


def assert_same_run(a, b) -> None:
    for name in SIGNALS:
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)
    assert a.metrics == b.metrics


def test_python_pd_equals_the_builtin_pid_bit_for_bit() -> None:
    builtin = arrc.simulate("tracking", "pid", duration=2.0)
    mine = arrc.simulate("tracking", python_pd(), duration=2.0)
    assert_same_run(mine, builtin)
    assert mine.controller == "python:test_pyloop.python_pd.<locals>.pd"
    assert builtin.controller == "pid"


def test_an_object_with_step_and_faults_and_overrides() -> None:
    class PD:
        def __init__(self):
            self.f = python_pd()
            self.calls = 0

        def step(self, *args):
            self.calls += 1
            return self.f(*args)

    faults = [{"kind": "missed-samples", "t_s": 0.2, "duration_s": 0.01}]
    obj = PD()
    mine = arrc.simulate("tracking", obj, duration=0.5, faults=faults, plant__mass=0.03)
    builtin = arrc.simulate("tracking", "pid", duration=0.5, faults=faults, plant__mass=0.03)
    assert_same_run(mine, builtin)
    assert obj.calls == 5000 - 100  # missed samples do not call the controller
    assert mine.faults == builtin.faults


def test_a_controller_object_runs_as_its_named_form_and_is_left_unchanged() -> None:
    c = arrc.ARC(k=30.0)
    before = c.get_state().copy()
    a = arrc.simulate("tracking", c, duration=1.0)
    b = arrc.simulate("tracking", "arc", duration=1.0, k=30.0)
    assert_same_run(a, b)
    np.testing.assert_array_equal(a.theta_hat, b.theta_hat)
    np.testing.assert_array_equal(c.get_state(), before)
    assert a.controller == "arc" and a.controller_params["k"] == 30.0
    with pytest.raises(ValueError, match="ts"):
        arrc.simulate("tracking", arrc.ARC(ts=2e-4), duration=0.1)
    with pytest.raises(TypeError, match="controller parameter"):
        arrc.simulate("tracking", c, duration=0.1, k=3.0)


def test_python_controller_errors_are_raised() -> None:
    def boom(t, *rest):
        if t > 0.01:
            raise RuntimeError("boom at %g" % t)
        return 0.0

    with pytest.raises(RuntimeError, match="boom"):
        arrc.simulate("tracking", boom, duration=0.5)
    with pytest.raises(TypeError, match="real number"):
        arrc.simulate("tracking", lambda *a: "1", duration=0.1)
    with pytest.raises(ValueError, match="finite"):
        arrc.simulate("tracking", lambda *a: float("nan"), duration=0.1)
    with pytest.raises(TypeError, match="controller"):
        arrc.simulate("tracking", 3, duration=0.1)
    with pytest.raises(TypeError, match="positional"):  # the callable's own error, as raised
        arrc.simulate("tracking", lambda t: 0.0, duration=0.1)


def run_python_loop(ctrl, scenario: str, duration: float):
    """simulate's loop, written out in Python with arrc.Plant and arrc.Sensors."""
    plant, sensors = arrc.Plant(scenario), arrc.Sensors(scenario)
    n = int(round(duration / plant.ts))
    x1 = np.empty(n)
    u = np.empty(n)
    for k in range(n):
        t = plant.t
        y, v = sensors.measure(plant.x1)
        y_d, v_d, a_d = plant.reference(t)
        x1[k] = plant.x1
        u[k] = ctrl.step(t, y, v, y_d, v_d, a_d)
        plant.step(u[k])
    return x1, u


def test_arc_through_plant_and_sensors_equals_simulate() -> None:
    x1, u = run_python_loop(arrc.ARC(), "tracking", 1.0)
    r = arrc.simulate("tracking", "arc", duration=1.0)
    np.testing.assert_array_equal(x1, r.x1)
    np.testing.assert_array_equal(u, r.u)


@pytest.mark.parametrize("name", ["pid", "dtrc", "arrc"])
def test_builtins_through_plant_and_sensors_equal_simulate(name) -> None:
    scenario = {"pid": "tracking", "dtrc": "regulation", "arrc": "tracking"}[name]
    cls = {"pid": arrc.PID, "dtrc": arrc.DTRC, "arrc": arrc.ARRC}[name]
    x1, u = run_python_loop(cls(), scenario, 0.3)
    r = arrc.simulate(scenario, name, duration=0.3)
    np.testing.assert_array_equal(x1, r.x1)
    np.testing.assert_array_equal(u, r.u)


def test_plant_step_array_equals_stepping() -> None:
    u = np.sin(np.arange(2000) * 1e-2)
    a, b = arrc.Plant("tracking"), arrc.Plant("tracking")
    rows = a.step_array(u)
    x = np.array([b.step(float(ui)) for ui in u])
    np.testing.assert_array_equal(rows["x1"][1:], x[:-1, 0])
    assert a.state == b.state and a.k == b.k == 2000
    np.testing.assert_array_equal(rows["t"], a.sample_times(2000))
    y1, v1 = arrc.Sensors("tracking").measure_array(rows["x1"])
    s = arrc.Sensors("tracking")
    y2 = [s.measure(float(x))[0] for x in rows["x1"]]
    np.testing.assert_array_equal(y1, y2)


def test_plant_and_sensors_refuse_what_they_do_not_run() -> None:
    with pytest.raises(TypeError, match="controller parameter"):
        arrc.Sensors("tracking", kp=3.0)
    with pytest.raises(ValueError, match="finite"):
        arrc.Plant("tracking").step(float("inf"))
    with pytest.raises(ValueError, match="linear"):
        arrc.Plant("tracking", plant="quadratic")


def test_linear_plant_preset() -> None:
    lin = arrc.simulate("tracking", "pid", duration=0.5, plant="linear")
    manual = arrc.simulate(
        "tracking", "pid", duration=0.5,
        plant__coulomb_friction=0.0, plant__stribeck_friction=0.0, plant__cogging=[],
    )
    assert_same_run(lin, manual)
    assert "coulomb_friction = 0.0" in lin.scenario
    assert not np.array_equal(lin.x1, arrc.simulate("tracking", "pid", duration=0.5).x1)


def test_to_pandas_and_to_xarray() -> None:
    pd = pytest.importorskip("pandas")
    r = arrc.simulate("tracking", "arc", duration=0.2, keep_every=10)
    df = r.to_pandas()
    assert isinstance(df, pd.DataFrame) and df.index.name == "t"
    np.testing.assert_array_equal(df.index.to_numpy(), r.t)
    np.testing.assert_array_equal(df["e1"].to_numpy(), r.e1)
    np.testing.assert_array_equal(df[[f"theta_hat_{j}" for j in range(4)]].to_numpy(), r.theta_hat)
    assert df.attrs["units"]["u"] == "V" and len(df) == len(r)
    xr = pytest.importorskip("xarray")
    ds = r.to_xarray()
    assert isinstance(ds, xr.Dataset)
    np.testing.assert_array_equal(ds["u"].to_numpy(), r.u)
    assert ds["u"].attrs["unit"] == "V"
    np.testing.assert_array_equal(ds["theta_hat"].to_numpy(), r.theta_hat)


def test_first_order_through_plant_and_sensors_equals_simulate() -> None:
    r = arrc.simulate("first-order", "arc", duration=0.2)
    x1, u = run_python_loop(arrc.FirstOrderARC(**r.controller_params), "first-order", 0.2)
    np.testing.assert_array_equal(x1, r.x1)
    np.testing.assert_array_equal(u, r.u)
    mine = arrc.simulate("first-order", lambda t, y, v, y_d, v_d, a_d: 20.0 * (y_d - y), duration=0.2)
    assert mine.controller.startswith("python:") and np.all(np.isfinite(mine.x1))
