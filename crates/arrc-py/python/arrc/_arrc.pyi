"""Type stubs of the extension module ``arrc._arrc`` (written by hand, kept beside the code)."""

import os
from typing import Any, Literal, Optional, Sequence, TypedDict, Union

import numpy as np
import numpy.typing as npt

__version__: str
CONTROLLERS: tuple[str, ...]
"""Controller names accepted by ``simulate``: ``("arc", "arrc", "dtrc", "pid")``."""

_F64 = npt.NDArray[np.float64]
_Arr = Union[npt.ArrayLike, Sequence[float]]
_Path = Union[str, "os.PathLike[str]"]

class StepParts(TypedDict):
    u: float
    u_a: float
    u_s1: float
    u_s2: float
    xi: float
    held: bool

class DtrcParts(TypedDict):
    u: float
    u_r: float
    u_p: float
    u_i: float
    u_d: float
    held: bool

class ARC:
    """Smooth-basis adaptive robust controller for the linear motor, paper (48)-(51).

    ``u = -Φᵀθ̂ + u_s1 + u_s2`` with ``Φ = [1, cos ωt, sin ωt, -sgn(v)]``,
    ``u_s1 = -kξ - k_e e1 - k_a e1²ξ``, ``u_s2 = -(h²/4ε)ξ``, ``ξ = ė1 + l1 e1``, and
    ``θ̂ ← clamp(θ̂ + ts Γ Φ ξ, θmin, θmax)`` after each sample. ``h=None`` evaluates
    ``‖θmax-θmin‖·‖Φ‖ + d_max`` at every sample. The friction sign is ``tanh(v/scale)``
    (``sign="smooth"``) or ``sgn(v)`` (``"exact"``) of the desired or measured velocity.
    Defaults are the paper's (51) at 10 kHz; ``omega=2π`` suits the 1 s tracking tasks,
    use ``200π`` for the 100 Hz regulation task. A bad value raises ``ValueError`` naming it.
    """

    def __init__(
        self,
        *,
        l1: float = 400.0,
        k: float = 25.0,
        k_e: float = 25.0,
        k_a: float = 25.0,
        epsilon: float = 500.0,
        d_max: float = 1.0,
        theta_min: _Arr = (-2.0, -2.0, -2.0, 0.0),
        theta_max: _Arr = (2.0, 2.0, 2.0, 0.15),
        theta_hat0: _Arr = (0.0, 0.0, 0.0, 0.1),
        gamma: _Arr = (1000.0, 1000.0, 1000.0, 0.0),
        h: Optional[float] = None,
        ts: float = 1e-4,
        omega: float = 6.283185307179586,
        sign: Literal["smooth", "exact"] = "smooth",
        sign_velocity: Literal["desired", "measured"] = "desired",
        sign_velocity_scale: float = 1e-3,
    ) -> None: ...
    def step(self, t: float, y: float, v: float, y_d: float, v_d: float, a_d: float) -> float:
        """One sample (time s, measured position m and velocity m/s, desired position,
        velocity, acceleration); returns u (V). A non-finite input returns 0 and leaves θ̂."""
    def step_parts(
        self, t: float, y: float, v: float, y_d: float, v_d: float, a_d: float
    ) -> StepParts:
        """As ``step``, returning u and its parts u_a, u_s1, u_s2, ξ and whether it was held."""
    def step_array(
        self, t: _Arr, y: _Arr, v: _Arr, y_d: _Arr, v_d: _Arr, a_d: _Arr
    ) -> dict[str, npt.NDArray[Any]]:
        """Steps every sample of equal-length 1-D arrays in order (GIL released). Returns
        ``u, u_a, u_s1, u_s2, xi`` (float64), ``held`` (bool) and ``theta_hat`` (samples × 4,
        the estimate after each sample's update)."""
    def reset(self) -> None:
        """θ̂ back to θ̂(0)."""
    def regressor(self, t: float, v: float = 0.0, v_d: float = 0.0, a_d: float = 0.0) -> _F64:
        """Φ at one sample, shape (4,)."""
    @property
    def theta_hat(self) -> _F64:
        """A copy of the current estimate θ̂, shape (4,)."""
    @property
    def params(self) -> dict[str, Any]:
        """The parameters; ``ARC(**arc.params)`` builds an equal controller."""

class ARRC:
    """Point-to-point adaptive robust repetitive controller for the motor: (49) with
    ``u_a = -φ̂_d(t)`` and the learning law (5) ``φ̂_d(t) = Proj(φ̂_d(t-T) + Γξ)``, parameters
    (52). The memory has ``period_samples // decimation`` slots (learning every
    ``decimation``-th sample); ``period_samples`` must be a multiple of ``decimation``."""

    def __init__(
        self,
        *,
        l1: float = 200.0,
        k: float = 20.0,
        k_e: float = 20.0,
        k_a: float = 20.0,
        epsilon: float = 1.0,
        gamma: float = 50.0,
        phi_min: float = -2.0,
        phi_max: float = 2.0,
        phi_hat0: float = 0.0,
        d_max: float = 1.0,
        h: Optional[float] = None,
        decimation: int = 4,
        period_samples: int = 10000,
    ) -> None: ...
    def step(self, t: float, y: float, v: float, y_d: float, v_d: float, a_d: float) -> float: ...
    def step_parts(
        self, t: float, y: float, v: float, y_d: float, v_d: float, a_d: float
    ) -> StepParts: ...
    def step_array(
        self, t: _Arr, y: _Arr, v: _Arr, y_d: _Arr, v_d: _Arr, a_d: _Arr
    ) -> dict[str, npt.NDArray[Any]]:
        """As ``ARC.step_array``; instead of theta_hat, ``phi_hat`` (the φ̂_d used at each
        sample)."""
    def reset(self) -> None: ...
    @property
    def memory(self) -> _F64:
        """A copy of the one-period memory φ̂_d, slot 0 first."""
    @property
    def phi_hat(self) -> float:
        """φ̂_d of the slot the next sample uses."""
    @property
    def index(self) -> int:
        """The slot the next sample uses."""
    @property
    def params(self) -> dict[str, Any]: ...

