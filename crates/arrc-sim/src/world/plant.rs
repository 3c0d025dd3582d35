//! The linear-motor plant (43) of the paper:
//!
//! ```text
//! ẋ1 = x2,
//! M ẋ2 = u − B x2 − F_fn(x2) − F_EM(x1, x2) + d(x, t),      y = x1,  u in volts.
//! ```
//!
//! The paper gives no plant numbers; the defaults of [`PlantParams`] are those of
//! docs/model.md § Plant (M, B and A_f as in public course code for the same kind of stage, the
//! rest ours). Forces are expressed in
//! volts (force divided by the force constant, ≈ 91 N/V), masses in V·s²/m.
//!
//! * Friction `F_fn(v) = (A_f + A_s·exp(−(v/v_s)²)) · tanh(v/v_ε)`: Coulomb friction A_f plus a
//!   Stribeck bump A_s that decays with the Stribeck velocity v_s, multiplied by a smooth sign so
//!   that the fixed-step integrator sees a Lipschitz right-hand side. v_ε = 1e-4 m/s by default:
//!   the friction is within 1 % of ±(A_f + A_s) above 0.27 mm/s, far below the paper's velocities.
//! * Cogging/ripple `F_EM(x1) = Σ_k A_k sin(2π k x1 / p + φ_k)` with pitch p = 0.06 m; the default
//!   has a first harmonic of 0.02 V and a second of 0.005 V. It depends on position only (the
//!   `x2` argument of (43) is not used by this model).
//! * The actuator is a zero-order hold with saturation: the saturated input is held constant over
//!   the whole sample while the state is integrated by the scenario's [`Integrator`]: classic RK4
//!   over `substeps` equal sub-steps (`rk4x4`, the default), or, in the samples that provably
//!   stay away from a velocity reversal, the solution's Taylor series in time where the friction
//!   is exactly `A_f·sign(v)` and one RK4 step elsewhere, and `rk4x4` in the others (`adaptive`;
//!   docs/model.md § Plant says what was measured).
//!
//! [`Plant::step`] allocates nothing and, with `rk4x4` (and in `adaptive`'s samples near a
//! reversal), calls `sin_cos` once per sample for the cogging term: at
//! the sample's start position it builds the degree-5 Taylor polynomial of F_EM (harmonics by the
//! angle-addition recurrence) and evaluates that polynomial at the RK4 stages. While the highest
//! harmonic's phase moves less than 0.01 rad within the sample (up to ≈ 0.5 m/s at 10 kHz with
//! the default pitch and harmonics) this is exact to rounding (truncation < 1.4e-15 of the
//! amplitude); beyond that the stages evaluate F_EM directly. `adaptive`'s one-step and sliding
//! samples use a degree-7 polynomial with a 0.05 rad reach instead, kept over the samples that
//! stay within it.

use serde::{Deserialize, Serialize};

use crate::error::{positive, Result, SimError};

/// Force constant of the stage used for the payload preset (docs/model.md § Plant): ≈ 91 N/V,
/// so a payload of m kg adds m / 91 V·s²/m to the mass M.
pub const FORCE_CONSTANT_N_PER_V: f64 = 91.0;

/// Largest allowed number of RK4 sub-steps per sample.
pub const MAX_SUBSTEPS: u32 = 10_000;

/// Largest allowed cogging harmonic order.
pub const MAX_COGGING_ORDER: u32 = 64;

/// Largest value of `h·λ` (RK4 sub-step times the friction stiffness) accepted by
/// [`PlantParams::check_sample_time`]; classic RK4 is stable on the real axis up to ≈ 2.785.
pub const MAX_STIFFNESS_STEP: f64 = 2.5;

/// One harmonic of the cogging/ripple force `A sin(2π k x1 / p + φ)` of (43).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CoggingHarmonic {
    /// Harmonic order k (1 = the fundamental of the magnet pitch), 1..=64.
    pub order: u32,
    /// Amplitude A_k in volts.
    pub amplitude: f64,
    /// Phase φ_k in radians (default 0).
    #[serde(default)]
    pub phase: f64,
}

/// How [`Plant::step`] integrates (43) over one sample (docs/model.md § Plant, "Integration").
///
/// Read once from the scenario (`[plant] integrator = "..."`, `--set plant.integrator=rk4x4`,
/// Python `**{"plant.integrator": "rk4x4"}`); an unknown name is refused by serde with the list
/// of allowed names.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Integrator {
    /// Classic RK4 over `substeps` equal sub-steps in every sample (4 by default). The default.
    #[default]
    Rk4x4,
    /// Three kinds of sample, chosen from the state and the input (see [`Plant::step`]):
    /// where the friction is exactly `A_f·sign(v)` over the whole sample (sliding), the
    /// solution's Taylor series in time; where the friction sign is not stiff (the velocity
    /// provably stays beyond 10 v_ε), one RK4 step; near a velocity reversal, RK4 over
    /// `substeps` sub-steps, exactly as `rk4x4`. Unlogged tracking loops about 2× faster, x1
    /// within 3.5e-15 m of `rk4x4` on the paper's experiments; not the default, because neither
    /// is within 1 nm of the reference (RK4 with 256 sub-steps) where the stage sticks and
    /// slips, `rk4x4` up to 5.5 nm after one sample (docs/model.md § Plant).
    Adaptive,
}

impl Integrator {
    /// Every integrator, in the order of the docs.
    pub const ALL: [Integrator; 2] = [Integrator::Rk4x4, Integrator::Adaptive];

    /// The name a scenario uses.
    pub fn name(self) -> &'static str {
        match self {
            Integrator::Rk4x4 => "rk4x4",
            Integrator::Adaptive => "adaptive",
        }
    }
}

