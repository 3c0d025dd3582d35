"""Type stubs of the extension module ``arrc._arrc`` (written by hand, kept beside the code).

The controller keywords are the fields of the arrc-core parameter structs (``defaults()`` gives
their values, the paper's) plus a few *loop arguments* (``loop_defaults()``) that the simulator
takes from the scenario. ``None`` for a settings keyword means its default. A test
(tests/test_surface.py) checks that these signatures, ``defaults()`` and the keywords
``simulate`` accepts are the same set.
"""

import os
from typing import Any, BinaryIO, Literal, Optional, Sequence, Union

import numpy as np
import numpy.typing as npt

__version__: str
"""Whether this build reads and writes MCAP logs (``read_mcap``, ``SimResult.to_mcap``)."""
CONTROLLERS: tuple[str, ...]
"""Controller names accepted by ``simulate``: ``dtrc``, ``arrc``, ``arrc-q``, ``arc``, ``pid``."""

_F64 = npt.NDArray[np.float64]
_Arr = Union[npt.ArrayLike, Sequence[float]]
_Path = Union[str, "os.PathLike[str]"]
# What read_mcap/read_metadata read: a path, the log's bytes, or a binary file object.
_Log = Union[_Path, bytes, bytearray, memoryview, BinaryIO]
_Sign = Literal["smooth", "exact"]
_SignVelocity = Literal["desired", "measured"]

class Controller:
    """The common base of the controller classes (not built directly).

    ``step`` runs one sample; ``step_parts`` returns every signal of the controller by its own
    name (``signals``: ``u`` first, then its terms, then its estimate), plus ``held`` and
    ``rejected``; ``step_array`` runs whole arrays (GIL released, Ctrl-C raises
    KeyboardInterrupt). A non-finite input returns ``u = 0``, leaves the estimate and is
    flagged ``held``; a reading DTRC's ``v_max`` test rejects repeats the last output and is
    flagged ``rejected``."""

    def step(self, t: float, y: float, v: float, y_d: float, v_d: float, a_d: float) -> float:
        """One sample (time s, measured position m and velocity m/s, desired position,
        velocity, acceleration); returns u."""
    def step_parts(
        self, t: float, y: float, v: float, y_d: float, v_d: float, a_d: float
    ) -> dict[str, Any]:
        """As ``step``: every signal (float), the estimate by its name (1-D array), ``held``
        and ``rejected`` (bool)."""
    def step_array(
        self, t: _Arr, y: _Arr, v: _Arr, y_d: _Arr, v_d: _Arr, a_d: _Arr
    ) -> dict[str, npt.NDArray[Any]]:
        """Steps every sample of equal-length 1-D arrays in order: every signal (float64),
        the estimate by its name (samples × N, the value after each sample), ``held`` and
        ``rejected`` (bool)."""
    def reset(self) -> None:
        """Back to the initial state."""
    def output(self, t: float, y: float, v: float, y_d: float, v_d: float, a_d: float) -> float:
        """The u the next ``step`` with these inputs would return, without changing the state
        (ARRC forms compute it on their state, without copying their memory; the others step a
        copy): for simulators that evaluate outputs several times per sample."""
    def get_state(self) -> _F64:
        """The state (estimates, memories, integrators, indices; not the parameters) as a flat
        float64 array: ``set_state`` of a controller built from the same ``params`` continues
        exactly from here."""
    def set_state(self, state: _Arr) -> None:
        """Restores a ``get_state`` array; a wrong length, an index out of range or a flag
        other than 0/1 raises ``ValueError`` and leaves the controller unchanged."""
    def __getnewargs_ex__(self) -> tuple[tuple[()], dict[str, Any]]:
        """``copy.copy``, ``copy.deepcopy`` and ``pickle`` rebuild the class from ``params``
        and restore ``__getstate__``: parameters and memory, so a restored controller continues
        exactly. A controller may be shared by threads: its calls run one at a time."""
    def __getstate__(self) -> tuple[_F64, _F64]: ...
    def __setstate__(self, state: tuple[_Arr, _Arr]) -> None: ...
    @property
    def estimate(self) -> _F64:
        """A copy of the current estimate (its initial value before the first sample; empty
        for DTRC and PID). Also available by its own name (``theta_hat``, ``phi_hat``)."""
    @property
    def memory(self) -> _F64:
        """A copy of the repetitive memory (ARRC's φ̂_d slots, DTRC's history), else empty."""
    @property
    def params(self) -> dict[str, Any]:
        """Every setting (defaults filled in) and loop argument: ``type(c)(**c.params)``
        builds an equal controller."""
    @property
    def signals(self) -> tuple[str, ...]:
        """The keys of ``step_parts`` besides ``held`` and ``rejected``."""
    def __getattr__(self, name: str) -> _F64: ...

