"""Sweeps: one ``simulate`` per point of a grid and per seed, on any executor.

``sweep(scenario, controller, grid={"k": [10, 30], "plant__mass": [0.02, 0.03]}, seeds=range(4))``
runs the Cartesian product of the grid (in the order of its keys, the last key varying fastest)
times the seeds (innermost), and returns a :class:`SweepResult`: one row per run, in that order,
whatever executor ran it.

The task sent to a worker is :func:`run_one`, a module-level function of plain data (str, numbers,
lists, dicts), so it pickles by reference and needs only ``import arrc`` in the worker:
``concurrent.futures`` thread and process pools, loky, Dask (``distributed.Client(...)
.get_executor()``, or the ``Client`` itself) and pools with ``map``/``imap``
(``multiprocessing.Pool``, ``ray.util.multiprocessing.Pool``) all run it unchanged.
"""

from __future__ import annotations

import concurrent.futures as cf
import hashlib
import itertools
import math
import numbers
import os
import re
import tempfile
import warnings
from typing import Any, Dict, Iterable, List, Mapping, Optional, Sequence, Tuple

import numpy as np

from ._arrc import simulate

__all__ = ["SweepResult", "run_one", "sweep"]

# The result keeps one sample in this many: the metrics are of every sample whatever keep_every,
# so a sweep never holds a run's trace (memory is bounded by the number of workers, not runs).
_KEEP_EVERY = 2**62


class SweepResult:
    """The table of a sweep: ``columns`` maps each name to a numpy array with one entry per run,
    in grid order (the Cartesian product of ``grid`` in the order of its keys, seeds innermost).

    Columns: each grid key (its values as given: float, int, str, or an object array of tuples for
    vector values such as ``gamma``), ``seed``, every scalar metric of ``simulate(...).metrics``
    (``transient``, ``final_error``, ``convergence_time``, ``chattering``, ``period_s``, ...; a
    metric that is ``None`` in a run is NaN) and the run's ``held`` and ``saturated`` counts."""

    def __init__(
        self,
        columns: Dict[str, np.ndarray],
        *,
        scenario: str,
        controller: str,
        grid_keys: Sequence[str],
        fixed: Mapping[str, Any],
    ) -> None:
        lengths = {len(v) for v in columns.values()}
        if len(lengths) > 1:
            raise ValueError(f"SweepResult columns must have equal lengths, got {sorted(lengths)}")
        self.columns = columns
        self.scenario = scenario
        self.controller = controller
        self.grid_keys = tuple(grid_keys)
        self.fixed = dict(fixed)

    def __len__(self) -> int:
        return len(next(iter(self.columns.values()))) if self.columns else 0

    def __getitem__(self, name: str) -> np.ndarray:
        return self.columns[name]

    def __repr__(self) -> str:
        return (
            f"SweepResult(scenario={self.scenario!r}, controller={self.controller!r}, "
            f"runs={len(self)}, grid={list(self.grid_keys)}, columns={list(self.columns)})"
        )

    def to_pandas(self):  # -> pandas.DataFrame
        """The table as a ``pandas.DataFrame`` (one row per run, columns in the same order)."""
        try:
            import pandas as pd
        except ImportError as e:  # pragma: no cover - depends on the environment
            raise ImportError(
                "SweepResult.to_pandas needs pandas: pip install pandas (or 'arrc[sweep]')"
            ) from e
        return pd.DataFrame({k: v for k, v in self.columns.items()})


def _scenario_file(text: str) -> str:
    """A file holding ``text`` in this machine's temp folder (written once per content), so that a
    scenario file read on the client also runs on a worker that does not share its disk."""
    digest = hashlib.sha256(text.encode()).hexdigest()[:24]
    path = os.path.join(tempfile.gettempdir(), f"arrc-sweep-{digest}.toml")
    if not os.path.isfile(path):
        fd, tmp = tempfile.mkstemp(suffix=".toml", dir=tempfile.gettempdir())
        with os.fdopen(fd, "w") as f:
            f.write(text)
        os.replace(tmp, path)
    return path