/// Physical parameters of the linear-motor plant (43), all in volts, metres and seconds.
///
/// Every field has a default (docs/model.md § Plant), so a scenario file may give only the
/// ones it changes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PlantParams {
    /// Mass M of the coil assembly without load, V·s²/m (default 0.025).
    pub mass: f64,
    /// Extra mass of a payload, V·s²/m (default 0; the 9.1 kg payload is 0.1, see
    /// [`PlantParams::with_payload_kg`]). The plant's mass is `mass + payload_mass`.
    pub payload_mass: f64,
    /// Viscous damping B, V·s/m (default 0.1).
    pub viscous_friction: f64,
    /// Coulomb friction amplitude A_f, V (default 0.1).
    pub coulomb_friction: f64,
    /// Extra static (Stribeck) friction A_s on top of A_f at zero velocity, V (default 0.02).
    pub stribeck_friction: f64,
    /// Stribeck velocity v_s, m/s (default 0.002).
    pub stribeck_velocity: f64,
    /// Velocity scale v_ε of the smooth sign tanh(v/v_ε), m/s (default 1e-4).
    pub sign_velocity: f64,
    /// Magnet pitch p of the cogging force, m (default 0.06).
    pub cogging_pitch: f64,
    /// Harmonics of the cogging force (default: order 1, 0.02 V and order 2, 0.005 V).
    pub cogging: Vec<CoggingHarmonic>,
    /// Actuator saturation |u| ≤ saturation, V (default 10).
    pub saturation: f64,
    /// RK4 sub-steps per sample, 1..=10 000 (default 4): in every sample with `rk4x4`, in the
    /// samples near a velocity reversal with `adaptive`.
    pub substeps: u32,
    /// The integrator of [`Plant::step`] (default `rk4x4`, RK4 over `substeps` sub-steps in
    /// every sample; `adaptive`, a Taylor series or one RK4 step in the samples away from
    /// velocity reversals).
    pub integrator: Integrator,
    /// Initial position x1(0), m (default 0).
    pub initial_position: f64,
    /// Initial velocity x2(0), m/s (default 0).
    pub initial_velocity: f64,
}

impl Default for PlantParams {
    fn default() -> Self {
        Self {
            mass: 0.025,
            payload_mass: 0.0,
            viscous_friction: 0.1,
            coulomb_friction: 0.1,
            stribeck_friction: 0.02,
            stribeck_velocity: 0.002,
            sign_velocity: 1e-4,
            cogging_pitch: 0.06,
            cogging: vec![
                CoggingHarmonic {
                    order: 1,
                    amplitude: 0.02,
                    phase: 0.0,
                },
                CoggingHarmonic {
                    order: 2,
                    amplitude: 0.005,
                    phase: 0.0,
                },
            ],
            saturation: 10.0,
            substeps: 4,
            integrator: Integrator::default(),
            initial_position: 0.0,
            initial_velocity: 0.0,
        }
    }
}

impl PlantParams {
    /// The plant's total mass `mass + payload_mass`, V·s²/m.
    pub fn total_mass(&self) -> f64 {
        self.mass + self.payload_mass
    }

    /// Sets `payload_mass` for a payload of `kg` kilograms, using the force constant
    /// [`FORCE_CONSTANT_N_PER_V`] (9.1 kg gives 0.1 V·s²/m, so M ≈ 0.125).
    pub fn with_payload_kg(mut self, kg: f64) -> Self {
        self.payload_mass = kg / FORCE_CONSTANT_N_PER_V;
        self
    }

    /// A linear plant: friction and cogging off (only M and B remain).
    pub fn linear(mut self) -> Self {
        self.coulomb_friction = 0.0;
        self.stribeck_friction = 0.0;
        self.cogging.clear();
        self
    }

    /// Checks every field; error field names are prefixed with `plant.`.
    pub fn validate(&self) -> Result<()> {
        use crate::world::ranges::{check, check_with, Range, PHASE, VOLTS};
        const FRICTION: Range = Range::closed(0.0, 1e3, "V");
        check(
            "plant.mass",
            self.mass,
            Range::open_closed(0.0, 1e3, "V·s²/m"),
        )?;
        check(
            "plant.payload_mass",
            self.payload_mass,
            Range::closed(0.0, 1e3, "V·s²/m"),
        )?;
        check(
            "plant.viscous_friction",
            self.viscous_friction,
            Range::closed(0.0, 1e4, "V·s/m"),
        )?;
        check("plant.coulomb_friction", self.coulomb_friction, FRICTION)?;
        check("plant.stribeck_friction", self.stribeck_friction, FRICTION)?;
        check(
            "plant.stribeck_velocity",
            self.stribeck_velocity,
            Range::closed(1e-9, 10.0, "m/s"),
        )?;
        check(
            "plant.sign_velocity",
            self.sign_velocity,
            Range::closed(1e-9, 1.0, "m/s"),
        )?;
        check(
            "plant.cogging_pitch",
            self.cogging_pitch,
            Range::closed(1e-6, 10.0, "m"),
        )?;
        for (i, h) in self.cogging.iter().enumerate() {
            if h.order == 0 || h.order > MAX_COGGING_ORDER {
                return Err(SimError::InvalidParameter {
                    field: format!("plant.cogging[{i}].order"),
                    value: f64::from(h.order),
                    allowed: "an integer in 1..=64",
                });
            }
            check_with(
                || format!("plant.cogging[{i}].amplitude"),
                h.amplitude,
                VOLTS,
            )?;
            check_with(|| format!("plant.cogging[{i}].phase"), h.phase, PHASE)?;
        }
        check(
            "plant.saturation",
            self.saturation,
            Range::open_closed(0.0, 1e3, "V"),
        )?;
        if self.substeps == 0 || self.substeps > MAX_SUBSTEPS {
            return Err(SimError::InvalidParameter {
                field: "plant.substeps".into(),
                value: f64::from(self.substeps),
                allowed: "an integer in 1..=10000",
            });
        }
        check(
            "plant.initial_position",
            self.initial_position,
            Range::closed(-10.0, 10.0, "m"),
        )?;
        check(
            "plant.initial_velocity",
            self.initial_velocity,
            Range::closed(-100.0, 100.0, "m/s"),
        )?;
        Ok(())
    }

    /// Checks that the sample time `ts` is positive and that RK4 with `substeps` sub-steps is
    /// stable for the stiffness of the smooth friction sign,
    /// `λ = (B + (A_f + A_s)/v_ε) / M`: requires `(ts/substeps)·λ ≤ 2.5`.
    /// With the defaults at 10 kHz, `h·λ ≈ 1.2`.
    pub fn check_sample_time(&self, ts: f64) -> Result<()> {
        positive("sample time (1 / sample_rate_hz)", ts)?;
        let lambda = self.stiffness();
        let h = ts / f64::from(self.substeps.max(1));
        if h * lambda > MAX_STIFFNESS_STEP {
            let needed = (ts * lambda / MAX_STIFFNESS_STEP).ceil();
            return Err(SimError::Inconsistent {
                field: "plant.substeps".into(),
                reason: format!(
                    "the RK4 sub-step {h:e} s times the friction stiffness {lambda:.4e} 1/s is \
                     {:.3}, above {MAX_STIFFNESS_STEP} (RK4 stability); use plant.substeps >= \
                     {needed} or a larger plant.sign_velocity",
                    h * lambda
                ),
            });
        }
        Ok(())
    }

