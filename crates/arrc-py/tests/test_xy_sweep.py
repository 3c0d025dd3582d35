"""X-Y scenarios from Python: keyword overrides naming the axis, faults of an axis, the X-Y
presets, and arrc.sweep on an X-Y scenario (the planner of arrc-sim sweep)."""

from __future__ import annotations

import concurrent.futures as cf
import multiprocessing
import pathlib

import numpy as np
import pytest

import arrc

ROOT = pathlib.Path(__file__).resolve().parents[3]
EXAMPLE = ROOT / "crates" / "arrc-sim" / "examples" / "scenarios" / "circle-cw.toml"


def test_xy_presets_are_listed_apart_from_the_single_axis_ones() -> None:
    assert arrc.xy_presets() == ["circle", "figure8"]
    assert not set(arrc.xy_presets()) & set(arrc.presets())
    assert "xy_presets" in arrc.__all__
    # Every single-axis preset still runs as one (what a loop over presets() expects).
    assert isinstance(arrc.simulate(arrc.presets()[0], "pid", duration=0.01), arrc.SimResult)


def test_keyword_overrides_name_the_axis() -> None:
    base = arrc.simulate("circle", "pid", duration=0.5)
    heavier = arrc.simulate("circle", "pid", duration=0.5, x__plant__mass=0.09)
    dotted = arrc.simulate("circle", "pid", duration=0.5, **{"x.plant.mass": 0.09})
    assert np.array_equal(heavier.contour_error, dotted.contour_error)
    assert not np.array_equal(heavier.u_x, base.u_x)
    # The axes do not interact under uncoupled PDs: Y is untouched by X's mass.
    assert np.array_equal(heavier.u_y, base.u_y)
    # A parameter of one axis's controller, and a field of the X-Y scenario.
    stiff = arrc.simulate("circle", "pid", duration=0.5, y__kp=1000.0)
    assert np.array_equal(stiff.u_x, base.u_x) and not np.array_equal(stiff.u_y, base.u_y)
    big = arrc.simulate("circle", "pid", duration=0.5, contour__radius=0.02)
    assert np.allclose(np.hypot(big.x_d, big.y_d), 0.02, atol=1e-12)


def test_a_bad_keyword_override_is_refused_naming_the_whole_key() -> None:
    with pytest.raises(arrc.ScenarioError, match=r"x__plant__mas.*unknown field `mas`"):
        arrc.simulate("circle", "pid", duration=0.1, x__plant__mas=1.0)
    with pytest.raises(arrc.ScenarioError, match=r"y\.plant\.mass"):
        arrc.simulate("circle", "pid", duration=0.1, y__plant__mass=-1.0)
    with pytest.raises(arrc.ParameterError, match=r"x\.controller\.pid\.kp"):
        arrc.simulate("circle", "pid", duration=0.1, x__kp="fast")
    with pytest.raises(arrc.ScenarioError, match="X-Y scenario keys"):
        arrc.simulate("circle", "pid", duration=0.1, kp=1.0)
    with pytest.raises(arrc.ScenarioError, match="not a table of an axis"):
        arrc.simulate("circle", "pid", duration=0.1, x__seed=1)
    with pytest.raises(TypeError, match="x__plant__mass"):
        arrc.simulate("circle", "pid", duration=0.1, x__plant__mass=object())


def test_faults_of_one_axis_from_python_and_from_a_file() -> None:
    glitch = {"kind": "encoder-glitch", "t_s": 0.2, "duration_s": 1e-4, "offset_m": 1e-5}
    base = arrc.simulate("circle", "pid", duration=0.4)
    hit = arrc.simulate("circle", "pid", duration=0.4, y__faults=[glitch])
    k = 2000  # the sample at 0.2 s
    assert np.array_equal(hit.u_y[:k], base.u_y[:k])
    assert not np.array_equal(hit.u_y[k:], base.u_y[k:])
    assert np.array_equal(hit.u_x, base.u_x), "a fault of Y changed X"
    with pytest.raises(arrc.ScenarioError, match=r"y\.faults\[0\]\.t_s"):
        arrc.simulate("circle", "pid", duration=0.1, y__faults=[dict(glitch, t_s=-1.0)])
    # The example file's [[y.faults]] (a glitch at 3 s) runs from Python too.
    r = arrc.simulate(EXAMPLE, "pid", duration=3.5)
    assert r.controllers == "pid" and len(r.t) == 35_000


def test_an_x_y_sweep_gives_the_contour_and_axis_columns_of_each_run_alone() -> None:
    grid = {"x__plant__mass": [0.06, 0.09]}
    res = arrc.sweep("circle", "pid-cc", grid, seeds=[0, 3], duration=1.2,
                     y__sensors__position_noise_std=2e-7)
    assert len(res) == 4
    names = list(res.columns)
    assert names[:4] == ["run", "x__plant__mass", "seed", "revolutions"]
    for col in ("final_max_contour_error", "final_reversal_spike", "final_circular_deviation",
                "x.final_error", "y.chattering", "y.rejected"):
        assert col in names, col
    assert res["revolutions"].tolist() == [1, 1, 1, 1]
    for i in range(len(res)):
        alone = arrc.simulate("circle", "pid-cc", duration=1.2, seed=int(res["seed"][i]),
                              x__plant__mass=float(res["x__plant__mass"][i]),
                              y__sensors__position_noise_std=2e-7)
        rev0 = alone.contour_metrics["per_revolution"][0]
        assert res["first_max_contour_error"][i] == rev0["max_contour_error"], i
        assert res["x.final_error"][i] == alone.metrics["x"]["final_error"], i
        assert res["y.transient"][i] == alone.metrics["y"]["transient"], i
    # Processes (each task pickled as its TOML, the X-Y scenario inline): the same table.
    ctx = multiprocessing.get_context("spawn")
    with cf.ProcessPoolExecutor(2, mp_context=ctx) as ex:
        again = arrc.sweep("circle", "pid-cc", grid, seeds=[0, 3], duration=1.2, executor=ex,
                           y__sensors__position_noise_std=2e-7)
    for name in names:
        assert np.array_equal(again[name], res[name], equal_nan=res[name].dtype.kind == "f"), name


def test_a_bad_x_y_sweep_is_refused_before_any_run() -> None:
    with pytest.raises(arrc.ScenarioError, match=r"grid\.k.*X-Y scenario keys"):
        arrc.sweep("circle", "arc", {"k": [1.0, 2.0]}, duration=0.1)
    with pytest.raises(arrc.ScenarioError, match=r"grid\.x\.plant\.mass\[1\]"):
        arrc.sweep("circle", "arc", {"x.plant.mass": [0.06, -1.0]}, duration=0.1)
    with pytest.raises(arrc.ScenarioError, match="X-Y scenarios only"):
        arrc.sweep("tracking", "pid-cc", duration=0.1)
    with pytest.raises(arrc.ScenarioError, match="ideal profile only"):
        arrc.sweep("circle", "arc", duration=0.1, profile="paper")
    with pytest.raises(arrc.ParameterError, match="pid-cc"):
        arrc.sweep("circle", "lqr", duration=0.1)