class ARC(Controller):
    """Smooth-basis ARC for the linear motor, (48)-(51): ``u = -Φᵀθ̂ + u_s1 + u_s2``,
    ``Φ = [1, cos ωt, sin ωt, -sgn(v)]``. Signals u, u_a, u_s1, u_s2, xi; estimate
    ``theta_hat`` (4). ``u_max`` (V): an output limit (saturated samples are reported); None:
    unlimited. Loop arguments: ``ts`` (s), ``period`` (s; ω = 2π/period when ``omega``
    is None), defaults from the ``tracking`` preset."""

    def __init__(
        self,
        *,
        d_max: Optional[float] = ...,
        epsilon: Optional[float] = ...,
        gamma: Optional[_Arr] = ...,
        h: Optional[float] = ...,
        k: Optional[float] = ...,
        k_a: Optional[float] = ...,
        k_e: Optional[float] = ...,
        l1: Optional[float] = ...,
        omega: Optional[float] = ...,
        sign: Optional[_Sign] = ...,
        sign_velocity: Optional[_SignVelocity] = ...,
        sign_velocity_scale: Optional[float] = ...,
        theta_hat0: Optional[_Arr] = ...,
        theta_max: Optional[_Arr] = ...,
        theta_min: Optional[_Arr] = ...,
        u_max: Optional[float] = ...,
        ts: float = ...,
        period: float = ...,
    ) -> None: ...
    @classmethod
    def defaults(cls) -> dict[str, Any]: ...
    @classmethod
    def loop_defaults(cls) -> dict[str, Any]: ...
    @property
    def theta_hat(self) -> _F64: ...

class ARRC(Controller):
    """Point-to-point ARRC for the linear motor, (5), (52): (49) with ``u_a = -φ̂_d(t)``.
    Signals u, u_a, u_s1, u_s2, xi; estimate ``phi_hat`` (1). Loop arguments: ``ts`` (s),
    ``period_samples`` (the memory has period_samples // decimation slots), defaults from the
    ``tracking`` preset."""

    def __init__(
        self,
        *,
        d_max: Optional[float] = ...,
        decimation: Optional[int] = ...,
        epsilon: Optional[float] = ...,
        gamma: Optional[float] = ...,
        h: Optional[float] = ...,
        k: Optional[float] = ...,
        k_a: Optional[float] = ...,
        k_e: Optional[float] = ...,
        l1: Optional[float] = ...,
        outlier_ratio: Optional[float] = ...,
        phi_hat0: Optional[float] = ...,
        phi_max: Optional[float] = ...,
        phi_min: Optional[float] = ...,
        q: Optional[_Arr] = ...,
        u_max: Optional[float] = ...,
        ts: float = ...,
        period_samples: int = ...,
    ) -> None: ...
    @classmethod
    def defaults(cls) -> dict[str, Any]: ...
    @classmethod
    def loop_defaults(cls) -> dict[str, Any]: ...
    @property
    def phi_hat(self) -> _F64: ...

class DTRC(Controller):
    """DTRC (53) ``Gr = k_r q⁻ᴺ A Q / (B (1 - Q q⁻ᴺ))`` on its baseline PD: ``u_r = Gr (y_d -
    y)`` is added to the PD's reference. Signals u, u_r (m), u_p, u_i, u_d; no estimate. The
    baseline gains left None are matched to B/A on ``nominal_mass``/``nominal_damping``; ``n``
    None is ``period_samples``. Loop arguments: ``ts``, ``period_samples``, ``nominal_mass``,
    ``nominal_damping``, defaults from the ``regulation`` preset."""

    def __init__(
        self,
        *,
        a: Optional[_Arr] = ...,
        b: Optional[_Arr] = ...,
        integral_limit: Optional[float] = ...,
        k_r: Optional[float] = ...,
        kd: Optional[float] = ...,
        kd_ref: Optional[float] = ...,
        ki: Optional[float] = ...,
        kp: Optional[float] = ...,
        n: Optional[int] = ...,
        outlier_ratio: Optional[float] = ...,
        q: Optional[_Arr] = ...,
        u_max: Optional[float] = ...,
        v_max: Optional[float] = ...,
        ts: float = ...,
        period_samples: int = ...,
        nominal_mass: float = ...,
        nominal_damping: float = ...,
    ) -> None: ...
    @classmethod
    def defaults(cls) -> dict[str, Any]: ...
    @classmethod
    def loop_defaults(cls) -> dict[str, Any]: ...