class DTRC:
    """Discrete-time repetitive controller (53)
    ``Gr = k_r q⁻ᴺ A Q / (B (1 - Q q⁻ᴺ))`` around a baseline PD: ``u_r = Gr (y_d - y)`` is added
    to the PD's reference. Unless ``kp, kd, kd_ref`` are all given, the PD is designed so that
    its nominal closed loop on ``mass·ÿ = u - damping·ẏ`` has the poles and zero of B/A."""

    def __init__(
        self,
        *,
        a: _Arr = (1.0, -1.96, 0.9608),
        b: _Arr = (0.0151, -0.01431),
        q: _Arr = (0.25, 0.5, 0.25),
        k_r: float = 1.0,
        n: int = 100,
        kp: Optional[float] = None,
        kd: Optional[float] = None,
        kd_ref: Optional[float] = None,
        ki: float = 0.0,
        integral_limit: Optional[float] = None,
        mass: float = 0.025,
        damping: float = 0.1,
        ts: float = 1e-4,
    ) -> None: ...
    def step(self, t: float, y: float, v: float, y_d: float, v_d: float, a_d: float) -> float: ...
    def step_parts(
        self, t: float, y: float, v: float, y_d: float, v_d: float, a_d: float
    ) -> DtrcParts: ...
    def step_array(
        self, t: _Arr, y: _Arr, v: _Arr, y_d: _Arr, v_d: _Arr, a_d: _Arr
    ) -> dict[str, npt.NDArray[Any]]:
        """Returns ``u, u_r, u_p, u_i, u_d`` (float64) and ``held`` (bool)."""
    def reset(self) -> None: ...
    @property
    def u_r(self) -> float:
        """The last repetitive offset u_r (m)."""
    @property
    def history(self) -> _F64:
        """A copy of the internal-model memory over the last N samples (ring order)."""
    @property
    def params(self) -> dict[str, Any]: ...

class SimResult:
    """One simulation run. Arrays have one entry per sample (``len(result)``) and are read-only
    (``to_mcap`` writes the run itself; copy an array to change it)."""

    t: _F64
    y_d: _F64
    v_d: _F64
    a_d: _F64
    y: _F64
    v: _F64
    x1: _F64
    x2: _F64
    e: _F64
    """Tracking error on the true position, ``x1 - y_d`` (m): what the metrics use."""
    e1: _F64
    xi: _F64
    u: _F64
    u_a: _F64
    u_s1: _F64
    u_s2: _F64
    u_applied: _F64
    d: _F64
    theta_hat: _F64
    """Estimates, samples × N."""
    metrics: dict[str, Any]
    """transient, final_error, convergence_time, chattering (m, m, s, V), period_s and
    per_period (list of dicts: index, start_time, samples, complete, max_abs_e1, rms_e1,
    rms_du)."""
    scenario: str
    """The scenario that ran, as TOML text."""
    scenario_name: str
    controller: str
    controller_params: str
    seed: int
    held: int
    def arrays(self) -> dict[str, _F64]: ...
    def to_mcap(self, path: _Path) -> None:
        """Writes the run's MCAP log (the same file as ``arrc-sim run --out``)."""
    def __len__(self) -> int: ...

def simulate(
    scenario: _Path,
    controller: Literal["arc", "arrc", "dtrc", "pid"],
    *,
    seed: Optional[int] = None,
    duration: Optional[float] = None,
    profile: Optional[Literal["ideal", "paper"]] = None,
    **overrides: Union[bool, int, float, str, Sequence[float]],
) -> SimResult:
    """Runs a preset (``presets()``) or a scenario TOML file with one controller (GIL released).

    ``seed``: the noise seed; ``None`` (default) keeps the scenario's own (0 for every preset).
    ``duration`` (s) replaces the scenario's.
    ``profile``: ``"ideal"`` (default: the scenario as it is) or ``"paper"`` (the calibrated
    cogging and noise of ``arrc-sim paper``), applied before the overrides.
    ``overrides``: a parameter of the chosen controller (``k=30``, ``gamma=[...]``,
    ``decimation=1``) or a scenario field, levels joined by ``__`` (``plant__mass=0.03``,
    ``sensors__position_noise_std=1e-6``). Unknown names raise ``ValueError`` listing the
    allowed ones."""

def presets() -> list[str]:
    """The scenario preset names."""

def read_mcap(
    path: _Path, *, topics: Optional[Sequence[str]] = None, skip_unsupported: bool = False
) -> dict[str, dict[str, Any]]:
    """Reads the JSON channels of any MCAP file: ``{topic: {field: array, "log_time": int64 ns}}``.

    Nested objects are flattened with ``.``; numbers → float64 (NaN where null or absent),
    booleans → bool (float64 with NaN if absent somewhere), arrays of numbers → 2-D float64
    (samples × length; different lengths → ``ValueError`` naming the field), strings →
    ``list[str | None]``, anything else → a list of Python objects. Messages are in log-time
    order. A non-json channel raises ``ValueError`` naming its topic and encoding unless
    ``skip_unsupported=True``; a file that is not MCAP (or is truncated) raises ``ValueError``
    naming it; a missing file ``FileNotFoundError``."""

def read_metadata(path: _Path) -> dict[str, dict[str, str]]:
    """The metadata records of an MCAP file by name (this project's logs have ``"arrc"``:
    scenario, controller, controller_params, seed, sample_rate_hz, version)."""
