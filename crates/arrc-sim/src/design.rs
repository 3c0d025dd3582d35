//! Design from the bounds: the constants γ1…γ4 of (47) for a scenario's stage and reference,
//! the smallest gains that satisfy (50), the bound `h` of (49), and the verdict on the
//! scenario's own gains (the paper's (51), (52) for the presets). The derivation is in
//! docs/design.md; the gain check itself is arrc-core's [`arrc_core::design`].
//!
//! With `ė1 = x2 − ẏ_d`, `ẋ2eq = ÿ_d − l1 ė1` (44) and the plant (43),
//!
//! ```text
//! Δφ = φ − φ_d = (M l1 − B) ė1 − [R(x2) − R(ẏ_d)] − [F_EM(x1) − F_EM(y_d)],   ė1 = ξ − l1 e1,
//! ```
//!
//! where `R(v) = F_fn(v) − (A_f + A_s) tanh(v/v_ε)` is the friction without its static level
//! (the Stribeck residue). The static level `(A_f + A_s) tanh(v/v_ε)` is a sign function: its
//! Lipschitz constant `(A_f + A_s)/v_ε` (1200 V·s/m by default) bounds nothing useful, so it is
//! left out of Δφ and carried by the regressor's `−sgn` entry of (51) or by `d` (its change is
//! at most `2(A_f + A_s)`, [`DesignReport::sign_part`]). With the global Lipschitz constants
//! `L_R` of R and `L_EM` of F_EM, and `a = max |M l1 − B|` over the parameter ranges,
//!
//! ```text
//! |Δφ| ≤ (a + L_R)(|ξ| + l1 |e1|) + L_EM |e1|:
//! γ1 = l1 (a + L_R) + L_EM,   γ2 = 0,   γ3 = a + L_R,   γ4 = 0,
//! ```
//!
//! for every state (no bound on |e1| or |ξ| is needed). γ2 = γ4 = 0 because M and B are
//! constants and F_EM depends on the position only: (43) has no term in a product of the errors.

use std::f64::consts::PI;

use arrc_core::{check_gains, Gammas, Margins, MotorGains};
use serde::{Deserialize, Serialize};

use crate::controllers::ControllerKind;
use crate::error::{Result, SimError};
use crate::scenario::Scenario;
use crate::world::disturbance::Disturbance;
use crate::world::plant::{Plant, PlantParams, FORCE_CONSTANT_N_PER_V};
use crate::world::reference::{Reference, ReferencePoint};
use crate::world::system::System;

/// `max_r r² sech² r = r*² − 1` with `r* tanh r* = 1` (r* ≈ 1.19968), rounded up: bounds the
/// part of R′ that comes from the smooth sign.
const SECH_PEAK: f64 = 0.439_229;

/// `max_q 2q exp(−q²) = √(2/e)`, rounded up: bounds the part of R′ that comes from the Stribeck
/// decay.
const STRIBECK_PEAK: f64 = 0.857_764;

/// The controllers whose law is (49) and therefore constrained by (50).
pub const DESIGN_CONTROLLERS: [ControllerKind; 3] = [
    ControllerKind::Arc,
    ControllerKind::Arrc,
    ControllerKind::ArrcQ,
];

/// What [`design`] is asked for.
#[derive(Debug, Clone, PartialEq)]
pub struct DesignOptions {
    /// The controller whose gains are checked: `arc`, `arrc` or `arrc-q`.
    pub controller: ControllerKind,
    /// The `l1` of the minimal gains; `None`: the scenario's own.
    pub l1: Option<f64>,
    /// Largest payload, kg: the mass range becomes `[mass, mass + max(payload_mass, kg/91)]`
    /// (force constant [`FORCE_CONSTANT_N_PER_V`]); `None`: the scenario's payload only.
    pub payload_max_kg: Option<f64>,
    /// Ranges of the stage's parameters ([`ParamRange`]; at most one per parameter): the
    /// design holds for every plant inside them. A parameter without a range is the
    /// scenario's value.
    pub ranges: Vec<ParamRange>,
}

impl DesignOptions {
    /// The options for `controller` with the scenario's `l1`, payload and parameter values.
    pub fn new(controller: ControllerKind) -> Self {
        Self {
            controller,
            l1: None,
            payload_max_kg: None,
            ranges: Vec::new(),
        }
    }
}

/// One row of [`RANGED`]: a stage parameter the design takes as a range, and how the range
/// enters [`StageBounds`] (each bound of (47) is monotone in each parameter, so the worst
/// plant of a box is at one of its ends).
pub struct Ranged {
    /// The name in `--range NAME=LO..HI` and Python's `ranges={NAME: (lo, hi)}`.
    pub name: &'static str,
    /// The unit of `lo` and `hi`.
    pub unit: &'static str,
    /// The scenario's own value (which the range must contain).
    pub value: fn(&PlantParams) -> f64,
    /// Sets `lo` or `hi` (or both) into the bounds.
    pub apply: fn(&mut StageBounds, f64, f64),
    /// The plant with the parameter at `v`, for the range check of [`PlantParams::validate`].
    pub set: fn(&mut PlantParams, f64),
}

