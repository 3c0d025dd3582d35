"""Controller classes: defaults, parameters, stepping, estimates, errors."""

from __future__ import annotations

import math

import numpy as np
import pytest

import arrc

N = 2000
TS = 1e-4


def signals(n: int = N, amplitude: float = 0.05):
    """A cosine reference and a 'measurement' lagging it, as 1-D float64 arrays."""
    t = np.arange(n) * TS
    w = 2 * math.pi
    y_d = amplitude * (1 - np.cos(w * t))
    v_d = amplitude * w * np.sin(w * t)
    a_d = amplitude * w * w * np.cos(w * t)
    y = y_d + 1e-6 * np.sin(50 * t)
    v = v_d + 1e-4 * np.cos(50 * t)
    return t, y, v, y_d, v_d, a_d


CLASSES = [arrc.ARC, arrc.ARRC, arrc.DTRC]


def test_arc_defaults_are_the_papers() -> None:
    p = arrc.ARC().params
    assert (p["l1"], p["k"], p["k_e"], p["k_a"], p["epsilon"], p["d_max"]) == (
        400.0, 25.0, 25.0, 25.0, 500.0, 1.0)
    assert p["theta_min"] == [-2.0, -2.0, -2.0, 0.0]
    assert p["theta_max"] == [2.0, 2.0, 2.0, 0.15]
    assert p["theta_hat0"] == [0.0, 0.0, 0.0, 0.1]
    assert p["gamma"] == [1000.0, 1000.0, 1000.0, 0.0]
    assert p["h"] is None and p["ts"] == 1e-4
    assert p["omega"] == 2 * math.pi and p["sign"] == "smooth" and p["sign_velocity"] == "desired"
    np.testing.assert_array_equal(arrc.ARC().theta_hat, [0, 0, 0, 0.1])


def test_arrc_defaults_are_the_papers() -> None:
    c = arrc.ARRC()
    p = c.params
    assert (p["l1"], p["k"], p["k_e"], p["k_a"], p["epsilon"], p["gamma"]) == (
        200.0, 20.0, 20.0, 20.0, 1.0, 50.0)
    assert (p["phi_min"], p["phi_max"], p["phi_hat0"], p["d_max"]) == (-2.0, 2.0, 0.0, 1.0)
    assert (p["decimation"], p["period_samples"]) == (4, 10000)
    assert c.memory.shape == (2500,) and not c.memory.any()
    assert arrc.ARRC(decimation=1).memory.shape == (10000,)


def test_dtrc_defaults_are_the_papers() -> None:
    p = arrc.DTRC().params
    assert p["a"] == [1.0, -1.96, 0.9608] and p["b"] == [0.0151, -0.01431]
    assert p["q"] == [0.25, 0.5, 0.25] and p["k_r"] == 1.0 and p["n"] == 100
    # The matched PD design (arrc-core docs: kp ≈ 2040, kd ≈ 9.9, kd_ref ≈ 3.8).
    assert p["kp"] == pytest.approx(2040, rel=1e-3)
    assert p["kd"] == pytest.approx(9.9, rel=1e-2)
    assert p["kd_ref"] == pytest.approx(3.8, rel=1e-2)
    assert arrc.DTRC().history.shape == (100,)
    q = arrc.DTRC(kp=1000.0, kd=5.0, kd_ref=1.0).params
    assert (q["kp"], q["kd"], q["kd_ref"]) == (1000.0, 5.0, 1.0)


@pytest.mark.parametrize("cls", CLASSES)
def test_params_round_trip_and_repr(cls) -> None:
    c = cls()
    again = cls(**c.params)
    assert again.params == c.params
    r = repr(c)
    assert r.startswith(cls.__name__ + "(")
    key = {"ARC": "epsilon=500.0", "ARRC": "decimation=4", "DTRC": "n=100"}[cls.__name__]
    assert key in r


@pytest.mark.parametrize("cls", CLASSES)
def test_step_parts_and_step_array_agree_with_step(cls) -> None:
    sig = signals()
    a, b, c = cls(), cls(), cls()
    us = [a.step(*(float(s[k]) for s in sig)) for k in range(N)]
    parts = [b.step_parts(*(float(s[k]) for s in sig)) for k in range(N)]
    out = c.step_array(*sig)
    np.testing.assert_array_equal(out["u"], us)
    np.testing.assert_array_equal(out["u"], [p["u"] for p in parts])
    assert out["u"].dtype == np.float64 and out["u"].shape == (N,)
    assert out["held"].dtype == np.bool_ and not out["held"].any()
    if cls is not arrc.DTRC:
        for key in ("u_a", "u_s1", "u_s2", "xi"):
            np.testing.assert_array_equal(out[key], [p[key] for p in parts])
        np.testing.assert_allclose(out["u"], out["u_a"] + out["u_s1"] + out["u_s2"], rtol=1e-12, atol=1e-15)
    else:
        for key in ("u_r", "u_p", "u_i", "u_d"):
            np.testing.assert_array_equal(out[key], [p[key] for p in parts])
        np.testing.assert_allclose(out["u"], out["u_p"] + out["u_i"] + out["u_d"], rtol=1e-12, atol=1e-15)


