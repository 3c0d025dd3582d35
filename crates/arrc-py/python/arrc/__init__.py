"""arrc: adaptive robust repetitive controllers (Xu & Yao) and a linear-motor simulator.

The numbers all come from Rust (the crates arrc-core and arrc-sim, through the extension
module ``arrc._arrc``); this package only re-exports them.

* ``ARC``, ``ARRC``, ``DTRC``: the paper's controllers, built from keyword parameters whose
  defaults are the paper's, stepped sample by sample (``step``, ``step_parts``) or over whole
  numpy arrays (``step_array``).
* ``simulate(scenario, controller, *, seed=None, duration=None, profile=None, **overrides)``: one
  run of the simulator (the same samples as ``arrc-sim run``), numpy arrays out.
* ``read_mcap(path)`` / ``read_metadata(path)``: any MCAP file with JSON channels as numpy
  arrays (the logs this project writes, and others).
* ``python -m arrc.figures OUT_DIR``: the paper's Figs 2-8 (needs ``pip install 'arrc[plot]'``).
"""

from ._arrc import (
    ARC,
    ARRC,
    CONTROLLERS,
    DTRC,
    SimResult,
    __version__,
    presets,
    read_mcap,
    read_metadata,
    simulate,
)

__all__ = [
    "ARC",
    "ARRC",
    "CONTROLLERS",
    "DTRC",
    "SimResult",
    "__version__",
    "presets",
    "read_mcap",
    "read_metadata",
    "simulate",
]
