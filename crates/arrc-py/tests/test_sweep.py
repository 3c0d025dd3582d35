"""arrc.sweep: the same small sweep serially, on threads, on processes, on a multiprocessing
pool and on a Dask LocalCluster, each table equal to individual simulate calls; grid order;
refusal of a bad grid before any run; to_pandas; cancellation."""

from __future__ import annotations

import concurrent.futures as cf
import math
import multiprocessing
import pickle
import threading
import time
import types

import numpy as np
import pytest

import arrc
from arrc.sweep import run_one

SCENARIO = "noise"  # measurement noise: the seeds give different runs
CONTROLLER = "arc"
GRID = {"k": [10.0, 30.0], "plant__mass": [0.02, 0.03]}
SEEDS = [0, 1]
DURATION = 0.05
FIXED = {"gamma": [10.0, 10.0, 10.0, 0.0]}


def scalar_metrics(r: arrc.SimResult) -> dict:
    """Every scalar (not list or dict) metric of a run, by name."""
    return {k: v for k, v in r.metrics.items() if not isinstance(v, (list, dict))}


def small_sweep(executor=None, **kw) -> arrc.SweepResult:
    return arrc.sweep(SCENARIO, CONTROLLER, GRID, SEEDS, executor, duration=DURATION, **FIXED, **kw)


@pytest.fixture(scope="module")
def expected() -> dict[str, list]:
    """The table built by hand from individual simulate calls, in the documented order: grid
    keys in order (the last fastest), seeds innermost."""
    cols: dict[str, list] = {k: [] for k in [*GRID, "seed"]}
    for k in GRID["k"]:
        for mass in GRID["plant__mass"]:
            for seed in SEEDS:
                r = arrc.simulate(SCENARIO, CONTROLLER, seed=seed, duration=DURATION, k=k,
                                  plant__mass=mass, **FIXED)
                cols["k"].append(k)
                cols["plant__mass"].append(mass)
                cols["seed"].append(seed)
                metrics = scalar_metrics(r)
                assert {"transient", "final_error", "chattering"} <= metrics.keys()
                for m, v in {**metrics, "held": r.held, "saturated": r.saturated}.items():
                    cols.setdefault(m, []).append(v)
    return cols


def assert_table(result: arrc.SweepResult, expected: dict[str, list]) -> None:
    assert len(result) == 8
    # grid keys in order and the seed first, then every scalar metric and no other column
    assert list(result.columns)[:3] == [*GRID, "seed"]
    assert set(result.columns) == set(expected)
    for name, values in expected.items():
        col = result.columns[name]
        assert isinstance(col, np.ndarray) and col.shape == (8,), name
        np.testing.assert_array_equal(col, np.asarray(values), err_msg=name)
    # the seeds matter here, so the equality above checks that each row got its own seed
    fe = result.columns["final_error"]
    assert fe[0] != fe[1]


def test_serial_map(expected) -> None:
    """A Pool-like object with only ``map`` (here the builtin: one run after the other)."""
    assert_table(small_sweep(types.SimpleNamespace(map=map)), expected)


def test_default_thread_pool(expected) -> None:
    assert_table(small_sweep(), expected)


def test_thread_pool_executor(expected) -> None:
    with cf.ThreadPoolExecutor(2) as ex:
        assert_table(small_sweep(ex), expected)
        # an executor passed in is left running
        assert ex.submit(lambda: 1).result() == 1


def test_process_pool_executor(expected) -> None:
    ctx = multiprocessing.get_context("spawn")  # a fresh interpreter: import-safe task
    with cf.ProcessPoolExecutor(2, mp_context=ctx) as ex:
        assert_table(small_sweep(ex), expected)


def test_multiprocessing_pool(expected) -> None:
    """``imap`` of a multiprocessing.Pool (the path of ray.util.multiprocessing.Pool too)."""
    with multiprocessing.get_context("spawn").Pool(2) as pool:
        assert_table(small_sweep(pool), expected)


def test_dask_local_cluster(expected) -> None:
    distributed = pytest.importorskip("distributed")
    t0 = time.monotonic()
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None, host="127.0.0.1") as cluster:
        with distributed.Client(cluster) as client:
            assert_table(small_sweep(client.get_executor()), expected)
            assert_table(small_sweep(client), expected)  # the Client itself
    assert time.monotonic() - t0 < 60


def test_scenario_file_runs_where_the_file_is_not(tmp_path, expected) -> None:
    """A scenario file is sent as text: a worker without the client's disk runs it too."""
    path = tmp_path / "noise.toml"
    path.write_text(arrc.simulate(SCENARIO, CONTROLLER, duration=DURATION).scenario)
    result = arrc.sweep(path, CONTROLLER, GRID, SEEDS, duration=DURATION, **FIXED)
    assert_table(result, expected)
    tasks = []
    ex = types.SimpleNamespace(map=lambda f, ts: [tasks.append(t) or f(t) for t in ts])
    arrc.sweep(str(path), CONTROLLER, {"k": [10.0]}, [0], ex, duration=DURATION)
    (task,) = tasks
    assert "scenario" not in task and task["scenario_text"] == path.read_text()
    path.unlink()
    assert run_one(pickle.loads(pickle.dumps(task)))["seed"] == 0