/// The stage parameters [`DesignOptions::ranges`] may give, with their units: the one table
/// the CLI's `--range`, Python's `ranges` and the docs' list come from.
pub const RANGED: [Ranged; 8] = [
    Ranged {
        name: "plant.mass",
        unit: "V s^2/m",
        value: |p| p.mass,
        // The payload adds to the upper end (a carriage in [lo, hi] carrying the payload).
        apply: |s, lo, hi| {
            let payload = s.mass_max - s.mass_min;
            s.mass_min = lo;
            s.mass_max = hi + payload;
        },
        set: |p, v| p.mass = v,
    },
    Ranged {
        name: "plant.viscous_friction",
        unit: "V s/m",
        value: |p| p.viscous_friction,
        apply: |s, lo, hi| {
            s.viscous_min = lo;
            s.viscous_max = hi;
        },
        set: |p, v| p.viscous_friction = v,
    },
    Ranged {
        name: "plant.coulomb_friction",
        unit: "V",
        value: |p| p.coulomb_friction,
        apply: |s, _, hi| s.coulomb_friction = hi,
        set: |p, v| p.coulomb_friction = v,
    },
    Ranged {
        name: "plant.stribeck_friction",
        unit: "V",
        value: |p| p.stribeck_friction,
        apply: |s, _, hi| s.stribeck_friction = hi,
        set: |p, v| p.stribeck_friction = v,
    },
    Ranged {
        name: "plant.stribeck_velocity",
        unit: "m/s",
        value: |p| p.stribeck_velocity,
        apply: |s, lo, _| s.stribeck_velocity = lo,
        set: |p, v| p.stribeck_velocity = v,
    },
    Ranged {
        name: "plant.sign_velocity",
        unit: "m/s",
        value: |p| p.sign_velocity,
        apply: |s, _, hi| s.sign_velocity = hi,
        set: |p, v| p.sign_velocity = v,
    },
    Ranged {
        name: "plant.cogging_pitch",
        unit: "m",
        value: |p| p.cogging_pitch,
        apply: |s, lo, _| s.cogging_pitch = lo,
        set: |p, v| p.cogging_pitch = v,
    },
    Ranged {
        // A factor on every amplitude A_k of the cogging series; the scenario's own is 1.
        name: "plant.cogging_scale",
        unit: "1",
        value: |_| 1.0,
        apply: |s, _, hi| s.cogging_order_amplitude *= hi,
        set: |p, v| {
            for h in p.cogging.iter_mut() {
                h.amplitude *= v;
            }
        },
    },
];

/// A stage parameter known to lie in `[lo, hi]` (one of [`RANGED`]), as `--range
/// plant.viscous_friction=0.05..0.2` gives it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ParamRange {
    /// A name of [`RANGED`].
    pub name: String,
    /// Lower end.
    pub lo: f64,
    /// Upper end.
    pub hi: f64,
}

impl std::str::FromStr for ParamRange {
    type Err = SimError;

    /// `NAME=LO..HI`.
    fn from_str(text: &str) -> Result<Self> {
        let bad = |reason: String| SimError::Inconsistent {
            field: "--range".into(),
            reason,
        };
        let (name, ends) = text
            .split_once('=')
            .ok_or_else(|| bad(format!("`{}`: expected NAME=LO..HI", crate::one_line(text))))?;
        let (lo, hi) = ends
            .split_once("..")
            .ok_or_else(|| bad(format!("`{}`: expected NAME=LO..HI", crate::one_line(text))))?;
        let number = |v: &str| {
            v.trim().parse::<f64>().map_err(|_| {
                bad(format!(
                    "`{}`: `{}` is not a number",
                    crate::one_line(text),
                    crate::one_line(v)
                ))
            })
        };
        Ok(ParamRange {
            name: name.trim().to_string(),
            lo: number(lo)?,
            hi: number(hi)?,
        })
    }
}

impl ParamRange {
    /// Checks the range against the scenario's plant (a known name, finite `lo ≤ hi`, both ends
    /// plausible plant values, the plant's own value inside) and widens `stage` by it.
    fn widen(&self, plant: &PlantParams, stage: &mut StageBounds) -> Result<()> {
        let field = format!("range {}", crate::one_line(&self.name));
        let Some(row) = RANGED.iter().find(|r| r.name == self.name) else {
            return Err(SimError::Inconsistent {
                field,
                reason: format!(
                    "not a parameter the design takes as a range; known: {}",
                    RANGED.map(|r| r.name).join(", ")
                ),
            });
        };
        let bad = |reason: String| SimError::Inconsistent {
            field: field.clone(),
            reason,
        };
        if !(self.lo.is_finite() && self.hi.is_finite() && self.lo <= self.hi) {
            return Err(bad(format!(
                "[{}, {}] is not a finite range with lo <= hi",
                self.lo, self.hi
            )));
        }
        let own = (row.value)(plant);
        if !(self.lo <= own && own <= self.hi) {
            return Err(bad(format!(
                "[{}, {}] {} does not contain the scenario's own value {own}",
                self.lo, self.hi, row.unit
            )));
        }
        for end in [self.lo, self.hi] {
            let mut p = plant.clone();
            (row.set)(&mut p, end);
            p.validate()?;
        }
        (row.apply)(stage, self.lo, self.hi);
        Ok(())
    }
}