    /// Largest slope of the velocity equation, `(B + (A_f + A_s)/v_ε) / M`, in 1/s.
    pub fn stiffness(&self) -> f64 {
        (self.viscous_friction
            + (self.coulomb_friction + self.stribeck_friction) / self.sign_velocity)
            / self.total_mass()
    }
}

/// The plant's state and the input it applied during the last sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlantOutput {
    /// True position x1 at the end of the sample, m.
    pub x1: f64,
    /// True velocity x2 at the end of the sample, m/s.
    pub x2: f64,
    /// The saturated input held over the sample, V.
    pub u_applied: f64,
}

/// Largest phase change (rad) of the highest cogging harmonic for which the in-sample degree-5
/// Taylor polynomial is used; its truncation error is below 0.01⁶/720 ≈ 1.4e-15 of the amplitude.
const TAYLOR_LIMIT: f64 = 0.01;

/// `adaptive`: the phase (rad) of the highest cogging harmonic over which the degree-7 Taylor
/// polynomial of the one-step samples is used; truncation below 0.05⁸/8! ≈ 1e-15 of the
/// amplitude, and it serves several samples at the paper's speeds.
const WIDE_TAYLOR_LIMIT: f64 = 0.05;

/// `adaptive`: the friction sign counts as smooth where |v| ≥ this many v_ε (there
/// `sech²(10) ≈ 8e-9`: the sign's slope is below 1e-8 of its value at v = 0).
const SMOOTH_SIGN_RATIO: f64 = 10.0;

/// `adaptive`: the largest velocity change per one-step sample within the Stribeck bump, in
/// units of v_s (the bump's derivatives scale with 1/v_s).
const BUMP_STEP: f64 = 0.1;

/// Beyond `q² = (v/v_s)² > 40` the Stribeck bump is taken as 0 ([`Plant::friction`]).
const BUMP_EXPONENT: f64 = 40.0;

/// [`Plant::friction`] rounds `tanh(v/v_ε)` to ±1 (and skips the call) where `|v/v_ε|` is at
/// least this (`tanh` rounds to exactly ±1 in f64 from 19.1).
const SIGN_SATURATION: f64 = 19.5;

/// `adaptive`: a sample slides (the friction is exactly `A_f·sign(v)` in f64 over all of it)
/// when the velocity provably stays beyond `20 v_ε` and `6.4 v_s` (6.4² = 40.96): margins over
/// [`SIGN_SATURATION`] and `√`[`BUMP_EXPONENT`] so that the rounded ratios `v/v_ε` and
/// `(v/v_s)²` of [`Plant::friction`] are past its thresholds too.
const SLIDING_SIGN_RATIO: f64 = 20.0;
const SLIDING_BUMP_RATIO: f64 = 6.4;

/// `adaptive`: the largest `ts · smooth_rate` for one RK4 step per sample (RK4's local error on
/// a mode of rate λ is about `(ts·λ)⁵/120`, below 1e-7 of that mode's amplitude here).
const SMOOTH_STEP: f64 = 0.1;

/// The plant (43) with its state `x = [x1, x2]`.
///
/// Parameters are validated once by [`Plant::new`]; [`Plant::step`] then cannot fail.
#[derive(Debug, Clone)]
pub struct Plant {
    params: PlantParams,
    inv_mass: f64,
    inv_stribeck_velocity: f64,
    inv_sign_velocity: f64,
    /// 2π / pitch, rad/m.
    wave_number: f64,
    /// Per order k = 1..=max: (A cos φ, A sin φ), summed over harmonics of equal order.
    harmonics: Vec<(f64, f64)>,
    /// `adaptive`: bound on the slope of the right-hand side where the friction sign is
    /// smooth (|v| ≥ 10 v_ε), 1/s; one RK4 step per sample needs `ts · smooth_rate ≤ 0.1`.
    smooth_rate: f64,
    /// `adaptive`: A_f + A_s + Σ|A_k|, the largest friction plus cogging force, V.
    force_bound: f64,
    /// `adaptive`: the velocity beyond which the friction sign is not stiff, `10 v_ε` (−∞
    /// without friction), m/s.
    smooth_velocity: f64,
    /// `adaptive`: the velocity beyond which the Stribeck bump is 0, `√40 v_s` (−∞ without
    /// it), m/s.
    bump_velocity: f64,
    /// `adaptive`: the velocity beyond which the friction is exactly `A_f·sign(v)`,
    /// `max(20 v_ε, 6.4 v_s)` over the friction terms present (−∞ without friction), m/s.
    sliding_velocity: f64,
    /// Wave number of the highest cogging harmonic, `max k · 2π/p`, rad/m (0 without cogging).
    max_wave: f64,
    /// `adaptive`: the degree-7 cogging polynomial of the one-step samples, kept over samples
    /// while they stay within its reach (its `x1` is NaN when there is none).
    wide: Anchor<8>,
    x1: f64,
    x2: f64,
}

/// Taylor expansion of the cogging force about the position at the start of a sample.
#[derive(Debug, Clone, Copy)]
struct Anchor<const K: usize> {
    x1: f64,
    /// Coefficients c_n = F_EM⁽ⁿ⁾(x1)/n!, n = 0..K (degree K − 1).
    coeffs: [f64; K],
    /// Largest |x − x1| for which the polynomial is used.
    reach: f64,
}

impl<const K: usize> Anchor<K> {
    /// The first `N` Taylor coefficients of the polynomial about `x1 + delta`, `F_EM⁽ᵐ⁾/m!`
    /// for m = 0..N (repeated synthetic division: pass m leaves the m-th in place).
    #[inline(always)]
    fn shifted<const N: usize>(&self, delta: f64) -> [f64; N] {
        let mut a = self.coeffs;
        for m in 0..N.min(K) {
            for j in (m..K - 1).rev() {
                a[j] += delta * a[j + 1];
            }
        }
        let mut out = [0.0; N];
        for (o, c) in out.iter_mut().zip(a) {
            *o = c;
        }
        out
    }
}

