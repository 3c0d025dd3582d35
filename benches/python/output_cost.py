"""The cost of `Controller.output` (the u of the next step, state unchanged) against `step`, per
call, for each motor controller after 3000 samples: what python-control pays about 6 times a
sample (docs/python-control.md).

Usage: python benches/python/output_cost.py [--calls N]
"""

from __future__ import annotations

import argparse
import os
import timeit

import arrc


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--calls", type=int, default=20000)
    n = ap.parse_args().calls
    print(f"load average {os.getloadavg()[0]:.2f}; best of 5 x {n} calls")
    for name, cls in [("ARC", arrc.ARC), ("ARRC", arrc.ARRC), ("DTRC", arrc.DTRC),
                      ("PID", arrc.PID)]:
        c = cls()
        for k in range(3000):
            c.step(k * 1e-4, 1e-5, 0.0, 2e-5, 0.0, 0.0)
        args = (0.3, 1e-5, 0.0, 2e-5, 0.0, 0.0)
        out = min(timeit.repeat(lambda: c.output(*args), number=n, repeat=5)) / n * 1e6
        step = min(timeit.repeat(lambda: c.step(*args), number=n, repeat=5)) / n * 1e6
        print(f"{name:5s} output {out:6.2f} us  step {step:6.2f} us  "
              f"({len(c.get_state())} state values)")


if __name__ == "__main__":
    main()
