"""simulate / SimResult: arrays, metrics, overrides, files, errors; equality with the Rust CLI,
with the controllers stepped from Python, and across threads."""

from __future__ import annotations

import json
import math
import pathlib
import subprocess
import sys
import threading
import time
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

import arrc

LOOP = ["t", "y_d", "v_d", "a_d", "y", "v", "x1", "x2", "e1", "d", "u_applied"]
OWN = {"arc": ["u", "u_a", "u_s1", "u_s2", "xi"], "arrc": ["u", "u_a", "u_s1", "u_s2", "xi"],
       "arrc-q": ["u", "u_a", "u_s1", "u_s2", "xi"],
       "dtrc": ["u", "u_r", "u_p", "u_i", "u_d"], "pid": ["u", "u_p", "u_i", "u_d"]}
FIRST_ORDER_OWN = ["u", "u_a", "u_s1", "u_s2", "z"]
ESTIMATE = {"arc": "theta_hat", "arrc": "phi_hat", "arrc-q": "phi_hat", "dtrc": None, "pid": None}


def assert_same_run(a: arrc.SimResult, b: arrc.SimResult) -> None:
    assert a.signals == b.signals
    for name in list(a.signals) + ["estimate"]:
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)
    assert a.metrics == b.metrics


def test_result_arrays_and_metrics(tracking_arc) -> None:
    r = tracking_arc
    n = len(r)
    assert n == 5000 and r.samples == n and r.keep_every == 1
    assert list(r.signals) == LOOP + OWN["arc"] + ["theta_hat"]
    assert r.signals["u"]["unit"] == "V" and "(49)" in r.signals["u"]["description"]
    for name in LOOP + OWN["arc"] + ["e"]:
        a = getattr(r, name)
        assert isinstance(a, np.ndarray) and a.dtype == np.float64 and a.shape == (n,), name
    assert r.theta_hat.shape == (n, 4)
    assert r.estimate is r.theta_hat or np.array_equal(r.estimate, r.theta_hat)
    assert r.e is r.e1
    with pytest.raises(AttributeError, match="phi_hat"):
        r.phi_hat  # noqa: B018 - ARC's estimate is theta_hat
    np.testing.assert_array_equal(r.t, np.arange(n) / 1e4)
    np.testing.assert_array_equal(r.e, r.x1 - r.y_d)
    np.testing.assert_array_equal(r.e1, r.e)
    np.testing.assert_allclose(r.y_d, 0.05 * (1 - np.cos(2 * np.pi * r.t)), atol=1e-15)
    assert set(r.arrays()) == set(LOOP + OWN["arc"]) | {"e", "theta_hat", "estimate"}
    assert r.u is r.u  # built once
    with pytest.raises(ValueError):
        r.u[0] = 1.0  # read-only: to_mcap writes the run, not edited arrays
    with pytest.raises(ValueError):
        r.theta_hat[0, 0] = 1.0
    edited = r.u.copy()
    edited[0] = 1.0
    m = r.metrics
    assert set(m) == {"transient", "final_error", "convergence_time", "chattering", "period_s",
                      "per_period", "converged"}
    assert m["period_s"] == 1.0
    assert m["transient"] == pytest.approx(np.abs(r.e).max())
    (p0,) = m["per_period"]
    assert p0["index"] == 0 and p0["samples"] == n and p0["complete"] is False
    assert p0["max_abs_e1"] == m["transient"]
    assert r.controller == "arc" and r.scenario_name == "tracking" and r.seed == 0
    assert r.held == 0 and r.saturated == 0
    assert "duration_s = 0.5" in r.scenario
    assert isinstance(r.controller_params, dict) and r.controller_params["l1"] == 400.0
    assert "tracking" in repr(r) and "arc" in repr(r)


