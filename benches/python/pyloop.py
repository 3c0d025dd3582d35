"""Per-sample cost of the loop routes open to Python, on the `tracking` preset (run once; the
numbers go to benches/README.md with the load average beside them).

1. simulate with the built-in `pid` (Rust throughout);
2. simulate with a Python PD callable (the same law, bit for bit: the cost of calling Python
   once per sample from the Rust loop);
3. simulate with an ARC controller *object* (runs as the built-in form);
4. a hand-written Python loop over arrc.Plant / arrc.Sensors with arrc.ARC().step;
5. the python-control route (arrc.control.closed_loop + input_output_response) with ARC.

Usage: python benches/python/pyloop.py [--duration S] [--rounds N]
"""

from __future__ import annotations

import argparse
import os
import time

import arrc


def best(f, rounds: int) -> float:
    out = []
    for _ in range(rounds):
        t0 = time.perf_counter()
        f()
        out.append(time.perf_counter() - t0)
    return min(out)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--duration", type=float, default=1.0)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--control-duration", type=float, default=0.05)
    a = ap.parse_args()
    d = a.duration
    p = arrc.PID.defaults()
    kp, kd, kd_ref = p["kp"], p["kd"], p["kd_ref"]

    def pd(t, y, v, y_d, v_d, a_d):
        return kp * (y_d - y) + 0.0 + (kd_ref * v_d - kd * v)

    def python_loop():
        plant, sensors, c = arrc.Plant("tracking"), arrc.Sensors("tracking"), arrc.ARC()
        for _ in range(int(round(d / plant.ts))):
            t = plant.t
            y, v = sensors.measure(plant.x1)
            y_d, v_d, a_d = plant.reference(t)
            plant.step(c.step(t, y, v, y_d, v_d, a_d))

    n = int(round(d * 1e4))
    rows = [
        ("simulate, built-in pid", lambda: arrc.simulate("tracking", "pid", duration=d), n),
        ("simulate, built-in arc", lambda: arrc.simulate("tracking", "arc", duration=d), n),
        ("simulate, Python PD callable", lambda: arrc.simulate("tracking", pd, duration=d), n),
        ("simulate, arrc.ARC() object", lambda: arrc.simulate("tracking", arrc.ARC(), duration=d), n),
        ("Python loop, Plant/Sensors + ARC.step", python_loop, n),
    ]
    try:
        import control as ct

        from arrc import control as ac

        cd = a.control_duration

        def via_control():
            sys, T, U, X0 = ac.closed_loop(arrc.ARC(), "tracking", duration=cd)
            ct.input_output_response(sys, T, U, X0)

        rows.append(("python-control, ARC + plant_system", via_control, int(round(cd * 1e4))))
    except ImportError:
        pass
    print(f"loadavg before: {open('/proc/loadavg').read().split()[:3]}  arrc {arrc.__version__}"
          f"  pid {os.getpid()}")
    base = None
    for name, f, samples in rows:
        s = best(f, a.rounds if samples >= 1000 else 1)
        per = s / samples * 1e6
        base = base or per
        print(f"{name:42s} {samples:7d} samples  {per:9.3f} us/sample  {per / base:9.1f}x")
    print(f"loadavg after:  {open('/proc/loadavg').read().split()[:3]}")


if __name__ == "__main__":
    main()