def test_step_array_accepts_lists_and_ints_and_empty() -> None:
    sig = signals(10)
    ref = arrc.ARC().step_array(*sig)["u"]
    lists = arrc.ARC().step_array(*(s.tolist() for s in sig))["u"]
    np.testing.assert_array_equal(ref, lists)
    ints = arrc.ARC().step_array(*(np.zeros(3, dtype=np.int64) for _ in range(6)))
    assert ints["u"].shape == (3,)
    strided = arrc.ARC().step_array(*(np.repeat(s, 2)[::2] for s in sig))["u"]
    np.testing.assert_array_equal(ref, strided)
    empty = arrc.ARC().step_array(*(np.zeros(0) for _ in range(6)))
    assert empty["u"].shape == (0,) and empty["theta_hat"].shape == (0, 4)


def test_arc_estimates_adapt_within_bounds_and_reset() -> None:
    arc = arrc.ARC()
    out = arc.step_array(*signals(5000))
    th = out["theta_hat"]
    assert th.shape == (5000, 4)
    np.testing.assert_array_equal(th[-1], arc.theta_hat)
    p = arc.params
    assert (th >= np.array(p["theta_min"])).all() and (th <= np.array(p["theta_max"])).all()
    assert not np.array_equal(arc.theta_hat, [0, 0, 0, 0.1])
    assert (th[:, 3] == 0.1).all()  # Γ4 = 0: the Coulomb amplitude is not adapted
    arc.theta_hat[0] = 99.0  # a copy: the controller is not changed
    assert arc.theta_hat[0] != 99.0
    arc.reset()
    np.testing.assert_array_equal(arc.theta_hat, [0, 0, 0, 0.1])
    again = arc.step_array(*signals(5000))
    np.testing.assert_array_equal(again["u"], out["u"])


def test_arc_regressor() -> None:
    arc = arrc.ARC(omega=2.0, sign="exact", sign_velocity="measured")
    np.testing.assert_allclose(arc.regressor(0.5, v=-1.0), [1, math.cos(1.0), math.sin(1.0), 1.0])
    smooth = arrc.ARC(sign_velocity_scale=1e-3)
    np.testing.assert_allclose(smooth.regressor(0.0, v_d=1e-3)[3], -math.tanh(1.0))