@pytest.mark.parametrize("scenario", arrc.presets())
@pytest.mark.parametrize("controller", arrc.CONTROLLERS)
def test_every_preset_and_controller_runs(scenario, controller) -> None:
    if scenario == "first-order" and controller in ("dtrc", "pid", "arrc-q"):
        with pytest.raises(ValueError, match="first-order"):
            arrc.simulate(scenario, controller, duration=0.05)
        return
    r = arrc.simulate(scenario, controller, duration=0.05)
    assert len(r) == 500 and np.isfinite(r.u).all()
    own = FIRST_ORDER_OWN if scenario == "first-order" else OWN[controller]
    est = ESTIMATE[controller]
    assert list(r.signals) == LOOP + own + ([est] if est else [])
    width = {"arc": 11 if scenario == "first-order" else 4, "arrc": 1, "arrc-q": 1, "dtrc": 0,
             "pid": 0}
    assert r.estimate.shape == (500, width[controller])
    if est:
        np.testing.assert_array_equal(getattr(r, est), r.estimate)
    for absent in {"xi", "theta_hat", "phi_hat", "u_r", "z"} - set(r.signals):
        with pytest.raises(AttributeError):
            getattr(r, absent)


def test_keep_every() -> None:
    full = arrc.simulate("tracking", "arc", duration=0.1)
    every = arrc.simulate("tracking", "arc", duration=0.1, keep_every=7)
    assert len(every) == len(range(0, 1000, 7)) and every.keep_every == 7 and every.samples == 1000
    for name in list(full.signals) + ["estimate"]:
        np.testing.assert_array_equal(getattr(every, name), getattr(full, name)[::7], err_msg=name)
    assert every.metrics == full.metrics  # online, of every sample
    for bad, exc in [(0, ValueError), (-3, ValueError), (1.5, TypeError), (True, TypeError)]:
        with pytest.raises(exc, match="keep_every"):
            arrc.simulate("tracking", "arc", duration=0.01, keep_every=bad)


def test_a_trace_that_cannot_be_kept() -> None:
    with pytest.raises(ValueError, match="keep every n-th sample"):
        arrc.simulate("tracking", "arc", duration=6000.0)
    r = arrc.simulate("tracking", "pid", duration=1.0, keep_every=10**6)
    assert len(r) == 1


def test_paper_result_arc_beats_arrc_on_tracking() -> None:
    arc_r = arrc.simulate("tracking", "arc", duration=3.0)
    arrc_r = arrc.simulate("tracking", "arrc", duration=3.0)
    assert arc_r.metrics["transient"] < 20e-6
    assert arc_r.metrics["final_error"] < arrc_r.metrics["final_error"]


def test_seed_and_duration() -> None:
    a = arrc.simulate("noise", "arc", duration=0.2)
    b = arrc.simulate("noise", "arc", duration=0.2, seed=0)
    c = arrc.simulate("noise", "arc", duration=0.2, seed=7)
    assert_same_run(a, b)
    assert not np.array_equal(a.y, c.y) and c.seed == 7
    assert len(arrc.simulate("tracking", "pid", duration=0.0123)) == 123


def test_overrides() -> None:
    base = arrc.simulate("tracking", "arc", duration=0.2)
    k = arrc.simulate("tracking", "arc", duration=0.2, k=50)
    assert k.controller_params["k"] == 50.0 and not np.array_equal(base.u, k.u)
    g = arrc.simulate("tracking", "arc", duration=0.2, gamma=np.array([0.0, 0, 0, 0]))
    assert (g.theta_hat == [0, 0, 0, 0.1]).all()
    assert_same_run(arrc.simulate("tracking", "arc", duration=0.2, k=50, h=None), k)
    dtrc_ki = arrc.simulate("regulation", "dtrc", duration=0.05, ki=1.0, integral_limit=5.0)
    assert dtrc_ki.controller_params["ki"] == 1.0
    mass = arrc.simulate("tracking", "arc", duration=0.2, plant__mass=0.05)
    assert "mass = 0.05" in mass.scenario
    noise = arrc.simulate("tracking", "arc", duration=0.2, **{"sensors.position_noise_std": 1e-6})
    assert "position_noise_std = 1e-6" in noise.scenario or "position_noise_std = 0.000001" in noise.scenario
    full = arrc.simulate("tracking", "arrc", duration=0.2, decimation=1)
    assert full.controller_params["decimation"] == 1
    exact = arrc.simulate("tracking", "arc", duration=0.2, sign="exact", omega=2 * math.pi)
    assert exact.controller_params["sign"] == "exact"
    np_scalar = arrc.simulate("tracking", "arc", duration=0.2, k=np.float64(50.0))
    np.testing.assert_array_equal(np_scalar.u, k.u)


