"""The paper's Figs 2-8 from fresh simulations, and the long-run figure of ``arrc-q``:
``python -m arrc.figures OUT_DIR``.

Needs matplotlib (``pip install 'arrc[plot]'``). Every run is ``arrc.simulate`` of a preset with
seed 0 on the ``paper`` profile (``--profile ideal`` for the presets as they are), the runs of
``arrc-sim paper``, so the figures show the samples of its logs. Prints the files written.
"""

from __future__ import annotations

import argparse
import os
import sys
from typing import Any, Callable, Dict, List, Sequence, Tuple

import arrc

UM = 1e6  # m -> µm

#: file name -> (title, what to draw)
FIGURES: Tuple[str, ...] = (
    "fig2_regulation_dtrc.png",
    "fig3_regulation_arrc.png",
    "fig4_regulation_arc.png",
    "fig5_tracking.png",
    "fig6_tracking_payload.png",
    "fig7_tracking_step.png",
    "fig8_estimates_step.png",
    "long_runs.png",
    "fault_glitch.png",
)

#: The fault of the recovery figure: a 1 mm encoder glitch for one sample at t = 1.5 s.
GLITCH = {"kind": "encoder-glitch", "t_s": 1.5, "duration_s": 0.0001, "offset_m": 0.001}

#: (scenario, periods) of the long-run figure: 100 periods of tracking (T = 1 s) and of
#: regulation (T = 0.01 s).
LONG_RUNS = (("tracking", 100.0), ("regulation", 1.0))


def _pyplot() -> Any:
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError as e:  # pragma: no cover - exercised by hand
        raise SystemExit(
            "arrc.figures needs matplotlib: pip install 'arrc[plot]' (or pip install matplotlib)"
        ) from e
    return plt


class _Runs:
    """Caches simulations so that Figs 7 and 8 share one run."""

    def __init__(self, seed: int = 0, profile: str = "paper") -> None:
        self.seed = seed
        self.profile = profile
        self._cache: Dict[Tuple[str, str], arrc.SimResult] = {}

    def __call__(self, scenario: str, controller: str) -> arrc.SimResult:
        key = (scenario, controller)
        if key not in self._cache:
            self._cache[key] = arrc.simulate(
                scenario, controller, seed=self.seed, profile=self.profile
            )
        return self._cache[key]


STEP_TIME = 4.0  # s, the step disturbance of the tracking-step preset


def _error_plot(
    plt: Any, title: str, runs: Sequence[Tuple[str, arrc.SimResult]], mark: float | None = None
) -> Any:
    fig, axes = plt.subplots(len(runs), 1, figsize=(8, 2.8 * len(runs)), squeeze=False)
    for ax, (label, r) in zip(axes[:, 0], runs):
        ax.plot(r.t, r.e * UM, lw=0.6)
        if mark is not None:
            ax.axvline(mark, color="tab:red", lw=0.8, ls="--", label="step disturbance")
            ax.legend(loc="upper left", fontsize=8)
        m = r.metrics
        ax.set_title(
            f"{label}: transient {m['transient'] * UM:.1f} µm, "
            f"final {m['final_error'] * UM:.2f} µm",
            fontsize=9,
        )
        ax.set_ylabel("tracking error e1 (µm)")
        ax.grid(True, alpha=0.3)
    axes[-1, 0].set_xlabel("time t (s)")
    fig.suptitle(title)
    fig.tight_layout()
    return fig


def make_figures(out_dir: str, seed: int = 0, profile: str = "paper") -> List[str]:
    """Writes the seven PNG files into ``out_dir`` (created if needed); returns their paths."""
    plt = _pyplot()
    os.makedirs(out_dir, exist_ok=True)
    run = _Runs(seed, profile)
    builders: Dict[str, Callable[[], Any]] = {
        "fig2_regulation_dtrc.png": lambda: _error_plot(
            plt,
            "Fig. 2: set-point regulation with DTRC (d = 0.2 sin 200πt V)",
            [("DTRC", run("regulation", "dtrc"))],
        ),
        "fig3_regulation_arrc.png": lambda: _error_plot(
            plt,
            "Fig. 3: set-point regulation with point-to-point ARRC",
            [("ARRC", run("regulation", "arrc"))],
        ),
        "fig4_regulation_arc.png": lambda: _error_plot(
            plt,
            "Fig. 4: set-point regulation with smooth-basis ARC",
            [("ARC", run("regulation", "arc"))],
        ),
        "fig5_tracking.png": lambda: _error_plot(
            plt,
            "Fig. 5: tracking y_d = 0.05(1 - cos 2πt) m, no load",
            [("ARC", run("tracking", "arc")), ("ARRC", run("tracking", "arrc"))],
        ),
        "fig6_tracking_payload.png": lambda: _error_plot(
            plt,
            "Fig. 6: tracking with a 9.1 kg payload",
            [
                ("ARC", run("tracking-payload", "arc")),
                ("ARRC", run("tracking-payload", "arrc")),
            ],
        ),
        "fig7_tracking_step.png": lambda: _error_plot(
            plt,
            "Fig. 7: tracking with a 0.5 V step disturbance at t = 4 s",
            [("ARC", run("tracking-step", "arc")), ("ARRC", run("tracking-step", "arrc"))],
            mark=STEP_TIME,
        ),
        "fig8_estimates_step.png": lambda: _estimates(plt, run("tracking-step", "arc")),
        "long_runs.png": lambda: _long_runs(plt, seed),
        "fault_glitch.png": lambda: _fault_glitch(plt, seed, profile),
    }
    written = []
    for name in FIGURES:
        fig = builders[name]()
        # The long-run figure draws both profiles itself.
        prof = "ideal and paper profiles" if name == "long_runs.png" else f"{profile} profile"
        fig.text(0.99, 0.005, f"simulated, {prof}, seed {seed}", ha="right", fontsize=7)
        path = os.path.join(out_dir, name)
        fig.savefig(path, dpi=120)
        plt.close(fig)
        written.append(path)
    return written