class PID(Controller):
    """The baseline PD/PID loop alone: ``u = u_p + u_i + u_d``. Loop argument: ``ts``."""

    def __init__(
        self,
        *,
        integral_limit: Optional[float] = ...,
        kd: Optional[float] = ...,
        kd_ref: Optional[float] = ...,
        ki: Optional[float] = ...,
        kp: Optional[float] = ...,
        u_max: Optional[float] = ...,
        ts: float = ...,
    ) -> None: ...
    @classmethod
    def defaults(cls) -> dict[str, Any]: ...
    @classmethod
    def loop_defaults(cls) -> dict[str, Any]: ...

class FirstOrderARC(Controller):
    """First-order ARC (38)-(39) on system (1) with a Fourier basis (33) of ``harmonics`` m
    (N = 2m + 1 entries per vector). Signals u, u_a, u_s1, u_s2, z; estimate ``theta_hat``
    (N). Loop arguments: ``ts``, ``period`` (ω = 2π/period when ``omega`` is None), defaults
    from the ``first-order`` preset."""

    def __init__(
        self,
        *,
        d_max: Optional[float] = ...,
        epsilon: Optional[float] = ...,
        gamma: Optional[_Arr] = ...,
        h: Optional[float] = ...,
        harmonics: Optional[int] = ...,
        k_s1: Optional[float] = ...,
        omega: Optional[float] = ...,
        theta_hat0: Optional[_Arr] = ...,
        theta_max: Optional[_Arr] = ...,
        theta_min: Optional[_Arr] = ...,
        u_max: Optional[float] = ...,
        ts: float = ...,
        period: float = ...,
    ) -> None: ...
    @classmethod
    def defaults(cls) -> dict[str, Any]: ...
    @classmethod
    def loop_defaults(cls) -> dict[str, Any]: ...
    @property
    def theta_hat(self) -> _F64: ...

class FirstOrderARRC(Controller):
    """First-order ARRC (5), (9) on system (1). Signals u, u_a, u_s1, u_s2, z; estimate
    ``phi_hat`` (1). Loop arguments: ``ts``, ``period_samples``, defaults from the
    ``first-order`` preset."""

    def __init__(
        self,
        *,
        d_max: Optional[float] = ...,
        decimation: Optional[int] = ...,
        epsilon: Optional[float] = ...,
        gamma: Optional[float] = ...,
        h: Optional[float] = ...,
        k_s1: Optional[float] = ...,
        outlier_ratio: Optional[float] = ...,
        phi_hat0: Optional[float] = ...,
        phi_max: Optional[float] = ...,
        phi_min: Optional[float] = ...,
        q: Optional[_Arr] = ...,
        u_max: Optional[float] = ...,
        ts: float = ...,
        period_samples: int = ...,
    ) -> None: ...
    @classmethod
    def defaults(cls) -> dict[str, Any]: ...
    @classmethod
    def loop_defaults(cls) -> dict[str, Any]: ...
    @property
    def phi_hat(self) -> _F64: ...

