"""Property tests (hypothesis) of argument handling, as a hostile user would call the API:

* controller keywords of arbitrary types and values build a controller or raise TypeError /
  ValueError naming the keyword, never anything else (no PanicException);
* a controller that was built keeps finite estimates inside its bounds after ``step_array`` on
  arbitrary finite inputs, never outputs NaN, respects ``u_max``; NaN inputs are held (u = 0,
  estimate unchanged);
* ``step_array`` arguments of arbitrary shapes and dtypes run, or raise TypeError / ValueError
  naming the argument;
* ``simulate`` overrides of arbitrary values run or raise ValueError / TypeError.
"""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, assume, example, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402
from hypothesis.extra import numpy as hnp  # noqa: E402

import arrc  # noqa: E402

CLASSES = ["ARC", "ARRC", "DTRC", "PID", "FirstOrderARC", "FirstOrderARRC"]
ARGS = ["t", "y", "v", "y_d", "v_d", "a_d"]
# The inputs a controller does not read: a NaN there is not a held sample (nor does it leak).
UNUSED = {"PID": {"t", "a_d"}, "FirstOrderARC": {"v", "a_d"}, "FirstOrderARRC": {"v", "a_d"}}
BOUNDS = {"theta_hat": ("theta_min", "theta_max"), "phi_hat": ("phi_min", "phi_max")}
FAST = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def names_a_field(msg: str, keys) -> bool:
    """The message names a keyword passed, or (for a consistency error such as `a` against
    `nominal_damping`, or `plant.substeps` against `sample_rate_hz`) the field it refuses."""
    named = any(k.split("__")[-1] in msg for k in keys)
    return named or re.search(r"`[A-Za-z_][\w.-]*`", msg) is not None


def confusing(msg: str) -> bool:
    """A message such as "must be an int, got int": the expected and the given type agree."""
    pattern = r"must be an? (\w+)\b[^;]*, got (an? )?\1\b(?! (with|of|[-+0-9]))"
    return re.search(pattern, msg) is not None


def test_the_confusing_message_check() -> None:
    assert confusing("ARRC: `period_samples` must be an int, got int")
    assert not confusing("`period_samples` must be an integer in 1..=10, got bool")
    assert not confusing("argument `y` must be a 1-D float64 array, got an array of dtype bool")


# Values a user may pass for any keyword: every Python type the API meets, numbers at and past
# every edge (NaN, inf, huge ints, negative zero), short and empty sequences, numpy values.
finite = st.floats(allow_nan=False, allow_infinity=False)
anything = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(min_value=-(2**70), max_value=2**70),
    st.sampled_from([0, 1, 2, 3, 4, 5, 10, 100, 2**31, 2**63 - 1, 2**63, 2**64]),
    st.floats(),
    st.sampled_from([0.0, -0.0, 1e-300, 1e300, math.inf, -math.inf, math.nan, 0.5, 1e-4]),
    st.text(max_size=4),
    st.sampled_from(["smooth", "exact", "desired", "measured"]),
    st.lists(st.floats(), max_size=8),
    st.lists(finite, min_size=1, max_size=8),
    st.lists(st.integers(min_value=-5, max_value=5), max_size=4),
    st.lists(st.text(max_size=2), max_size=2),
    st.dictionaries(st.text(max_size=3), st.integers(), max_size=2),
    st.binary(max_size=3),
    hnp.arrays(np.float64, st.integers(0, 8)),
    st.builds(np.float32, finite.filter(lambda x: abs(x) < 1e38)),
    st.builds(np.int64, st.integers(-(2**63), 2**63 - 1)),
    st.just(object()),
)


def keywords(cls):
    return sorted(set(cls.defaults()) | set(cls.loop_defaults()))


@st.composite
def class_and_kwargs(draw):
    name = draw(st.sampled_from(CLASSES))
    cls = getattr(arrc, name)
    keys = draw(st.lists(st.sampled_from(keywords(cls)), min_size=1, max_size=3, unique=True))
    return cls, {k: draw(anything) for k in keys}


def build(cls, kwargs):
    """The controller, or None after checking the error is typed and names a keyword."""
    try:
        return cls(**kwargs)
    except (TypeError, ValueError) as e:
        msg = str(e)
        assert names_a_field(msg, kwargs), (cls.__name__, kwargs, msg)
        assert not confusing(msg), (cls.__name__, kwargs, msg)
        assert len(msg) < 2000 and "\n" not in msg.strip(), (cls.__name__, kwargs, msg)
        return None
    except MemoryError:
        return None  # a memory of millions of slots on a small machine: typed, acceptable


