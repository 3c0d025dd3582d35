"""A Python controller as a built-in one (issue 20): its run's MCAP log, sweeps of it, the
faults of a scenario through arrc.Plant / arrc.Sensors, and a raised exception that stops the
run at once."""

from __future__ import annotations

import concurrent.futures as cf
import copy
import json
import pickle
import threading
from typing import Any, Dict, List

import numpy as np
import pytest

import arrc

LOOP = ["y_d", "v_d", "a_d", "y", "v", "x1", "x2", "e1", "d", "u_applied"]


def python_pd(**gains):
    """The built-in baseline PD (arrc-core's Baseline with ki = 0), operation for operation."""
    p = {**arrc.PID.defaults(), **gains}
    kp, kd, kd_ref = p["kp"], p["kd"], p["kd_ref"]

    def pd(t, y, v, y_d, v_d, a_d):
        return kp * (y_d - y) + 0.0 + (kd_ref * v_d - kd * v)

    return pd


class CountingPD:
    """The PD as an object with `step`, counting its calls (module level: it pickles)."""

    def __init__(self) -> None:
        self.f = python_pd()
        self.calls = 0

    def step(self, t, y, v, y_d, v_d, a_d):
        self.calls += 1
        return self.f(t, y, v, y_d, v_d, a_d)


# -- the log -------------------------------------------------------------------------------


def test_a_python_controller_run_has_a_log_equal_to_its_arrays(tmp_path) -> None:
    r = arrc.simulate("tracking", python_pd(), duration=0.3)
    name = "python:test_pyctl.python_pd.<locals>.pd"
    assert r.controller == name and r.controller_params == {}
    path = tmp_path / "pd.mcap"
    r.to_mcap(path)
    logs = arrc.read_mcap(path)
    assert set(logs) == {"/loop"}
    assert set(logs["/loop"]) == set(LOOP) | {"u", "log_time"}
    for s in LOOP + ["u"]:
        np.testing.assert_array_equal(logs["/loop"][s], getattr(r, s), err_msg=s)
    meta = arrc.read_metadata(path)["arrc"]
    assert meta["controller"] == name and json.loads(meta["controller_params"]) == {}
    # Equal runs, equal bytes (the name is no repr with an address).
    again = tmp_path / "again.mcap"
    arrc.simulate("tracking", python_pd(), duration=0.3).to_mcap(again)
    assert path.read_bytes() == again.read_bytes()
    # The same /loop values as the built-in pid's log (the Python PD is the pid bit for bit).
    arrc.simulate("tracking", "pid", duration=0.3).to_mcap(tmp_path / "pid.mcap")
    pid = arrc.read_mcap(tmp_path / "pid.mcap")["/loop"]
    for s in LOOP + ["u", "log_time"]:
        np.testing.assert_array_equal(logs["/loop"][s], pid[s], err_msg=s)


def test_the_official_reader_decodes_a_python_controller_log(tmp_path) -> None:
    reader = pytest.importorskip("mcap.reader")
    decoder = pytest.importorskip("mcap_protobuf.decoder")
    obj = CountingPD()
    faults = [{"kind": "encoder-glitch", "t_s": 0.05, "duration_s": 0.01, "offset_m": 1e-4}]
    r = arrc.simulate("tracking", obj, duration=0.2, faults=faults)
    assert r.controller == "python:test_pyctl.CountingPD.step"
    path = tmp_path / "obj.mcap"
    r.to_mcap(path, compression="lz4")
    rows: Dict[str, List[Any]] = {}
    topics = set()
    with open(path, "rb") as f:
        mr = reader.make_reader(f, decoder_factories=[decoder.DecoderFactory()])
        for _s, channel, _m, msg in mr.iter_decoded_messages():
            topics.add(channel.topic)
            if channel.topic != "/loop":
                continue
            for field in msg.DESCRIPTOR.fields:
                rows.setdefault(field.name, []).append(getattr(msg, field.name))
    assert topics == {"/loop", "/fault"}
    assert len(rows["u"]) == len(r) == 2000
    for s in LOOP + ["u"]:
        np.testing.assert_array_equal(rows[s], getattr(r, s), err_msg=s)