/// The parameter ranges of the stage that enter (47). Amplitudes enter by their upper bound,
/// the Stribeck velocity by its lower bound; a scenario gives one plant, so every range is that
/// plant's value except the mass, `[mass, mass + payload]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StageBounds {
    /// Smallest mass M (no payload), V·s²/m.
    pub mass_min: f64,
    /// Largest mass M (with the largest payload), V·s²/m.
    pub mass_max: f64,
    /// Smallest viscous damping B, V·s/m.
    pub viscous_min: f64,
    /// Largest viscous damping B, V·s/m.
    pub viscous_max: f64,
    /// Coulomb friction A_f (upper bound), V.
    pub coulomb_friction: f64,
    /// Stribeck friction A_s (upper bound), V.
    pub stribeck_friction: f64,
    /// Stribeck velocity v_s (lower bound), m/s.
    pub stribeck_velocity: f64,
    /// Smooth-sign velocity v_ε of the friction model (upper bound), m/s.
    pub sign_velocity: f64,
    /// Cogging pitch p, m.
    pub cogging_pitch: f64,
    /// `Σ k |A_k|` over the cogging harmonics, V (the cogging slope is `2π/p` times this).
    pub cogging_order_amplitude: f64,
}

impl StageBounds {
    /// The ranges of `plant` with the mass up to `mass + max(payload_mass, payload_max_mass)`.
    pub fn from_plant(plant: &PlantParams, payload_max_mass: f64) -> Result<Self> {
        plant.validate()?;
        crate::world::ranges::check(
            "payload_max_kg",
            payload_max_mass * FORCE_CONSTANT_N_PER_V,
            crate::world::ranges::Range::closed(0.0, 1e5, "kg"),
        )?;
        Ok(Self {
            mass_min: plant.mass,
            mass_max: plant.mass + plant.payload_mass.max(payload_max_mass),
            viscous_min: plant.viscous_friction,
            viscous_max: plant.viscous_friction,
            coulomb_friction: plant.coulomb_friction,
            stribeck_friction: plant.stribeck_friction,
            stribeck_velocity: plant.stribeck_velocity,
            sign_velocity: plant.sign_velocity,
            cogging_pitch: plant.cogging_pitch,
            cogging_order_amplitude: plant
                .cogging
                .iter()
                .map(|h| f64::from(h.order) * h.amplitude.abs())
                .sum(),
        })
    }

    /// The ranges of `plant` and its payload (as [`StageBounds::from_plant`]), widened by
    /// `ranges` (each checked: see [`ParamRange`]; a parameter given twice is refused).
    pub fn with_ranges(
        plant: &PlantParams,
        payload_max_mass: f64,
        ranges: &[ParamRange],
    ) -> Result<Self> {
        let mut stage = Self::from_plant(plant, payload_max_mass)?;
        for (i, r) in ranges.iter().enumerate() {
            if ranges[..i].iter().any(|o| o.name == r.name) {
                return Err(SimError::Inconsistent {
                    field: format!("range {}", crate::one_line(&r.name)),
                    reason: "given twice".into(),
                });
            }
            r.widen(plant, &mut stage)?;
        }
        Ok(stage)
    }

    /// `max |M l1 − B|` over the mass and damping ranges (an affine function of (M, B): its
    /// largest magnitude is at a corner), V·s/m.
    pub fn mass_damping(&self, l1: f64) -> f64 {
        (self.mass_max * l1 - self.viscous_min)
            .abs()
            .max((self.mass_min * l1 - self.viscous_max).abs())
    }

    /// Global Lipschitz constant `L_R` of the Stribeck residue
    /// `R(v) = −A_s (1 − exp(−(v/v_s)²)) tanh(v/v_ε)`, V·s/m:
    /// `|R′| ≤ A_s (√(2/e)/v_s + 0.43923 v_ε/v_s²)` (docs/design.md).
    pub fn friction_lipschitz(&self) -> f64 {
        let (a, vs, ve) = (
            self.stribeck_friction,
            self.stribeck_velocity,
            self.sign_velocity,
        );
        a * (STRIBECK_PEAK / vs + SECH_PEAK * ve / (vs * vs))
    }