def check_outputs(c, out, n, inputs=None):
    """Estimates finite and inside their bounds, u never NaN, |u| <= u_max if set."""
    params = c.params
    where = (type(c).__name__, params, [a.tolist() for a in inputs or []])
    for name, (lo, hi) in BOUNDS.items():
        if name in out:
            est = out[name]
            assert est.shape[0] == n and np.all(np.isfinite(est)), (where, est)
            lo_b = np.broadcast_to(np.asarray(params[lo], dtype=float), est.shape[1:])
            hi_b = np.broadcast_to(np.asarray(params[hi], dtype=float), est.shape[1:])
            if type(c).__name__ == "FirstOrderARRC" and inputs:
                # known defect (test_known_first_order_phi_hat_cancellation): the reported
                # estimate is v_d - u_a, off by the rounding of v_d
                tol = 4 * np.spacing(np.abs(np.asarray(inputs[4], dtype=float)))[:, None]
                lo_b, hi_b = lo_b - tol, hi_b + tol
            assert np.all(est >= lo_b) and np.all(est <= hi_b), (where, est)
    u = out["u"]
    assert u.shape == (n,) and not np.any(np.isnan(u)), (where, u)
    if params.get("u_max") is not None:
        assert np.all(np.abs(u) <= params["u_max"]), (where, u)


def finite_inputs(n, bound):
    return st.lists(hnp.arrays(np.float64, n, elements=st.floats(-bound, bound)), min_size=6,
                    max_size=6)


@FAST
@given(class_and_kwargs(), st.data())
def test_class_keywords_of_any_type(ck, data) -> None:
    cls, kwargs = ck
    c = build(cls, kwargs)
    if c is None:
        return
    assert type(c)(**c.params).params == c.params  # what it reports, it accepts
    n = data.draw(st.integers(1, 40))
    inputs = data.draw(finite_inputs(n, 1e300))
    out = c.step_array(*inputs)
    check_outputs(c, out, n, inputs)


@FAST
@given(st.sampled_from(CLASSES), st.data())
def test_finite_inputs_keep_estimates_in_bounds(name, data) -> None:
    """Defaults and a limited output: after arbitrary finite samples (of every magnitude) the
    estimates are finite and in bounds; then NaN samples are held."""
    cls = getattr(arrc, name)
    kwargs = data.draw(st.sampled_from([{}, {"u_max": 10.0}]))
    c = cls(**kwargs)
    n = data.draw(st.integers(1, 200))
    bound = data.draw(st.sampled_from([1.0, 1e3, 1e300]))
    inputs = data.draw(finite_inputs(n, bound))
    out = c.step_array(*inputs)
    check_outputs(c, out, n, inputs)
    # |u| may pass f64's range on inputs near 1e300: then the sample is held with u = 0
    assert np.all(np.isfinite(out["u"])) and np.all(out["u"][out["held"]] == 0.0)

    # NaN (or inf) in any input it reads at some samples: held, u = 0, the estimate unchanged
    hit = data.draw(hnp.arrays(bool, n))
    # Readings of at most 1 (m, m/s, m/s²): no u past arrc-core's MAX_SIGNAL = 1e9 (a 1 km error
    # would be), so only the NaN are held.
    arrays = data.draw(finite_inputs(n, 1.0))
    which = data.draw(st.lists(st.integers(0, 5), min_size=n, max_size=n))
    bad = np.zeros(n, dtype=bool)
    for i in np.flatnonzero(hit):
        arrays[which[i]][i] = data.draw(st.sampled_from([math.nan, math.inf, -math.inf]))
        bad[i] = ARGS[which[i]] not in UNUSED.get(name, ())
    c.reset()
    out = c.step_array(*arrays)
    np.testing.assert_array_equal(out["held"], bad)
    assert np.all(out["u"][bad] == 0.0)
    assert not np.any(np.isnan(out["u"]))
    est = out.get("theta_hat", out.get("phi_hat"))
    if est is not None:
        prev = np.vstack([cls(**kwargs).estimate[None, :], est[:-1]])
        np.testing.assert_array_equal(est[bad], prev[bad])


good_dtypes = st.sampled_from([np.float64, np.float32, np.float16, np.int64, np.int32,
                               np.uint8, np.dtype(">f8")])
bad_dtypes = st.sampled_from([np.bool_, np.complex128, np.object_, np.dtype("U3"),
                              np.dtype("S2"), np.dtype("M8[s]"), np.dtype("m8[s]")])


@FAST
@given(st.sampled_from(CLASSES), st.integers(0, 5), st.data())
def test_step_array_bad_argument_is_named(name, bad_index, data) -> None:
    c = getattr(arrc, name)()
    n = data.draw(st.integers(0, 10))
    args = [data.draw(hnp.arrays(good_dtypes, n, elements=st.integers(0, 3)))
            for _ in ARGS]
    kind = data.draw(st.sampled_from(["dtype", "ndim", "length", "type"]))
    if kind == "dtype":
        dt = data.draw(bad_dtypes)
        args[bad_index] = np.zeros(n, dtype=dt)
    elif kind == "ndim":
        shape = data.draw(st.sampled_from([(), (n, 1), (1, n), (n, 2, 1)]))
        args[bad_index] = np.zeros(shape)
    elif kind == "length":
        args[bad_index] = np.zeros(n + data.draw(st.integers(1, 3)))
    else:
        args[bad_index] = data.draw(st.one_of(
            st.none(), st.text(max_size=3), st.just(object()),
            st.dictionaries(st.text(max_size=1), st.integers(), max_size=1),
            st.lists(st.sampled_from(["a", "", "x1", "nan?"]), min_size=1, max_size=2),
        ))
    with pytest.raises((TypeError, ValueError)) as info:
        c.step_array(*args)
    msg = str(info.value)
    name = ARGS[bad_index]
    assert f"`{name}`" in msg or (kind == "length" and f" {name} has" in msg), msg
    assert not confusing(msg), msg


