"""The circular test of the X-Y stage as a ballbar draws it: ``python -m arrc.ballbar OUT_DIR``.

Needs matplotlib (``pip install 'arrc[plot]'``). Runs the ``circle`` preset (10 mm, 1 rev/s,
10 s, ideal profile, seed 0) with PD, cross-coupled PD, ARC, ARRC and arrc-q, and writes:

* ``ballbar.png``: per controller, the tool's radial error ``r - R`` about the nominal centre,
  magnified, drawn on the nominal circle (polar), revolution 0 against the last complete one;
* ``contour_per_rev.png``: the max contour error of each revolution, per controller.

Prints the files written.
"""

from __future__ import annotations

import argparse
import os
import sys
from typing import Any, Dict, List, Sequence

import numpy as np

import arrc

UM = 1e6  # m -> µm

#: The controllers of the README's contouring table, in its order.
CONTROLLERS = ("pid", "pid-cc", "arc", "arrc", "arrc-q")

#: What the figures are called.
FILES = ("ballbar.png", "contour_per_rev.png")


def _pyplot() -> Any:
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError as e:  # pragma: no cover - exercised by hand
        raise SystemExit("arrc.ballbar needs matplotlib: pip install 'arrc[plot]'") from e
    return plt


def runs(seed: int = 0) -> Dict[str, Any]:
    """The ``circle`` preset with each controller of :data:`CONTROLLERS`."""
    return {c: arrc.simulate("circle", c, seed=seed) for c in CONTROLLERS}


def _revolution(r: Any, j: int) -> np.ndarray:
    return (r.phase >= j) & (r.phase < j + 1)


def make_figures(out_dir: str, seed: int = 0) -> List[str]:
    """Writes :data:`FILES` into ``out_dir`` (created if needed); returns their paths."""
    plt = _pyplot()
    os.makedirs(out_dir, exist_ok=True)
    rs = runs(seed)
    radius = 0.01
    paths = []

    # Ballbar: r - R magnified onto the circle (the grey circle is the nominal one, 0 µm); each
    # panel has its own scale, marked on its radial axis.
    fig, axes = plt.subplots(1, len(rs), subplot_kw={"projection": "polar"}, figsize=(18, 4.2))
    for ax, (name, r) in zip(axes, rs.items()):
        revs = r.contour_metrics["per_revolution"]
        last = max(p["index"] for p in revs if p["complete"])
        shown = [(j, style, _revolution(r, j)) for j, style in ((0, "C3"), (last, "C0"))]
        errs = [(np.hypot(r.x_tool[m], r.y_tool[m]) - radius) * UM for _, _, m in shown]
        tick = float(np.ceil(max(np.max(np.abs(e)) for e in errs) / 5.0) * 5.0)
        for (j, style, m), err_um in zip(shown, errs):
            angle = np.arctan2(r.y_tool[m], r.x_tool[m])
            ax.plot(angle, 1.0 + 0.9 * err_um / tick, style, lw=1.0, label=f"rev {j}")
        ax.plot(np.linspace(0, 2 * np.pi, 361), np.ones(361), color="0.6", lw=0.8)
        ax.set_ylim(0.0, 2.0)
        ax.set_yticks([0.1, 1.0, 1.9])
        ax.set_yticklabels([f"-{tick:g} µm", "0", f"+{tick:g} µm"], fontsize=7)
        ax.set_title(name)
        ax.legend(loc="lower left", fontsize=7, bbox_to_anchor=(-0.1, -0.15))
    fig.suptitle("circle R = 10 mm, 1 rev/s, CCW: radial error r - R, magnified")
    path = os.path.join(out_dir, FILES[0])
    fig.savefig(path, dpi=110, bbox_inches="tight")
    plt.close(fig)
    paths.append(path)

    fig, ax = plt.subplots(figsize=(7, 4))
    for name, r in rs.items():
        revs = [p for p in r.contour_metrics["per_revolution"] if p["complete"]]
        ax.semilogy([p["index"] for p in revs], [p["max_contour_error"] * UM for p in revs],
                    "o-", label=name)
    ax.set_xlabel("revolution")
    ax.set_ylabel("max |contour error| (µm)")
    ax.set_title("circle R = 10 mm, 1 rev/s: max contour error per revolution")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    path = os.path.join(out_dir, FILES[1])
    fig.savefig(path, dpi=110, bbox_inches="tight")
    plt.close(fig)
    paths.append(path)
    return paths


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m arrc.ballbar", description=__doc__)
    parser.add_argument("out_dir")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)
    for p in make_figures(args.out_dir, args.seed):
        print(p)
    return 0


if __name__ == "__main__":
    sys.exit(main())
