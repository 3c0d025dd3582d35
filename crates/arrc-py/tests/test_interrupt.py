"""Ctrl-C in long calls: KeyboardInterrupt within a fraction of a second, never a
PanicException (e.g. numpy's C API imported inside a GIL-released call)."""

from __future__ import annotations

import os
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
z = np.zeros(2_000_000)  # one ARRC step_array of these: about 0.3 s on a quiet machine
c = arrc.ARRC()
t0 = time.monotonic()
c.step_array(z, z, z, z, z, z)
one = time.monotonic() - t0
print("start", flush=True)
try:
    if what == "simulate":
        arrc.simulate("tracking", "arc", duration=3000.0, keep_every=1000)
    else:
        while True:
            c.step_array(z, z, z, z, z, z)
    print("finished", flush=True)
except KeyboardInterrupt:
    print("interrupted", time.monotonic(), one, flush=True)
"""


def quick(one: float) -> float:
    """The bound of the delay between SIGINT and KeyboardInterrupt in a loop of calls that
    each take `one` s: a quarter of a call (so that an interrupt seen only between calls fails
    it three times in four), and no less than 0.15 s (the machine's scheduling); a loaded
    machine makes the calls, and so the bound, longer."""
    return min(one, max(0.15, one / 4))


# simulate: within 0.5 s; step_array: within `quick` of one call's duration.
@pytest.mark.parametrize("what, bound", [("simulate", 0.5), ("step_array", None)])
def test_ctrl_c_raises_keyboard_interrupt_quickly(what, bound) -> None:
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
    at, one = float(lines[1]), float(lines[2])
    bound = bound if bound is not None else quick(one)
    assert at - sent < bound, (at - sent, one)


def test_no_panic_when_interrupted_at_import() -> None:
    """SIGINT pending while the first numpy array is made (module import time)."""
    code = ("import os, signal\n"
            "signal.signal(signal.SIGINT, signal.default_int_handler)\n"
            "try:\n"
            "    os.kill(os.getpid(), signal.SIGINT)\n"
            "    import arrc\n"
            "except KeyboardInterrupt:\n"
            "    pass\n"
            "import arrc\n"
            "print(arrc.simulate('tracking', 'arc', duration=0.01).u.shape)\n")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert "PanicException" not in proc.stderr and "panicked" not in proc.stderr, proc.stderr
    assert proc.stdout.strip() == "(100,)", (proc.stdout, proc.stderr)


READER = r"""
import os, sys, tempfile, time
import arrc
what = sys.argv[1]
path = os.path.join(tempfile.mkdtemp(), "long.mcap")
arrc.simulate("tracking", "arc", duration=60.0).to_mcap(path)  # 600 000 messages, ~47 MB
data = open(path, "rb").read()
def threads():
    return len(os.listdir("/proc/self/task"))
def read():
    if what == "bytes":
        arrc.read_mcap(data)
    elif what == "file":
        with open(path, "rb") as f:
            arrc.read_mcap(f)
    else:
        arrc.read_mcap(path)
t0 = time.monotonic()
read()
one = time.monotonic() - t0
before = threads()
print("start", flush=True)
try:
    while True:
        read()
except KeyboardInterrupt:
    t = time.monotonic()
    print("interrupted", t, one, before, threads(), flush=True)
"""


@pytest.mark.skipif(not os.path.isdir("/proc/self/task"), reason="counts threads in /proc")
@pytest.mark.parametrize("what", ["path", "bytes", "file"])
def test_ctrl_c_stops_read_mcap_and_leaves_no_thread(what) -> None:
    """read_mcap in a loop (a path, bytes, a file object): SIGINT raises KeyboardInterrupt
    within `quick` of one read's duration, and the process has as many threads right after
    as before the reads (the reader runs on the caller's thread: nothing is left running)."""
    proc = subprocess.Popen([sys.executable, "-c", READER, what], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    assert proc.stdout is not None
    assert proc.stdout.readline().strip() == "start"
    time.sleep(1.0)
    sent = time.monotonic()
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=60)
    assert "PanicException" not in err and "panicked" not in err, err
    words = out.split()
    assert words[:1] == ["interrupted"], (out, err)
    at, one, before, after = float(words[1]), float(words[2]), int(words[3]), int(words[4])
    assert at - sent < quick(one), (at - sent, one)
    assert after == before, (before, after)
