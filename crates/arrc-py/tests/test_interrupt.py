"""Ctrl-C in long calls: KeyboardInterrupt within a fraction of a second, never a
PanicException (e.g. numpy's C API imported inside a GIL-released call)."""

from __future__ import annotations

import signal
import subprocess
import sys
import time

import pytest

CHILD = r"""
import sys, time
import numpy as np
import arrc
what = sys.argv[1]
print("start", flush=True)
t0 = None
try:
    if what == "simulate":
        arrc.simulate("tracking", "arc", duration=3000.0, keep_every=1000)
    else:
        n = 50_000_000
        z = np.zeros(n)
        arrc.ARC().step_array(z, z, z, z, z, z)
    print("finished", flush=True)
except KeyboardInterrupt:
    print("interrupted", time.monotonic(), flush=True)
"""


@pytest.mark.parametrize("what", ["simulate", "step_array"])
def test_ctrl_c_raises_keyboard_interrupt_quickly(what) -> None:
    proc = subprocess.Popen([sys.executable, "-c", CHILD, what], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    assert proc.stdout is not None
    assert proc.stdout.readline().strip() == "start"
    time.sleep(1.0)
    sent = time.monotonic()
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=60)
    lines = out.split()
    assert "PanicException" not in err and "panicked" not in err, err
    assert lines[:1] == ["interrupted"], (out, err)
    assert float(lines[1]) - sent < 0.5, float(lines[1]) - sent