def run_one(task: Mapping[str, Any]) -> Dict[str, Any]:
    """One run of a sweep (the function sent to the workers): ``task`` is a dict of plain data
    with ``scenario`` (a preset name) or ``scenario_text`` (TOML), ``controller``, ``seed``,
    ``duration``, ``profile`` and ``overrides``; returns the run's scalar metrics, ``held`` and
    ``saturated`` as a dict of Python numbers (and ``seed``, the seed that ran)."""
    scenario = task.get("scenario")
    if scenario is None:
        scenario = _scenario_file(task["scenario_text"])
    r = simulate(
        scenario,
        task["controller"],
        seed=task["seed"],
        duration=task["duration"],
        profile=task["profile"],
        keep_every=_KEEP_EVERY,
        **task["overrides"],
    )
    row = {k: v for k, v in r.metrics.items() if v is None or isinstance(v, (bool, int, float))}
    row["seed"] = r.seed
    row["held"] = r.held
    row["saturated"] = r.saturated
    return row


def _grid_points(grid: Optional[Mapping[str, Sequence[Any]]]) -> Tuple[List[str], List[tuple]]:
    if grid is None:
        return [], [()]
    if not isinstance(grid, Mapping):
        raise TypeError(
            f"argument `grid` must be a dict of key -> list of values, got {type(grid).__name__}"
        )
    keys, values = [], []
    for key, vals in grid.items():
        if not isinstance(key, str):
            raise TypeError(f"argument `grid`: keys must be str, got {key!r}")
        if isinstance(vals, (str, bytes)) or not isinstance(vals, Iterable):
            raise TypeError(
                f"argument `grid`: `{key}` must map to a list of values, got {type(vals).__name__}"
            )
        vals = list(vals)
        if not vals:
            raise ValueError(f"argument `grid`: `{key}` has no values")
        keys.append(key)
        values.append(vals)
    return keys, list(itertools.product(*values))


def _seed_list(seeds: Any) -> List[Optional[int]]:
    if seeds is None:
        return [None]
    if isinstance(seeds, numbers.Integral) and not isinstance(seeds, bool):
        raise TypeError(
            f"argument `seeds` must be a list of ints (e.g. range({int(seeds)}) for {int(seeds)} "
            f"seeds), got the int {int(seeds)}"
        )
    if isinstance(seeds, (str, bytes)) or not isinstance(seeds, Iterable):
        raise TypeError(f"argument `seeds` must be a list of ints, got {type(seeds).__name__}")
    out = []
    for s in seeds:
        if isinstance(s, bool) or not isinstance(s, numbers.Integral):
            raise TypeError(f"argument `seeds`: every seed must be an int, got {s!r}")
        if not 0 <= int(s) < 2**64:
            raise ValueError(f"argument `seeds`: every seed must be in 0..=2**64-1, got {int(s)}")
        out.append(int(s))
    if not out:
        raise ValueError("argument `seeds` is empty")
    return out


def _plain(value: Any) -> Any:
    """numpy scalars and arrays as Python numbers and lists (picklable anywhere, and what
    ``simulate`` accepts)."""
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, tuple):
        return [_plain(v) for v in value]
    return value


_RATE = re.compile(r"^\s*sample_rate_hz\s*=\s*([0-9.eE+_-]+)\s*$", re.M)


def _one_sample(text: str, overrides: Mapping[str, Any]) -> float:
    """The duration of about one sample of the scenario ``text`` with ``overrides``."""
    rate = overrides.get("sample_rate_hz")
    if not isinstance(rate, (int, float)) or isinstance(rate, bool):
        m = _RATE.search(text)
        rate = float(m.group(1).replace("_", "")) if m else 1e4
    rate = float(rate)
    return 1.0 / rate if math.isfinite(rate) and rate > 0 else 1e-4


def _validate(base: Dict[str, Any], text: str, keys: List[str], points: List[tuple]) -> None:
    """Every grid value (each with the other keys at their first value) and the fixed overrides go
    through ``simulate`` for about one sample, so that a bad key or value is refused, naming it,
    before any run of the sweep starts."""
    first = dict(zip(keys, points[0]))
    probes = [first]
    for i, key in enumerate(keys):
        seen = []
        for p in points:
            v = p[i]
            if any(v == s and type(v) is type(s) for s in seen):
                continue
            seen.append(v)
            probes.append({**first, key: v})
    for probe in probes:
        overrides = {**base["overrides"], **probe}
        duration = _one_sample(text, overrides)
        simulate(
            base["scenario_path"],
            base["controller"],
            seed=None,
            duration=duration,
            profile=base["profile"],
            keep_every=_KEEP_EVERY,
            **overrides,
        )


