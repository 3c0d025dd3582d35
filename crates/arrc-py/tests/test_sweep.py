"""arrc.sweep: the same small sweep serially, on threads, on processes, on a multiprocessing
pool and on a Dask LocalCluster, each table equal to individual simulate calls; grid order;
refusal of a bad grid before any run; to_pandas; cancellation; and, table-driven, the same
specs refused and accepted, with equal rows and columns, by `arrc.sweep` and `arrc-sim sweep`."""

from __future__ import annotations

import concurrent.futures as cf
import csv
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


# The table's columns after the grid keys and `seed`: the metrics and counts of a run.
SCALARS = ["transient", "final_error", "convergence_time", "chattering", "converged", "period_s",
           "held", "saturated", "rejected"]


def scalar_metrics(r: arrc.SimResult) -> dict:
    """Every scalar (not list or dict) metric of a run and its counts, by name."""
    m = {k: v for k, v in r.metrics.items() if not isinstance(v, (list, dict))}
    return {**m, "held": r.held, "saturated": r.saturated, "rejected": r.rejected}


def small_sweep(executor=None, **kw) -> arrc.SweepResult:
    return arrc.sweep(SCENARIO, CONTROLLER, GRID, SEEDS, executor, duration=DURATION, **FIXED, **kw)


@pytest.fixture(scope="module")
def expected() -> dict[str, list]:
    """The table built by hand from individual simulate calls, in the documented order: grid
    keys in order (the last fastest), seeds innermost."""
    cols: dict[str, list] = {k: [] for k in ["run", *GRID, "seed"]}
    for k in GRID["k"]:
        for mass in GRID["plant__mass"]:
            for seed in SEEDS:
                r = arrc.simulate(SCENARIO, CONTROLLER, seed=seed, duration=DURATION, k=k,
                                  plant__mass=mass, **FIXED)
                cols["run"].append(len(cols["run"]))
                cols["k"].append(k)
                cols["plant__mass"].append(mass)
                cols["seed"].append(seed)
                metrics = scalar_metrics(r)
                assert set(metrics) == set(SCALARS)
                for m in SCALARS:
                    cols.setdefault(m, []).append(metrics[m])
    return cols


def assert_table(result: arrc.SweepResult, expected: dict[str, list]) -> None:
    assert len(result) == 8
    # the run, grid keys in order and the seed first, then every scalar metric, in order
    assert list(result.columns) == ["run", *GRID, "seed", *SCALARS]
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
    """A task carries its scenario inline: it runs where the file is not (no temp file)."""
    path = tmp_path / "noise.toml"
    path.write_text(arrc.simulate(SCENARIO, CONTROLLER, duration=DURATION).scenario)
    result = arrc.sweep(path, CONTROLLER, GRID, SEEDS, duration=DURATION, **FIXED)
    assert_table(result, expected)
    tasks = []
    ex = types.SimpleNamespace(map=lambda f, ts: [tasks.append(t) or f(t) for t in ts])
    arrc.sweep(str(path), CONTROLLER, {"k": [10.0]}, [0], ex, duration=DURATION)
    (task,) = tasks
    text = pickle.dumps(task)
    assert str(path).encode() not in text and len(text) < 20_000
    path.unlink()
    copy = pickle.loads(text)
    assert copy.index == 0 and run_one(copy) == run_one(task)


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
    assert r["converged"].dtype == bool and r["run"].dtype == np.int64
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
    assert list(arrc.sweep("tracking", "pid", seeds=3, duration=0.01)["seed"]) == [0, 1, 2]
    assert list(arrc.sweep("tracking", "pid", duration=0.01)["seed"]) == [0]  # the scenario's


def test_to_pandas(expected) -> None:
    pd = pytest.importorskip("pandas")
    df = small_sweep().to_pandas()
    assert isinstance(df, pd.DataFrame) and df.shape == (8, len(expected))
    assert list(df.columns) == ["run", *GRID, "seed", *SCALARS]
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
        ({"k": [10.0, 30.0, 10.0]}, {}, r"k\[2\]"),  # a repeated value
    ],
)
def test_bad_grid_refused_before_any_run(grid, fixed, name) -> None:
    CountingExecutor.submitted = 0
    with CountingExecutor(2) as ex:
        with pytest.raises(arrc.ScenarioError, match=name):
            arrc.sweep("tracking", "arc", grid, [0], ex, duration=0.01, **fixed)
    assert CountingExecutor.submitted == 0


