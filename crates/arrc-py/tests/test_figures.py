"""python -m arrc.figures OUT_DIR writes the paper's Figs 2-8."""

from __future__ import annotations

import importlib.util
import subprocess
import sys

import pytest

import arrc.figures

EXPECTED = [
    "fig2_regulation_dtrc.png",
    "fig3_regulation_arrc.png",
    "fig4_regulation_arc.png",
    "fig5_tracking.png",
    "fig6_tracking_payload.png",
    "fig7_tracking_step.png",
    "fig8_estimates_step.png",
    "long_runs.png",
    "fault_glitch.png",
]


def test_figure_names() -> None:
    assert list(arrc.figures.FIGURES) == EXPECTED


@pytest.mark.skipif(importlib.util.find_spec("matplotlib") is None,
                    reason="matplotlib not installed (pip install 'arrc[plot]')")
def test_figures_cli(tmp_path) -> None:
    out = tmp_path / "figs"
    proc = subprocess.run([sys.executable, "-m", "arrc.figures", str(out)], check=True,
                          capture_output=True, text=True, timeout=900)
    printed = [line.strip() for line in proc.stdout.splitlines() if line.strip()]
    assert printed == [str(out / n) for n in EXPECTED]
    for n in EXPECTED:
        data = (out / n).read_bytes()
        assert data.startswith(b"\x89PNG") and len(data) > 10_000, n


def test_missing_matplotlib_message(tmp_path) -> None:
    """Without matplotlib the module says what to install."""
    code = (
        "import sys; sys.modules['matplotlib'] = None\n"
        "import arrc.figures\n"
        f"arrc.figures.main([{str(tmp_path)!r}])\n"
    )
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert proc.returncode != 0
    assert "pip install 'arrc[plot]'" in proc.stderr