def _column(values: List[Any]) -> np.ndarray:
    if all(isinstance(v, bool) for v in values):
        return np.asarray(values, dtype=bool)
    if all(isinstance(v, numbers.Integral) and not isinstance(v, bool) for v in values):
        return np.asarray(values, dtype=np.int64)
    if all(v is None or isinstance(v, numbers.Real) for v in values):
        return np.asarray([math.nan if v is None else float(v) for v in values], dtype=np.float64)
    if all(isinstance(v, str) for v in values):
        return np.asarray(values, dtype=str)
    out = np.empty(len(values), dtype=object)
    for i, v in enumerate(values):
        out[i] = tuple(v) if isinstance(v, list) else v
    return out


def _progress_bar(enabled: bool, total: int):
    if not enabled:
        return None
    try:
        from tqdm.auto import tqdm
    except ImportError:
        warnings.warn("arrc.sweep(progress=True) needs tqdm (pip install tqdm); no progress bar",
                      stacklevel=3)
        return None
    return tqdm(total=total, unit="run", desc="arrc.sweep")


def _window(executor: Any) -> int:
    """How many runs to keep submitted at once: a few per worker, so that the futures held stay
    bounded by the number of workers, not of runs (a Dask executor: its cluster's threads)."""
    workers = getattr(executor, "_max_workers", None)
    if not isinstance(workers, int) or workers < 1:
        client = getattr(executor, "_client", None)
        try:
            workers = sum(client.nthreads().values()) if client is not None else 0
        except Exception:  # noqa: BLE001 - any failure: fall back to a fixed window
            workers = 0
    return max(64, 4 * workers) if workers else 1024


def _run_futures(executor: Any, tasks: List[Dict[str, Any]], bar) -> List[Dict[str, Any]]:
    """Runs ``tasks`` on ``executor`` with at most ``_window`` of them submitted at a time; the
    rows come back in task order. The first error (or Ctrl-C) cancels every pending run."""
    rows: List[Any] = [None] * len(tasks)
    pending: Dict[cf.Future, int] = {}
    window = _window(executor)
    todo = iter(enumerate(tasks))
    try:
        for i, t in itertools.islice(todo, window):
            pending[executor.submit(run_one, t)] = i
        while pending:
            done, _ = cf.wait(pending, return_when=cf.FIRST_COMPLETED)
            for f in done:
                rows[pending.pop(f)] = f.result()  # an error raises here, cancelling the rest
                if bar is not None:
                    bar.update(1)
            for i, t in itertools.islice(todo, len(done)):
                pending[executor.submit(run_one, t)] = i
        return rows
    except BaseException:
        for f in pending:
            f.cancel()
        raise


def _run_map(pool: Any, tasks: List[Dict[str, Any]], bar) -> List[Dict[str, Any]]:
    mapper = getattr(pool, "imap", None) or pool.map
    out = []
    for row in mapper(run_one, tasks):
        out.append(row)
        if bar is not None:
            bar.update(1)
    return out