    /// Global Lipschitz constant `L_EM = (2π/p) Σ k |A_k|` of the cogging force, V/m.
    pub fn cogging_lipschitz(&self) -> f64 {
        2.0 * PI / self.cogging_pitch * self.cogging_order_amplitude
    }

    /// γ1…γ4 of (47) for the error metric's `l1` (module docs).
    pub fn gammas(&self, l1: f64) -> Result<Gammas<f64>> {
        crate::error::positive("l1", l1)?;
        let a = self.mass_damping(l1) + self.friction_lipschitz();
        Ok(Gammas {
            g1: l1 * a + self.cogging_lipschitz(),
            g2: 0.0,
            g3: a,
            g4: 0.0,
        })
    }

    /// The largest change of the static friction level `(A_f + A_s) tanh(v/v_ε)` between two
    /// velocities, `2(A_f + A_s)`, V: not in Δφ (module docs), but in the regressor or `d`.
    pub fn sign_part(&self) -> f64 {
        2.0 * (self.coulomb_friction + self.stribeck_friction)
    }
}

/// The reference's bounds over a period (the operating region's velocity and acceleration).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ReferenceBounds {
    /// Smallest y_d, m.
    pub position_min: f64,
    /// Largest y_d, m.
    pub position_max: f64,
    /// max |ẏ_d|, m/s.
    pub velocity_max: f64,
    /// max |ÿ_d|, m/s².
    pub acceleration_max: f64,
}

impl ReferenceBounds {
    /// The bounds of `reference` (closed form for each kind).
    pub fn of(reference: &Reference) -> Self {
        match *reference {
            Reference::Constant { value } => Self {
                position_min: value,
                position_max: value,
                velocity_max: 0.0,
                acceleration_max: 0.0,
            },
            Reference::Cosine { amplitude, period } => {
                let (a, w) = (amplitude.abs(), 2.0 * PI / period);
                Self {
                    position_min: amplitude.min(0.0) * 2.0,
                    position_max: amplitude.max(0.0) * 2.0,
                    velocity_max: a * w,
                    acceleration_max: a * w * w,
                }
            }
            Reference::Sine { amplitude, period } => {
                let (a, w) = (amplitude.abs(), 2.0 * PI / period);
                Self {
                    position_min: -a,
                    position_max: a,
                    velocity_max: a * w,
                    acceleration_max: a * w * w,
                }
            }
            Reference::Harmonic {
                amplitude,
                period,
                offset,
                ramp_s,
                ..
            } => {
                // θ̇ ≤ ω; during the smooth start θ̈ ≤ 1.5 ω / ramp_s, so |ÿ_d| ≤ a (θ̇² + θ̈).
                let (a, w) = (amplitude.abs(), 2.0 * PI / period);
                let start = if ramp_s > 0.0 { 1.5 * w / ramp_s } else { 0.0 };
                Self {
                    position_min: offset - a,
                    position_max: offset + a,
                    velocity_max: a * w,
                    acceleration_max: a * (w * w + start),
                }
            }
        }
    }
}

/// The parts of (49) the design reads from a scenario's controller settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LawSettings {
    /// `l1`, `k`, `k_e`, `k_a`.
    pub gains: MotorGains<f64>,
    /// ε of u_s2 = −(h²/4ε) ξ, V·m/s.
    pub epsilon: f64,
    /// d_max of (3), V.
    pub d_max: f64,
    /// The override of h, V (`None`: the controller's formula every sample).
    pub h: Option<f64>,
    /// The bound h of (49) the settings' ranges need, V: ARC (docs/model.md § Readings, 2, of (49))
    /// `‖θmax − θmin‖·max‖Φ‖ + d_max` with `max‖Φ‖ = √3` for the regressor (51); ARRC
    /// `(φmax − φmin) + d_max`.
    pub h_required: f64,
}