def test_scenario_file(tmp_path, tracking_arc) -> None:
    path = tmp_path / "my.toml"
    path.write_text(tracking_arc.scenario)
    from_file = arrc.simulate(path, "arc")
    assert_same_run(from_file, tracking_arc)
    assert_same_run(arrc.simulate(str(path), "arc"), tracking_arc)
    bad = tmp_path / "bad.toml"
    bad.write_text(tracking_arc.scenario.replace("mass = 0.025", "mass = -1.0"))
    with pytest.raises(ValueError, match="plant.mass"):
        arrc.simulate(bad, "arc")
    broken = tmp_path / "broken.toml"
    broken.write_text("this is = = not toml")
    with pytest.raises(ValueError, match="broken.toml"):
        arrc.simulate(broken, "arc")


@pytest.mark.parametrize(
    "call, exc, words",
    [
        (lambda: arrc.simulate("nope", "arc"), ValueError, ["nope", "regulation", "tracking-step"]),
        (lambda: arrc.simulate("tracking", "lqr"), ValueError, ["lqr", "dtrc, arrc, arrc-q, arc, pid"]),
        (lambda: arrc.simulate(3, "arc"), TypeError, ["scenario"]),
        (lambda: arrc.simulate("tracking", 3), TypeError, ["controller"]),
        (lambda: arrc.simulate("tracking", "arc", bogus=1), ValueError, ["bogus", "gamma"]),
        (lambda: arrc.simulate("tracking", "arc", decimation=2), ValueError, ["decimation"]),
        (lambda: arrc.simulate("tracking", "arc", k={"a": 1}), TypeError, ["`k`", "dict"]),
        (lambda: arrc.simulate("tracking", "arc", plant__mass=None), TypeError, ["plant__mass"]),
        (lambda: arrc.simulate("tracking", "arc", xi=1.0), ValueError, ["xi", "theta_hat0"]),
        (lambda: arrc.simulate("tracking", "arc", k=-1.0), ValueError, ["`k`", "> 0"]),
        (lambda: arrc.simulate("tracking", "arrc", decimation=3), ValueError, ["decimation"]),
        (lambda: arrc.simulate("tracking", "arc", plant__mass=-1.0), ValueError, ["plant.mass"]),
        (lambda: arrc.simulate("tracking", "arc", seed=-1), ValueError, ["seed"]),
        (lambda: arrc.simulate("tracking", "arc", seed=1.5), TypeError, ["seed"]),
        (lambda: arrc.simulate("tracking", "arc", duration=-1.0), ValueError, ["duration"]),
        (lambda: arrc.simulate("tracking", "arc", duration="1"), TypeError, ["duration"]),
        (lambda: arrc.simulate("tracking", "arc", duration=1e9), ValueError, ["duration_s"]),
        (lambda: arrc.simulate("tracking", "arc", profile="noisy"), ValueError,
         ["profile", "ideal", "paper"]),
        (lambda: arrc.simulate("tracking", "arc", profile=3), TypeError, ["profile"]),
        (lambda: arrc.simulate("first-order", "arc", theta_min=[float("nan")] * 4,
                               theta_max=[float("nan")] * 4), ValueError, ["theta_min"]),
        (lambda: arrc.simulate("regulation", "dtrc", n=2**62), ValueError, ["controller.dtrc.n"]),
        (lambda: arrc.simulate("regulation", "pid", kp=-1.0), ValueError, ["controller.pid.kp"]),
    ],
)
def test_bad_arguments(call, exc, words) -> None:
    with pytest.raises(exc) as info:
        call()
    for w in words:
        assert w in str(info.value), (w, str(info.value))