class SimResult:
    """One simulation run. Every recorded signal is an attribute by its name (``signals``:
    the loop's t, y_d, v_d, a_d, y, v, x1, x2, e1, d, u_applied, then the controller's own, e.g.
    u, u_a, u_s1, u_s2, xi for ARC/ARRC, u, u_r, u_p, u_i, u_d for DTRC), plus ``e`` (= e1),
    the estimate by its name (``theta_hat`` for ARC, ``phi_hat`` for ARRC; samples × N) and
    ``estimate`` (samples × N, N = 0 for DTRC and PID). Arrays have ``len(result)`` rows (every
    ``keep_every``-th sample) and are read-only."""

    t: _F64
    y: _F64
    y_d: _F64
    e: _F64
    """Tracking error on the true position, ``x1 - y_d`` (m): what the metrics use."""
    e1: _F64
    u: _F64
    estimate: _F64
    metrics: dict[str, Any]
    """transient, final_error, convergence_time, chattering (m, m, s, V), period_s and
    per_period (list of dicts), of every sample whatever ``keep_every``."""
    signals: dict[str, dict[str, str]]
    """``{name: {"unit": ..., "description": ...}}`` of every signal and the estimate."""
    scenario: str
    """The scenario that ran, as TOML text."""
    scenario_name: str
    controller: str
    """``arc``, ``arrc``, ...; a Python controller: ``python:<module>.<qualname>`` (as the log's
    metadata names it)."""
    controller_params: dict[str, Any]
    """The controller's settings as run (defaults filled in): ``{field: value}``; ``{}`` for a
    Python controller."""
    seed: int
    held: int
    saturated: int
    #: samples whose reading DTRC's plausibility test (v_max) rejected
    rejected: int
    #: samples affected by each kind of injected fault, e.g. {"encoder-glitch": 1, ...}
    faults: dict[str, int]
    samples: int
    keep_every: int
    def __getattr__(self, name: str) -> _F64: ...
    def arrays(self) -> dict[str, _F64]: ...
    def to_mcap(
        self,
        path: _Path,
        *,
        compression: Optional[Literal["zstd", "lz4", "none"]] = None,
        precision: Optional[Literal["f64", "f32"]] = None,
    ) -> None:
        """Writes the kept samples as the run's MCAP log (the file of ``arrc-sim run --out``).
        I/O errors raise ``OSError``."""
    def to_pandas(self) -> Any:
        """The kept samples as a pandas DataFrame indexed by ``t`` (s): one column per signal,
        the estimate as ``<name>_0``, ``<name>_1``, ...; units in ``df.attrs["units"]``."""
    def to_xarray(self) -> Any:
        """The kept samples as an xarray Dataset on ``t`` (s), each variable with its ``unit``
        and ``description``; the estimate 2-D (``t`` × ``<name>_index``)."""
    def __len__(self) -> int: ...

class Plant:
    """The scenario's plant ((43), or (1) on the first-order system) with its disturbances,
    stepped one sample at a time with the simulator's integrator and zero-order hold. Units:
    m, m/s, u in V (force / 91 N/V). The scenario's faults act as in ``simulate``:
    ``actuator-limit`` clips u in ``step``; ``missed`` says that ``simulate`` holds the last u
    at sample k (the reading faults are ``Sensors``')."""

    def __init__(
        self, scenario: _Path, *, seed: Optional[int] = None,
        profile: Optional[Literal["ideal", "paper"]] = None, **overrides: Any,
    ) -> None: ...
    ts: float
    samples: int
    k: int
    """Index of the next sample (assignable)."""
    missed: bool
    """Whether a ``missed-samples`` fault is active at sample k: ``simulate`` does not step the
    controller there and holds its last u."""
    u_limit: Optional[float]
    """The active ``actuator-limit`` at sample k (V), which ``step`` clips u to; None: none."""
    t: float
    """Time of the next sample, k / sample rate (s)."""
    x1: float
    x2: float
    state: tuple[float, float]
    """The true state (x1 m, x2 m/s); assignable."""
    scenario: str
    def step(self, u: float) -> tuple[float, float]:
        """One sample with u (V) and d(t_k) held; returns the state at t_k+1."""
    def step_array(self, u: _Arr) -> dict[str, _F64]:
        """One sample per entry of u: ``t``, ``x1``, ``x2`` at the start of each, the ``d`` and
        ``u_applied`` held over it."""
    def sample_times(self, n: int) -> _F64:
        """t_k = k / sample rate for k < n, as ``simulate`` computes them."""
    def reference(self, t: float) -> tuple[float, float, float]:
        """``(y_d, v_d, a_d)`` at t."""
    def reference_array(self, t: _Arr) -> dict[str, _F64]: ...
    def reset(self) -> None: ...

