"""Controller state you can hold: copy, deepcopy, pickle (parameters and memory; a restored
controller continues exactly), get_state/set_state, an output that changes nothing, and the
edges of issue 22: a huge broadcast array and a controller shared by threads."""

from __future__ import annotations

import copy
import pickle
import threading

import numpy as np
import pytest

import arrc

CLASSES = [arrc.ARC, arrc.ARRC, arrc.DTRC, arrc.PID, arrc.FirstOrderARC, arrc.FirstOrderARRC]


def inputs(n: int, seed: int = 1) -> list[np.ndarray]:
    """Six input arrays of a plausible tracking run with measurement wobble."""
    rng = np.random.default_rng(seed)
    t = np.arange(n) * 1e-4
    y_d = 0.05 * (1 - np.cos(2 * np.pi * t))
    v_d = 0.05 * 2 * np.pi * np.sin(2 * np.pi * t)
    a_d = 0.05 * (2 * np.pi) ** 2 * np.cos(2 * np.pi * t)
    y = y_d + 1e-4 * rng.standard_normal(n)
    v = v_d + 1e-3 * rng.standard_normal(n)
    return [t, y, v, y_d, v_d, a_d]


def run(c, cols, lo, hi) -> np.ndarray:
    return np.array([c.step(*(float(a[k]) for a in cols)) for k in range(lo, hi)])


@pytest.mark.parametrize("cls", CLASSES, ids=lambda c: c.__name__)
@pytest.mark.parametrize("how", ["pickle", "copy", "deepcopy"])
def test_restored_mid_run_continues_exactly(cls, how) -> None:
    # Short periods so that the repetitive memories wrap during the test.
    kw = {"period_samples": 500} if "period_samples" in cls.loop_defaults() else {}
    c = cls(**kw)
    cols = inputs(3000)
    run(c, cols, 0, 1700)  # mid-period, memories and estimates far from their start
    if how == "pickle":
        d = pickle.loads(pickle.dumps(c))
    elif how == "copy":
        d = copy.copy(c)
    else:
        d = copy.deepcopy(c)
    assert type(d) is cls and d is not c
    assert d.params == c.params
    np.testing.assert_array_equal(d.estimate, c.estimate)
    np.testing.assert_array_equal(d.memory, c.memory)
    a, b = run(c, cols, 1700, 3000), run(d, cols, 1700, 3000)
    assert np.array_equal(a, b), f"{cls.__name__}: restored controller diverged"
    # and they are independent
    c.step(0.3, 0.01, 0.0, 0.0, 0.0, 0.0)
    assert not np.array_equal(c.get_state(), d.get_state()) or cls is arrc.PID


def test_pickle_in_a_fresh_process_equals(tmp_path) -> None:
    import subprocess
    import sys

    c = arrc.ARRC(period_samples=400)
    cols = inputs(1200)
    run(c, cols, 0, 900)
    (tmp_path / "c.pkl").write_bytes(pickle.dumps(c))
    np.save(tmp_path / "cols.npy", np.array(cols))
    code = (
        "import pickle, numpy as np; c = pickle.load(open('c.pkl','rb')); cols = np.load('cols.npy');"
        "np.save('out.npy', np.array([c.step(*map(float, cols[:, k])) for k in range(900, 1200)]))"
    )
    subprocess.run([sys.executable, "-c", code], cwd=tmp_path, check=True)
    np.testing.assert_array_equal(np.load(tmp_path / "out.npy"), run(c, cols, 900, 1200))


@pytest.mark.parametrize("cls", CLASSES, ids=lambda c: c.__name__)
def test_output_changes_nothing(cls) -> None:
    c = cls()
    cols = inputs(400)
    run(c, cols, 0, 300)
    before = c.get_state().copy()
    args = [float(a[300]) for a in cols]
    peeks = [c.output(*args) for _ in range(6)]
    np.testing.assert_array_equal(c.get_state(), before)
    assert c.step(*args) == peeks[0] and len(set(peeks)) == 1


def test_set_state_is_checked() -> None:
    c = arrc.ARRC(period_samples=100)
    s = c.get_state()
    with pytest.raises(ValueError, match="too few"):
        c.set_state(s[:-1])
    with pytest.raises(ValueError, match="values"):
        c.set_state(np.append(s, 0.0))
    bad = s.copy()
    bad[len(c.memory)] = 1e9  # the slot index (after the slots), beyond them
    with pytest.raises(ValueError, match="index"):
        c.set_state(bad)
    np.testing.assert_array_equal(c.get_state(), s)  # unchanged by a refused restore
    with pytest.raises(TypeError):
        c.__setstate__("junk")


def test_step_array_of_a_huge_broadcast_is_an_error_not_an_abort() -> None:
    # issue 22 item 7: a view claiming 2**33 samples (8 bytes of memory) aborted the interpreter.
    z = np.broadcast_to(0.0, (2**33,))
    c = arrc.ARC()
    # Refused by its length before anything is copied (not a MemoryError after trying).
    with pytest.raises(ValueError, match="at most"):
        c.step_array(z, z, z, z, z, z)
    # The controller is untouched and still works.
    assert c.step(0.0, 0.0, 0.0, 0.0, 0.0, 0.0) == arrc.ARC().step(0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    p = arrc.Plant("tracking")
    with pytest.raises(ValueError, match="at most"):
        p.step_array(z)


def test_a_controller_shared_by_threads_runs_one_call_at_a_time() -> None:
    # issue 22 item 10: two threads using one controller raised "RuntimeError: Already borrowed".
    c = arrc.ARRC(period_samples=1000)
    ref = copy.deepcopy(c)
    cols = inputs(100_000)
    errors: list[BaseException] = []

    def work() -> None:
        try:
            c.step_array(*cols)
        except BaseException as e:  # noqa: BLE001 - the test reports any
            errors.append(e)

    threads = [threading.Thread(target=work) for _ in range(3)]
    for t in threads:
        t.start()
    while any(t.is_alive() for t in threads):
        c.estimate, c.memory  # reads from this thread meanwhile wait their turn too
    for t in threads:
        t.join()
    assert errors == []
    # Each call ran whole, one after the other: the state is that of three serial calls.
    for _ in range(3):
        ref.step_array(*cols)
    np.testing.assert_array_equal(c.get_state(), ref.get_state())