def test_paper_profile_adds_noise_and_cogging() -> None:
    ideal = arrc.simulate("tracking", "arc", duration=0.5)
    default = arrc.simulate("tracking", "arc", duration=0.5, profile=None)
    paper = arrc.simulate("tracking", "arc", duration=0.5, profile="paper")
    np.testing.assert_array_equal(ideal.u, default.u)
    assert not np.array_equal(ideal.y, paper.y)
    assert "position_noise_std = 0.000001" in paper.scenario
    # Overrides apply after the profile.
    quiet = arrc.simulate(
        "tracking", "arc", duration=0.5, profile="paper", sensors__position_noise_std=0.0
    )
    assert "position_noise_std = 0.0" in quiet.scenario


def test_to_mcap_path_is_typed(tracking_arc) -> None:
    with pytest.raises(TypeError, match="`path`"):
        tracking_arc.to_mcap(None)


def test_to_mcap_errors(tmp_path, tracking_arc) -> None:
    with pytest.raises(FileNotFoundError):
        tracking_arc.to_mcap(tmp_path / "no" / "such" / "dir" / "x.mcap")
    with pytest.raises(OSError):
        tracking_arc.to_mcap(tmp_path)  # a directory
    with pytest.raises(TypeError, match="`path`"):
        tracking_arc.to_mcap(None)


CLI_RUNS = [
    ("tracking", "arc", 0, 0.5, "ideal"),
    ("regulation", "dtrc", 0, 0.1, "ideal"),
    ("noise", "arrc", 3, 0.3, "ideal"),
    ("tracking-step", "arc", 0, 4.2, "ideal"),
    ("first-order", "arc", 0, 0.3, "ideal"),
    ("tracking", "arrc", 5, 0.4, "paper"),
]


@pytest.mark.parametrize("scenario, controller, seed, duration, profile", CLI_RUNS)
def test_equal_to_the_rust_cli(
    arrc_sim_bin, tmp_path, scenario, controller, seed, duration, profile
) -> None:
    out = tmp_path / "cli.mcap"
    subprocess.run(
        [arrc_sim_bin, "run", "--scenario", scenario, "--controller", controller,
         "--seed", str(seed), "--duration", str(duration), "--profile", profile,
         "--out", str(out)],
        check=True, capture_output=True, timeout=600,
    )
    logs = arrc.read_mcap(out)
    r = arrc.simulate(scenario, controller, seed=seed, duration=duration, profile=profile)
    assert len(logs["/loop"]["log_time"]) == len(r)
    np.testing.assert_array_equal(logs["/loop"]["log_time"], np.round(r.t * 1e9).astype(np.int64))
    # One topic whose fields follow the signal tables: every loop signal but t (the log time),
    # then the controller's own signals and its estimate.
    own = [n for n in r.signals if n not in LOOP]
    assert set(logs) == {"/loop"}
    assert set(logs["/loop"]) == set(LOOP[1:]) | set(own) | {"log_time"}
    for name in LOOP[1:] + own:
        np.testing.assert_array_equal(logs["/loop"][name], getattr(r, name), err_msg=name)
    meta = arrc.read_metadata(out)["arrc"]
    assert meta["scenario"] == r.scenario
    assert json.loads(meta["controller_params"]) == r.controller_params
    # The same run written from Python gives the same bytes (deterministic logs).
    mine = tmp_path / "py.mcap"
    r.to_mcap(mine)
    assert mine.read_bytes() == out.read_bytes()


def preset_params(scenario: str, controller: str) -> dict:
    """The settings a preset runs its controller with."""
    return arrc.simulate(scenario, controller, duration=1e-4).controller_params