class Sensors:
    """The scenario's encoder (quantised, noisy) and velocity estimator, seeded as in
    ``simulate``; on the first-order system y = x, v = 0. The scenario's reading faults
    (``encoder-dropout``, ``encoder-glitch``, ``sensor-stuck``) act at its count ``k``."""

    def __init__(
        self, scenario: _Path, *, seed: Optional[int] = None,
        profile: Optional[Literal["ideal", "paper"]] = None, **overrides: Any,
    ) -> None: ...
    k: int
    """Index of the next reading (one per ``measure``)."""
    def measure(self, x1: float) -> tuple[float, float]:
        """One sample of the true position: ``(y, v)``, with the reading faults of sample k."""
    def measure_array(self, x1: _Arr) -> tuple[_F64, _F64]: ...
    def reset(self) -> None: ...

def simulate(
    scenario: _Path,
    controller: Union[Literal["arc", "arrc", "arrc-q", "dtrc", "pid"], Controller, Any],
    *,
    seed: Optional[int] = None,
    duration: Optional[float] = None,
    profile: Optional[Literal["ideal", "paper"]] = None,
    keep_every: int = 1,
    **overrides: Union[None, bool, int, float, str, Sequence[float]],
) -> SimResult:
    """Runs a preset (``presets()``) or a scenario TOML file with one controller (GIL
    released; Ctrl-C raises ``KeyboardInterrupt``).

    ``seed``: the noise seed; ``None`` keeps the scenario's own (0 for every preset).
    ``duration`` (s) replaces the scenario's. ``profile``: ``"ideal"`` (default) or
    ``"paper"`` (the calibrated cogging and noise of ``arrc-sim paper``), before the overrides.
    ``keep_every``: keep every n-th sample in the result. ``overrides``: a keyword of the
    controller's class (its settings; ``None``: the default) or a scenario field, levels joined
    by ``__`` or ``.`` (``plant__mass=0.03``; ``plant="linear"``: friction and cogging off),
    the path of the CLI's ``--set``. ``controller`` may also be a controller object (a copy
    runs from its state) or your own: a callable ``f(t, y, v, y_d, v_d, a_d) -> u`` (V) or an
    object with such a ``step``, called once per sample (its result's ``controller`` is
    ``"python:<module>.<qualname>"``, its ``controller_params`` ``{}``, ``to_mcap`` writes its
    log; an exception stops the run at that sample and is raised as it is). Unknown names
    raise ``ValueError`` listing the allowed ones; a trace that does not fit in memory
    ``MemoryError``.

    An X-Y scenario (``xy_presets()``: ``"circle"``, ``"figure8"``, or a file with a
    ``[contour]`` table) returns a ``types.SimpleNamespace`` of both axes instead (``x``,
    ``y``, ``x_d``, ``y_d``, ``u_x``, ``u_y``, ``contour_error``, ``contour_metrics``, ...,
    and ``to_mcap(path, compression=, precision=)``: the X-Y log, the bytes of
    ``arrc-sim run --out``);
    ``controller`` is then a name on both axes, ``"pid-cc"`` or ``"X/Y"``, and ``overrides``
    are X-Y keys: ``x__plant__mass=0.08``, ``y__sensors__resolution=0.0``, ``x__k=30.0`` (a
    parameter of the X axis's controller), ``contour__radius=0.02``, ``cross_coupling__kp``
    (docs/sweeps.md § X-Y keys); an unknown key raises ``arrc.ScenarioError`` naming it."""

def design(
    scenario: _Path,
    controller: Literal["arc", "arrc", "arrc-q"] = "arc",
    *,
    l1: Optional[float] = None,
    payload_max_kg: Optional[float] = None,
    payload_sweep: Optional[Sequence[float]] = None,
    **overrides: Union[None, bool, int, float, str, Sequence[float]],
) -> dict[str, Any]:
    """Design from the bounds (``arrc-sim design``): the constants ``gammas`` (``gamma1`` ...
    ``gamma4``) of (47) for the scenario's stage, the smallest gains ``minimal`` of (50) at
    ``l1`` (None: the scenario's), the scenario's own ``settings``, the ``margins`` of each
    inequality of (50), ``holds``, ``payload_limits``, ``decay_rate``, ``h_margin``,
    ``sampled_gain`` and ``payload_sweep`` (rows at the largest payloads given, kg; else None).
    ``payload_max_kg`` widens the mass range. ``overrides`` as for ``simulate`` (the
    controller's own l1, which its gains are checked at, is ``controller__arc__l1=...``). An unknown
    scenario raises ``arrc.ScenarioError``; a bad setting, or a controller without the law
    (49), ``arrc.ParameterError``."""

