"""Sweeps: one run per point of a grid and per seed, on any executor.

The plan is arrc-sim's (``arrc._arrc.SweepPlan``, the planner of ``arrc-sim sweep``): the same
checks of every grid point before any run, seeds, order and columns. This module only hands the
runs to an executor and builds the table. Each task is :func:`run_one` of a ``SweepPoint``,
which pickles as its own TOML text (scenario inline), so it needs only ``import arrc`` in the
worker: ``concurrent.futures`` thread and process pools, loky, Dask (``Client.get_executor()``
or the ``Client``) and pools with ``imap``/``map`` (``multiprocessing.Pool``, Ray's) run it.

A Python controller (a callable or an object with ``step``) sweeps too: every run steps a fresh
``copy.deepcopy`` of it, with the GIL held, so its runs go one after the other in the calling
thread (an executor given still gets them: a process pool runs them in parallel when the
controller pickles).
"""

from __future__ import annotations

import concurrent.futures as cf
import itertools
import os
import warnings
from typing import Any, Dict, Iterable, List, Mapping, Optional, Sequence, Union

import numpy as np

from ._arrc import SweepPlan, SweepPoint

__all__ = ["SweepResult", "run_one", "sweep"]


class SweepResult:
    """The table of a sweep: ``columns`` maps each name to a numpy array with one entry per run,
    in grid order; the names are those of ``arrc-sim sweep``'s CSV (``run``, the grid keys,
    ``seed``, then the metrics and counts of the run: see ``docs/python-sweeps.md``)."""

    def __init__(self, columns: Dict[str, np.ndarray], *, scenario: str, controller: str,
                 grid_keys: Sequence[str], fixed: Mapping[str, Any]) -> None:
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
        return (f"SweepResult(scenario={self.scenario!r}, controller={self.controller!r}, "
                f"runs={len(self)}, grid={list(self.grid_keys)}, columns={list(self.columns)})")

    def to_pandas(self):  # -> pandas.DataFrame
        """The table as a ``pandas.DataFrame`` (one row per run, columns in the same order)."""
        try:
            import pandas as pd
        except ImportError as e:  # pragma: no cover - depends on the environment
            raise ImportError("SweepResult.to_pandas needs pandas: pip install pandas "
                              "(or 'arrc[sweep]')") from e
        return pd.DataFrame(dict(self.columns))


def run_one(point: SweepPoint) -> tuple:
    """One run of a sweep (the function sent to the workers): the row from ``seed`` on."""
    return point.run()


def _column(values: Sequence[Any]) -> np.ndarray:
    """float, int, bool or str values as such an array; anything else (tuples) as objects."""
    for kind in (bool, int, float, str):
        if all(isinstance(v, kind) for v in values):
            return np.asarray(values)
    if all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values):
        return np.asarray(values, dtype=np.float64)
    out = np.empty(len(values), dtype=object)
    for i, v in enumerate(values):
        out[i] = v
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


def _run_futures(executor: Any, tasks: Iterable[SweepPoint], n: int, bar) -> List[tuple]:
    """Runs ``tasks`` with at most ``_window`` submitted at a time; rows in task order. The
    first error (or Ctrl-C) cancels every pending run."""
    rows: List[Any] = [None] * n
    pending: Dict[cf.Future, int] = {}
    todo = enumerate(tasks)
    try:
        for i, t in itertools.islice(todo, _window(executor)):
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


def _dispatch(executor: Any, tasks: Iterable[SweepPoint], n: int, bar) -> List[tuple]:
    if executor is None:  # our own thread pool: the runs release the GIL
        pool = cf.ThreadPoolExecutor(max_workers=os.cpu_count() or 1)
        try:
            rows = _run_futures(pool, tasks, n, bar)
        except BaseException:
            pool.shutdown(wait=False, cancel_futures=True)
            raise
        pool.shutdown(wait=True)
        return rows
    if isinstance(executor, cf.Executor):
        return _run_futures(executor, tasks, n, bar)
    if hasattr(executor, "get_executor"):  # a distributed.Client
        return _run_futures(executor.get_executor(), tasks, n, bar)
    rows = []
    for row in (getattr(executor, "imap", None) or executor.map)(run_one, tasks):
        rows.append(row)
        if bar is not None:
            bar.update(1)
    return rows


def sweep(scenario: Union[str, "os.PathLike[str]"], controller: Any,
          grid: Optional[Mapping[str, Iterable[Any]]] = None, seeds: Any = None,
          executor: Any = None, *, duration: Optional[float] = None,
          profile: Optional[str] = None, progress: bool = False, **fixed: Any) -> SweepResult:
    """Runs ``controller`` on ``scenario`` for every point of the Cartesian product of ``grid``
    (``{key: [values]}``, keys as for ``simulate``'s overrides; the last key varies fastest)
    and every seed (innermost: a count ``n`` for 0..n-1, a list of distinct seeds, or None for
    the scenario's own), ``fixed`` overrides on every run; returns the table, one row per run
    in that order, whatever ``executor`` ran it: a ``concurrent.futures.Executor``, a Dask
    ``Client`` or a pool with ``imap``/``map``; None: a thread pool of ``os.cpu_count()``
    workers, shut down before returning (an executor passed in is not). ``progress``: a tqdm
    bar. The spec is checked as ``arrc-sim sweep`` checks it, every grid point as a whole,
    before any run (``arrc.ScenarioError`` naming the field). Ctrl-C (or the first failing
    run) cancels the runs not yet started and re-raises. ``controller``: a name, or a Python
    controller (a callable ``f(t, y, v, y_d, v_d, a_d) -> u`` or an object with such a ``step``,
    as ``simulate`` takes), deep-copied for every run; with one, the grid and ``fixed`` keys are
    scenario fields and ``executor=None`` runs the runs in this thread, one after the other."""
    if not (executor is None or isinstance(executor, cf.Executor)
            or any(hasattr(executor, a) for a in ("get_executor", "imap", "map"))):
        raise TypeError("argument `executor` must be a concurrent.futures.Executor, a dask "
                        f"Client or a pool with map/imap, got {type(executor).__name__}")
    plan = SweepPlan(scenario, controller, dict(grid) if isinstance(grid, Mapping) else grid,
                     seeds, duration=duration, profile=profile, fixed=fixed)
    n, keys = len(plan), plan.keys
    bar = _progress_bar(progress, n)
    try:
        if plan.python and executor is None:  # its runs hold the GIL: no pool
            rows = []
            for i in range(n):
                rows.append(run_one(plan.task(i)))
                if bar is not None:
                    bar.update(1)
        else:
            rows = _dispatch(executor, (plan.task(i) for i in range(n)), n, bar)
    finally:
        if bar is not None:
            bar.close()
    columns: Dict[str, np.ndarray] = {"run": np.arange(n, dtype=np.int64)}
    inner = n
    for key, values in zip(keys, plan.values):  # grid order: the first key slowest
        inner //= len(values)
        col = np.repeat(_column(values), inner)
        columns[key] = np.tile(col, n // len(col))
    for j, name in enumerate(plan.columns[1 + len(keys):]):
        columns[name] = _column([row[j] for row in rows])
    columns["seed"] = columns["seed"].astype(np.uint64)
    return SweepResult(columns, scenario=os.fspath(scenario), controller=plan.controller,
                       grid_keys=keys, fixed=fixed)