def test_long_and_odd_names_stay_one_bounded_line(tmp_path) -> None:
    def f(*a):
        return 0.0

    f.__qualname__ = "x\n" * 500
    r = arrc.simulate("tracking", f, duration=0.01)
    assert r.controller.startswith("python:test_pyctl.x?") and "\n" not in r.controller
    assert len(r.controller) < 260
    r.to_mcap(tmp_path / "odd.mcap")
    assert arrc.read_metadata(tmp_path / "odd.mcap")["arrc"]["controller"] == r.controller
    # A callable instance is named by its type, a partial by functools.partial.
    import functools

    part = functools.partial(lambda k, *a: k, 0.0)
    assert arrc.simulate("tracking", part, duration=0.01).controller == "python:functools.partial"


# -- an exception stops the run at once ----------------------------------------------------


class Boom:
    def __init__(self, at: int) -> None:
        self.at, self.calls = at, 0

    def step(self, *args):
        self.calls += 1
        if self.calls == self.at:
            raise RuntimeError(f"boom at call {self.calls}")
        return 0.0


@pytest.mark.parametrize("at", [1, 50, 999, 1001])
def test_an_exception_stops_the_run_at_that_sample(at) -> None:
    obj = Boom(at)
    with pytest.raises(RuntimeError, match=f"boom at call {at}$"):
        arrc.simulate("tracking", obj, duration=0.5)
    assert obj.calls == at  # not called again after the raise


def test_a_bad_result_stops_the_run_at_once() -> None:
    calls = []

    def bad(t, *rest):
        calls.append(t)
        return "1" if len(calls) == 7 else 0.0

    with pytest.raises(TypeError, match="real number"):
        arrc.simulate("tracking", bad, duration=0.5)
    assert len(calls) == 7


# -- sweeps --------------------------------------------------------------------------------

GRID = {"plant.mass": [0.025, 0.03]}
METRICS = ["transient", "final_error", "convergence_time", "chattering", "held", "saturated"]


def test_a_sweep_of_a_python_controller_equals_the_builtin_one() -> None:
    obj = CountingPD()
    mine = arrc.sweep("tracking", obj, GRID, seeds=2, duration=0.05)
    builtin = arrc.sweep("tracking", "pid", GRID, seeds=2, duration=0.05)
    assert mine.controller == "python:test_pyctl.CountingPD.step"
    assert list(mine.columns) == list(builtin.columns) and len(mine) == 4
    for name in mine.columns:
        np.testing.assert_array_equal(mine[name], builtin[name], err_msg=name)
    assert obj.calls == 0  # every run stepped a copy
    # An executor given gets the runs (a thread pool: one at a time, the GIL held).
    with cf.ThreadPoolExecutor(2) as pool:
        threaded = arrc.sweep("tracking", obj, GRID, seeds=2, duration=0.05, executor=pool)
    for name in mine.columns:
        np.testing.assert_array_equal(threaded[name], mine[name], err_msg=name)


class Integrating:
    """A PI whose integral is its state: each run must start from the state it was given."""

    def __init__(self) -> None:
        self.i = 0.0

    def step(self, t, y, v, y_d, v_d, a_d):
        self.i += 1e-4 * (y_d - y)
        return 2000.0 * (y_d - y) + 300.0 * self.i + 3.8 * v_d - 9.9 * v


def test_each_grid_point_starts_from_a_fresh_copy() -> None:
    c = Integrating()
    c.i = 1e-6  # a state given: every run starts from it
    res = arrc.sweep("tracking", c, {"plant.mass": [0.025, 0.03]}, duration=0.05)
    rev = arrc.sweep("tracking", c, {"plant.mass": [0.03, 0.025]}, duration=0.05)
    assert c.i == 1e-6
    # A run does not see the state another run left: the order of the points changes nothing.
    assert list(res["final_error"]) == list(rev["final_error"][::-1])
    assert res["final_error"][0] != res["final_error"][1]
    alone = arrc.simulate("tracking", copy.deepcopy(c), duration=0.05, plant__mass=0.03)
    assert res["final_error"][1] == alone.metrics["final_error"]
    plan = arrc._arrc.SweepPlan("tracking", c, {"plant.mass": [0.03]}, duration=0.05)
    assert plan.python and plan.controller == "python:test_pyctl.Integrating.step"
    point = pickle.loads(pickle.dumps(plan.task(0)))  # the controller travels with the point
    assert point.run() == plan.task(0).run()


