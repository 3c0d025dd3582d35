"""Reading a log back against making it: `arrc.read_mcap` of a 10 s tracking log versus the
`arrc.simulate` call that made it, and `SimResult.to_mcap`, in one process (medians of N runs).

Usage: python benches/python/read_vs_simulate.py [--duration 10] [--repeat 5]
Needs the installed module (`pip install ./crates/arrc-py`).
"""

from __future__ import annotations

import argparse
import os
import statistics
import tempfile
import time

import arrc


def median_time(fn, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--duration", type=float, default=10.0)
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as d:
        path = os.path.join(d, "tracking-arc.mcap")
        result = {}

        def sim() -> None:
            result["r"] = arrc.simulate("tracking", "arc", duration=args.duration)

        t_sim = median_time(sim, args.repeat)
        t_write = median_time(lambda: result["r"].to_mcap(path), args.repeat)
        t_read = median_time(lambda: arrc.read_mcap(path), args.repeat)
        size = os.path.getsize(path)
        samples = len(result["r"])
        logs = arrc.read_mcap(path)
        assert (logs["/loop"]["e1"] == result["r"].e1).all()
    print(f"tracking/arc, {args.duration:g} s simulated, {samples} samples, medians of {args.repeat}")
    print(f"  arrc.simulate       {t_sim * 1e3:8.1f} ms")
    print(f"  SimResult.to_mcap   {t_write * 1e3:8.1f} ms  ({size / samples:.1f} B/sample)")
    print(f"  arrc.read_mcap      {t_read * 1e3:8.1f} ms  ({t_read / t_sim:.2f}x simulate)")


if __name__ == "__main__":
    main()