impl Plant {
    /// Builds the plant after validating every parameter ([`PlantParams::validate`]); the state
    /// starts at `(initial_position, initial_velocity)`.
    pub fn new(params: PlantParams) -> Result<Self> {
        params.validate()?;
        let max_order = params.cogging.iter().map(|h| h.order).max().unwrap_or(0) as usize;
        let mut harmonics = vec![(0.0, 0.0); max_order];
        for h in &params.cogging {
            if let Some(slot) = harmonics.get_mut(h.order as usize - 1) {
                slot.0 += h.amplitude * h.phase.cos();
                slot.1 += h.amplitude * h.phase.sin();
            }
        }
        let mass = params.total_mass();
        let friction = params.coulomb_friction + params.stribeck_friction;
        let wave_number = 2.0 * std::f64::consts::PI / params.cogging_pitch;
        // Slopes of the right-hand side in the smooth region, 1/s: viscous B/M; the Stribeck
        // bump's largest slope A_s·√(2/e)/v_s over M; the sign's at |v| = 10 v_ε,
        // (A_f + A_s)·sech²(10)/v_ε over M; the cogging spring's frequency √(Σ|A_k|·k·2π/p / M).
        let sech2 = {
            let c = SMOOTH_SIGN_RATIO.cosh();
            1.0 / (c * c)
        };
        let spring: f64 = params
            .cogging
            .iter()
            .map(|h| h.amplitude.abs() * f64::from(h.order) * wave_number)
            .sum();
        let smooth_rate = params.viscous_friction / mass
            + params.stribeck_friction * (2.0 / std::f64::consts::E).sqrt()
                / params.stribeck_velocity
                / mass
            + friction * sech2 / params.sign_velocity / mass
            + (spring / mass).sqrt();
        let force_bound = friction
            + params
                .cogging
                .iter()
                .map(|h| h.amplitude.abs())
                .sum::<f64>();
        let smooth_velocity = if friction == 0.0 {
            f64::NEG_INFINITY
        } else {
            SMOOTH_SIGN_RATIO * params.sign_velocity
        };
        let bump_velocity = if params.stribeck_friction == 0.0 {
            f64::NEG_INFINITY
        } else {
            BUMP_EXPONENT.sqrt() * params.stribeck_velocity
        };
        let sliding_velocity = f64::max(
            if params.coulomb_friction == 0.0 && params.stribeck_friction == 0.0 {
                f64::NEG_INFINITY
            } else {
                SLIDING_SIGN_RATIO * params.sign_velocity
            },
            if params.stribeck_friction == 0.0 {
                f64::NEG_INFINITY
            } else {
                SLIDING_BUMP_RATIO * params.stribeck_velocity
            },
        );
        Ok(Self {
            wide: Anchor {
                x1: f64::NAN,
                coeffs: [0.0; 8],
                reach: 0.0,
            },
            bump_velocity,
            sliding_velocity,
            max_wave: max_order as f64 * wave_number,
            smooth_rate,
            force_bound,
            smooth_velocity,
            inv_mass: 1.0 / mass,
            inv_stribeck_velocity: 1.0 / params.stribeck_velocity,
            inv_sign_velocity: 1.0 / params.sign_velocity,
            wave_number,
            harmonics,
            x1: params.initial_position,
            x2: params.initial_velocity,
            params,
        })
    }

    /// The validated parameters.
    pub fn params(&self) -> &PlantParams {
        &self.params
    }

    /// True position x1, m.
    pub fn x1(&self) -> f64 {
        self.x1
    }

    /// True velocity x2, m/s.
    pub fn x2(&self) -> f64 {
        self.x2
    }

    /// Overwrites the state.
    pub fn set_state(&mut self, x1: f64, x2: f64) {
        self.x1 = x1;
        self.x2 = x2;
        self.wide.x1 = f64::NAN;
    }

    /// Returns the state to `(initial_position, initial_velocity)`.
    pub fn reset(&mut self) {
        self.x1 = self.params.initial_position;
        self.x2 = self.params.initial_velocity;
        self.wide.x1 = f64::NAN;
    }

    /// The saturated input `clamp(u, −saturation, saturation)`; NaN stays NaN.
    #[inline]
    pub fn saturate(&self, u: f64) -> f64 {
        u.clamp(-self.params.saturation, self.params.saturation)
    }

    /// Friction force `F_fn(v) = (A_f + A_s exp(−(v/v_s)²)) tanh(v/v_ε)` of (43), V.
    #[inline(always)]
    pub fn friction(&self, v: f64) -> f64 {
        let p = &self.params;
        if p.coulomb_friction == 0.0 && p.stribeck_friction == 0.0 {
            return 0.0;
        }
        let r = v * self.inv_sign_velocity;
        // tanh(r) rounds to exactly ±1 in f64 for |r| ≥ 19.1; skip the call there.
        let sign = if r.abs() >= SIGN_SATURATION {
            r.signum()
        } else {
            r.tanh()
        };
        let q = v * self.inv_stribeck_velocity;
        let q2 = q * q;
        // exp(−40) ≈ 4e-18: the bump is below rounding of A_f beyond that.
        let bump = if q2 > BUMP_EXPONENT {
            0.0
        } else {
            p.stribeck_friction * (-q2).exp()
        };
        (p.coulomb_friction + bump) * sign
    }

    /// Cogging/ripple force `F_EM(x1) = Σ A_k sin(2π k x1/p + φ_k)` of (43), V, evaluated
    /// directly (the reference for the fast in-sample evaluation used by [`Plant::step`]).
    pub fn cogging(&self, x1: f64) -> f64 {
        let theta = self.wave_number * x1;
        self.harmonics
            .iter()
            .enumerate()
            .map(|(i, &(a_cos, a_sin))| {
                let (s, c) = ((i as f64 + 1.0) * theta).sin_cos();
                a_cos * s + a_sin * c
            })
            .sum()
    }

