"""python-control interop: an arrc controller and arrc's plant as discrete-time
``control.nlsys`` systems, to be joined by ``control.interconnect`` and run by
``control.input_output_response`` (docs/python-control.md).

Needs ``pip install control`` (tested with control 0.10.2); importing this module without it
raises ImportError.

* ``controller_system(ctrl)``: the controller as an ``nlsys`` whose state is the controller's
  own (``ctrl.get_state()``): the update function restores it into a private copy and
  ``step``s, the output function restores it and calls ``output`` (which changes nothing), so
  python-control may evaluate the output as often as it likes. Inputs ``y, v, y_d, v_d, a_d``
  (m, m/s, m, m/s, m/s²), output ``u`` (V), sample time the controller's ``ts``.
* ``plant_system(scenario, ...)``: the scenario's plant (43) and sensors as an ``nlsys`` with
  state ``x1, x2`` (m, m/s), input ``u`` (V), outputs ``y, v`` (what the sensors read) and
  ``x1``, on the scenario's sample time. The sensors' own memory (the velocity window, the
  noise stream) is not a state of the system: they are read once per sample, in time order,
  and a repeated evaluation at the same time returns the same reading.
* ``reference_inputs(scenario, T)``: the reference ``y_d, v_d, a_d`` at the times ``T`` (the
  external inputs of the loop).
* ``closed_loop(ctrl, scenario, duration=None)``: the interconnection of the two with the
  times, inputs and initial state that reproduce ``arrc.simulate(scenario, ctrl)``.
"""

from __future__ import annotations

import copy

import numpy as np

try:
    import control as _ct
except ImportError as e:  # pragma: no cover - exercised only without python-control
    raise ImportError("arrc.control needs python-control (pip install control)") from e

from ._arrc import Controller, Plant, Sensors

__all__ = ["controller_system", "plant_system", "reference_inputs", "closed_loop"]

#: The controller system's inputs and their units.
CONTROLLER_INPUTS = ("y", "v", "y_d", "v_d", "a_d")


def controller_system(ctrl: Controller, *, name: str = "controller") -> "_ct.NonlinearIOSystem":
    """``ctrl`` (an ``arrc`` controller, left unchanged) as a discrete-time ``control.nlsys``.

    The state vector is ``ctrl.get_state()`` (its initial value is the system's ``x0``
    attribute); the update is ``step``, the output ``output``. Sample time: ``ctrl.params["ts"]``.
    """
    if not isinstance(ctrl, Controller):
        raise TypeError(f"controller_system: expected an arrc controller, got {type(ctrl).__name__}")
    work = copy.deepcopy(ctrl)
    x0 = np.asarray(ctrl.get_state(), dtype=float)

    def update(t, x, u, params):
        work.set_state(x)
        work.step(float(t), *map(float, u))
        return work.get_state()

    def output(t, x, u, params):
        work.set_state(x)
        return np.array([work.output(float(t), *map(float, u))])

    sys = _ct.nlsys(
        update,
        output,
        inputs=list(CONTROLLER_INPUTS),
        outputs=["u"],
        states=len(x0),
        dt=float(ctrl.params["ts"]),
        name=name,
    )
    sys.x0 = x0
    return sys


def plant_system(scenario, *, name: str = "plant", seed=None, profile=None, **overrides):
    """The scenario's plant and sensors as a discrete-time ``control.nlsys``.

    ``scenario``, ``seed``, ``profile`` and ``overrides`` as for ``arrc.Plant``. State
    ``x1, x2``; input ``u``; outputs ``y, v, x1``; its initial state is the ``x0`` attribute.
    """
    plant = Plant(scenario, seed=seed, profile=profile, **overrides)
    sensors = Sensors(scenario, seed=seed, profile=profile, **overrides)
    ts = plant.ts
    read = {"k": -1, "y": None}
    moved = {"key": None, "x": None}

    def sample(t):
        return int(round(float(t) / ts))

    def update(t, x, u, params):
        k = sample(t)
        key = (k, float(x[0]), float(x[1]), float(u[0]))
        if moved["key"] != key:
            if k == 0:
                plant.reset()
            plant.state = (float(x[0]), float(x[1]))
            plant.k = k
            moved["key"], moved["x"] = key, np.array(plant.step(float(u[0])))
        return moved["x"]

    def output(t, x, u, params):
        k = sample(t)
        if k != read["k"]:
            if k == 0:
                sensors.reset()
            elif k != read["k"] + 1:
                raise ValueError(
                    f"plant_system: the sensors are read once per sample in time order; "
                    f"sample {k} follows {read['k']}"
                )
            y, v = sensors.measure(float(x[0]))
            read["k"], read["y"] = k, np.array([y, v, float(x[0])])
        return read["y"]

    sys = _ct.nlsys(
        update,
        output,
        inputs=["u"],
        outputs=["y", "v", "x1"],
        states=["x1", "x2"],
        dt=ts,
        name=name,
    )
    sys.x0 = np.array(plant.state)
    return sys


def reference_inputs(scenario, T, **overrides) -> np.ndarray:
    """The reference ``(y_d, v_d, a_d)`` of ``scenario`` at the times ``T`` (s), shape (3, len(T))."""
    r = Plant(scenario, **overrides).reference_array(np.asarray(T, dtype=float))
    return np.vstack([r["y_d"], r["v_d"], r["a_d"]])


def closed_loop(ctrl: Controller, scenario, *, duration=None, seed=None, profile=None, **overrides):
    """``(sys, T, U, X0)``: ``controller_system(ctrl)`` and ``plant_system(scenario)`` joined
    as ``simulate`` joins them, with the sample times of ``duration`` (default: the
    scenario's), the reference inputs and the initial state, for
    ``control.input_output_response(sys, T, U, X0)``; the outputs are ``x1`` (m) and ``u`` (V).
    """
    c = controller_system(ctrl)
    p = plant_system(scenario, seed=seed, profile=profile, **overrides)
    ref = Plant(scenario, seed=seed, profile=profile, **overrides)
    n = ref.samples if duration is None else int(round(float(duration) / ref.ts))
    T = ref.sample_times(n)
    sys = _ct.interconnect(
        [c, p],
        connections=[
            ["controller.y", "plant.y"],
            ["controller.v", "plant.v"],
            ["plant.u", "controller.u"],
        ],
        inplist=["controller.y_d", "controller.v_d", "controller.a_d"],
        inputs=["y_d", "v_d", "a_d"],
        outlist=["plant.x1", "controller.u"],
        outputs=["x1", "u"],
        dt=ref.ts,
        name="loop",
    )
    U = reference_inputs(scenario, T, seed=seed, profile=profile, **overrides)
    return sys, T, U, np.concatenate([c.x0, p.x0])