def test_arrc_memory_learns_and_resets() -> None:
    c = arrc.ARRC(decimation=2, period_samples=1000)
    assert c.memory.shape == (500,)
    out = c.step_array(*signals(1500))
    np.testing.assert_array_equal(out["phi_hat"], -out["u_a"])
    assert c.memory.any() and c.index == (1500 // 2) % 500
    assert (np.abs(c.memory) <= 2.0).all()
    c.reset()
    assert not c.memory.any() and c.index == 0


def test_dtrc_history_and_reset() -> None:
    d = arrc.DTRC(n=50)
    out = d.step_array(*signals(300))
    assert d.u_r == out["u_r"][-1]
    assert d.history.shape == (50,) and d.history.any()
    d.reset()
    assert not d.history.any() and d.u_r == 0.0


@pytest.mark.parametrize("cls", CLASSES)
def test_non_finite_input_is_held(cls) -> None:
    c = cls()
    parts = c.step_parts(0.0, math.nan, 0.0, 0.0, 0.0, 0.0)
    assert parts["held"] is True and parts["u"] == 0.0
    out = c.step_array([0.0, 1e-4], [math.inf, 0.0], [0.0, 0.0], [0.0, 1e-5], [0.0, 0.0], [0.0, 0.0])
    assert out["held"].tolist() == [True, False]


@pytest.mark.parametrize(
    "make, exc, words",
    [
        (lambda: arrc.ARC(k=-1), ValueError, ["`k`", "> 0"]),
        (lambda: arrc.ARC(epsilon=math.nan), ValueError, ["`epsilon`", "finite"]),
        (lambda: arrc.ARC(theta_min=[1, 2]), ValueError, ["theta_min", "4 elements"]),
        (lambda: arrc.ARC(theta_min=[3, -2, -2, 0]), ValueError, ["theta_min"]),
        (lambda: arrc.ARC(theta_hat0=[0, 0, 0, 1.0]), ValueError, ["theta_hat0", "bounds"]),
        (lambda: arrc.ARC(gamma=[1, 1, 1, -1]), ValueError, ["gamma", ">= 0"]),
        (lambda: arrc.ARC(gamma="abcd"), TypeError, ["gamma"]),
        (lambda: arrc.ARC(k="x"), TypeError, ["`k`", "real number"]),
        (lambda: arrc.ARC(omega=0.0), ValueError, ["omega"]),
        (lambda: arrc.ARC(sign="fuzzy"), ValueError, ["sign", "'smooth'", "'exact'"]),
        (lambda: arrc.ARC(sign=3), TypeError, ["sign", "str"]),
        (lambda: arrc.ARC(sign_velocity="x"), ValueError, ["sign_velocity", "'desired'"]),
        (lambda: arrc.ARC(sign_velocity_scale=-1.0), ValueError, ["sign_velocity_scale"]),
        (lambda: arrc.ARC(nonsense=1), TypeError, ["nonsense"]),
        (lambda: arrc.ARRC(decimation=3), ValueError, ["period_samples", "multiple", "decimation"]),
        (lambda: arrc.ARRC(decimation=0), ValueError, ["decimation", ">= 1"]),
        (lambda: arrc.ARRC(decimation=2.5), TypeError, ["decimation", "int"]),
        (lambda: arrc.ARRC(period_samples=-4), ValueError, ["period_samples"]),
        (lambda: arrc.ARRC(phi_min=3.0), ValueError, ["phi_min"]),
        (lambda: arrc.ARRC(gamma=0.0), ValueError, ["gamma", "> 0"]),
        (lambda: arrc.DTRC(n=2), ValueError, ["`n`", "3"]),
        (lambda: arrc.DTRC(n=2**62), ValueError, ["`n`", "at most"]),
        (lambda: arrc.ARRC(period_samples=2**62), ValueError, ["period_samples", "at most"]),
        (lambda: arrc.DTRC(b=[0.01, 0.02]), ValueError, ["`b`"]),
        (lambda: arrc.DTRC(a=[1, 2]), ValueError, ["`a`", "3 elements"]),
        (lambda: arrc.DTRC(mass=-1.0), ValueError, ["mass"]),
        (lambda: arrc.DTRC(k_r=0.0), ValueError, ["k_r"]),
    ],
)
def test_bad_parameters(make, exc, words) -> None:
    with pytest.raises(exc) as info:
        make()
    for w in words:
        assert w in str(info.value), (w, str(info.value))


def test_bad_step_arguments() -> None:
    c = arrc.ARC()
    with pytest.raises(TypeError, match="`y`"):
        c.step(0.0, "x", 0.0, 0.0, 0.0, 0.0)
    with pytest.raises(TypeError, match="`a_d`"):
        c.step_parts(0.0, 0.0, 0.0, 0.0, 0.0, None)
    sig = list(signals(5))
    with pytest.raises(ValueError, match="equal lengths.*y has 4"):
        c.step_array(sig[0], sig[1][:4], *sig[2:])
    with pytest.raises(ValueError, match="`v` must be 1-D"):
        c.step_array(sig[0], sig[1], np.zeros((5, 1)), *sig[3:])
    with pytest.raises(TypeError, match="`t` must be a 1-D"):
        c.step_array(1.0, *sig[1:])
    with pytest.raises(TypeError, match="`y_d`.*dtype"):
        c.step_array(*sig[:3], np.array(["a"] * 5), *sig[4:])
    with pytest.raises(TypeError, match="`y_d`.*dtype"):
        c.step_array(*sig[:3], sig[3].astype(complex), *sig[4:])
    with pytest.raises(TypeError, match="`t`"):
        c.step_array(["a", "b", "c", "d", "e"], *sig[1:])
    with pytest.raises(TypeError, match="`t`"):
        c.step_array({"a": 1}, *sig[1:])
    # Nothing was stepped by the refused calls.
    np.testing.assert_array_equal(c.theta_hat, [0, 0, 0, 0.1])


def test_signatures_show_the_defaults() -> None:
    import inspect

    sig = inspect.signature(arrc.ARC)
    assert sig.parameters["epsilon"].default == 500.0
    assert sig.parameters["sign"].default == "smooth"
    assert inspect.signature(arrc.ARRC).parameters["decimation"].default == 4
    assert inspect.signature(arrc.DTRC).parameters["n"].default == 100
    assert all(p.kind is inspect.Parameter.KEYWORD_ONLY for p in sig.parameters.values())


def test_step_array_releases_the_gil() -> None:
    import threading
    import time

    sig = signals(300_000)
    ticks = 0
    stop = threading.Event()

    def count() -> None:
        nonlocal ticks
        while not stop.is_set():
            ticks += 1
            time.sleep(0.001)

    th = threading.Thread(target=count)
    th.start()
    try:
        time.sleep(0.01)
        before = ticks
        start = time.perf_counter()
        arrc.ARRC().step_array(*sig)
        elapsed = time.perf_counter() - start
        during = ticks - before
    finally:
        stop.set()
        th.join()
    assert during >= min(3, int(elapsed / 0.004)), (during, elapsed)