    /// The degree-(K − 1) Taylor expansion of the cogging force about `x0` (one `sin_cos`; the
    /// harmonics by the angle-addition recurrence), used while the highest harmonic's phase
    /// moves at most `limit` rad.
    fn anchor<const K: usize>(&self, x0: f64, limit: f64) -> Anchor<K> {
        let mut coeffs = [0.0; K];
        if self.harmonics.is_empty() {
            return Anchor {
                x1: x0,
                coeffs,
                reach: f64::INFINITY,
            };
        }
        let (s1, c1) = (self.wave_number * x0).sin_cos();
        let (mut s, mut c) = (s1, c1);
        for (i, &(a_cos, a_sin)) in self.harmonics.iter().enumerate() {
            if i > 0 {
                let s_next = s * c1 + c * s1;
                c = c * c1 - s * s1;
                s = s_next;
            }
            // g(δ) = a_cos sin(kθ + ωδ) + a_sin cos(kθ + ωδ), ω = k·2π/p: derivatives cycle
            // through p0, p1, −p0, −p1 times ωⁿ.
            let p0 = a_cos * s + a_sin * c;
            let p1 = a_cos * c - a_sin * s;
            let w = (i as f64 + 1.0) * self.wave_number;
            let mut wn = 1.0;
            for (n, slot) in coeffs.iter_mut().enumerate() {
                let p = match n % 4 {
                    0 => p0,
                    1 => p1,
                    2 => -p0,
                    _ => -p1,
                };
                *slot += wn * p;
                wn *= w;
            }
        }
        const INV_FACTORIAL: [f64; 8] = [
            1.0,
            1.0,
            0.5,
            1.0 / 6.0,
            1.0 / 24.0,
            1.0 / 120.0,
            1.0 / 720.0,
            1.0 / 5040.0,
        ];
        for (c, f) in coeffs.iter_mut().zip(INV_FACTORIAL) {
            *c *= f;
        }
        Anchor {
            x1: x0,
            coeffs,
            reach: limit / self.max_wave,
        }
    }

    /// Cogging force at `x1` from a Taylor expansion, or directly when `x1` is beyond its
    /// reach (fast motion).
    #[inline(always)]
    fn cogging_fast<const K: usize>(&self, anchor: &Anchor<K>, x1: f64) -> f64 {
        let dx = x1 - anchor.x1;
        if dx.abs() <= anchor.reach {
            // Horner: c0 + dx (c1 + dx (c2 + …)).
            anchor.coeffs.iter().rev().fold(0.0, |acc, &c| acc * dx + c)
        } else {
            self.cogging(x1)
        }
    }

    /// Right-hand side of (43): (ẋ1, ẋ2).
    #[inline(always)]
    fn derivative<const K: usize>(
        &self,
        anchor: &Anchor<K>,
        x1: f64,
        x2: f64,
        u: f64,
        d: f64,
    ) -> (f64, f64) {
        let force = u
            - self.params.viscous_friction * x2
            - self.friction(x2)
            - self.cogging_fast(anchor, x1)
            + d;
        (x2, force * self.inv_mass)
    }

    /// Whether the velocity provably stays at `|v| ≥ 10 v_ε` (same sign) over the next sample
    /// of length `ts` with the held force `force = u + d`, and the smooth region's slopes allow
    /// one RK4 step (`ts · smooth_rate ≤ 0.1`). With `|M v̇| ≤ |force| + B|v| + force_bound`,
    /// the velocity moves by at most `Δ = ts (|force| + B|v0| + force_bound) / (M − ts B)`.
    ///
    /// Returns `Δ` when the sample is smooth.
    #[inline(always)]
    fn smooth_over(&self, force: f64, ts: f64) -> Option<f64> {
        // (NaN compares false: not smooth.)
        let slopes_fit = ts * self.smooth_rate <= SMOOTH_STEP;
        if !slopes_fit {
            return None;
        }
        let v0 = self.x2.abs();
        let b = self.params.viscous_friction;
        let dv =
            ts * (force.abs() + b * v0 + self.force_bound) / (self.params.total_mass() - ts * b);
        // The Stribeck bump varies on the scale v_s: a step may cross at most 0.1 v_s of it,
        // unless the whole sample is beyond √40 v_s, where the bump is 0.
        let bump_ok =
            dv <= BUMP_STEP * self.params.stribeck_velocity || v0 - dv >= self.bump_velocity;
        (bump_ok && v0 - dv >= self.smooth_velocity).then_some(dv)
    }

    /// One sliding sample of length `ts` with the held force `force = u + d`: where the friction
    /// is exactly `A_f·sign(v)` over the whole sample (see [`Plant::step`]), (43) reads
    /// `M ẋ2 = force − A_f·sign(x2) − B x2 − F_EM(x1)`, and its solution is summed as a Taylor
    /// series in time to the sixth derivative of x2, every derivative from the state at the
    /// sample's start (the cogging's derivatives from the `anchor` polynomial, shifted to x1).
    /// With `G_m = F_EM⁽ᵐ⁾(x1)/M`, `β = B/M`, `vₙ = x2⁽ⁿ⁾` (each the time derivative of the
    /// one before, by the chain rule through `ẋ1 = v`):
    ///
    /// ```text
    /// v1 = (force − A_f·sign(v))/M − β v − G0
    /// v2 = −β v1 − G1 v
    /// v3 = −β v2 − G1 v1 − G2 v²
    /// v4 = −β v3 − G1 v2 − 3 G2 v v1 − G3 v³
    /// v5 = −β v4 − G1 v3 − G2 (4 v v2 + 3 v1²) − 6 G3 v² v1 − G4 v⁴
    /// v6 = −β v5 − G1 v4 − G2 (5 v v3 + 10 v1 v2) − G3 (10 v² v2 + 15 v v1²) − 10 G4 v³ v1 − G5 v⁵
    /// ```
    ///
    /// The series is in the small numbers `β ts` (4e-4 at the defaults), `k ω v ts` (the
    /// highest harmonic's phase step, ≤ 0.01 rad by the caller's condition) and `k ω v1 ts²`
    /// (8e-4 at the full 10 V on the bare stage). The terms left out, from `ts⁷/7! · v7` on, are
    /// about 1e-16 m/s per sample at the full input (`ts⁶/6! · v6` alone is 2.6e-15 m/s there,
    /// which is why it is kept); against RK4 with 64 sub-steps a sample is within 1e-15 m/s
    /// (`sliding_samples_match_rk4_with_64_substeps`). No term waits on a right-hand side
    /// evaluated at another, so this is a short chain of multiply-adds instead of RK4's four
    /// dependent evaluations of (43).
    #[inline(always)]
    fn slide(&self, anchor: &Anchor<8>, force: f64, ts: f64) -> (f64, f64) {
        let (x, v) = (self.x1, self.x2);
        let im = self.inv_mass;
        let [c0, c1, c2, c3, c4, c5] = anchor.shifted::<6>(x - anchor.x1);
        let (g0, g1, g2) = (c0 * im, c1 * im, 2.0 * c2 * im);
        let (g3, g4, g5) = (6.0 * c3 * im, 24.0 * c4 * im, 120.0 * c5 * im);
        let beta = self.params.viscous_friction * im;
        let coulomb = self.params.coulomb_friction * v.signum();
        let vv = v * v;
        let v1 = (force - coulomb) * im - beta * v - g0;
        let v2 = -beta * v1 - g1 * v;
        let v3 = -beta * v2 - g1 * v1 - g2 * vv;
        let v4 = -beta * v3 - g1 * v2 - 3.0 * g2 * v * v1 - g3 * vv * v;
        let v5 = -beta * v4
            - g1 * v3
            - g2 * (4.0 * v * v2 + 3.0 * v1 * v1)
            - 6.0 * g3 * vv * v1
            - g4 * vv * vv;
        let v6 = -beta * v5
            - g1 * v4
            - g2 * (5.0 * v * v3 + 10.0 * v1 * v2)
            - g3 * (10.0 * vv * v2 + 15.0 * v * v1 * v1)
            - 10.0 * g4 * vv * v * v1
            - g5 * vv * vv * v;
        let t = ts;
        let (t2, t3, t4, t5, t6, t7) = (
            0.5 * t,
            t * (1.0 / 3.0),
            0.25 * t,
            0.2 * t,
            t * (1.0 / 6.0),
            t * (1.0 / 7.0),
        );
        let x_next =
            x + t * (v + t2 * (v1 + t3 * (v2 + t4 * (v3 + t5 * (v4 + t6 * (v5 + t7 * v6))))));
        let v_next = v + t * (v1 + t2 * (v2 + t3 * (v3 + t4 * (v4 + t5 * (v5 + t6 * v6)))));
        (x_next, v_next)
    }