def presets() -> list[str]:
    """The single-axis scenario preset names (``simulate`` returns a ``SimResult``); the X-Y
    presets are ``xy_presets()``."""

def xy_presets() -> list[str]:
    """The X-Y scenario preset names, ``["circle", "figure8"]``: ``simulate`` on one of them
    returns a ``types.SimpleNamespace`` of both axes (``x``, ``y``, ``contour_error``, ...), and
    ``sweep`` gives the X-Y columns (docs/sweeps.md § X-Y sweeps)."""

def read_mcap(
    path: _Log,
    *,
    topics: Optional[Sequence[str]] = None,
    skip_unsupported: bool = False,
    max_output_bytes: Optional[int] = None,
) -> dict[str, dict[str, Any]]:
    """Reads an MCAP log by the project's reader (the crate arrc-mcap): ``{topic: {field:
    array, "log_time": int64 ns}}``; scalar fields 1-D float64, vector fields 2-D (samples ×
    length). ``path``: a path, ``bytes`` / ``bytearray`` / ``memoryview`` (the log itself), or
    a binary file object (read from its current position). Every CRC is checked: a corrupt or
    truncated log raises ``arrc.CorruptLogError`` (a ``ValueError``), a missing file
    ``FileNotFoundError``; a channel that is neither protobuf nor JSON raises
    ``arrc.CorruptLogError`` unless ``skip_unsupported=True``. Ctrl-C raises
    ``KeyboardInterrupt`` and stops the reader (it runs on the calling thread). The columns
    returned are at most ``max_output_bytes`` (default 4 GiB) and at most 100 times the log's
    size plus 64 MiB (what a log can plausibly hold; a decompression bomb stops there with
    ``arrc.CorruptLogError``); memory that cannot be allocated raises ``MemoryError``."""

def read_metadata(path: _Log) -> dict[str, dict[str, str]]:
    """The metadata records of an MCAP log (a path, bytes or a binary file object, as for
    ``read_mcap``) by name (this project's logs have ``"arrc"``: scenario, controller,
    controller_params, seed, sample_rate_hz, version)."""

class SweepPlan:
    """A sweep checked by arrc-sim's planner (the one of ``arrc-sim sweep``): the arguments of
    ``arrc.sweep`` as a spec, every grid point applied as a whole before this returns; a
    refused spec raises ``arrc.ScenarioError`` naming the field (``grid.k[2]``, ``set.kk``,
    ``seeds[1]``, ``grid`` for values that clash together). Runs are numbered in grid order:
    the first key slowest, seeds fastest."""

    def __init__(
        self,
        scenario: _Path,
        controller: Any,
        grid: Optional[dict[str, Any]] = None,
        seeds: Union[None, int, Sequence[int]] = None,
        *,
        duration: Optional[float] = None,
        profile: Optional[str] = None,
        fixed: Optional[dict[str, Any]] = None,
    ) -> None: ...
    def __len__(self) -> int: ...
    @property
    def keys(self) -> list[str]:
        """The grid keys, in grid order."""
    @property
    def values(self) -> list[list[Any]]:
        """Each key's values (float, int, bool, str; tuples for vectors), in key order."""
    @property
    def seeds(self) -> list[int]:
        """The seeds, in order."""
    @property
    def columns(self) -> list[str]:
        """The table's columns, those of ``arrc-sim sweep``'s CSV: ``run``, the keys, ``seed``,
        the metrics and counts."""
    @property
    def controller(self) -> str:
        """``arc``, ...; a Python controller: ``python:<module>.<qualname>``."""
    @property
    def python(self) -> bool:
        """Whether the controller is a Python one (each run steps a ``copy.deepcopy`` of it
        with the GIL held)."""
    def task(self, run: int) -> SweepPoint:
        """Run ``run`` (``0 <= run < len(plan)``) as a picklable point."""

class SweepPoint:
    """One run of a sweep, self-contained (its scenario inline); pickles as its TOML text."""

    def __init__(self, index: int, toml: str, controller: Any = None) -> None: ...
    @property
    def index(self) -> int:
        """The run's index in grid order."""
    def run(self) -> tuple[Union[int, float, bool], ...]:
        """Runs it (GIL released; Ctrl-C raises ``KeyboardInterrupt``): ``(seed, *metrics)``
        in the order of ``SweepPlan.columns``; a failure names the run and its point."""
