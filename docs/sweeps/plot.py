"""Figures of docs/sweeps.md from the tables of `arrc-sim sweep` (python3 + matplotlib).

    python3 docs/sweeps/plot.py out/sweeps docs/figures

reads gain_study.csv, mc_arc.csv, mc_arrc.csv and mc_arrc_q.csv from the first folder and writes
sweep_gain_final_error.png, sweep_gain_chattering.png and sweep_mc_final_error.png to the second.
"""

import csv
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.colors import LogNorm  # noqa: E402


def read(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def gamma_scale(cell):
    """The first entry of a Γ vector written as TOML, `[1000.0, 1000.0, 1000.0, 0.0]`."""
    return float(cell.strip("[]").split(",")[0])


def heatmap(rows, column, scale, unit, title, out):
    ks = sorted({float(r["k"]) for r in rows})
    gs = sorted({gamma_scale(r["gamma"]) for r in rows})
    grid = [[float("nan")] * len(gs) for _ in ks]
    for r in rows:
        grid[ks.index(float(r["k"]))][gs.index(gamma_scale(r["gamma"]))] = (
            float(r[column]) * scale
        )
    fig, ax = plt.subplots(figsize=(6.4, 4.8))
    im = ax.imshow(grid, origin="lower", cmap="viridis", norm=LogNorm(), aspect="auto")
    ax.set_xticks(range(len(gs)), [f"{g:g}" for g in gs])
    ax.set_yticks(range(len(ks)), [f"{k:g}" for k in ks])
    ax.set_xlabel("adaptation rate g, Γ = g·[1, 1, 1, 0]  (V/m)")
    ax.set_ylabel("robust gain k  (V·s/m)")
    ax.set_title(title)
    for i, row in enumerate(grid):
        for j, v in enumerate(row):
            ax.text(j, i, f"{v:.3g}", ha="center", va="center", color="w", fontsize=7)
    fig.colorbar(im, ax=ax, label=unit)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)


def histogram(tables, out):
    """One panel per controller: their final errors differ by an order of magnitude."""
    fig, axes = plt.subplots(1, len(tables), figsize=(4.8 * len(tables), 3.8))
    for ax, (name, rows) in zip(axes, tables):
        e = [float(r["final_error"]) * 1e6 for r in rows]
        mean = sum(e) / len(e)
        ax.hist(e, bins=20, color={"ARC": "C0", "ARRC": "C1"}.get(name, "C2"))
        ax.axvline(mean, color="k", lw=1, ls="--")
        ax.set_title(f"{name}: {len(e)} seeds, mean {mean:.2f} µm")
        ax.set_xlabel("final error max|e1|, last period (µm)")
        ax.set_ylabel("runs")
    fig.suptitle("Monte Carlo on `noise` (1 µm position, 1 mm/s velocity noise)")
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)


def main():
    src, dst = Path(sys.argv[1]), Path(sys.argv[2])
    dst.mkdir(parents=True, exist_ok=True)
    gain = read(src / "gain_study.csv")
    heatmap(gain, "final_error", 1e6, "µm", "ARC on tracking (paper profile): final error (µm)",
            dst / "sweep_gain_final_error.png")
    heatmap(gain, "chattering", 1e3, "mV", "ARC on tracking (paper profile): chattering (mV)",
            dst / "sweep_gain_chattering.png")
    histogram([("ARC", read(src / "mc_arc.csv")), ("ARRC", read(src / "mc_arrc.csv")),
               ("arrc-q", read(src / "mc_arrc_q.csv"))],
              dst / "sweep_mc_final_error.png")


if __name__ == "__main__":
    main()
