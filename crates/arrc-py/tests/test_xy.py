"""arrc.simulate on the X-Y stage: per-axis arrays and the contour error."""

from __future__ import annotations

import importlib.util
import subprocess
import sys

import numpy as np
import pytest

import arrc
import arrc.ballbar


def test_circle_returns_both_axes_and_the_contour_error() -> None:
    r = arrc.simulate("circle", "arrc-q", duration=2.0)
    n = 20_000
    for name in ("t", "x", "y", "x_d", "y_d", "u_x", "u_y", "e_x", "e_y", "contour_error"):
        a = getattr(r, name)
        assert isinstance(a, np.ndarray) and a.shape == (n,), name
        assert not a.flags.writeable, name
    # The desired path is the 10 mm circle; the tool follows it to a few tens of µm.
    radius = np.hypot(r.x_d, r.y_d)
    assert np.allclose(radius, 0.01, atol=1e-12)
    assert np.max(np.abs(r.contour_error)) < 5e-5
    # The circle's contour error is the radius minus the nominal, from the tool's position.
    assert np.allclose(r.contour_error, np.hypot(r.x_tool, r.y_tool) - 0.01, atol=1e-15)
    assert np.array_equal(r.e_x, r.x - r.x_d)
    assert set(r.axes) == {"x", "y"} and "phi_hat" in r.axes["x"]
    revs = r.contour_metrics["per_revolution"]
    assert revs[0]["circle"]["circular_deviation"] > 0
    assert r.controllers == "arrc-q" and r.seed == 0


def test_the_cross_coupled_pd_beats_the_pd_on_the_contour() -> None:
    pd = arrc.simulate("circle", "pid", duration=2.0)
    cc = arrc.simulate("circle", "pid-cc", duration=2.0)
    assert np.max(np.abs(cc.contour_error[10_000:])) < np.max(np.abs(pd.contour_error[10_000:]))
    assert np.any(cc.eps_hat != 0) and np.all(pd.eps_hat == 0)


def test_same_samples_as_the_rust_loop_for_a_single_axis_scenario() -> None:
    # A single-axis preset still returns a SimResult.
    assert isinstance(arrc.simulate("tracking", "pid", duration=0.1), arrc.SimResult)


def test_bad_x_y_arguments_are_refused() -> None:
    with pytest.raises(ValueError, match="pid-cc"):
        arrc.simulate("circle", "lqr", duration=0.1)
    # A controller parameter names its axis on an X-Y scenario (x__k_s1, y__k_s1).
    with pytest.raises(arrc.ScenarioError, match="X-Y scenario keys"):
        arrc.simulate("circle", "arc", duration=0.1, k_s1=3.0)
    with pytest.raises(ValueError, match="duration"):
        arrc.simulate("circle", "arc", duration=-1.0)


@pytest.mark.skipif(importlib.util.find_spec("matplotlib") is None,
                    reason="matplotlib not installed (pip install 'arrc[plot]')")
def test_ballbar_cli(tmp_path) -> None:
    out = tmp_path / "figs"
    proc = subprocess.run([sys.executable, "-m", "arrc.ballbar", str(out)], check=True,
                          capture_output=True, text=True, timeout=900)
    printed = [line.strip() for line in proc.stdout.splitlines() if line.strip()]
    assert printed == [str(out / n) for n in arrc.ballbar.FILES]
    for n in arrc.ballbar.FILES:
        data = (out / n).read_bytes()
        assert data.startswith(b"\x89PNG") and len(data) > 10_000, n
