"""arrc.design: the bounds (47), the minimal gains of (50), the verdict on the paper's gains,
the payload sweep and typed errors; equal to ``arrc-sim design --json``."""

from __future__ import annotations

import json
import math
import os
import subprocess

import pytest

import arrc


def test_paper_gains_fail_50_and_the_report_is_consistent() -> None:
    r = arrc.design("tracking", "arc")
    g, m, s = r["gammas"], r["minimal"], r["settings"]["gains"]
    assert (s["l1"], s["k"], s["k_e"], s["k_a"]) == (400.0, 25.0, 25.0, 25.0)
    assert g["gamma2"] == 0.0 and g["gamma4"] == 0.0
    assert math.isclose(m["k"], g["gamma1"] / 2 + g["gamma3"] + g["gamma4"] / 4)
    assert math.isclose(m["k_e"] * m["l1"], g["gamma1"] / 2 + g["gamma2"] / 4)
    assert r["holds"] is False
    assert math.isclose(r["margins"]["k"], 25.0 - m["k"])
    assert r["margins"]["k_e_l1"] > 0 and r["margins"]["k_a"] == 25.0
    assert r["payload_sweep"] is None
    assert r["h_margin"] is None and r["settings"]["h_required"] > 13.0


def test_minimal_gains_pass_and_l1_changes_them() -> None:
    r = arrc.design("tracking", "arrc", l1=50)
    m = r["minimal"]
    assert m["l1"] == 50.0
    # `l1` is the minimal gains'; the controller's own l1 is the override controller__arrc__l1.
    ok = arrc.design("tracking", "arrc", k=m["k"] * 1.0001, k_e=m["k_e"] * 1.0001,
                     controller__arrc__l1=50)
    assert ok["holds"] is True and ok["decay_rate"] > 0
    assert ok["settings"]["gains"]["l1"] == 50.0
    not_yet = arrc.design("tracking", "arrc", l1=50, k=m["k"] * 1.0001, k_e=m["k_e"] * 1.0001)
    assert not_yet["holds"] is False  # checked at the scenario's l1 = 200


def test_payload_sweep_and_limits() -> None:
    r = arrc.design("tracking", "arrc", payload_sweep=[0.0, 9.1, 20.0])
    rows = r["payload_sweep"]
    assert [row["payload_kg"] for row in rows] == [0.0, 9.1, 20.0]
    assert [row["holds"] for row in rows] == [False, False, False]
    assert rows[0]["minimal"]["k"] < rows[1]["minimal"]["k"] < rows[2]["minimal"]["k"]
    limit = r["payload_limits"]["k_e_l1"]
    assert r["payload_limits"]["k"] is None and 9.1 < limit < 20.0
    assert rows[1]["margins"]["k_e_l1"] > 0 > rows[2]["margins"]["k_e_l1"]
    wide = arrc.design("tracking", "arc", payload_max_kg=9.1)
    assert math.isclose(wide["stage"]["mass_max"], 0.125, rel_tol=1e-9)


def test_bad_input_raises_typed_errors() -> None:
    with pytest.raises(arrc.ScenarioError, match="nope"):
        arrc.design("nope")
    with pytest.raises(arrc.ParameterError, match="controller"):
        arrc.design("tracking", "dtrc")
    with pytest.raises(arrc.ParameterError, match="controller"):
        arrc.design("tracking", "lqr")
    with pytest.raises(arrc.ParameterError, match=r"controller\.arc\.l1"):
        arrc.design("tracking", l1=-1.0)
    with pytest.raises(arrc.ParameterError, match=r"controller\.arc\.k"):
        arrc.design("tracking", k=float("nan"))
    with pytest.raises(arrc.ScenarioError, match="payload_max_kg"):
        arrc.design("tracking", payload_max_kg=-2.0)
    with pytest.raises(arrc.ScenarioError, match="system"):
        arrc.design("first-order")
    with pytest.raises(arrc.ScenarioError, match="payload_sweep"):
        arrc.design("tracking", payload_sweep=[])
    with pytest.raises(TypeError, match="l1"):
        arrc.design("tracking", l1="big")


def test_parameter_ranges_widen_the_bounds() -> None:
    own = arrc.design("tracking", "arc")
    wide = arrc.design("tracking", "arc", ranges={
        "plant.viscous_friction": (0.05, 0.2),
        "plant.stribeck_friction": [0.01, 0.03],
        "plant.cogging_scale": (0.5, 1.5),
    })
    assert (wide["stage"]["viscous_min"], wide["stage"]["viscous_max"]) == (0.05, 0.2)
    assert wide["stage"]["stribeck_friction"] == 0.03
    assert wide["friction_lipschitz"] > own["friction_lipschitz"]
    assert math.isclose(wide["cogging_lipschitz"], 1.5 * own["cogging_lipschitz"])
    assert wide["minimal"]["k"] > own["minimal"]["k"]
    with pytest.raises(arrc.ScenarioError, match="known: plant.mass"):
        arrc.design("tracking", ranges={"plant.inertia": (0, 1)})
    with pytest.raises(arrc.ScenarioError, match="own value"):
        arrc.design("tracking", ranges={"plant.viscous_friction": (0.2, 0.3)})
    with pytest.raises(ValueError, match="expected \\(lo, hi\\)"):
        arrc.design("tracking", ranges={"plant.mass": (0.02,)})
    with pytest.raises(TypeError, match="ranges"):
        arrc.design("tracking", ranges={"plant.mass": "wide"})
    with pytest.raises(TypeError):
        arrc.design("tracking", ranges=[("plant.mass", 0.02, 0.03)])


def test_gains_that_meet_50_report_the_ball_of_15() -> None:
    m = arrc.design("tracking", "arc", l1=20)["minimal"]
    r = arrc.design("tracking", "arc", k=1.25 * m["k"], k_e=1.25 * m["k_e"], k_a=1e-3,
                    controller__arc__l1=20)
    assert r["holds"] and r["decay_rate"] > 0
    ball = math.sqrt(2 * r["settings"]["epsilon"] / (r["decay_rate"] * 1.25 * m["k_e"]))
    assert math.isclose(r["final_ball"], ball)
    assert arrc.design("tracking", "arc")["final_ball"] is None


def test_same_report_as_the_cli() -> None:
    exe = os.environ.get("ARRC_SIM_BIN")
    if not exe:
        pytest.skip("ARRC_SIM_BIN is not set (scripts/test.sh sets it)")
    out = subprocess.run(
        [exe, "design", "--scenario", "tracking-payload", "--controller", "arrc", "--json",
         "--payload-sweep", "0,5", "--range", "plant.viscous_friction=0.05..0.2"],
        check=True, capture_output=True, text=True,
    ).stdout
    cli = json.loads(out)
    py = arrc.design("tracking-payload", "arrc", payload_sweep=[0, 5],
                     ranges={"plant.viscous_friction": (0.05, 0.2)})
    assert py.pop("payload_sweep") == cli["payload_sweep"]
    assert py == cli["design"]