/// The settings of the scenario's `[controller.<name>]` table as the controller reads them
/// (defaults filled in), reduced to what the design needs. The one place that reads controller
/// settings for the design.
pub fn scenario_gains(scenario: &Scenario, kind: ControllerKind) -> Result<LawSettings> {
    if !DESIGN_CONTROLLERS.contains(&kind) {
        return Err(SimError::Inconsistent {
            field: "controller".into(),
            reason: format!(
                "`{kind}` does not use the law (49); the design applies to {}",
                DESIGN_CONTROLLERS.map(|k| k.name()).join(", ")
            ),
        });
    }
    if scenario.system != System::Motor {
        return Err(SimError::Inconsistent {
            field: "system".into(),
            reason: "the design of (47)-(50) is for the motor (43); this scenario runs the \
                     first-order system (1)"
                .into(),
        });
    }
    let json = scenario
        .controller
        .settings(kind, System::Motor)?
        .to_json()?;
    #[derive(Deserialize)]
    struct Read {
        l1: f64,
        k: f64,
        k_e: f64,
        k_a: f64,
        epsilon: f64,
        d_max: f64,
        h: Option<f64>,
        theta_min: Option<Vec<f64>>,
        theta_max: Option<Vec<f64>>,
        phi_min: Option<f64>,
        phi_max: Option<f64>,
    }
    let r: Read = serde_json::from_value(json).map_err(|e| SimError::Inconsistent {
        field: format!("controller.{kind}"),
        reason: format!("settings without the gains of (49): {e}"),
    })?;
    let h_required = match (r.theta_min, r.theta_max, r.phi_min, r.phi_max) {
        (Some(lo), Some(hi), _, _) => {
            let range = lo
                .iter()
                .zip(&hi)
                .map(|(l, h)| (h - l) * (h - l))
                .sum::<f64>()
                .sqrt();
            arrc_core::robust::h_bound(range, 3f64.sqrt(), r.d_max)
        }
        (_, _, Some(lo), Some(hi)) => (hi - lo) + r.d_max,
        _ => {
            return Err(SimError::Inconsistent {
                field: format!("controller.{kind}"),
                reason: "settings without the bounds of the estimate (theta or phi)".into(),
            })
        }
    };
    Ok(LawSettings {
        gains: MotorGains {
            l1: r.l1,
            k: r.k,
            k_e: r.k_e,
            k_a: r.k_a,
        },
        epsilon: r.epsilon,
        d_max: r.d_max,
        h: r.h,
        h_required,
    })
}

/// Everything `arrc-sim design` prints and `arrc.design` returns.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DesignReport {
    /// The scenario's name.
    pub scenario: String,
    /// The controller.
    pub controller: ControllerKind,
    /// Where the bounds (47) hold.
    pub region: String,
    /// The stage's parameter ranges.
    pub stage: StageBounds,
    /// The reference's bounds.
    pub reference: ReferenceBounds,
    /// The `l1` of the minimal gains.
    pub l1: f64,
    /// `max |M l1 − B|` at that `l1`, V·s/m.
    pub mass_damping: f64,
    /// Lipschitz constant of the Stribeck residue R, V·s/m.
    pub friction_lipschitz: f64,
    /// Lipschitz constant of the cogging force, V/m.
    pub cogging_lipschitz: f64,
    /// γ1…γ4 of (47) at `l1`.
    pub gammas: Gammas<f64>,
    /// The smallest gains of (50) at `l1`.
    pub minimal: MotorGains<f64>,
    /// The scenario's own settings of the law.
    pub settings: LawSettings,
    /// γ1…γ4 at the scenario's own `l1` (what its gains are checked against).
    pub settings_gammas: Gammas<f64>,
    /// The margin of each inequality of (50) for the scenario's gains.
    pub margins: Margins<f64>,
    /// Whether the scenario's gains satisfy (50).
    pub holds: bool,
    /// The largest payload at which each mass-dependent inequality of (50) holds for the
    /// scenario's gains.
    pub payload_limits: PayloadLimits,
    /// λ of `V̇ ≤ −λV + ε` for the scenario's gains, 1/s (0 unless every margin is positive).
    pub decay_rate: f64,
    /// The radius `√(2ε/(λ k_e))` of the ball that |e1| enters as t → ∞ by (15)'s motor-form
    /// analogue ([`lyapunov_bound`]: `½k_e e1² ≤ V → ε/λ`), m; `None` unless λ > 0.
    pub final_ball: Option<f64>,
    /// `h` in use minus the `h` (49) requires, V; `None` when the controller evaluates the
    /// formula every sample (so (49) holds by construction).
    pub h_margin: Option<f64>,
    /// `2(A_f + A_s)`, V: the change of the static friction level, carried by the regressor's
    /// sign entry (ARC) or by d (module docs).
    pub sign_part: f64,
    /// Σ of the amplitudes of the scenario's sine and step disturbances, plus 4σ of its noise
    /// disturbances, V: with `sign_part`, what `d_max` should cover.
    pub disturbance_bound: f64,
    /// `(k + h²/4ε)·Ts / M_min` of the scenario's gains: the ξ loop's gain per sample. The
    /// continuous-time analysis of (47)-(50) says nothing about a sampled loop unless this is
    /// well below 1 (the explicit pole 1 − this must stay in (−1, 1)).
    pub sampled_gain: f64,
}