def test_a_scenario_file_that_is_not_utf8_is_named(tmp_path) -> None:
    path = tmp_path / "latin1.toml"
    path.write_bytes(b'name = "caf\xe9"\n')
    with pytest.raises(ValueError, match="latin1.toml.*UTF-8"):
        arrc.sweep(path, "arc", duration=0.01)


def test_grid_order_and_column_types() -> None:
    r = arrc.sweep("tracking", "arrc", {"decimation": [1, 2, 4], "gamma": [1.0, 2.0]},
                   seeds=[5, 7], duration=0.01)
    assert len(r) == 12
    np.testing.assert_array_equal(r["decimation"], np.repeat([1, 2, 4], 4))
    np.testing.assert_array_equal(r["gamma"], np.tile(np.repeat([1.0, 2.0], 2), 3))
    np.testing.assert_array_equal(r["seed"], np.tile([5, 7], 6))
    assert r["decimation"].dtype == np.int64 and r["gamma"].dtype == np.float64
    assert r["held"].dtype == np.int64
    assert "per_period" not in r.columns
    assert "runs=12" in repr(r) and "arrc" in repr(r) and "decimation" in repr(r)


def test_vector_grid_values_and_no_grid() -> None:
    gammas = [[10.0, 10.0, 10.0, 0.0], np.array([1.0, 1.0, 1.0, 0.0])]
    r = arrc.sweep("tracking", "arc", {"gamma": gammas}, duration=0.01)
    assert r["gamma"].dtype == object and r["gamma"][1] == (1.0, 1.0, 1.0, 0.0)
    one = arrc.simulate("tracking", "arc", duration=0.01, gamma=gammas[1].tolist())
    assert r["final_error"][1] == one.metrics["final_error"]
    r = arrc.sweep("tracking", "pid", seeds=range(3), duration=0.01)
    assert len(r) == 3 and list(r["seed"]) == [0, 1, 2] and r.grid_keys == ()


def test_to_pandas(expected) -> None:
    pd = pytest.importorskip("pandas")
    df = small_sweep().to_pandas()
    assert isinstance(df, pd.DataFrame) and df.shape == (8, len(expected))
    assert set(df.columns) == set(expected) and list(df.columns)[:3] == [*GRID, "seed"]
    np.testing.assert_array_equal(df["final_error"].to_numpy(), expected["final_error"])


class CountingExecutor(cf.ThreadPoolExecutor):
    submitted = 0

    def submit(self, fn, /, *args, **kwargs):
        CountingExecutor.submitted += 1
        return super().submit(fn, *args, **kwargs)


@pytest.mark.parametrize(
    "grid, fixed, name",
    [
        ({"k": [10.0, 30.0], "bogus_key": [1.0]}, {}, "bogus_key"),
        ({"plant__bogus": [1.0]}, {}, "bogus"),
        ({"k": [10.0, 30.0]}, {"nope": 1.0}, "nope"),
        ({"k": [10.0, -1.0]}, {}, "k"),  # a bad value of the grid, not only its first
        ({"plant__mass": [0.02, "heavy"]}, {}, "mass"),
        ({"k": [10.0]}, {"k": 30.0}, "k"),  # both fixed and in the grid
        ({"seed": [1, 2]}, {}, "seed"),
    ],
)
def test_bad_grid_refused_before_any_run(grid, fixed, name) -> None:
    CountingExecutor.submitted = 0
    with CountingExecutor(2) as ex:
        with pytest.raises((ValueError, TypeError), match=name):
            arrc.sweep("tracking", "arc", grid, [0], ex, duration=0.01, **fixed)
    assert CountingExecutor.submitted == 0


@pytest.mark.parametrize(
    "kw, match",
    [
        ({"seeds": 3}, "range"),
        ({"seeds": [0, 1.5]}, "seed"),
        ({"seeds": [-1]}, "seed"),
        ({"seeds": []}, "seeds"),
        ({"grid": {"k": []}}, "k"),
        ({"grid": {"k": 3.0}}, "k"),
        ({"grid": [("k", [1.0])]}, "grid"),
        ({"duration": -1.0}, "duration"),
        ({"duration": math.nan}, "duration"),
        ({"executor": object()}, "executor"),
    ],
)
def test_bad_arguments_are_typed_errors(kw, match) -> None:
    with pytest.raises((ValueError, TypeError), match=match):
        arrc.sweep("tracking", "arc", **{"duration": 0.01, **kw})


