"""The peer a user would otherwise write: the ARC tracking loop in plain Python + numpy.

Same scenario as ``arrc.simulate("tracking", "arc")``: the plant (43) with the defaults of
docs/model.md § Plant (M = 0.025, B = 0.1, Coulomb 0.1 V + Stribeck 0.02 V at 2 mm/s with the
smooth sign tanh(v / 1e-4), cogging 0.02 V sin(2πx/0.06) + 0.005 V sin(4πx/0.06), ±10 V saturation,
zero-order hold, classic RK4 with 4 sub-steps per 100 µs sample), the sensors (1 µm encoder,
round half away from zero; velocity = (y_k − y_{k−4}) / (4 Ts), shorter window at the start),
the reference y_d = 0.05 (1 − cos 2πt), and the ARC of (51) with the project's defaults
(l1 = 400, k = k_e = k_a = 25, ε = 500, d_max = 1, θ ∈ [−2, −2, −2, 0]..[2, 2, 2, 0.15],
θ̂(0) = [0, 0, 0, 0.1], Γ = diag(1000, 1000, 1000, 0), Φ = [1, cos ωt, sin ωt, −tanh(ẏ_d / 1 mm/s)],
h = ‖θmax − θmin‖·‖Φ‖ + d_max every sample).

It is written the way a control engineer would write it from the paper: a per-sample Python
loop, numpy for the vectors (Φ, θ̂, the projection by ``np.clip``), ``math`` for scalars. The
plant evaluates the cogging force directly at every RK4 stage (the Rust plant uses a Taylor
expansion per sample that is exact to ~1e-15 of the amplitude).

Run (from the repository root, with the ``arrc`` module installed in the interpreter)::

    python benches/python/peer_arc.py [--duration 1.0] [--repeat 5]

It times both in the same process (best of ``--repeat`` runs each; the Python loop is run
fewer times when it is slow), prints the ratio (goal: arrc ≥ 100× faster), and checks that
the two error trajectories e1 = x1 − y_d agree within ``--tolerance`` (default 1e-7 m, a tenth
of an encoder count: a last-bit difference can move one quantised sample by a count, which the
loop then damps). Exit code 1 if they do not agree.
"""

from __future__ import annotations

import argparse
import math
import sys
import time

import numpy as np

# --- scenario "tracking" -------------------------------------------------------------------
FS = 10_000.0
TS = 1.0 / FS
AMPLITUDE, PERIOD = 0.05, 1.0
W_REF = 2.0 * math.pi / PERIOD

# --- plant (43), defaults of docs/model.md § Plant -------------------------------------------
MASS, DAMPING = 0.025, 0.1
COULOMB, STRIBECK, V_STRIBECK, V_SIGN = 0.1, 0.02, 0.002, 1e-4
PITCH = 0.06
COGGING = ((1, 0.02), (2, 0.005))  # (order, amplitude), phase 0
SATURATION = 10.0
SUBSTEPS = 4

# --- sensors --------------------------------------------------------------------------------
RESOLUTION = 1e-6
WINDOW = 4

# --- ARC (51) -------------------------------------------------------------------------------
L1, K, K_E, K_A, EPSILON, D_MAX = 400.0, 25.0, 25.0, 25.0, 500.0, 1.0
THETA_MIN = np.array([-2.0, -2.0, -2.0, 0.0])
THETA_MAX = np.array([2.0, 2.0, 2.0, 0.15])
THETA_HAT0 = np.array([0.0, 0.0, 0.0, 0.1])
GAMMA = np.array([1000.0, 1000.0, 1000.0, 0.0])
SIGN_SCALE = 1e-3  # smooth sign of the desired velocity in the friction regressor
W_BASIS = 2.0 * math.pi / PERIOD


def friction(v: float) -> float:
    """(A_f + A_s exp(−(v/v_s)²)) tanh(v/v_ε)."""
    q = v / V_STRIBECK
    return (COULOMB + STRIBECK * math.exp(-q * q)) * math.tanh(v / V_SIGN)


def cogging(x: float) -> float:
    theta = 2.0 * math.pi / PITCH * x
    return sum(a * math.sin(k * theta) for k, a in COGGING)


def accel(x1: float, x2: float, u: float) -> float:
    return (u - DAMPING * x2 - friction(x2) - cogging(x1)) / MASS