def test_sweep_refusals_of_a_python_controller_are_typed() -> None:
    with pytest.raises(TypeError, match="`kp` is a parameter of a built-in controller"):
        arrc.sweep("tracking", CountingPD(), {"kp": [1.0, 2.0]}, duration=0.01)
    with pytest.raises(TypeError, match="controller.pid.kp"):
        arrc.sweep("tracking", CountingPD(), duration=0.01, **{"controller.pid.kp": 1.0})

    class Locked(CountingPD):
        def __init__(self) -> None:
            super().__init__()
            self.lock = threading.Lock()

    with pytest.raises(TypeError, match="deepcopy"):
        arrc.sweep("tracking", Locked(), GRID, duration=0.01)
    with pytest.raises(TypeError, match="by its name and keywords"):
        arrc.sweep("tracking", arrc.ARC(), GRID, duration=0.01)
    with pytest.raises(TypeError, match="callable"):
        arrc.sweep("tracking", 3, GRID, duration=0.01)
    # The controller's own exception, as raised.
    with pytest.raises(RuntimeError, match="boom"):
        arrc.sweep("tracking", Boom(10), GRID, duration=0.01)


# -- faults through arrc.Plant / arrc.Sensors ----------------------------------------------

FAULTS = [
    {"kind": "encoder-glitch", "t_s": 0.05, "duration_s": 0.01, "offset_m": 2e-4},
    {"kind": "encoder-dropout", "t_s": 0.08, "duration_s": 0.002},
    {"kind": "sensor-stuck", "t_s": 0.11, "duration_s": 0.01},
    {"kind": "actuator-limit", "t_s": 0.13, "duration_s": 0.03, "u_max": 0.5},
    {"kind": "missed-samples", "t_s": 0.17, "duration_s": 0.005},
]


def python_loop(ctrl, scenario: str, duration: float, **kw):
    """simulate's loop in Python, faults included (the loop of crates/arrc-py/README.md)."""
    plant, sensors = arrc.Plant(scenario, **kw), arrc.Sensors(scenario, **kw)
    n = int(round(duration / plant.ts))
    x1, us = np.empty(n), np.empty(n)
    u = 0.0
    for k in range(n):
        t = plant.t
        y, v = sensors.measure(plant.x1)
        x1[k] = plant.x1
        if not plant.missed:
            u = ctrl.step(t, y, v, *plant.reference(t))
        us[k] = u
        plant.step(u)
    return x1, us


@pytest.mark.parametrize("scenario, name", [("tracking", "arc"), ("tracking", "pid"),
                                            ("regulation", "dtrc"), ("first-order", "arc")])
def test_plant_and_sensors_apply_the_faults_as_simulate(scenario, name) -> None:
    r = arrc.simulate(scenario, name, duration=0.2, faults=FAULTS)
    assert all(n > 0 for n in r.faults.values()), r.faults
    cls = {"arc": arrc.ARC, "pid": arrc.PID, "dtrc": arrc.DTRC}[name]
    if scenario == "first-order":
        cls = arrc.FirstOrderARC
    x1, u = python_loop(cls(**r.controller_params), scenario, 0.2, faults=FAULTS)
    np.testing.assert_array_equal(x1, r.x1)
    np.testing.assert_array_equal(u, r.u)
    clean = arrc.simulate(scenario, name, duration=0.2)
    assert not np.array_equal(clean.x1, r.x1)


def test_plant_reports_missed_samples_and_the_limit() -> None:
    plant = arrc.Plant("tracking", faults=FAULTS)
    assert not plant.missed and plant.u_limit is None
    plant.k = 1300  # t = 0.13 s
    assert plant.u_limit == 0.5 and not plant.missed
    plant.step(10.0)
    rows = arrc.Plant("tracking", faults=FAULTS)
    rows.k = 1300
    out = rows.step_array(np.full(3, 10.0))
    np.testing.assert_array_equal(out["u_applied"], [0.5, 0.5, 0.5])
    plant.k = 1700
    assert plant.missed
    s = arrc.Sensors("tracking", faults=FAULTS)
    assert s.k == 0
    s.measure(0.0)
    assert s.k == 1