def test_a_failing_run_cancels_the_rest() -> None:
    """The first error raises from sweep; the runs not yet started are cancelled."""
    started = []
    release = threading.Event()

    class Ex(cf.ThreadPoolExecutor):
        def submit(self, fn, /, *args, **kwargs):
            def wrapped(task):
                started.append(task["seed"])
                if task["seed"] == 0:
                    raise RuntimeError("run 0 failed")
                release.wait(5)
                return fn(task)
            return super().submit(wrapped, *args, **kwargs)

    with Ex(1) as ex:
        with pytest.raises(RuntimeError, match="run 0 failed"):
            arrc.sweep("tracking", "arc", seeds=range(50), executor=ex, duration=0.01)
        release.set()
    assert started == [0]  # one worker: the 49 pending runs never started


def test_progress_bar(capsys) -> None:
    pytest.importorskip("tqdm")
    r = arrc.sweep("tracking", "arc", {"k": [10.0, 30.0]}, duration=0.01, progress=True)
    assert len(r) == 2
    assert "2/2" in capsys.readouterr().err


CTRL_C_CHILD = r"""
import sys, time
import concurrent.futures as cf
import arrc
print("start", flush=True)
t0 = time.monotonic()
try:
    # 40 runs of about 0.5 s each on 2 threads: about 10 s if nothing is cancelled
    arrc.sweep("tracking", "arc", seeds=range(40), duration=50.0)
    print("finished", flush=True)
except KeyboardInterrupt:
    print("interrupted", time.monotonic(), flush=True)
"""


def test_ctrl_c_cancels_the_pending_runs() -> None:
    import signal
    import subprocess
    import sys

    proc = subprocess.Popen([sys.executable, "-c", CTRL_C_CHILD], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    assert proc.stdout is not None
    assert proc.stdout.readline().strip() == "start"
    time.sleep(1.5)
    sent = time.monotonic()
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=60)
    ended = time.monotonic()
    lines = out.split()
    assert lines[:1] == ["interrupted"], (out, err)
    assert float(lines[1]) - sent < 0.5
    # the process ends once the runs under way are done, not after the 40
    assert ended - sent < 4.0, ended - sent


def test_submitted_runs_stay_bounded() -> None:
    """At most a window of runs is submitted at once (futures bounded by the workers, not the
    runs), and the rows still come back in grid order."""
    lock = threading.Lock()
    state = {"out": 0, "max": 0}

    class Ex(cf.ThreadPoolExecutor):
        def submit(self, fn, /, *args, **kwargs):
            with lock:
                state["out"] += 1
                state["max"] = max(state["max"], state["out"])
            f = super().submit(fn, *args, **kwargs)

            def done(_):
                with lock:
                    state["out"] -= 1

            f.add_done_callback(done)
            return f

    with Ex(2) as ex:
        r = arrc.sweep("tracking", "pid", {"kp": [1000.0, 2000.0]}, seeds=range(150),
                       executor=ex, duration=0.001)
    assert len(r) == 300 and list(r["seed"][:3]) == [0, 1, 2]
    np.testing.assert_array_equal(r["kp"], np.repeat([1000.0, 2000.0], 150))
    assert 2 <= state["max"] <= 64, state


def test_loky_executor(expected) -> None:
    """loky's reusable executor (skipped where loky is not installed)."""
    loky = pytest.importorskip("loky")
    ex = loky.get_reusable_executor(max_workers=2)
    try:
        assert_table(small_sweep(ex), expected)
    finally:
        ex.shutdown(wait=True)


def test_rows_equal_the_cli_sweep(arrc_sim_bin, tmp_path) -> None:
    """`arrc.sweep` and `arrc-sim sweep` run the same closed loop: for the same spec, every row's
    metrics are equal (the CSV writes floats that read back to the same f64)."""
    import csv
    import subprocess

    spec = tmp_path / "spec.toml"
    spec.write_text(f'scenario = "{SCENARIO}"\ncontroller = "{CONTROLLER}"\n'
                    f"duration_s = {DURATION!r}\nseeds = {list(SEEDS)!r}\n"
                    "[grid]\nk = [10.0, 30.0]\n")
    table = tmp_path / "out.csv"
    subprocess.run([arrc_sim_bin, "sweep", str(spec), "--out", str(table), "--jobs", "2"],
                   check=True, capture_output=True, timeout=300)
    rows = list(csv.DictReader(table.open()))
    py = arrc.sweep(SCENARIO, CONTROLLER, {"k": [10.0, 30.0]}, SEEDS, duration=DURATION)
    assert len(rows) == len(py) == 2 * len(SEEDS)
    for name in ("transient", "final_error", "convergence_time", "chattering"):
        cli = [float(r[name]) for r in rows]
        assert cli == list(py.columns[name]), name
    assert [int(r["seed"]) for r in rows] == list(py.columns["seed"])
