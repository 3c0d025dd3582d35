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


CLASSES = [arrc.ARC, arrc.ARRC, arrc.DTRC, arrc.PID, arrc.FirstOrderARC, arrc.FirstOrderARRC]
# The terms whose sum is u, per class.
SUM_OF = {"ARC": ("u_a", "u_s1", "u_s2"), "ARRC": ("u_a", "u_s1", "u_s2"),
          "DTRC": ("u_p", "u_i", "u_d"), "PID": ("u_p", "u_i", "u_d"),
          "FirstOrderARC": ("u_a", "u_s1", "u_s2"), "FirstOrderARRC": ("u_a", "u_s1", "u_s2")}


def test_arc_defaults_are_the_papers() -> None:
    p = arrc.ARC.defaults()
    assert (p["l1"], p["k"], p["k_e"], p["k_a"], p["epsilon"], p["d_max"]) == (
        400.0, 25.0, 25.0, 25.0, 500.0, 1.0)
    assert p["theta_min"] == [-2.0, -2.0, -2.0, 0.0]
    assert p["theta_max"] == [2.0, 2.0, 2.0, 0.15]
    assert p["theta_hat0"] == [0.0, 0.0, 0.0, 0.1]
    assert p["gamma"] == [1000.0, 1000.0, 1000.0, 0.0]
    assert p["h"] is None and p["omega"] is None
    assert p["sign"] == "smooth" and p["sign_velocity"] == "desired"
    assert arrc.ARC.loop_defaults() == {"ts": 1e-4, "period": 1.0}
    assert arrc.ARC().params == {**p, "ts": 1e-4, "period": 1.0}
    np.testing.assert_array_equal(arrc.ARC().theta_hat, [0, 0, 0, 0.1])
    np.testing.assert_array_equal(arrc.ARC().estimate, [0, 0, 0, 0.1])


def test_arrc_defaults_are_the_papers() -> None:
    c = arrc.ARRC()
    p = c.params
    assert (p["l1"], p["k"], p["k_e"], p["k_a"], p["epsilon"], p["gamma"]) == (
        200.0, 20.0, 20.0, 20.0, 1.0, 50.0)
    assert (p["phi_min"], p["phi_max"], p["phi_hat0"], p["d_max"]) == (-2.0, 2.0, 0.0, 1.0)
    assert (p["decimation"], p["period_samples"]) == (4, 10000)
    assert c.memory.shape == (2500,) and not c.memory.any()
    assert arrc.ARRC(decimation=1).memory.shape == (10000,)
    assert c.phi_hat.shape == (1,) and c.signals == ("u", "u_a", "u_s1", "u_s2", "xi", "phi_hat")


def test_dtrc_defaults_are_the_papers() -> None:
    d = arrc.DTRC.defaults()
    assert d["a"] == [1.0, -1.96, 0.9608] and d["b"] == [0.0151, -0.01431]
    assert d["q"] == [0.25, 0.5, 0.25] and d["k_r"] == 1.0 and d["n"] is None
    assert d["kp"] is None and d["kd"] is None  # None: matched to B/A on the nominal plant
    assert arrc.DTRC.loop_defaults() == {"ts": 1e-4, "period_samples": 100,
                                         "nominal_mass": 0.025, "nominal_damping": 0.1}
    assert arrc.DTRC().memory.shape == (100,)
    assert arrc.DTRC(n=50).memory.shape == (50,)
    assert arrc.DTRC(period_samples=70).memory.shape == (70,)
    assert arrc.DTRC().signals == ("u", "u_r", "u_p", "u_i", "u_d")
    assert arrc.DTRC().estimate.shape == (0,)
    # The PID baseline's defaults are the matched PD design (kp ≈ 2040, kd ≈ 9.9, kd_ref ≈ 3.8).
    p = arrc.PID.defaults()
    assert p["kp"] == pytest.approx(2040, rel=1e-3)
    assert p["kd"] == pytest.approx(9.9, rel=1e-2)
    assert p["kd_ref"] == pytest.approx(3.8, rel=1e-2)
    assert arrc.PID().signals == ("u", "u_p", "u_i", "u_d")


def test_first_order_forms() -> None:
    fa = arrc.FirstOrderARC()
    assert fa.signals == ("u", "u_a", "u_s1", "u_s2", "z", "theta_hat")
    assert fa.theta_hat.shape == (2 * arrc.FirstOrderARC.defaults()["harmonics"] + 1,)
    n = 11
    five = arrc.FirstOrderARC(harmonics=5, gamma=[1.0] * n, theta_min=[-1.0] * n,
                              theta_max=[1.0] * n, theta_hat0=[0.5] * n)
    np.testing.assert_array_equal(five.theta_hat, [0.5] * n)  # every element of θ̂(0) honoured
    fr = arrc.FirstOrderARRC(period_samples=1000)
    assert fr.signals == ("u", "u_a", "u_s1", "u_s2", "z", "phi_hat")
    assert fr.memory.shape == (1000,)


@pytest.mark.parametrize("cls", CLASSES)
def test_params_round_trip_and_repr(cls) -> None:
    c = cls()
    again = cls(**c.params)
    assert again.params == c.params
    r = repr(c)
    assert r.startswith(cls.__name__ + "(")
    for k in cls.defaults():
        assert f"{k}=" in r, k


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
    c0 = cls()
    assert set(out) == set(c0.signals) | {"held", "rejected"} and set(parts[0]) == set(out)
    for key in c0.signals:
        np.testing.assert_array_equal(out[key], [p[key] for p in parts], err_msg=key)
    terms = SUM_OF[cls.__name__]
    np.testing.assert_allclose(out["u"], sum(out[k] for k in terms), rtol=1e-12, atol=1e-15)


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
    assert arrc.DTRC().step_array(*(np.zeros(0) for _ in range(6)))["u"].shape == (0,)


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


