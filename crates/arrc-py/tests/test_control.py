"""python-control interop (arrc.control): an arrc controller and arrc's plant as discrete-time
nlsys, interconnected and run by input_output_response, give simulate's trajectory."""

from __future__ import annotations

import numpy as np
import pytest

import arrc

ct = pytest.importorskip("control")
from arrc import control as ac  # noqa: E402


def test_controller_system_splits_state_and_output() -> None:
    c = arrc.ARC()
    sys = ac.controller_system(c)
    assert sys.isdtime(strict=True) and sys.dt == c.params["ts"]
    assert sys.ninputs == 5 and sys.noutputs == 1 and sys.nstates == len(c.get_state())
    x0 = sys.x0
    u = np.array([0.001, 0.0, 0.002, 0.01, 0.0])
    # The output is a function of (t, x, u): evaluating it many times changes nothing...
    outs = [sys._out(0.0, x0, u) for _ in range(6)]
    assert all(np.array_equal(o, outs[0]) for o in outs)
    # ... and equals the controller's step, whose new state is the update.
    ref = arrc.ARC()
    assert outs[0][0] == ref.step(0.0, *u)
    np.testing.assert_array_equal(sys._rhs(0.0, x0, u), ref.get_state())
    np.testing.assert_array_equal(c.get_state(), x0)  # the controller given is untouched


@pytest.mark.parametrize("name,cls", [("arc", arrc.ARC), ("pid", arrc.PID)])
def test_interconnect_gives_simulates_trajectory(name, cls) -> None:
    duration = 0.05
    sys, T, U, X0 = ac.closed_loop(cls(), "tracking", duration=duration)
    resp = ct.input_output_response(sys, T, U, X0)
    r = arrc.simulate("tracking", name, duration=duration)
    x1, u = resp.outputs
    assert len(x1) == len(r.x1) == 500
    np.testing.assert_allclose(x1, r.x1, rtol=0, atol=1e-12)
    np.testing.assert_allclose(u, r.u, rtol=0, atol=1e-9)


def test_the_documented_recipe() -> None:
    """docs/python-control.md, written out."""
    C = ac.controller_system(arrc.ARC())
    P = ac.plant_system("tracking")
    loop = ct.interconnect(
        [C, P],
        connections=[["controller.y", "plant.y"], ["controller.v", "plant.v"],
                     ["plant.u", "controller.u"]],
        inplist=["controller.y_d", "controller.v_d", "controller.a_d"],
        outlist=["plant.x1"],
    )
    T = arrc.Plant("tracking").sample_times(300)
    U = ac.reference_inputs("tracking", T)
    resp = ct.input_output_response(loop, T, U, np.concatenate([C.x0, P.x0]))
    r = arrc.simulate("tracking", "arc", duration=0.03)
    np.testing.assert_allclose(np.ravel(resp.outputs), r.x1, rtol=0, atol=1e-12)