/// The design of `scenario` for `options` (module docs).
pub fn design(scenario: &Scenario, options: &DesignOptions) -> Result<DesignReport> {
    scenario.validate()?;
    let settings = scenario_gains(scenario, options.controller)?;
    let payload = match options.payload_max_kg {
        Some(kg) => {
            crate::error::finite("payload_max_kg", kg)?;
            kg / FORCE_CONSTANT_N_PER_V
        }
        None => 0.0,
    };
    let stage = StageBounds::with_ranges(&scenario.plant, payload, &options.ranges)?;
    if let Some(l1) = options.l1 {
        // The l1 of the minimal gains is a setting of the controller's law (49).
        crate::error::positive(format!("controller.{}.l1", options.controller), l1)?;
    }
    let l1 = options.l1.unwrap_or(settings.gains.l1);
    let gammas = stage.gammas(l1)?;
    let minimal = gammas.minimal_gains(l1).map_err(|e| core_error("l1", e))?;
    let settings_gammas = stage.gammas(settings.gains.l1)?;
    let margins =
        check_gains(&settings_gammas, &settings.gains).map_err(|e| core_error("gains", e))?;
    let decay_rate = margins
        .decay_rate(settings.gains.k_e, stage.mass_max)
        .map_err(|e| core_error("gains", e))?;
    let h = settings.h.unwrap_or(settings.h_required);
    let disturbance_bound = scenario
        .disturbances
        .iter()
        .map(|d| match *d {
            Disturbance::Sine { amplitude, .. } | Disturbance::Step { amplitude, .. } => {
                amplitude.abs()
            }
            Disturbance::Noise { std, .. } => 4.0 * std,
        })
        .fold(0.0, |a, b| a + b);
    let payload_limits = payload_limits(&stage, &settings.gains);
    Ok(DesignReport {
        scenario: scenario.name.clone(),
        controller: options.controller,
        region: "every (e1, xi): the constants are global Lipschitz constants".into(),
        reference: ReferenceBounds::of(&scenario.reference),
        l1,
        mass_damping: stage.mass_damping(l1),
        friction_lipschitz: stage.friction_lipschitz(),
        cogging_lipschitz: stage.cogging_lipschitz(),
        gammas,
        minimal,
        settings_gammas,
        holds: margins.holds(),
        margins,
        payload_limits,
        decay_rate,
        final_ball: (decay_rate > 0.0)
            .then(|| (2.0 * settings.epsilon / (decay_rate * settings.gains.k_e)).sqrt()),
        h_margin: settings.h.map(|h| h - settings.h_required),
        sign_part: stage.sign_part(),
        disturbance_bound,
        sampled_gain: (settings.gains.k + h * h / (4.0 * settings.epsilon))
            * scenario.sample_time()
            / stage.mass_min,
        settings,
        stage,
    })
}

/// The largest payload (kg, on top of the stage's `mass_min`) at which an inequality of (50)
/// holds; `None`: at no payload (not even without one).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PayloadLimits {
    /// For `k ≥ γ1/2 + γ3 + γ4/4`.
    pub k: Option<f64>,
    /// For `k_e l1 ≥ γ1/2 + γ2/4`.
    pub k_e_l1: Option<f64>,
}

/// Closed form of [`PayloadLimits`]: with `a = M l1 − B` (for `M l1 ≥ B_min`), (50) reads
/// `a ≤ (k − L_EM/2)/(l1/2 + 1) − L_R` and `a ≤ (2 k_e l1 − L_EM)/l1 − L_R`.
fn payload_limits(stage: &StageBounds, g: &MotorGains<f64>) -> PayloadLimits {
    let (lr, lem) = (stage.friction_lipschitz(), stage.cogging_lipschitz());
    let limit = |a_max: f64| {
        // The mass range's other corner, |M_min l1 − B_max|, must fit as well.
        let low = (stage.mass_min * g.l1 - stage.viscous_max).abs();
        let m_max = (a_max + stage.viscous_min) / g.l1;
        (a_max >= low && m_max >= stage.mass_min)
            .then_some((m_max - stage.mass_min) * FORCE_CONSTANT_N_PER_V)
    };
    PayloadLimits {
        k: limit((g.k - lem / 2.0) / (g.l1 / 2.0 + 1.0) - lr),
        k_e_l1: limit((2.0 * g.k_e * g.l1 - lem) / g.l1 - lr),
    }
}

fn core_error(field: &str, e: arrc_core::ParamError) -> SimError {
    SimError::Inconsistent {
        field: field.into(),
        reason: e.to_string(),
    }
}

/// One row of [`payload_sweep`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PayloadRow {
    /// Largest payload, kg.
    pub payload_kg: f64,
    /// The mass range's upper end, V·s²/m.
    pub mass_max: f64,
    /// γ1…γ4 at the scenario's `l1`.
    pub gammas: Gammas<f64>,
    /// The smallest gains of (50) at the scenario's `l1`.
    pub minimal: MotorGains<f64>,
    /// The scenario's gains against (50).
    pub margins: Margins<f64>,
    /// Whether they satisfy (50).
    pub holds: bool,
}