    /// RK4 over `n` equal sub-steps of `[t0, t0 + ts)` from the current state, with the
    /// disturbance `d(t, x1, x2)` at every stage.
    #[inline(always)]
    fn rk4<F, const K: usize>(
        &self,
        anchor: &Anchor<K>,
        u: f64,
        t0: f64,
        ts: f64,
        n: u32,
        d: &F,
    ) -> (f64, f64)
    where
        F: Fn(f64, f64, f64) -> f64,
    {
        let h = ts / f64::from(n);
        let (h2, h6) = (0.5 * h, h * (1.0 / 6.0));
        let (mut x1, mut x2) = (self.x1, self.x2);
        for i in 0..n {
            let t = t0 + f64::from(i) * h;
            let th = t + h2;
            let (k1a, k1b) = self.derivative(anchor, x1, x2, u, d(t, x1, x2));
            let (y1, y2) = (x1 + h2 * k1a, x2 + h2 * k1b);
            let (k2a, k2b) = self.derivative(anchor, y1, y2, u, d(th, y1, y2));
            let (y1, y2) = (x1 + h2 * k2a, x2 + h2 * k2b);
            let (k3a, k3b) = self.derivative(anchor, y1, y2, u, d(th, y1, y2));
            let (y1, y2) = (x1 + h * k3a, x2 + h * k3b);
            let (k4a, k4b) = self.derivative(anchor, y1, y2, u, d(t + h, y1, y2));
            x1 += h6 * (k1a + 2.0 * k2a + 2.0 * k3a + k4a);
            x2 += h6 * (k1b + 2.0 * k2b + 2.0 * k3b + k4b);
        }
        (x1, x2)
    }

    /// Advances one sample of length `ts` with the input `u` (V, saturated then held: ZOH) and a
    /// disturbance `d` (V) held constant over the sample, with the scenario's
    /// [`Integrator`]: `rk4x4`, RK4 over `substeps` sub-steps; `adaptive`, when the velocity
    /// provably stays beyond 10 v_ε during the sample (the friction sign is then not stiff),
    /// either the solution's Taylor series in time (to the sixth derivative of x2), if the
    /// velocity also stays beyond `max(20 v_ε, 6.4 v_s)` (the friction is then exactly
    /// `A_f·sign(v)`) and the highest cogging harmonic's phase moves at most 0.01 rad, or one
    /// RK4 step; RK4 over `substeps` sub-steps otherwise (docs/model.md § Plant).
    ///
    /// The caller checks `ts` once ([`PlantParams::check_sample_time`]). Allocation-free.
    #[inline]
    pub fn step(&mut self, u: f64, d: f64, ts: f64) -> PlantOutput {
        let u_applied = self.saturate(u);
        let smooth = match self.params.integrator {
            Integrator::Adaptive => self.smooth_over(u_applied + d, ts),
            Integrator::Rk4x4 => None,
        };
        let (x1, x2) = match smooth {
            Some(dv) => {
                // One step, with the wide cogging polynomial kept while the whole sample stays
                // within its reach (|x − anchor| ≤ |x1 − anchor| + (|v0| + Δ) ts).
                let travel = (self.x2.abs() + dv) * ts;
                // (NaN, no polynomial yet, compares false: a new one.)
                let within = (self.x1 - self.wide.x1).abs() + travel <= self.wide.reach;
                if !within {
                    self.wide = self.anchor(self.x1, WIDE_TAYLOR_LIMIT);
                }
                // Sliding: the friction is A_f·sign(v) over the whole sample, and the highest
                // harmonic's phase moves at most 0.01 rad (see `slide`).
                let sliding = self.x2.abs() - dv >= self.sliding_velocity
                    && travel * self.max_wave <= TAYLOR_LIMIT;
                if sliding {
                    self.slide(&self.wide, u_applied + d, ts)
                } else {
                    self.rk4(&self.wide, u_applied, 0.0, ts, 1, &|_, _, _| d)
                }
            }
            None => {
                let anchor: Anchor<6> = self.anchor(self.x1, TAYLOR_LIMIT);
                self.rk4(
                    &anchor,
                    u_applied,
                    0.0,
                    ts,
                    self.params.substeps,
                    &|_, _, _| d,
                )
            }
        };
        self.x1 = x1;
        self.x2 = x2;
        PlantOutput { x1, x2, u_applied }
    }

