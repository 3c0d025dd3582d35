"""The plant integrator keyword ``plant.integrator`` of ``arrc.simulate`` (docs/model.md, Plant:
Integration): ``"rk4x4"`` is the default run, ``"adaptive"`` a different run within the
documented distance of it, anything else a ``ValueError`` naming the field."""

from __future__ import annotations

import numpy as np
import pytest

import arrc

# The encoder's quantisation off (sensors.resolution = 0), so that one flipped rounding cannot
# fork the two closed loops; docs/model.md: with it off, "adaptive" is within 3.5e-15 m of
# "rk4x4" on every motor experiment of `arrc-sim paper` (this run is a prefix of one of them).
QUANTISATION_OFF = {"sensors.resolution": 0}
ADAPTIVE_DISTANCE_M = 3.5e-15


def run(controller: str, **overrides: object) -> arrc.SimResult:
    return arrc.simulate("tracking", controller, duration=0.5, **QUANTISATION_OFF, **overrides)


@pytest.mark.parametrize("controller", ["arc", "pid"])
def test_rk4x4_is_the_default(controller: str) -> None:
    default = run(controller)
    rk4x4 = run(controller, **{"plant.integrator": "rk4x4"})
    assert default.signals == rk4x4.signals
    for name in default.signals:
        np.testing.assert_array_equal(getattr(default, name), getattr(rk4x4, name), err_msg=name)
    assert default.metrics == rk4x4.metrics


@pytest.mark.parametrize("controller", ["arc", "pid"])
def test_adaptive_is_a_different_run_within_the_documented_distance(controller: str) -> None:
    rk4x4 = run(controller, **{"plant.integrator": "rk4x4"})
    adaptive = run(controller, **{"plant.integrator": "adaptive"})
    assert len(adaptive) == len(rk4x4)
    np.testing.assert_array_equal(adaptive.t, rk4x4.t)
    dx1 = np.abs(adaptive.x1 - rk4x4.x1)
    # Another integration: the sliding samples' series and the one-step samples change x1's
    # last bits.
    assert dx1.max() > 0.0, "adaptive gave the rk4x4 run bit for bit"
    assert dx1.max() <= ADAPTIVE_DISTANCE_M, f"max |x1 adaptive - x1 rk4x4| = {dx1.max():e} m"


@pytest.mark.parametrize("integrator", ["rk4x4", "adaptive"])
def test_equal_seeds_give_the_same_run_and_log_bytes(integrator: str, tmp_path) -> None:
    def noisy() -> arrc.SimResult:
        return arrc.simulate(
            "noise", "arc", duration=0.3, seed=7, **{"plant.integrator": integrator}
        )

    a, b = noisy(), noisy()
    for name in a.signals:
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)
    a.to_mcap(tmp_path / "a.mcap")
    b.to_mcap(tmp_path / "b.mcap")
    assert (tmp_path / "a.mcap").read_bytes() == (tmp_path / "b.mcap").read_bytes()


def test_the_dunder_spelling_is_the_same_field() -> None:
    dotted = run("arc", **{"plant.integrator": "adaptive"})
    dunder = run("arc", plant__integrator="adaptive")
    np.testing.assert_array_equal(dotted.x1, dunder.x1)


@pytest.mark.parametrize("bad", ["rk5", "RK4X4", "", 4])
def test_a_bad_integrator_names_the_field(bad: object) -> None:
    # ScenarioError is an ArrcError, a ValueError.
    with pytest.raises(arrc.ScenarioError, match="plant.integrator") as e:
        arrc.simulate("tracking", "arc", duration=0.01, **{"plant.integrator": bad})
    assert isinstance(e.value, ValueError)
    if isinstance(bad, str):
        assert "rk4x4" in str(e.value) and "adaptive" in str(e.value), str(e.value)
    else:
        assert "expected a name (a string), got integer 4" in str(e.value), str(e.value)