def sweep(
    scenario: Any,
    controller: str,
    grid: Optional[Mapping[str, Sequence[Any]]] = None,
    seeds: Optional[Iterable[int]] = (0,),
    executor: Any = None,
    *,
    duration: Optional[float] = None,
    profile: Optional[str] = None,
    progress: bool = False,
    **fixed: Any,
) -> SweepResult:
    """Runs ``simulate(scenario, controller, seed=s, duration=..., profile=..., **fixed,
    **point)`` for every ``point`` of the Cartesian product of ``grid`` and every seed ``s``,
    and returns the table (:class:`SweepResult`), one row per run in grid order: the product in
    the order of the grid's keys (the last key varies fastest), seeds innermost.

    ``grid``: ``{key: [values]}``, each key an override of ``simulate`` (a controller parameter
    such as ``k`` or ``gamma``, or a scenario path such as ``plant__mass``); ``None``: one point.
    ``seeds``: a list of noise seeds (``range(100)`` for 100; ``None``: the scenario's own).
    ``fixed``: overrides applied to every run (a key may not be both fixed and in the grid).
    ``executor``: a ``concurrent.futures.Executor`` (thread or process pool, loky, Dask's
    ``Client.get_executor()``), a Dask ``Client``, or a pool with ``imap``/``map``
    (``multiprocessing.Pool``, ``ray.util.multiprocessing.Pool``); ``None``: a thread pool of
    ``os.cpu_count()`` workers (the runs release the GIL), shut down before returning. An
    executor passed in is not shut down.
    ``progress``: a tqdm progress bar (if tqdm is installed; otherwise a warning).

    Every grid value and the fixed overrides are first tried in this process for about one
    sample: a bad key or value raises ``ValueError``/``TypeError`` naming it before any run.
    Ctrl-C (or the first failing run) cancels the runs not yet started and re-raises."""
    if not isinstance(controller, str):
        raise TypeError(f"argument `controller` must be a str, got {type(controller).__name__}")
    keys, points = _grid_points(grid)
    clash = sorted(set(keys) & set(fixed))
    if clash:
        raise ValueError(f"`{clash[0]}` is both in `grid` and a fixed override")
    reserved = {"seed", "held", "saturated"} & set(keys)
    if reserved:
        raise ValueError(f"argument `grid`: `{sorted(reserved)[0]}` is not an override "
                         "(use `seeds` for seeds)")
    seed_list = _seed_list(seeds)
    if duration is not None and not (
        isinstance(duration, numbers.Real) and not isinstance(duration, bool)
        and math.isfinite(duration) and duration > 0
    ):
        raise ValueError(f"argument `duration` must be finite and > 0 (seconds), got {duration!r}")

    if not (executor is None or isinstance(executor, cf.Executor)
            or any(hasattr(executor, a) for a in ("get_executor", "imap", "map"))):
        raise TypeError(
            "argument `executor` must be a concurrent.futures.Executor, a dask Client or a "
            f"pool with map/imap, got {type(executor).__name__}"
        )
    points = [tuple(_plain(v) for v in p) for p in points]
    fixed = {k: _plain(v) for k, v in fixed.items()}

    if isinstance(scenario, os.PathLike) or (isinstance(scenario, str) and os.path.isfile(scenario)
                                             and scenario not in _presets()):
        path = os.fspath(scenario)
        try:
            with open(path, encoding="utf-8") as f:
                text = f.read()
        except UnicodeDecodeError as e:
            raise ValueError(
                f"argument `scenario`: `{path}` is not UTF-8 text (byte {e.start}: {e.reason})"
            ) from None
        where: Dict[str, Any] = {"scenario_text": text}
        label = path
    elif isinstance(scenario, str):
        path, label, where = scenario, scenario, {"scenario": scenario}
        text = ""
    else:
        raise TypeError(
            "argument `scenario` must be a preset name or the path of a scenario TOML file, got "
            f"{type(scenario).__name__}"
        )
    if not text:
        # A preset: its text (for the sample rate) from a run of about one sample.
        text = simulate(path, controller, duration=1e-3, profile=profile,
                        keep_every=_KEEP_EVERY).scenario
    base = {"scenario_path": path, "controller": controller, "profile": profile,
            "overrides": fixed}
    _validate(base, text, keys, points)
    tasks = [
        {**where, "controller": controller, "seed": s, "duration": duration, "profile": profile,
         "overrides": {**fixed, **dict(zip(keys, p))}}
        for p in points
        for s in seed_list
    ]
    bar = _progress_bar(progress, len(tasks))
    try:
        if executor is None:
            pool = cf.ThreadPoolExecutor(max_workers=os.cpu_count() or 1)
            try:
                rows = _run_futures(pool, tasks, bar)
            except BaseException:
                pool.shutdown(wait=False, cancel_futures=True)
                raise
            pool.shutdown(wait=True)
        elif isinstance(executor, cf.Executor):
            rows = _run_futures(executor, tasks, bar)
        elif hasattr(executor, "get_executor"):  # a distributed.Client
            rows = _run_futures(executor.get_executor(), tasks, bar)
        else:
            rows = _run_map(executor, tasks, bar)
    finally:
        if bar is not None:
            bar.close()

    names: Dict[str, None] = {}
    for row in rows:
        names.update(dict.fromkeys(row))
    columns: Dict[str, np.ndarray] = {}
    for i, key in enumerate(keys):
        columns[key] = _column([p[i] for p in points for _ in seed_list])
    columns["seed"] = np.asarray([row.pop("seed") for row in rows], dtype=np.uint64)
    names.pop("seed", None)
    for name in names:
        columns[name] = _column([row.get(name) for row in rows])
    return SweepResult(columns, scenario=label, controller=controller, grid_keys=keys, fixed=fixed)


def _presets() -> List[str]:
    from ._arrc import presets

    return presets()
