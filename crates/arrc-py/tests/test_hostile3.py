"""Hostile input, round three: the Python edges (issue items 8, 9, 11, 12, 14, 18)."""

from __future__ import annotations

import os
import pathlib
import threading

import numpy as np
import pytest

import arrc


def _scenario_file(tmp_path: pathlib.Path) -> pathlib.Path:
    r = arrc.simulate("tracking", "arc", duration=0.05)
    path = tmp_path / "my2.toml"
    path.write_text(r.scenario)
    return path


def test_to_mcap_refuses_to_replace_the_runs_own_scenario(tmp_path):
    path = _scenario_file(tmp_path)
    before = path.read_bytes()
    r = arrc.simulate(str(path), "arc", duration=0.05)
    for target in (str(path), path, tmp_path / "." / "my2.toml"):
        with pytest.raises(arrc.LogError, match="protected"):
            r.to_mcap(target)
        assert path.read_bytes() == before
    r.to_mcap(tmp_path / "ok.mcap")
    assert arrc.read_metadata(tmp_path / "ok.mcap")["arrc"]["controller"] == "arc"


def _blocks(fn, *args) -> BaseException | None:
    """Runs fn(*args) on a thread; fails the test if it is still running after 10 s."""
    result: list = []

    def go():
        try:
            fn(*args)
            result.append(None)
        except BaseException as e:  # noqa: BLE001 - the error is the result
            result.append(e)

    t = threading.Thread(target=go, daemon=True)
    t.start()
    t.join(10)
    if t.is_alive():
        # Unblock it: open the FIFO for writing once, then close.
        fd = os.open(args[0], os.O_WRONLY | os.O_NONBLOCK)
        os.close(fd)
        t.join(5)
        pytest.fail(f"{fn.__name__} blocked on a FIFO")
    return result[0]


@pytest.mark.parametrize("reader", [arrc.read_mcap, arrc.read_metadata])
def test_a_fifo_is_refused_before_it_is_opened(tmp_path, reader):
    fifo = tmp_path / "log.mcap"
    os.mkfifo(fifo)
    e = _blocks(reader, str(fifo))
    assert isinstance(e, arrc.CorruptLogError), repr(e)
    assert "not a regular file" in str(e)


def test_read_mcap_takes_an_output_budget(tmp_path):
    r = arrc.simulate("tracking", "arc", duration=0.1)
    path = tmp_path / "r.mcap"
    r.to_mcap(path)
    assert len(arrc.read_mcap(path)["/loop"]["u"]) == 1000
    with pytest.raises(arrc.CorruptLogError, match="columns would exceed 1000 bytes"):
        arrc.read_mcap(path, max_output_bytes=1000)
    with pytest.raises(ValueError, match="max_output_bytes"):
        arrc.read_mcap(path, max_output_bytes=0)
    with pytest.raises(TypeError, match="max_output_bytes"):
        arrc.read_mcap(path, max_output_bytes="big")


@pytest.mark.parametrize(
    "make, name",
    [
        (lambda: arrc.ARC(k=1e300), "k"),
        (lambda: arrc.ARC(epsilon=1e-300), "epsilon"),
        (lambda: arrc.ARC(ts=1e300), "ts"),
        (lambda: arrc.ARC(period=1e-300), "period"),
        (lambda: arrc.PID(ts=1e-300), "ts"),
        (lambda: arrc.PID(kp=1e300), "kp"),
        (lambda: arrc.DTRC(v_max=1e-300), "v_max"),
        (lambda: arrc.DTRC(nominal_mass=1e-300), "nominal_mass"),
        (lambda: arrc.DTRC(ts=1e-300), "ts"),
    ],
)
def test_absurd_parameters_are_refused_naming_them(make, name):
    with pytest.raises(ValueError, match=f"`{name}`"):
        make()


def test_the_default_dtrc_never_returns_or_keeps_a_1e300_outlier():
    c = arrc.DTRC()
    n = 100
    for k in range(25 * n):
        y = 1e300 if k == 2 * n + 7 else 1e-6 * np.sin(0.1 * k)
        u = c.step(k * 1e-4, y, 0.0, 0.0, 0.0, 0.0)
        assert np.isfinite(u) and abs(u) < 1e3, (k, u)


def test_simulate_with_a_huge_gain_is_refused_not_infinite():
    with pytest.raises(arrc.ParameterError, match="`k`"):
        arrc.simulate("tracking", "arc", duration=0.05, k=1e300)


def test_too_many_q_taps_name_q_and_the_count():
    with pytest.raises(ValueError) as e:
        arrc.ARRC(q=[1.0] * 100001)
    assert "`q` has 100001 taps" in str(e.value), str(e.value)
    assert "invalid length" not in str(e.value)


@pytest.mark.parametrize("make", [arrc.Plant, arrc.Sensors, lambda s: arrc.simulate(s, "arc")])
def test_a_non_utf8_scenario_path_names_the_argument(make):
    name = b"\xff-no-such.toml".decode("utf-8", "surrogateescape")
    with pytest.raises(ValueError) as e:
        make(name)
    assert "argument `scenario`" in str(e.value), str(e.value)
    assert not isinstance(e.value, UnicodeError)


_OOM_CHILD = """
import resource, sys
import arrc

def vm_bytes():
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmSize"):
                return int(line.split()[1]) * 1024

path = sys.argv[1]
# Address space for 20 MB more than now: the log's columns need about 48 MB.
limit = vm_bytes() + 20_000_000
_, hard = resource.getrlimit(resource.RLIMIT_AS)
resource.setrlimit(resource.RLIMIT_AS, (limit, hard))
try:
    arrc.read_mcap(path)
    print("read")
except MemoryError as e:
    print("MemoryError:", e)
except BaseException as e:
    print("other:", type(e).__name__, e)
resource.setrlimit(resource.RLIMIT_AS, (hard, hard))
print("alive", len(arrc.read_mcap(path)["/loop"]))
"""


@pytest.mark.skipif(not os.path.exists("/proc/self/status"), reason="needs Linux's /proc")
def test_read_mcap_out_of_memory_is_a_memory_error_and_the_interpreter_goes_on(tmp_path):
    """Item 9: an allocation that fails inside read_mcap (the address space capped below what
    the columns need) is a MemoryError naming the log, not a ValueError, and not an abort."""
    import subprocess
    import sys

    path = tmp_path / "big.mcap"
    arrc.simulate("tracking", "arc", duration=30.0).to_mcap(path)
    out = subprocess.run(
        [sys.executable, "-c", _OOM_CHILD, str(path)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert out.returncode == 0, out.stderr
    lines = out.stdout.splitlines()
    assert lines[0].startswith("MemoryError:") and "out of memory" in lines[0], out.stdout
    assert str(path) in lines[0]
    assert lines[1].startswith("alive"), out.stdout