/// The design at each largest payload of `payloads_kg` for the scenario's own gains: where
/// they stop satisfying (50). `options` gives the controller and the other parameter ranges
/// (its `payload_max_kg` is replaced by each payload; its `l1` is not used: the rows are at
/// the scenario's `l1`). Refuses an empty list or more than 10 000 payloads.
pub fn payload_sweep(
    scenario: &Scenario,
    options: &DesignOptions,
    payloads_kg: &[f64],
) -> Result<Vec<PayloadRow>> {
    if payloads_kg.is_empty() || payloads_kg.len() > 10_000 {
        return Err(SimError::Inconsistent {
            field: "payload_sweep".into(),
            reason: format!("{} payloads; allowed 1..=10000", payloads_kg.len()),
        });
    }
    payloads_kg
        .iter()
        .map(|&kg| {
            let r = design(
                scenario,
                &DesignOptions {
                    l1: None,
                    payload_max_kg: Some(kg),
                    ..options.clone()
                },
            )?;
            Ok(PayloadRow {
                payload_kg: kg,
                mass_max: r.stage.mass_max,
                gammas: r.settings_gammas,
                minimal: r.minimal,
                margins: r.margins,
                holds: r.holds,
            })
        })
        .collect()
}

/// `V = ½Mξ² + ½k_e e1²` with `ξ = ė1 + l1 e1` (44): the function whose derivative (50)
/// bounds (docs/design.md § Where (50) comes from), at the true errors `e1 = x1 − y_d`,
/// `ė1 = x2 − ẏ_d` of a plant of mass `mass`.
pub fn lyapunov(gains: &MotorGains<f64>, mass: f64, e1: f64, e1_dot: f64) -> f64 {
    let xi = e1_dot + gains.l1 * e1;
    0.5 * mass * xi * xi + 0.5 * gains.k_e * e1 * e1
}

/// The motor-form analogue of Theorem 2.1's (15): from `V̇ ≤ −λV + ε`,
/// `V(t) ≤ e^{−λt} V(0) + (ε/λ)(1 − e^{−λt})`, and `V(0) + εt` when λ = 0 (no decay:
/// a margin of (50) is zero).
pub fn lyapunov_bound(decay_rate: f64, epsilon: f64, v0: f64, t: f64) -> f64 {
    if decay_rate > 0.0 {
        let decay = (-decay_rate * t).exp();
        decay * v0 + epsilon / decay_rate * (1.0 - decay)
    } else {
        v0 + epsilon * t
    }
}

/// Δφ = φ − φ_d of (46) at the true state `(x1, x2)` and the reference point `r`, from the
/// plant's own forces, with the static friction level left out (module docs):
/// `φ = −M ẋ2eq − B x2 − R(x2) − F_EM(x1)`, `φ_d = −M ÿ_d − B ẏ_d − R(ẏ_d) − F_EM(y_d)`,
/// `ẋ2eq = ÿ_d − l1 (x2 − ẏ_d)`.
pub fn model_error(plant: &Plant, l1: f64, x1: f64, x2: f64, r: &ReferencePoint) -> f64 {
    let p = plant.params();
    let (m, b) = (p.total_mass(), p.viscous_friction);
    let level = p.coulomb_friction + p.stribeck_friction;
    let residue = |v: f64| plant.friction(v) - level * (v / p.sign_velocity).tanh();
    let x2eq_dot = r.a_d - l1 * (x2 - r.v_d);
    let phi = -m * x2eq_dot - b * x2 - residue(x2) - plant.cogging(x1);
    let phi_d = -m * r.a_d - b * r.v_d - residue(r.v_d) - plant.cogging(r.y_d);
    phi - phi_d
}