def test_python_stepped_controllers_equal_simulate() -> None:
    """Feeding a run's recorded measurements back into a fresh controller gives its u exactly."""
    cases = [
        ("tracking", "arc", arrc.ARC()),
        ("regulation", "arc", arrc.ARC(period=0.01)),
        ("regulation", "arc", arrc.ARC(omega=200 * math.pi)),
        ("tracking", "arrc", arrc.ARRC()),
        ("regulation", "arrc", arrc.ARRC(period_samples=100)),
        ("regulation", "dtrc", arrc.DTRC()),
        ("tracking", "pid", arrc.PID()),
        ("noise", "arc", arrc.ARC()),
        ("first-order", "arc", arrc.FirstOrderARC(**preset_params("first-order", "arc"))),
        ("first-order", "arrc", arrc.FirstOrderARRC(**preset_params("first-order", "arrc"))),
    ]
    for scenario, name, ctrl in cases:
        r = arrc.simulate(scenario, name, duration=0.5 if scenario != "regulation" else 0.1)
        out = ctrl.step_array(r.t, r.y, r.v, r.y_d, r.v_d, r.a_d)
        assert set(out) - {"held", "rejected"} == set(ctrl.signals)
        for part in ctrl.signals:
            np.testing.assert_array_equal(out[part], getattr(r, part), err_msg=f"{scenario}/{name} {part}")
    # Sample by sample with step(), too.
    r = arrc.simulate("tracking", "arc", duration=0.05)
    arc = arrc.ARC()
    us = [arc.step(*(float(getattr(r, s)[k]) for s in ("t", "y", "v", "y_d", "v_d", "a_d")))
          for k in range(len(r))]
    np.testing.assert_array_equal(us, r.u)
    np.testing.assert_array_equal(arc.theta_hat, r.theta_hat[-1])


def test_threads_give_the_sequential_results() -> None:
    jobs = [("tracking", "arc", 1.0), ("tracking", "arrc", 1.0), ("noise", "arc", 1.0),
            ("regulation", "dtrc", 0.3)]
    sequential = [arrc.simulate(s, c, duration=d) for s, c, d in jobs]
    with ThreadPoolExecutor(max_workers=2) as pool:
        parallel = list(pool.map(lambda j: arrc.simulate(j[0], j[1], duration=j[2]), jobs))
    for a, b in zip(sequential, parallel):
        assert_same_run(a, b)


def test_gil_is_released_during_a_run() -> None:
    """A Python thread keeps running while simulate() works in Rust."""
    ticks = 0
    stop = threading.Event()

    def count() -> None:
        nonlocal ticks
        while not stop.is_set():
            ticks += 1
            time.sleep(0.001)

    th = threading.Thread(target=count)
    th.start()
    try:
        time.sleep(0.01)
        before = ticks
        start = time.perf_counter()
        arrc.simulate("tracking-step", "arrc", duration=6.0)
        elapsed = time.perf_counter() - start
        during = ticks - before
    finally:
        stop.set()
        th.join()
    # With the GIL held for the whole run the counter could not move at all.
    assert during >= min(5, int(elapsed / 0.004)), (during, elapsed)


def test_a_trace_memory_cannot_hold_is_memory_error() -> None:
    """Under a 2 GB address-space limit, a 4000 s trace (about 5 GB) is refused with
    MemoryError, never an abort."""
    code = ("import resource, arrc\n"
            "resource.setrlimit(resource.RLIMIT_AS, (2 << 30, 2 << 30))\n"
            "try:\n"
            "    arrc.simulate('tracking', 'arc', duration=4000.0)\n"
            "    print('ran')\n"
            "except MemoryError as e:\n"
            "    print('MemoryError', e)\n")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.startswith("MemoryError") and "trace" in proc.stdout, proc.stdout


def test_disk_full_is_os_error(tmp_path, tracking_arc) -> None:
    """to_mcap on a full 64 KiB tmpfs: OSError saying so, and no file left behind."""
    mnt = tmp_path / "small"
    mnt.mkdir()
    if subprocess.run(["mount", "-t", "tmpfs", "-o", "size=64k", "tmpfs", str(mnt)],
                      capture_output=True).returncode != 0:
        pytest.skip("cannot mount a tmpfs here")
    try:
        with pytest.raises(OSError, match="(?i)no space left on device") as info:
            tracking_arc.to_mcap(mnt / "full.mcap")
        assert not isinstance(info.value, (FileNotFoundError, PermissionError))
        assert list(mnt.iterdir()) == []
    finally:
        subprocess.run(["umount", str(mnt)], check=False)