def plant_step(x1: float, x2: float, u: float) -> tuple[float, float]:
    """One sample: saturated u held, RK4 over SUBSTEPS sub-steps."""
    u = min(max(u, -SATURATION), SATURATION)
    h = TS / SUBSTEPS
    for _ in range(SUBSTEPS):
        k1a, k1b = x2, accel(x1, x2, u)
        y1, y2 = x1 + 0.5 * h * k1a, x2 + 0.5 * h * k1b
        k2a, k2b = y2, accel(y1, y2, u)
        y1, y2 = x1 + 0.5 * h * k2a, x2 + 0.5 * h * k2b
        k3a, k3b = y2, accel(y1, y2, u)
        y1, y2 = x1 + h * k3a, x2 + h * k3b
        k4a, k4b = y2, accel(y1, y2, u)
        x1 += h / 6.0 * (k1a + 2.0 * k2a + 2.0 * k3a + k4a)
        x2 += h / 6.0 * (k1b + 2.0 * k2b + 2.0 * k3b + k4b)
    return x1, x2


def round_half_away(x: float) -> float:
    return math.copysign(math.floor(abs(x) + 0.5), x)


def simulate_python(duration: float) -> np.ndarray:
    """The error trajectory e1 = x1 − y_d at every sample (before the plant moves)."""
    n = int(round(duration * FS))
    e1 = np.empty(n)
    x1 = x2 = 0.0
    counts_hist: list[float] = []
    theta_hat = THETA_HAT0.copy()
    range_norm = float(np.linalg.norm(THETA_MAX - THETA_MIN))
    for k in range(n):
        t = k / FS
        # reference
        s, c = math.sin(W_REF * t), math.cos(W_REF * t)
        y_d = AMPLITUDE * (1.0 - c)
        v_d = AMPLITUDE * W_REF * s
        # sensors
        counts = round_half_away(x1 / RESOLUTION)
        counts_hist.append(counts)
        m = min(k, WINDOW)
        v = 0.0 if m == 0 else (counts - counts_hist[k - m]) * RESOLUTION / (m * TS)
        y = counts * RESOLUTION
        # ARC (49)-(51)
        e = y - y_d
        xi = (v - v_d) + L1 * e
        phi = np.array(
            [1.0, math.cos(W_BASIS * t), math.sin(W_BASIS * t), -math.tanh(v_d / SIGN_SCALE)]
        )
        h = range_norm * float(np.linalg.norm(phi)) + D_MAX
        u_a = -float(phi @ theta_hat)
        u_s1 = -K * xi - K_E * e - K_A * e * e * xi
        u_s2 = -(h * h / (4.0 * EPSILON)) * xi
        u = u_a + u_s1 + u_s2
        theta_hat = np.clip(theta_hat + TS * GAMMA * phi * xi, THETA_MIN, THETA_MAX)
        e1[k] = x1 - y_d
        x1, x2 = plant_step(x1, x2, u)
    return e1


def best_time(fn, repeat: int) -> tuple[float, object]:
    best, out = math.inf, None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--duration", type=float, default=1.0, help="simulated seconds (default 1)")
    ap.add_argument("--repeat", type=int, default=5, help="runs of arrc.simulate (best is kept)")
    ap.add_argument("--python-repeat", type=int, default=1, help="runs of the Python loop")
    ap.add_argument("--tolerance", type=float, default=1e-7, help="max |Δe1| allowed, m")
    args = ap.parse_args()

    import arrc  # the module under comparison

    t_rs, res = best_time(
        lambda: arrc.simulate("tracking", "arc", duration=args.duration), args.repeat
    )
    t_py, e_py = best_time(lambda: simulate_python(args.duration), args.python_repeat)
    e_rs = np.asarray(res.e)
    n = min(len(e_rs), len(e_py))
    diff = float(np.max(np.abs(e_rs[:n] - e_py[:n]))) if n else math.inf
    scale = float(np.max(np.abs(e_rs[:n]))) if n else 0.0
    samples = len(e_rs)
    print(f"scenario tracking, controller arc, {args.duration:g} s simulated ({samples} samples)")
    print(
        f"arrc.simulate   : {t_rs * 1e3:9.2f} ms  ({args.duration / t_rs:8.0f}x real time, "
        f"{t_rs / samples * 1e9:7.0f} ns/sample)"
    )
    print(
        f"python + numpy  : {t_py * 1e3:9.2f} ms  ({args.duration / t_py:8.1f}x real time, "
        f"{t_py / samples * 1e6:7.1f} us/sample)"
    )
    print(f"ratio           : {t_py / t_rs:9.0f}x  (goal >= 100x)")
    print(
        f"max |e1_arrc - e1_python| = {diff:.3e} m over {n} samples "
        f"(max |e1| = {scale:.3e} m, tolerance {args.tolerance:.1e} m)"
    )
    if len(e_rs) != len(e_py) or not diff <= args.tolerance:
        print("MISMATCH: the error trajectories differ", file=sys.stderr)
        return 1
    print("trajectories agree")
    return 0


if __name__ == "__main__":
    sys.exit(main())