/// The report as the text `arrc-sim design` prints.
pub fn format_design(r: &DesignReport) -> String {
    use std::fmt::Write as _;
    let mut o = String::new();
    let s = &r.stage;
    let g = &r.gammas;
    let m = &r.minimal;
    let law = &r.settings;
    let _ = writeln!(
        o,
        "design of `{}` (49)-(50) for scenario `{}`",
        r.controller, r.scenario
    );
    let _ = writeln!(
        o,
        "stage: M in [{}, {}] V s^2/m, B in [{}, {}] V s/m, A_f {} V, A_s {} V, v_s {} m/s, \
         v_eps {} m/s, cogging sum k|A_k| {} V over pitch {} m",
        s.mass_min,
        s.mass_max,
        s.viscous_min,
        s.viscous_max,
        s.coulomb_friction,
        s.stribeck_friction,
        s.stribeck_velocity,
        s.sign_velocity,
        s.cogging_order_amplitude,
        s.cogging_pitch
    );
    let rf = &r.reference;
    let _ = writeln!(
        o,
        "reference: y_d in [{}, {}] m, |y_d'| <= {:.4} m/s, |y_d''| <= {:.4} m/s^2",
        rf.position_min, rf.position_max, rf.velocity_max, rf.acceleration_max
    );
    let _ = writeln!(
        o,
        "Lipschitz: max|M l1 - B| = {:.4} V s/m (l1 = {}), Stribeck residue {:.4} V s/m, \
         cogging {:.4} V/m",
        r.mass_damping, r.l1, r.friction_lipschitz, r.cogging_lipschitz
    );
    let _ = writeln!(o, "bounds (47) at l1 = {}, on {}:", r.l1, r.region);
    let _ = writeln!(
        o,
        "  gamma1 = {:.4} V/m, gamma2 = {:.4} V/m^2, gamma3 = {:.4} V s/m, gamma4 = {:.4} V s/m^2",
        g.g1, g.g2, g.g3, g.g4
    );
    let _ = writeln!(
        o,
        "minimal gains (50) at l1 = {}: k >= {:.4}, k_e >= {:.4}, k_a >= {:.4}{}",
        m.l1,
        m.k,
        m.k_e,
        m.k_a,
        if m.k_a == 0.0 { " (any k_a > 0)" } else { "" }
    );
    let sg = &r.settings_gammas;
    let gains = &law.gains;
    let _ = writeln!(
        o,
        "scenario gains: l1 = {}, k = {}, k_e = {}, k_a = {} (gamma1 = {:.4}, gamma3 = {:.4} at \
         this l1)",
        gains.l1, gains.k, gains.k_e, gains.k_a, sg.g1, sg.g3
    );
    let rows = [
        ("k >= gamma1/2 + gamma3 + gamma4/4", gains.k, r.margins.k),
        (
            "k_e l1 >= gamma1/2 + gamma2/4",
            gains.k_e * gains.l1,
            r.margins.k_e_l1,
        ),
        ("k_a >= gamma2 + gamma4", gains.k_a, r.margins.k_a),
    ];
    for (what, lhs, margin) in rows {
        let verdict = if margin >= 0.0 {
            format!("holds, margin {margin:.4}")
        } else {
            format!("FAILS by {:.4}", -margin)
        };
        let _ = writeln!(
            o,
            "  {what:<34} {lhs:>12.4} >= {:>12.4}  {verdict}",
            lhs - margin
        );
    }
    let _ = writeln!(
        o,
        "verdict: (50) {}{}",
        if r.holds { "holds" } else { "fails" },
        match r.final_ball {
            Some(ball) if r.decay_rate > 0.0 => format!(
                ", V' <= -{:.4} V + epsilon: (15) gives |e1| -> at most {:.4e} m",
                r.decay_rate, ball
            ),
            _ => String::new(),
        }
    );
    let shown = |l: Option<f64>| match l {
        Some(kg) => format!("up to {kg:.3} kg"),
        None => "at no payload".to_string(),
    };
    let _ = writeln!(
        o,
        "payload (force constant 91 N/V): k holds {}, k_e l1 holds {}",
        shown(r.payload_limits.k),
        shown(r.payload_limits.k_e_l1)
    );
    let _ = writeln!(
        o,
        "h (49): required {:.4} V; {}",
        law.h_required,
        match r.h_margin {
            None => "the controller evaluates it every sample (holds)".to_string(),
            Some(mg) if mg >= 0.0 => format!("override holds, margin {mg:.4} V"),
            Some(mg) => format!("override FAILS by {:.4} V", -mg),
        }
    );
    let _ = writeln!(
        o,
        "sampling: (k + h^2/4 eps) Ts / M_min = {:.4} (the continuous-time analysis needs it \
         well below 1)",
        r.sampled_gain
    );
    let _ = writeln!(
        o,
        "not in (47): static friction level 2(A_f + A_s) = {:.4} V (regressor sign entry or d), \
         disturbances {:.4} V; d_max = {} V",
        r.sign_part, r.disturbance_bound, law.d_max
    );
    o
}

/// The rows of [`payload_sweep`] as text.
pub fn format_payload_sweep(rows: &[PayloadRow]) -> String {
    use std::fmt::Write as _;
    let mut o = String::new();
    let _ = writeln!(
        o,
        "{:>10} {:>10} {:>12} {:>10} {:>10} {:>10} {:>12} {:>10}  (50)",
        "payload kg", "M_max", "gamma1", "gamma3", "k min", "k_e min", "margin k", "margin ke"
    );
    for r in rows {
        let _ = writeln!(
            o,
            "{:>10} {:>10.4} {:>12.4} {:>10.4} {:>10.4} {:>10.4} {:>12.4} {:>10.4}  {}",
            r.payload_kg,
            r.mass_max,
            r.gammas.g1,
            r.gammas.g3,
            r.minimal.k,
            r.minimal.k_e,
            r.margins.k,
            r.margins.k_e_l1,
            if r.holds { "holds" } else { "fails" }
        );
    }
    match rows.iter().position(|r| !r.holds) {
        None => o.push_str("the gains satisfy (50) at every payload listed\n"),
        Some(0) => o.push_str("the gains satisfy (50) at no payload listed\n"),
        Some(i) => {
            let _ = writeln!(
                o,
                "the gains stop satisfying (50) between {} kg and {} kg",
                rows[i - 1].payload_kg,
                rows[i].payload_kg
            );
        }
    }
    o
}