def test_arrc_memory_learns_and_resets() -> None:
    c = arrc.ARRC(decimation=2, period_samples=1000)
    assert c.memory.shape == (500,)
    out = c.step_array(*signals(1500))
    assert out["phi_hat"].shape == (1500, 1)
    np.testing.assert_array_equal(out["phi_hat"][:, 0], -out["u_a"])
    np.testing.assert_array_equal(c.phi_hat, out["phi_hat"][-1])
    assert c.memory.any()
    assert (np.abs(c.memory) <= 2.0).all()
    c.reset()
    assert not c.memory.any()
    again = c.step_array(*signals(1500))
    np.testing.assert_array_equal(again["u"], out["u"])


def test_dtrc_history_and_reset() -> None:
    d = arrc.DTRC(n=50)
    out = d.step_array(*signals(300))
    assert d.memory.shape == (50,) and d.memory.any() and out["u_r"].any()
    d.reset()
    assert not d.memory.any()
    again = d.step_array(*signals(300))
    np.testing.assert_array_equal(again["u_r"], out["u_r"])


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
        (lambda: arrc.ARC(k=-1), ValueError, ["ARC", "`k`", "> 0"]),
        (lambda: arrc.ARC(epsilon=math.nan), ValueError, ["`epsilon`", "finite"]),
        (lambda: arrc.ARC(theta_min=[1, 2]), ValueError, ["`theta_min`", "4 numbers"]),
        (lambda: arrc.ARC(theta_min=[3, -2, -2, 0]), ValueError, ["theta_min"]),
        (lambda: arrc.ARC(theta_hat0=[0, 0, 0, 1.0]), ValueError, ["theta_hat0"]),
        (lambda: arrc.ARC(gamma=[1, 1, 1, -1]), ValueError, ["gamma"]),
        (lambda: arrc.ARC(gamma="abcd"), ValueError, ["gamma"]),
        (lambda: arrc.ARC(k="x"), ValueError, ["`k`"]),
        (lambda: arrc.ARC(k={"a": 1}), TypeError, ["`k`", "dict"]),
        (lambda: arrc.ARC(omega=0.0), ValueError, ["omega"]),
        (lambda: arrc.ARC(sign="fuzzy"), ValueError, ["sign", "fuzzy"]),
        (lambda: arrc.ARC(sign_velocity="x"), ValueError, ["sign_velocity"]),
        (lambda: arrc.ARC(sign_velocity_scale=-1.0), ValueError, ["sign_velocity_scale"]),
        (lambda: arrc.ARC(nonsense=1), TypeError, ["nonsense", "allowed", "theta_hat0", "period"]),
        (lambda: arrc.ARC(ts=0.0), ValueError, ["`ts`", "> 0"]),
        (lambda: arrc.ARC(period="1"), TypeError, ["`period`"]),
        (lambda: arrc.ARRC(decimation=3), ValueError, ["decimation", "divide", "10000"]),
        (lambda: arrc.ARRC(decimation=0), ValueError, ["decimation", "at least 1"]),
        (lambda: arrc.ARRC(decimation=2.5), ValueError, ["decimation", "2.5"]),
        (lambda: arrc.ARRC(period_samples=-4), ValueError, ["period_samples", "-4"]),
        (lambda: arrc.ARRC(period_samples=2.0), TypeError, ["period_samples", "float"]),
        (lambda: arrc.ARRC(phi_min=3.0), ValueError, ["phi_min"]),
        (lambda: arrc.ARRC(gamma=0.0), ValueError, ["gamma", "> 0"]),
        (lambda: arrc.DTRC(n=2), ValueError, ["`n`"]),
        (lambda: arrc.DTRC(n=2**62), ValueError, ["`n`", "at most"]),
        (lambda: arrc.DTRC(n=2**63), ValueError, ["`n`", "64-bit"]),
        (lambda: arrc.ARRC(period_samples=2**62), ValueError, ["period_samples", "1..=10000000"]),
        (lambda: arrc.ARRC(period_samples=2**63), ValueError,
         ["`period_samples` must be an integer in 1..=10000000", "9223372036854775808"]),
        (lambda: arrc.DTRC(b=[0.01, 0.02]), ValueError, ["`b`"]),
        (lambda: arrc.DTRC(a=[1, 2]), ValueError, ["`a`", "length 3"]),
        (lambda: arrc.DTRC(nominal_mass=-1.0), ValueError, ["nominal_mass"]),
        (lambda: arrc.DTRC(k_r=0.0), ValueError, ["k_r"]),
        (lambda: arrc.PID(kp=-1.0), ValueError, ["PID", "kp"]),
        (lambda: arrc.FirstOrderARC(harmonics=4), ValueError, ["harmonics", "1, 3, 5, 10, 20"]),
        (lambda: arrc.FirstOrderARC(harmonics=5, gamma=[1.0] * 7), ValueError, ["gamma", "11"]),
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
    with pytest.raises(AttributeError, match="phi_hat"):
        c.phi_hat  # noqa: B018 - ARC's estimate is theta_hat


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
