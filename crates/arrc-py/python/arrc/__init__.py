"""arrc: adaptive robust repetitive controllers (Xu & Yao) and a linear-motor simulator.

The numbers all come from Rust (the crates arrc-core and arrc-sim, through the extension
module ``arrc._arrc``); this package only re-exports them.

* ``ARC``, ``ARRC``, ``DTRC``, ``PID``, ``FirstOrderARC``, ``FirstOrderARRC``: the controllers,
  built from keywords that are the fields of their arrc-core parameter structs (``defaults()``:
  the paper's values) and a few loop arguments (``loop_defaults()``), stepped sample by sample
  (``step``, ``step_parts``) or over whole numpy arrays (``step_array``).
* ``simulate(scenario, controller, *, seed=None, duration=None, profile=None, keep_every=1,
  **overrides)``: one
  run of the simulator (the same samples as ``arrc-sim run``), numpy arrays out.
* ``Plant(scenario)``, ``Sensors(scenario)``: the simulator's stage and sensors stepped from
  Python (``simulate``'s loop written out); ``simulate(scenario, my_controller)`` runs your own
  callable; ``arrc.control`` (needs python-control) makes both python-control systems.
* Controllers support ``copy``, ``deepcopy``, ``pickle``, ``get_state``/``set_state`` and
  ``output`` (u without changing the state).
* ``design(scenario, controller="arc", *, l1=None, payload_max_kg=None, payload_sweep=None,
  **overrides)``: the bounds (47) of the scenario's stage, the smallest gains of (50) and the
  verdict on the scenario's own gains, as a dict (``arrc-sim design``; docs/design.md).
* ``read_mcap(path)`` / ``read_metadata(path)``: MCAP logs (a path, bytes or a binary file
  object; the logs this project writes, protobuf or JSON channels of others) as numpy
  arrays, by the project's reader (the crate arrc-mcap).
* ``sweep(scenario, controller, grid=None, seeds=None, executor=None, *, duration=None,
  profile=None, progress=False, **fixed)``: one run per grid point and seed, planned by the
  planner of ``arrc-sim sweep``, on any ``concurrent.futures`` executor (threads by default,
  processes, Dask) or pool, a ``SweepResult`` table out (``arrc.sweep`` module).
* ``ArrcError`` (a ``ValueError``) and its ``ParameterError``, ``ScenarioError``, ``LogError``
  (also an ``OSError``) and ``CorruptLogError``: what arrc refuses (``arrc.errors``).
* ``python -m arrc.figures OUT_DIR``: the paper's Figs 2-8 (needs ``pip install 'arrc[plot]'``).
"""

from ._arrc import (
    ARC,
    ARRC,
    CONTROLLERS,
    DTRC,
    PID,
    Controller,
    FirstOrderARC,
    FirstOrderARRC,
    Plant,
    Sensors,
    SimResult,
    __version__,
    design,
    presets,
    read_mcap,
    read_metadata,
    simulate,
    xy_presets,
)
from .errors import ArrcError, CorruptLogError, LogError, ParameterError, ScenarioError
from .sweep import SweepResult, sweep

__all__ = [
    "ArrcError",
    "CorruptLogError",
    "LogError",
    "ParameterError",
    "ScenarioError",
    "ARC",
    "ARRC",
    "CONTROLLERS",
    "DTRC",
    "PID",
    "Controller",
    "FirstOrderARC",
    "FirstOrderARRC",
    "Plant",
    "Sensors",
    "SimResult",
    "__version__",
    "design",
    "presets",
    "read_mcap",
    "read_metadata",
    "simulate",
    "sweep",
    "xy_presets",
    "SweepResult",
]