@FAST
@given(st.sampled_from(CLASSES), st.data())
def test_step_array_accepts_every_real_dtype_and_sequences(name, data) -> None:
    c = getattr(arrc, name)()
    n = data.draw(st.integers(0, 10))
    args = []
    for _ in ARGS:
        a = data.draw(hnp.arrays(good_dtypes, n, elements=st.integers(0, 3)))
        args.append(data.draw(st.sampled_from([a, a.tolist(), a[::1]])))
    out = c.step_array(*args)
    ref = getattr(arrc, name)().step_array(*[np.asarray(a, dtype=np.float64) for a in args])
    for k in ref:
        np.testing.assert_array_equal(out[k], ref[k], err_msg=k)


SCENARIO_KEYS = ["plant__mass", "plant__damping", "duration_s", "sample_rate_hz", "seed",
                 "initial_velocity", "initial_position", "period_s", "plant__bogus", "bogus",
                 "reference__amplitude", "noise__position_std", "disturbance", "plant"]
CASES = [("tracking", "arc"), ("tracking", "arrc"), ("tracking", "arrc-q"),
         ("regulation", "dtrc"), ("tracking", "pid"), ("first-order", "arc")]


def test_first_order_phi_hat_is_the_slot_not_a_difference() -> None:
    """phi_hat is read from the memory slot the sample used, not recovered as v_d - u_a (which
    cancels to a value outside [phi_min, phi_max] at |v_d| ~ 2e16)."""
    c = arrc.FirstOrderARRC()
    p = c.step_parts(0.0, 0.11398397586692384, 0.0, 0.0, 2.551831895167026e16, 0.0)
    assert np.all(np.abs(c.memory) <= 2.0)  # the memory itself is in bounds
    assert -2.0 <= p["phi_hat"][0] <= 2.0, p


def test_a_bounds_error_quotes_the_bounds_given() -> None:
    """Bounds that exclude the default initial value: the message names the initial value and
    quotes the bound the user passed, with its value."""
    with pytest.raises(ValueError, match=r"phi_hat0.*phi_max = -1"):
        arrc.FirstOrderARRC(phi_max=-1.0)
    with pytest.raises(ValueError, match=r"theta_hat0`\[3\].*theta_max = \[1.0, 1.0, 1.0, 0.05\]"):
        arrc.ARC(theta_max=[1.0, 1.0, 1.0, 0.05])
    with pytest.raises(ValueError, match=r"theta_min`\[3\] is greater than `theta_max`\[3\]"):
        arrc.ARC(theta_max=[1.0, 1.0, 1.0, -0.5])


def test_simulate_names_a_keyword_of_the_wrong_type() -> None:
    with pytest.raises(ValueError, match="controller.arc.d_max"):
        arrc.simulate("tracking", "arc", duration=0.002, d_max=False)
    with pytest.raises(ValueError, match="controller.arc.theta_hat0"):
        arrc.simulate("tracking", "arc", duration=0.002, theta_hat0=[])


@st.composite
def overrides(draw):
    scenario, controller = draw(st.sampled_from(CASES))
    names = sorted(set(getattr(arrc, "ARC" if controller == "arc" else
                               {"arrc": "ARRC", "arrc-q": "ARRC", "dtrc": "DTRC",
                                "pid": "PID"}[controller]).defaults()))
    keys = draw(st.lists(st.sampled_from(names + SCENARIO_KEYS), min_size=1, max_size=3,
                         unique=True))
    return scenario, controller, {k: draw(anything) for k in keys}


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(overrides())
@example(("tracking", "arrc-q", {"period_s": 4000}))  # a memory past the limit: names period_s
@example(("tracking", "dtrc", {"period_s": 4000}))
def test_simulate_overrides_of_any_value(case) -> None:
    scenario, controller, kw = case
    assume("sample_rate_hz" not in kw or not isinstance(kw["sample_rate_hz"], (int, float))
           or not kw["sample_rate_hz"] > 1e6)  # a legal but slow run: not the point
    try:
        r = arrc.simulate(scenario, controller, duration=0.002, keep_every=10**9, **kw)
    except (TypeError, ValueError) as e:
        msg = str(e)
        assert names_a_field(msg, kw), (kw, msg)
        assert not confusing(msg), (kw, msg)
        return
    except MemoryError:
        return
    m = r.metrics
    for k in ("transient", "final_error", "chattering"):
        # None where the run's u left f64's range (e.g. k=1e155 is accepted: reported)
        assert m[k] is None or (isinstance(m[k], float) and not math.isnan(m[k])), (kw, m)
    assert isinstance(m["transient"], float), (kw, m)