def _long_runs(plt: Any, seed: int) -> Any:
    """max |e1| per period over 100 periods, log scale: ARC, ARRC and arrc-q (and the PD
    baseline in regulation), tracking and regulation, ideal (solid) and paper (dashed)
    profiles. Only the metrics are needed, so the runs keep one sample in 10 000."""
    fig, axes = plt.subplots(1, 2, figsize=(11, 4), squeeze=False)
    styles = {"ideal": "-", "paper": "--"}
    for ax, (scenario, duration) in zip(axes[0], LONG_RUNS):
        controllers = ["arc", "arrc", "arrc-q"] + (["pid"] if scenario == "regulation" else [])
        for i, controller in enumerate(controllers):
            for profile, ls in styles.items():
                r = arrc.simulate(scenario, controller, seed=seed, duration=duration,
                                  profile=profile, keep_every=10_000)
                per = [p["max_abs_e1"] * UM for p in r.metrics["per_period"] if p["complete"]]
                ax.semilogy(range(len(per)), per, ls, color=f"C{i}", lw=1.0,
                            label=f"{controller} ({profile})")
        ax.set_title(f"{scenario}: max |e1| per period", fontsize=10)
        ax.set_xlabel("period k")
        ax.set_ylabel("max |e1| (µm)")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7, ncol=2)
    fig.suptitle("Long runs: the paper's ARRC drifts, arrc-q (Q-filtered memory) holds")
    fig.tight_layout()
    return fig


def _fault_glitch(plt: Any, seed: int, profile: str) -> Any:
    """A 1 mm encoder glitch for one sample at t = 1.5 s on tracking: the error of ARC, ARRC and
    DTRC (with u_max = 10 V, which turns its learning guard on, and the plausibility test of a
    1 m/s top speed, which rejects the glitch) around it and one period later, against the same
    run without the fault."""
    cases = [("ARC", "arc", {}), ("ARRC", "arrc", {}),
             ("DTRC, u_max = 10 V, v_max = 1 m/s", "dtrc", {"u_max": 10.0, "v_max": 1.0})]
    fig, axes = plt.subplots(len(cases), 1, figsize=(8, 2.6 * len(cases)), squeeze=False)
    for ax, (label, controller, params) in zip(axes[:, 0], cases):
        clean = arrc.simulate("tracking", controller, seed=seed, duration=4.0, profile=profile,
                              **params)
        r = arrc.simulate("tracking", controller, seed=seed, duration=4.0, profile=profile,
                          faults=[GLITCH], **params)
        window = (r.t >= 1.3) & (r.t < 2.7)
        ax.plot(r.t[window], clean.e[window] * UM, lw=0.6, color="0.6", label="no fault")
        ax.plot(r.t[window], r.e[window] * UM, lw=0.7, label="1 mm glitch at 1.5 s")
        ax.axvline(GLITCH["t_s"], color="tab:red", lw=0.8, ls="--")
        last = [p["max_abs_e1"] for p in r.metrics["per_period"] if p["complete"]][-1]
        last0 = [p["max_abs_e1"] for p in clean.metrics["per_period"] if p["complete"]][-1]
        ax.set_title(f"{label}: last period max |e1| {last * UM:.2f} µm "
                     f"(no fault {last0 * UM:.2f} µm)", fontsize=9)
        ax.set_ylabel("e1 (µm)")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7, loc="upper right")
    axes[-1, 0].set_xlabel("time t (s)")
    fig.suptitle("Fault recovery: one 1 mm encoder glitch (tracking)")
    fig.tight_layout()
    return fig


def _estimates(plt: Any, r: arrc.SimResult) -> Any:
    th = r.theta_hat
    labels = ["θ̂1 (offset, V)", "θ̂2 (cos ωt, V)", "θ̂3 (sin ωt, V)", "θ̂4 (Coulomb A_f, V)"]
    n = th.shape[1]
    fig, axes = plt.subplots(n, 1, figsize=(8, 1.9 * n), sharex=True, squeeze=False)
    for i, ax in enumerate(axes[:, 0]):
        ax.plot(r.t, th[:, i], lw=0.8)
        ax.axvline(STEP_TIME, color="tab:red", lw=0.8, ls="--")
        ax.set_ylabel(labels[i] if i < len(labels) else f"θ̂{i + 1}", fontsize=8)
        ax.grid(True, alpha=0.3)
    axes[-1, 0].set_xlabel("time t (s)")
    fig.suptitle("Fig. 8: ARC parameter estimates, step disturbance at t = 4 s")
    fig.tight_layout()
    return fig


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m arrc.figures", description="Draw the paper's Figs 2-8 and the long-run figure as PNG files."
    )
    parser.add_argument("out_dir", help="directory for the PNG files (created if needed)")
    parser.add_argument("--seed", type=int, default=0, help="noise seed (default 0)")
    parser.add_argument(
        "--profile",
        choices=("paper", "ideal"),
        default="paper",
        help="unmodelled parts of the stage, as `arrc-sim paper --profile` (default paper)",
    )
    args = parser.parse_args(argv)
    for path in make_figures(args.out_dir, seed=args.seed, profile=args.profile):
        print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