@pytest.mark.parametrize(
    "kw, match",
    [
        ({"seeds": 0}, "seeds"),
        ({"seeds": [0, 1.5]}, "seed"),
        ({"seeds": [-1]}, "seed"),
        ({"seeds": []}, "seeds"),
        ({"seeds": [4, 4]}, r"seeds\[1\]"),
        ({"seeds": range(10**12)}, "seeds"),  # refused before it is read
        ({"seeds": True}, "seeds"),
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
                started.append(task.index)
                if task.index == 0:
                    raise RuntimeError("run 0 failed")
                release.wait(5)
                return fn(task)
            return super().submit(wrapped, *args, **kwargs)

    with Ex(1) as ex:
        with pytest.raises(RuntimeError, match="run 0 failed"):
            arrc.sweep("tracking", "arc", seeds=range(50), executor=ex, duration=0.01)
        release.set()
    # One worker: the pending runs never started, but for the one it may take from the queue
    # between run 0's failure and the main thread's cancel (a race the load decides).
    assert started[0] == 0 and len(started) <= 2, started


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


def toml_of(v) -> str:
    """A Python value of a case as TOML (the spec file's form of the same value)."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return f'"{v}"'
    if isinstance(v, (list, tuple, range)):
        return "[" + ", ".join(toml_of(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{k} = {toml_of(x)}" for k, x in v.items()) + "}"
    return repr(v)


def spec_text(case: dict) -> str:
    """The spec file of a case: the same fields `arrc.sweep` is given."""
    lines = [f"{k} = {toml_of(case[k])}" for k in ("scenario", "controller", "profile",
                                                  "duration_s", "seeds") if k in case]
    for table in ("set", "grid"):
        lines.append(f"[{table}]")
        lines += [f'"{k}" = {toml_of(v)}' for k, v in case.get(table, {}).items()]
    return "\n".join(lines) + "\n"


def python_sweep(case: dict) -> arrc.SweepResult:
    return arrc.sweep(case["scenario"], case["controller"], case.get("grid"),
                      case.get("seeds"), duration=case.get("duration_s"),
                      profile=case.get("profile"), **case.get("set", {}))


def cell(text: str):
    """A CSV cell as a value: true/false, an int, a float or a [vector]."""
    if text in ("true", "false"):
        return text == "true"
    if text.startswith("["):
        return tuple(cell(x.strip()) for x in text[1:-1].split(","))
    try:
        return int(text)
    except ValueError:
        return float(text)


def same(a, b) -> bool:
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a):
        return math.isnan(b)
    return a == b and type(a) is type(b)


BASE = {"scenario": "tracking", "controller": "arc", "duration_s": 0.02}
THETA = {"theta_hat0": [[0.0, 0.0, 0.0, 0.12]], "theta_max": [[2.0, 2.0, 2.0, 0.11]]}

# Each divergence the two sweeps once had: (case, the field a refusal names, or None to accept).
CASES = [
    ("repeated seeds", {**BASE, "seeds": [3, 3]}, "seeds[1]"),
    ("a count of seeds", {**BASE, "seeds": 4}, None),
    ("no seeds: the scenario's", dict(BASE), None),
    ("a list of seeds", {**BASE, "seeds": [7, 2]}, None),
    ("the largest seed", {**BASE, "seeds": [2**63 - 1]}, None),
    ("a negative seed", {**BASE, "seeds": [1, -2]}, "seeds[1]"),
    ("a seed past 2^63 - 1", {**BASE, "seeds": [2**63]}, "seeds"),
    ("a seed that is not an integer", {**BASE, "seeds": [0.5]}, "seeds[0]"),
    ("no seed at all", {**BASE, "seeds": []}, "seeds"),
    ("a count of 0", {**BASE, "seeds": 0}, "seeds"),
    ("values fine alone, not together", {**BASE, "grid": THETA}, "grid"),
    ("a bad value after the first", {**BASE, "grid": {"k": [10.0, -1.0]}}, "grid.k[1]"),
    ("a bad key", {**BASE, "grid": {"kk": [1.0]}}, "grid.kk"),
    ("a bad fixed key", {**BASE, "set": {"kk": 1.0}}, "set.kk"),
    ("a repeated grid value", {**BASE, "grid": {"k": [10.0, 20.0, 10.0]}}, "grid.k[2]"),
    ("a key fixed and swept", {**BASE, "set": {"k": 20.0}, "grid": {"k": [10.0]}}, "grid.k"),
    ("one field, two spellings",
     {**BASE, "grid": {"plant__mass": [0.02], "plant.mass": [0.03]}}, "grid.plant.mass"),
    ("seed in the grid", {**BASE, "grid": {"seed": [1, 2]}}, "grid.seed"),
    ("duration_s in the grid and the spec",
     {**BASE, "grid": {"duration_s": [0.01, 0.02]}}, "grid.duration_s"),
    ("duration_s in the grid alone",
     {"scenario": "tracking", "controller": "pid", "grid": {"duration_s": [0.01, 0.02]}}, None),
    ("a bad duration", {**BASE, "duration_s": -1.0}, "duration_s"),
    ("a grid value that is not a list", {**BASE, "grid": {"k": 3.0}}, "grid.k"),
    ("an empty grid list", {**BASE, "grid": {"k": []}}, "grid.k"),
    ("an unknown scenario", {**BASE, "scenario": "nope"}, "scenario"),
    ("a grid, seeds, fixed values and vectors: the columns",
     {"scenario": "noise", "controller": "arc", "duration_s": 0.05, "seeds": [0, 1],
      "set": {"k_e": 30.0},
      "grid": {"k": [10.0, 30.0], "gamma": [[10.0, 10.0, 10.0, 0.0], [20.0, 20.0, 20.0, 0.0]]}},
     None),
    ("a controller that rejects samples: the `rejected` column",
     {"scenario": "tracking", "controller": "dtrc", "duration_s": 0.05, "seeds": 2,
      "set": {"u_max": 10.0, "faults": [{"kind": "encoder-glitch", "t_s": 0.02,
                                          "duration_s": 0.0001, "offset_m": 0.001}]},
      "grid": {"v_max": [1.0, 100.0]}}, None),
    ("the paper profile", {**BASE, "profile": "paper", "grid": {"k": [10.0, 25.0]}}, None),
]


@pytest.mark.parametrize("name, case, field", CASES, ids=[c[0] for c in CASES])
def test_python_and_cli_refuse_and_accept_the_same_specs(arrc_sim_bin, tmp_path, name, case,
                                                         field) -> None:
    """`arrc.sweep` and `arrc-sim sweep` on the same spec: both refuse it naming the same field,
    or both accept it with the same columns and bit-identical rows."""
    import subprocess

    spec = tmp_path / "spec.toml"
    spec.write_text(spec_text(case))
    table = tmp_path / "out.csv"
    cli = subprocess.run([arrc_sim_bin, "sweep", str(spec), "--out", str(table), "--jobs", "1"],
                         capture_output=True, text=True, timeout=300)
    if field is not None:
        assert cli.returncode != 0 and not table.exists(), cli.stderr
        with pytest.raises((arrc.ArrcError, TypeError, ValueError)) as e:
            python_sweep(case)
        if field != "seeds" or "2^63" not in name:  # TOML itself cannot write 2^63
            assert f"`{field}`" in cli.stderr, cli.stderr
            assert f"`{field}`" in str(e.value), str(e.value)
        return
    assert cli.returncode == 0, cli.stderr
    with table.open(newline="") as f:
        header, *rows = list(csv.reader(f))
    py = python_sweep(case)
    assert list(py.columns) == header
    assert header[-len(SCALARS):] == SCALARS
    assert len(py) == len(rows) > 0
    for i, row in enumerate(rows):
        for name_, text in zip(header, row):
            got = py.columns[name_][i]
            got = got.item() if hasattr(got, "item") else got
            assert same(cell(text), got), (i, name_, text, got)
    if "rejected" in name:
        assert py["rejected"].max() > 0 and py["rejected"].min() == 0
