"""Fault injection from Python (issue 13): a scenario's `faults` list given as `faults=[{...}]`,
the controllers' recovery, and the output limit."""

from __future__ import annotations

import numpy as np
import pytest

import arrc

GLITCH = [{"kind": "encoder-glitch", "t_s": 1.5, "duration_s": 0.0001, "offset_m": 0.001}]


def last_period_max(r: arrc.SimResult) -> float:
    done = [p for p in r.metrics["per_period"] if p["complete"]]
    return done[-1]["max_abs_e1"]


@pytest.mark.parametrize(
    "controller, params, bounds",
    [
        ("arc", {}, lambda c: (np.array(c["theta_min"]), np.array(c["theta_max"]))),
        ("arrc", {}, lambda c: (c["phi_min"], c["phi_max"])),
        ("arrc-q", {}, lambda c: (c["phi_min"], c["phi_max"])),
        ("dtrc", {"u_max": 10.0, "v_max": 1.0}, None),
    ],
)
def test_a_1mm_glitch_is_recovered_within_one_period(controller, params, bounds) -> None:
    clean = arrc.simulate("tracking", controller, duration=4.0, **params)
    r = arrc.simulate("tracking", controller, duration=4.0, faults=GLITCH, **params)
    assert r.faults["encoder-glitch"] == 1 and sum(r.faults.values()) == 1
    assert clean.faults["encoder-glitch"] == 0
    # the glitch reached the measurement, and the true error felt it
    k = int(1.5e4)
    assert r.y[k] - clean.y[k] == pytest.approx(1e-3, abs=2e-6)
    assert last_period_max(r) <= 2.0 * last_period_max(clean), (
        last_period_max(r), last_period_max(clean))
    if bounds is not None:
        lo, hi = bounds(r.controller_params)
        est = r.estimate
        assert np.all(est >= np.asarray(lo) - 1e-12) and np.all(est <= np.asarray(hi) + 1e-12)
    if "u_max" in params:
        assert np.all(np.abs(r.u) <= params["u_max"])


def test_dtrc_with_an_output_limit_recovers_from_a_glitch_once_converged() -> None:
    """DTRC learns what it sees. With u_max alone its learning guard is on, but the guard
    compares an error with the previous period's largest: at 1.5 s DTRC is still converging
    (its first period's error is 1 mm), so a 1 mm glitch there is learned and replayed (it takes
    ``v_max`` to reject it, the test above). After convergence (a glitch at 3.5 s) the guard
    keeps it out of the memory: the next period is within 2x of the run without the fault, and
    |u| never exceeds u_max."""
    glitch = [dict(GLITCH[0], t_s=3.5)]
    clean = arrc.simulate("tracking", "dtrc", duration=5.0, u_max=10.0)
    r = arrc.simulate("tracking", "dtrc", duration=5.0, u_max=10.0, faults=glitch)
    per = [p["max_abs_e1"] for p in r.metrics["per_period"]]
    per0 = [p["max_abs_e1"] for p in clean.metrics["per_period"]]
    assert per[3] > 2.0 * per0[3]  # the glitch is felt in its own period
    assert per[4] <= 2.0 * per0[4], (per, per0)
    assert np.all(np.abs(r.u) <= 10.0)


def test_dtrc_rejects_the_glitch_only_with_v_max() -> None:
    kw = dict(duration=2.0, u_max=10.0, faults=GLITCH)
    assert arrc.simulate("tracking", "dtrc", **kw).rejected == 0
    # up, down, and the velocity differenced over the glitched count
    assert arrc.simulate("tracking", "dtrc", v_max=1.0, **kw).rejected == 3
    assert arrc.simulate("tracking", "dtrc", v_max=1.0, duration=2.0).rejected == 0
    with pytest.raises(ValueError, match="v_max"):
        arrc.DTRC(v_max=-1.0)


def test_step_array_flags_rejected_samples() -> None:
    """A DTRC with v_max rejects a 1 mm glitch of the position (up and down) and repeats its
    last output; without v_max nothing is flagged."""
    n = 40
    t = np.arange(n) * 1e-4
    y = np.zeros(n)
    y[20] = 1e-3
    z = np.zeros(n)
    y_d = np.full(n, 1e-5)  # a constant error of 10 um: u is not 0
    out = arrc.DTRC(u_max=10.0, v_max=1.0).step_array(t, y, z, y_d, z, z)
    assert out["rejected"].dtype == np.bool_
    assert np.flatnonzero(out["rejected"]).tolist() == [20, 21]
    assert out["u"][19] != 0.0
    assert out["u"][20] == out["u"][19] and out["u"][21] == out["u"][19]
    assert not out["held"].any()
    plain = arrc.DTRC(u_max=10.0).step_array(t, y, z, y_d, z, z)
    assert not plain["rejected"].any()
    assert plain["u"][20] != out["u"][20]  # without v_max the loop acts on the glitch
    assert arrc.DTRC(v_max=1.0).step_parts(0.0, 0.0, 0.0, 0.0, 0.0, 0.0)["rejected"] is False


def test_faults_are_validated_by_path() -> None:
    with pytest.raises(ValueError, match=r"faults\[0\]\.offset_m"):
        arrc.simulate("tracking", "arc", duration=0.01,
                      faults=[{"kind": "encoder-glitch", "t_s": 0.0, "duration_s": 1e-4,
                               "offset_m": 1e300}])
    with pytest.raises(ValueError, match="gremlin"):
        arrc.simulate("tracking", "arc", duration=0.01,
                      faults=[{"kind": "gremlin", "t_s": 0.0, "duration_s": 1e-4}])
    with pytest.raises(TypeError, match="dict keys must be str"):
        arrc.simulate("tracking", "arc", duration=0.01, faults=[{1: 2}])


def test_a_dropout_holds_the_controller_and_the_preset_shows_both() -> None:
    r = arrc.simulate("tracking-faults", "arc", duration=3.0)
    assert r.faults["encoder-dropout"] == 100 and r.faults["encoder-glitch"] == 1
    assert r.held >= 100
    assert np.isfinite(r.u).all()


def test_plant_mass_out_of_range_is_refused_with_its_range() -> None:
    with pytest.raises(ValueError, match=r"plant\.mass.*allowed"):
        arrc.simulate("tracking", "arc", plant__mass=1e300)