    /// Like [`Plant::step`] but with a disturbance `d(t, x1, x2)` evaluated at every RK4 stage;
    /// `t0` is the time at the start of the sample. Integrates by RK4 over `substeps`
    /// sub-steps whatever the integrator (a state-dependent disturbance has no bound for the
    /// `adaptive` test), so it equals [`Plant::step`] with `rk4x4` for a constant `d`.
    pub fn step_with<F>(&mut self, u: f64, t0: f64, ts: f64, d: F) -> PlantOutput
    where
        F: Fn(f64, f64, f64) -> f64,
    {
        let u_applied = self.saturate(u);
        let anchor: Anchor<6> = self.anchor(self.x1, TAYLOR_LIMIT);
        let (x1, x2) = self.rk4(&anchor, u_applied, t0, ts, self.params.substeps, &d);
        self.x1 = x1;
        self.x2 = x2;
        PlantOutput { x1, x2, u_applied }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_validate_and_are_stable_at_10khz() {
        let p = PlantParams::default();
        p.validate().unwrap();
        p.check_sample_time(1e-4).unwrap();
        assert!((p.clone().with_payload_kg(9.1).total_mass() - 0.125).abs() < 1e-12);
    }

    #[test]
    fn too_few_substeps_for_the_friction_stiffness_is_refused() {
        let p = PlantParams {
            substeps: 1,
            ..PlantParams::default()
        };
        let msg = p.check_sample_time(1e-4).unwrap_err().to_string();
        assert!(msg.contains("plant.substeps"), "{msg}");
    }

    #[test]
    fn invalid_fields_are_named() {
        let cases: Vec<(PlantParams, &str)> = vec![
            (
                PlantParams {
                    mass: 0.0,
                    ..Default::default()
                },
                "plant.mass",
            ),
            (
                PlantParams {
                    viscous_friction: f64::NAN,
                    ..Default::default()
                },
                "plant.viscous_friction",
            ),
            (
                PlantParams {
                    substeps: 0,
                    ..Default::default()
                },
                "plant.substeps",
            ),
            (
                PlantParams {
                    cogging: vec![CoggingHarmonic {
                        order: 0,
                        amplitude: 1.0,
                        phase: 0.0,
                    }],
                    ..Default::default()
                },
                "plant.cogging[0].order",
            ),
            (
                PlantParams {
                    sign_velocity: -1.0,
                    ..Default::default()
                },
                "plant.sign_velocity",
            ),
        ];
        for (p, field) in cases {
            let msg = Plant::new(p).unwrap_err().to_string();
            assert!(msg.contains(field), "{msg} should name {field}");
            assert!(msg.contains("allowed"), "{msg}");
        }
    }

    /// Harmonics 1 and 3 with phases: every term of the cogging polynomials is non-zero.
    fn two_harmonics() -> PlantParams {
        PlantParams {
            cogging: vec![
                CoggingHarmonic {
                    order: 1,
                    amplitude: 0.02,
                    phase: 0.3,
                },
                CoggingHarmonic {
                    order: 3,
                    amplitude: 0.007,
                    phase: -1.0,
                },
            ],
            ..Default::default()
        }
    }

    #[test]
    fn fast_cogging_matches_direct_evaluation() {
        let params = two_harmonics();
        let plant = Plant::new(params).unwrap();
        for &x0 in &[0.0, 0.0123, -0.4, 1.7] {
            let anchor: Anchor<6> = plant.anchor(x0, TAYLOR_LIMIT);
            let wide: Anchor<8> = plant.anchor(x0, WIDE_TAYLOR_LIMIT);
            for &dx in &[0.0, 1e-7, -3e-5, 4e-4, -3e-4, 2e-3, -0.05] {
                let fast = plant.cogging_fast(&anchor, x0 + dx);
                let direct = plant.cogging(x0 + dx);
                let wide = plant.cogging_fast(&wide, x0 + dx);
                assert!(
                    (wide - direct).abs() < 1e-15,
                    "wide x0 {x0} dx {dx}: {wide} vs {direct}"
                );
                assert!(
                    (fast - direct).abs() < 1e-15,
                    "x0 {x0} dx {dx}: {fast} vs {direct}"
                );
            }
        }
    }

    fn factorial_of(n: usize) -> f64 {
        (1..=n).map(|k| k as f64).product()
    }

    /// The Taylor shift of the wide polynomial against the series' derivatives,
    /// `F_EM⁽ᵐ⁾(x)/m! = Σ A_k (kω)ᵐ sin(kωx + φ_k + mπ/2)/m!`, within the polynomial's reach.
    #[test]
    fn shifted_cogging_polynomial_gives_the_series_derivatives() {
        let params = two_harmonics();
        let plant = Plant::new(params.clone()).unwrap();
        let w = plant.wave_number;
        for &x0 in &[0.0, 0.0123, -0.4] {
            let wide: Anchor<8> = plant.anchor(x0, WIDE_TAYLOR_LIMIT);
            for frac in [0.0, 0.3, -0.7, 1.0] {
                let x = x0 + frac * wide.reach;
                let shifted = wide.shifted::<6>(x - x0);
                for (m, &got) in shifted.iter().enumerate() {
                    let f = factorial_of(m);
                    let (direct, scale) = params.cogging.iter().fold((0.0, 0.0), |(s, a), h| {
                        let kw = f64::from(h.order) * w;
                        let phase = kw * x + h.phase + m as f64 * std::f64::consts::FRAC_PI_2;
                        let size = h.amplitude * kw.powi(m as i32) / f;
                        (s + size * phase.sin(), a + size)
                    });
                    // The polynomial has degree 7: its m-th coefficient leaves out the
                    // degree-8 term, (0.05)^(8−m)/(8−m)! of `scale` at the edge of the reach.
                    let left_out = 0.05_f64.powi(8 - m as i32) / factorial_of(8 - m);
                    // (1e-13: the two compute the phases, near 125 rad at x = −0.4, apart.)
                    let tol = scale * (2.0 * left_out + 1e-13);
                    assert!(
                        (got - direct).abs() <= tol,
                        "x0 {x0} x {x} m {m}: {got:e} vs {direct:e} (tol {tol:e})"
                    );
                }
            }
        }
    }

    /// `adaptive`'s sliding samples (the Taylor series in time of `Plant::slide`) against RK4
    /// with 64 sub-steps, from states across the paper's speeds, under every input sign; and
    /// the slide taken exactly where the bound of `Plant::step` allows it (not at 1 m/s, nor
    /// where the velocity may come below 6.4 v_s: those samples take RK4).
    #[test]
    fn sliding_samples_match_rk4_with_64_substeps() {
        let ts = 1e-4;
        let adaptive = PlantParams {
            integrator: Integrator::Adaptive,
            ..Default::default()
        };
        let reference = PlantParams {
            substeps: 64,
            ..Default::default()
        };
        let (mut fast, mut fine) = (
            Plant::new(adaptive).unwrap(),
            Plant::new(reference).unwrap(),
        );
        let (mut worst_x, mut worst_v, mut slid) = (0.0_f64, 0.0_f64, 0);
        for &x0 in &[0.0, 0.0123, -0.4] {
            for &v0 in &[0.02, -0.05, 0.3, -0.31, 1.0] {
                for &(u, d) in &[(0.0, 0.0), (2.5, 0.3), (-10.0, 0.0), (12.0, -1.0)] {
                    fast.set_state(x0, v0);
                    fine.set_state(x0, v0);
                    let a = fast.step(u, d, ts);
                    let b = fine.step(u, d, ts);
                    // Which path: the slide from the same state and polynomial, bit for bit,
                    // exactly where the documented bound says the sample slides.
                    let mut probe = fast.clone();
                    probe.set_state(x0, v0);
                    probe.wide = fast.wide;
                    let force = probe.saturate(u) + d;
                    let took_slide = probe.slide(&probe.wide, force, ts) == (a.x1, a.x2);
                    let p = &probe.params;
                    let dv = ts * (force.abs() + p.viscous_friction * v0.abs() + 0.145)
                        / (p.mass - ts * p.viscous_friction);
                    let phase = (v0.abs() + dv) * ts * 2.0 * probe.wave_number;
                    let slides = v0.abs() - dv >= 6.4 * 0.002 && phase <= 0.01;
                    assert_eq!(took_slide, slides, "x0 {x0} v0 {v0} u {u} d {d}");
                    if slides {
                        slid += 1;
                        worst_x = worst_x.max((a.x1 - b.x1).abs());
                        worst_v = worst_v.max((a.x2 - b.x2).abs());
                    }
                }
            }
        }
        // Of the 60 cases, 1 m/s never slides (the highest harmonic's phase moves 0.021 rad
        // in a sample, over the slide's 0.01), nor do 20 mm/s under the larger inputs and
        // −50 mm/s under −10 V (the velocity may come below 6.4 v_s).
        assert_eq!(slid, 36);
        // Rounding: one ulp of x1 = 0.4 m is 5.6e-17 m, of 0.3 m/s 5.6e-17 m/s, and the
        // reference adds 64 sub-steps' increments to each (measured: 2.2e-16 m, 2.8e-16 m/s;
        // without the sixth derivative, 2.6e-15 m/s).
        println!("sliding samples against RK4x64: x1 {worst_x:e} m, x2 {worst_v:e} m/s");
        assert!(worst_x <= 1e-15, "x1: {worst_x:e} m");
        assert!(worst_v <= 1e-15, "x2: {worst_v:e} m/s");
    }

    /// The series' coefficients, sharply: slides of 1 and 2 ms (10-20 samples' length, so
    /// that the terms left out are well above rounding) against RK4 with 1 000 sub-steps on the
    /// same polynomial and friction, where the friction stays at `A_f·sign(v)` and the
    /// polynomial's reach holds the motion. A series correct through the sixth derivative of
    /// x2 leaves out `ts⁷/7! · v7` there, so halving `ts` divides x2's error by 2⁷ = 128 (the
    /// measured ratio: 128.1); a wrong coefficient in the n-th derivative would leave an error
    /// that falls only as 2ⁿ (n ≤ 6). x1's error is at rounding already at 2 ms (6e-16 m).
    #[test]
    fn long_slides_converge_at_the_series_order() {
        let mut plant = Plant::new(PlantParams::default()).unwrap();
        let mut error = |ts: f64| {
            let (mut worst_x, mut worst_v) = (0.0_f64, 0.0_f64);
            for &v0 in &[0.06, -0.06] {
                for &force in &[0.3, -0.3, 0.1] {
                    plant.set_state(0.0123, v0);
                    plant.wide = plant.anchor(plant.x1, WIDE_TAYLOR_LIMIT);
                    let wide = plant.wide;
                    let (x, v) = plant.slide(&wide, force, ts);
                    let (xr, vr) = plant.rk4(&wide, force, 0.0, ts, 1000, &|_, _, _| 0.0);
                    // Sliding all along (beyond 6.4 v_s) and within the polynomial's reach.
                    assert!(vr.abs().min(v0.abs()) > 0.02);
                    assert!(vr.abs().max(v0.abs()) * ts < wide.reach);
                    worst_x = worst_x.max((x - xr).abs());
                    worst_v = worst_v.max((v - vr).abs());
                }
            }
            println!("{ts} s slide against RK4x1000: x1 {worst_x:e} m, x2 {worst_v:e} m/s");
            (worst_x, worst_v)
        };
        let (x2ms, v2ms) = error(2e-3);
        let (_, v1ms) = error(1e-3);
        assert!(x2ms <= 2e-15, "x1: {x2ms:e} m");
        let ratio = v2ms / v1ms;
        assert!((100.0..160.0).contains(&ratio), "x2 error ratio {ratio}");
    }

    /// The velocity beyond which a sample may slide follows the friction terms present.
    #[test]
    fn the_sliding_velocity_follows_the_friction_terms() {
        let with = |coulomb: f64, stribeck: f64| {
            let params = PlantParams {
                coulomb_friction: coulomb,
                stribeck_friction: stribeck,
                ..Default::default()
            };
            Plant::new(params).unwrap().sliding_velocity
        };
        // Defaults: v_ε = 1e-4, v_s = 2e-3 m/s.
        assert_eq!(with(0.1, 0.02), 6.4 * 2e-3);
        assert_eq!(with(0.0, 0.02), 6.4 * 2e-3);
        assert_eq!(with(0.1, 0.0), 20.0 * 1e-4);
        assert_eq!(with(0.0, 0.0), f64::NEG_INFINITY);
    }

    #[test]
    fn friction_is_odd_and_has_the_stribeck_bump() {
        let plant = Plant::new(PlantParams::default()).unwrap();
        assert_eq!(plant.friction(0.0), 0.0);
        let v = 0.01; // 100 v_eps: sign = 1, bump = 0.02 exp(-25)
        let expected = 0.1 + 0.02 * (-25.0f64).exp();
        assert!((plant.friction(v) - expected).abs() < 1e-15);
        assert_eq!(plant.friction(-v), -plant.friction(v));
        // near zero velocity the static level A_f + A_s is approached
        let v = 2e-5_f64;
        let expected = (0.1 + 0.02 * (-(v / 0.002).powi(2)).exp()) * (v / 1e-4).tanh();
        assert!((plant.friction(v) - expected).abs() < 1e-15);
        assert!((plant.friction(1.0) - 0.1).abs() < 1e-16);
    }
}
