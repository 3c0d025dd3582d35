//! The controllers a run can use, configured from a scenario's `[controller.*]` tables.
//!
//! Each configuration struct mirrors an arrc-core parameter struct with the same field names and
//! the paper's defaults; a TOML table (or a Python keyword) overrides fields by name, and an
//! unknown name is refused with the list of allowed ones. The simulator runs everything in
//! `f64` with heap storage for the repetitive memories (sized from the scenario's period).

use std::fmt;
use std::str::FromStr;

use arrc_core::basis::{motor_regressor_with, Fourier, MotorRegressor, VelocitySource};
use arrc_core::{
    Arc, ArcParams, Arrc, ArrcParams, Baseline, BaselineParams, ControlOutput, DtrcLoop,
    DtrcParams, FirstOrderArc, FirstOrderArcParams, FirstOrderArrc, FirstOrderArrcParams,
    FirstOrderInput, MotorInput, SignFn, Status,
};
use nalgebra::SVector;
use serde::{de::DeserializeOwned, Deserialize, Serialize};

use crate::error::{Result, SimError};
use crate::scenario::ControllerOverrides;

/// Which controller runs the loop.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ControllerKind {
    /// Smooth-basis ARC (48)-(51) (first-order form (38)-(39) on system (1)).
    Arc,
    /// Point-to-point ARRC (5), (52) (first-order form (5), (9) on system (1)).
    Arrc,
    /// DTRC (53) on its baseline PD loop.
    Dtrc,
    /// The baseline PD/PID alone.
    Pid,
}

impl ControllerKind {
    /// Every controller, in table order.
    pub const ALL: [ControllerKind; 4] = [
        ControllerKind::Dtrc,
        ControllerKind::Arrc,
        ControllerKind::Arc,
        ControllerKind::Pid,
    ];

    /// The lowercase name used by the CLI, TOML and Python.
    pub fn name(self) -> &'static str {
        match self {
            ControllerKind::Arc => "arc",
            ControllerKind::Arrc => "arrc",
            ControllerKind::Dtrc => "dtrc",
            ControllerKind::Pid => "pid",
        }
    }
}

impl fmt::Display for ControllerKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for ControllerKind {
    type Err = SimError;
    fn from_str(s: &str) -> Result<Self> {
        Self::ALL
            .into_iter()
            .find(|k| k.name() == s)
            .ok_or_else(|| SimError::Inconsistent {
                field: "controller".into(),
                reason: format!("unknown controller `{s}`; allowed: arc, arrc, dtrc, pid"),
            })
    }
}

/// Sign function of the ARC friction regressor.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SignKind {
    /// `tanh(v / sign_velocity_scale)` (default).
    #[default]
    Smooth,
    /// Exact `sgn(v)`.
    Exact,
}

/// Velocity read by the ARC friction regressor.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SignSource {
    /// Desired velocity ẏ_d (default).
    #[default]
    Desired,
    /// Measured velocity (the paper's printed `sgn(ẋ2)`).
    Measured,
}

/// ARC configuration (`[controller.arc]`): [`ArcParams`] with the regressor of (51).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ArcConfig {
    /// ξ gain l1 (44).
    pub l1: f64,
    /// k of (49).
    pub k: f64,
    /// k_e of (49).
    pub k_e: f64,
    /// k_a of (49).
    pub k_a: f64,
    /// ε of (49).
    pub epsilon: f64,
    /// d_max.
    pub d_max: f64,
    /// θmin.
    pub theta_min: [f64; 4],
    /// θmax.
    pub theta_max: [f64; 4],
    /// θ̂(0).
    pub theta_hat0: [f64; 4],
    /// diag Γ.
    pub gamma: [f64; 4],
    /// Override of h (None: SPEC reading 2 every sample).
    pub h: Option<f64>,
    /// Fundamental ω of the Fourier terms, rad/s; None: 2π / the scenario's period.
    pub omega: Option<f64>,
    /// `smooth` or `exact` sign in the friction regressor.
    pub sign: SignKind,
    /// `desired` or `measured` velocity in the friction regressor.
    pub sign_velocity: SignSource,
    /// Velocity scale of the smooth sign, m/s.
    pub sign_velocity_scale: f64,
    /// Number of Fourier harmonics m on system (1) (first-order form only; N = 2m + 1 ≤ 41).
    pub harmonics: usize,
    /// k_s1 of (12) on system (1) (first-order form only).
    pub k_s1: f64,
}

impl Default for ArcConfig {
    fn default() -> Self {
        let p = ArcParams::<f64, 4>::default();
        Self {
            l1: p.l1,
            k: p.k,
            k_e: p.k_e,
            k_a: p.k_a,
            epsilon: p.epsilon,
            d_max: p.d_max,
            theta_min: p.theta_min.into(),
            theta_max: p.theta_max.into(),
            theta_hat0: p.theta_hat0.into(),
            gamma: p.gamma.into(),
            h: None,
            omega: None,
            sign: SignKind::Smooth,
            sign_velocity: SignSource::Desired,
            sign_velocity_scale: 1e-3,
            harmonics: 3,
            k_s1: 20.0,
        }
    }
}

/// ARRC configuration (`[controller.arrc]`): [`ArrcParams`] (52).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ArrcConfig {
    /// ξ gain l1 (44).
    pub l1: f64,
    /// k of (49).
    pub k: f64,
    /// k_e of (49).
    pub k_e: f64,
    /// k_a of (49).
    pub k_a: f64,
    /// ε of (49).
    pub epsilon: f64,
    /// Learning gain Γ of (5).
    pub gamma: f64,
    /// φmin.
    pub phi_min: f64,
    /// φmax.
    pub phi_max: f64,
    /// φ̂_d(0).
    pub phi_hat0: f64,
    /// d_max.
    pub d_max: f64,
    /// Override of h.
    pub h: Option<f64>,
    /// Learn every `decimation`-th sample (4 = 2.5 kHz at 10 kHz; 1 = full rate).
    pub decimation: usize,
    /// k_s1 of (12) on system (1) (first-order form only).
    pub k_s1: f64,
}

impl Default for ArrcConfig {
    fn default() -> Self {
        let p = ArrcParams::<f64>::default();
        Self {
            l1: p.l1,
            k: p.k,
            k_e: p.k_e,
            k_a: p.k_a,
            epsilon: p.epsilon,
            gamma: p.gamma,
            phi_min: p.phi_min,
            phi_max: p.phi_max,
            phi_hat0: p.phi_hat0,
            d_max: p.d_max,
            h: p.h,
            decimation: p.decimation,
            k_s1: 20.0,
        }
    }
}

/// Baseline PD/PID configuration (`[controller.pid]`, and the inner loop of DTRC).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PidConfig {
    /// kp, V/m.
    pub kp: f64,
    /// ki, V/(m·s).
    pub ki: f64,
    /// kd on the measured velocity, V·s/m.
    pub kd: f64,
    /// kd_ref on the reference velocity, V·s/m.
    pub kd_ref: f64,
    /// Anti-windup limit of the integral term, V.
    pub integral_limit: f64,
}

impl Default for PidConfig {
    fn default() -> Self {
        let p = BaselineParams::<f64>::default();
        Self {
            kp: p.kp,
            ki: p.ki,
            kd: p.kd,
            kd_ref: p.kd_ref,
            integral_limit: p.integral_limit,
        }
    }
}

/// DTRC configuration (`[controller.dtrc]`): [`DtrcParams`] (53) and its baseline gains.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DtrcConfig {
    /// `[1, a1, a2]` of A(q⁻¹).
    pub a: [f64; 3],
    /// `[b1, b2]` of B(q⁻¹).
    pub b: [f64; 2],
    /// `[q₊₁, q₀, q₋₁]` of Q.
    pub q: [f64; 3],
    /// Repetitive gain k_r.
    pub k_r: f64,
    /// Period N in samples; None: the scenario's period (100 at 10 kHz for regulation).
    pub n: Option<usize>,
    /// Baseline gains (None: matched to B/A on the scenario's nominal plant mass and damping).
    pub kp: Option<f64>,
    /// Baseline kd.
    pub kd: Option<f64>,
    /// Baseline kd_ref.
    pub kd_ref: Option<f64>,
}

impl Default for DtrcConfig {
    fn default() -> Self {
        let p = DtrcParams::<f64>::default();
        Self {
            a: p.a,
            b: p.b,
            q: p.q,
            k_r: p.k_r,
            n: None,
            kp: None,
            kd: None,
            kd_ref: None,
        }
    }
}

/// Reads a configuration from a TOML table over its defaults; unknown fields are refused with
/// the field name and the allowed ones (serde's message).
pub fn config_from_table<C: DeserializeOwned>(controller: &str, table: &toml::Table) -> Result<C> {
    C::deserialize(toml::Value::Table(table.clone())).map_err(|e| SimError::Inconsistent {
        field: format!("controller.{controller}"),
        reason: e.to_string().trim().to_string(),
    })
}

/// The effective configuration of `kind` (defaults with the scenario's overrides applied) as
/// JSON: the controller parameters recorded in a log's metadata.
pub fn config_json(kind: ControllerKind, tables: &ControllerOverrides) -> Result<String> {
    fn json<C: DeserializeOwned + Serialize>(name: &str, t: &toml::Table) -> Result<String> {
        let c: C = config_from_table(name, t)?;
        serde_json::to_string(&c).map_err(|e| SimError::Inconsistent {
            field: format!("controller.{name}"),
            reason: e.to_string(),
        })
    }
    match kind {
        ControllerKind::Arc => json::<ArcConfig>("arc", &tables.arc),
        ControllerKind::Arrc => json::<ArrcConfig>("arrc", &tables.arrc),
        ControllerKind::Dtrc => json::<DtrcConfig>("dtrc", &tables.dtrc),
        ControllerKind::Pid => json::<PidConfig>("pid", &tables.pid),
    }
}

/// The parameter names `kind` accepts (its configuration's fields).
pub fn parameter_names(kind: ControllerKind) -> Vec<String> {
    fn names<C: Default + Serialize>() -> Vec<String> {
        match serde_json::to_value(C::default()) {
            Ok(serde_json::Value::Object(m)) => m.keys().cloned().collect(),
            _ => Vec::new(),
        }
    }
    match kind {
        ControllerKind::Arc => names::<ArcConfig>(),
        ControllerKind::Arrc => names::<ArrcConfig>(),
        ControllerKind::Dtrc => names::<DtrcConfig>(),
        ControllerKind::Pid => names::<PidConfig>(),
    }
}

/// Largest memory (ARRC slots, DTRC period) a simulated controller may ask for: 10⁷ samples
/// (80 MB), far beyond any period of these experiments; larger requests are refused instead of
/// exhausting memory.
pub const MAX_MEMORY: usize = 10_000_000;

/// A zeroed memory of `len` samples, refused above [`MAX_MEMORY`].
fn memory(field: &str, len: usize) -> Result<Vec<f64>> {
    if len > MAX_MEMORY {
        return Err(SimError::Inconsistent {
            field: field.into(),
            reason: format!("a memory of {len} samples; allowed at most {MAX_MEMORY}"),
        });
    }
    Ok(vec![0.0; len])
}

/// What the loop needs to know to size and tune a controller.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoopInfo {
    /// Sample period Ts, s.
    pub ts: f64,
    /// Period of the repetitive task, s.
    pub period_s: f64,
    /// Nominal mass (no payload) and damping, for the DTRC baseline design.
    pub nominal_mass: f64,
    /// Nominal viscous damping.
    pub nominal_damping: f64,
}

impl LoopInfo {
    /// Samples per period, refused unless it is a whole number ≥ 1.
    pub fn period_samples(&self) -> Result<usize> {
        let n = self.period_s / self.ts;
        let r = n.round();
        if !(r >= 1.0 && (n - r).abs() < 1e-6 * r.max(1.0) && r < 1e9) {
            return Err(SimError::Inconsistent {
                field: "period_s".into(),
                reason: format!(
                    "the period {} s must be a whole number (>= 1) of samples of {} s",
                    self.period_s, self.ts
                ),
            });
        }
        Ok(r as usize)
    }
}

fn core_err(controller: &str, e: arrc_core::ParamError) -> SimError {
    SimError::Inconsistent {
        field: format!("controller.{controller}"),
        reason: e.to_string(),
    }
}

/// A motor controller ready to run (f64, heap memories).
#[derive(Debug, Clone)]
#[allow(clippy::large_enum_variant)] // built once per run
pub enum MotorController {
    /// ARC (51).
    Arc(Box<Arc<f64, MotorRegressor<f64>, 4>>),
    /// ARRC (52).
    Arrc(Arrc<f64, Vec<f64>>),
    /// DTRC (53) + baseline.
    Dtrc(DtrcLoop<f64, Vec<f64>>),
    /// Baseline alone.
    Pid(Baseline<f64>),
}

impl MotorController {
    /// Builds `kind` from the scenario's override tables.
    pub fn build(
        kind: ControllerKind,
        tables: &ControllerOverrides,
        info: &LoopInfo,
    ) -> Result<Self> {
        match kind {
            ControllerKind::Arc => {
                let c: ArcConfig = config_from_table("arc", &tables.arc)?;
                let params = ArcParams::<f64, 4> {
                    l1: c.l1,
                    k: c.k,
                    k_e: c.k_e,
                    k_a: c.k_a,
                    epsilon: c.epsilon,
                    d_max: c.d_max,
                    theta_min: SVector::from(c.theta_min),
                    theta_max: SVector::from(c.theta_max),
                    theta_hat0: SVector::from(c.theta_hat0),
                    gamma: SVector::from(c.gamma),
                    h: c.h,
                    ts: info.ts,
                    ..Default::default()
                };
                let omega = c
                    .omega
                    .unwrap_or(2.0 * std::f64::consts::PI / info.period_s);
                let sign = match c.sign {
                    SignKind::Smooth => {
                        if !(c.sign_velocity_scale > 0.0 && c.sign_velocity_scale.is_finite()) {
                            return Err(SimError::Inconsistent {
                                field: "controller.arc.sign_velocity_scale".into(),
                                reason: "must be a finite number > 0 (m/s)".into(),
                            });
                        }
                        SignFn::Smooth(c.sign_velocity_scale)
                    }
                    SignKind::Exact => SignFn::Exact,
                };
                let source = match c.sign_velocity {
                    SignSource::Desired => VelocitySource::Desired,
                    SignSource::Measured => VelocitySource::Measured,
                };
                let basis = motor_regressor_with(omega, sign, source);
                Ok(MotorController::Arc(Box::new(
                    Arc::new(params, basis).map_err(|e| core_err("arc", e))?,
                )))
            }
            ControllerKind::Arrc => {
                let c: ArrcConfig = config_from_table("arrc", &tables.arrc)?;
                let params = arrc_params(&c);
                let len = memory_len(info, c.decimation)?;
                Ok(MotorController::Arrc(
                    Arrc::new(params, memory("controller.arrc.decimation", len)?)
                        .map_err(|e| core_err("arrc", e))?,
                ))
            }
            ControllerKind::Dtrc => {
                let c: DtrcConfig = config_from_table("dtrc", &tables.dtrc)?;
                let n = match c.n {
                    Some(n) => n,
                    None => info.period_samples()?,
                };
                let matched = BaselineParams::matched(
                    c.a,
                    c.b,
                    info.nominal_mass,
                    info.nominal_damping,
                    info.ts,
                )
                .map_err(|e| core_err("dtrc", e))?;
                let baseline = BaselineParams {
                    kp: c.kp.unwrap_or(matched.kp),
                    kd: c.kd.unwrap_or(matched.kd),
                    kd_ref: c.kd_ref.unwrap_or(matched.kd_ref),
                    ..matched
                };
                let params = DtrcParams {
                    a: c.a,
                    b: c.b,
                    q: c.q,
                    k_r: c.k_r,
                    ..Default::default()
                };
                Ok(MotorController::Dtrc(
                    DtrcLoop::new(baseline, params, memory("controller.dtrc.n", n)?)
                        .map_err(|e| core_err("dtrc", e))?,
                ))
            }
            ControllerKind::Pid => {
                let c: PidConfig = config_from_table("pid", &tables.pid)?;
                let params = BaselineParams {
                    kp: c.kp,
                    ki: c.ki,
                    kd: c.kd,
                    kd_ref: c.kd_ref,
                    integral_limit: c.integral_limit,
                    ts: info.ts,
                    ..Default::default()
                };
                Ok(MotorController::Pid(
                    Baseline::new(params).map_err(|e| core_err("pid", e))?,
                ))
            }
        }
    }

    /// Number of logged estimate entries: θ̂ (4) for ARC, φ̂_d (1) for ARRC, u_r (1) for DTRC,
    /// 0 for PID.
    pub fn estimate_len(&self) -> usize {
        match self {
            MotorController::Arc(_) => 4,
            MotorController::Arrc(_) | MotorController::Dtrc(_) => 1,
            MotorController::Pid(_) => 0,
        }
    }

    /// One sample; writes the estimate entries into `estimate` (length ≥ [`Self::estimate_len`]).
    pub fn step(&mut self, input: &MotorInput<f64>, estimate: &mut [f64]) -> ControlOutput<f64> {
        match self {
            MotorController::Arc(c) => {
                let out = c.step(input);
                for (e, &th) in estimate.iter_mut().zip(c.theta_hat().iter()) {
                    *e = th;
                }
                out
            }
            MotorController::Arrc(c) => {
                let out = c.step(input);
                // A held sample keeps the previous entry rather than logging a false φ̂ = 0.
                if let (Some(e), Status::Ok) = (estimate.first_mut(), out.status) {
                    *e = -out.u_a;
                }
                out
            }
            MotorController::Dtrc(c) => {
                let o = c.step(input);
                if let (Some(e), Status::Ok) = (estimate.first_mut(), o.status) {
                    *e = o.u_r;
                }
                ControlOutput {
                    u: o.u,
                    u_a: 0.0,
                    u_s1: o.u_p + o.u_i,
                    u_s2: o.u_d,
                    xi: input.y - input.y_d,
                    status: o.status,
                }
            }
            MotorController::Pid(c) => {
                let o = c.step(input);
                ControlOutput {
                    u: o.u,
                    u_a: 0.0,
                    u_s1: o.u_p + o.u_i,
                    u_s2: o.u_d,
                    xi: input.y - input.y_d,
                    status: o.status,
                }
            }
        }
    }
}

fn arrc_params(c: &ArrcConfig) -> ArrcParams<f64> {
    ArrcParams {
        l1: c.l1,
        k: c.k,
        k_e: c.k_e,
        k_a: c.k_a,
        epsilon: c.epsilon,
        gamma: c.gamma,
        phi_min: c.phi_min,
        phi_max: c.phi_max,
        phi_hat0: c.phi_hat0,
        d_max: c.d_max,
        h: c.h,
        decimation: c.decimation,
        ..Default::default()
    }
}

/// Learning slots per period: period samples / decimation, which must divide evenly.
fn memory_len(info: &LoopInfo, decimation: usize) -> Result<usize> {
    let n = info.period_samples()?;
    if decimation == 0 || n % decimation != 0 {
        return Err(SimError::Inconsistent {
            field: "controller.arrc.decimation".into(),
            reason: format!(
                "must be >= 1 and divide the {n} samples of one period (got {decimation})"
            ),
        });
    }
    Ok(n / decimation)
}

/// Largest Fourier basis on system (1): m ≤ 20 harmonics.
const MAX_HARMONICS: usize = 20;

/// A first-order ARC with a Fourier basis of 1..=20 harmonics (size chosen at run time from a
/// fixed set of monomorphised sizes).
#[derive(Debug, Clone)]
// Built once per run and kept behind a `Box` in `FirstOrderController`: the size spread of the
// variants (θ̂ of 3 to 41 entries) costs nothing.
#[allow(clippy::large_enum_variant)]
pub enum FirstOrderArcAny {
    /// m = 1.
    M1(FirstOrderArc<f64, Fourier<f64, 3>, 3>),
    /// m = 3.
    M3(FirstOrderArc<f64, Fourier<f64, 7>, 7>),
    /// m = 5.
    M5(FirstOrderArc<f64, Fourier<f64, 11>, 11>),
    /// m = 10.
    M10(FirstOrderArc<f64, Fourier<f64, 21>, 21>),
    /// m = 20.
    M20(FirstOrderArc<f64, Fourier<f64, 41>, 41>),
}

/// A controller of the first-order system (1).
#[derive(Debug, Clone)]
#[allow(clippy::large_enum_variant)] // built once per run
pub enum FirstOrderController {
    /// ARC (38)-(39) with a Fourier basis.
    Arc(Box<FirstOrderArcAny>),
    /// ARRC (5), (9).
    Arrc(FirstOrderArrc<f64, Vec<f64>>),
}

fn fo_arc<const N: usize>(
    c: &ArcConfig,
    info: &LoopInfo,
) -> Result<FirstOrderArc<f64, Fourier<f64, N>, N>> {
    // Bounds: every Fourier amplitude within ±(φ range) given by theta_min[0]/theta_max[0].
    let lo = c.theta_min[0];
    let hi = c.theta_max[0];
    let params = FirstOrderArcParams::<f64, N> {
        k_s1: c.k_s1,
        epsilon: c.epsilon,
        d_max: c.d_max,
        theta_min: SVector::repeat(lo),
        theta_max: SVector::repeat(hi),
        // 0 when inside the bounds, else the lower bound; NaN or inverted bounds are left for
        // `FirstOrderArc::new` to refuse by name.
        theta_hat0: SVector::repeat(if lo <= 0.0 && 0.0 <= hi { 0.0 } else { lo }),
        gamma: SVector::repeat(c.gamma[0]),
        h: c.h,
        ts: info.ts,
        ..Default::default()
    };
    let omega = c
        .omega
        .unwrap_or(2.0 * std::f64::consts::PI / info.period_s);
    FirstOrderArc::new(params, Fourier::new(omega)).map_err(|e| core_err("arc", e))
}

impl FirstOrderController {
    /// Builds `kind` for system (1). ARC uses a Fourier basis of `harmonics` ∈ {1, 3, 5, 10, 20}
    /// harmonics whose amplitudes share the bounds `[theta_min[0], theta_max[0]]` and rate
    /// `gamma[0]`; DTRC and PID are refused (they are motor-loop designs).
    pub fn build(
        kind: ControllerKind,
        tables: &ControllerOverrides,
        info: &LoopInfo,
    ) -> Result<Self> {
        match kind {
            ControllerKind::Arc => {
                let c: ArcConfig = config_from_table("arc", &tables.arc)?;
                let any = match c.harmonics {
                    1 => FirstOrderArcAny::M1(fo_arc::<3>(&c, info)?),
                    3 => FirstOrderArcAny::M3(fo_arc::<7>(&c, info)?),
                    5 => FirstOrderArcAny::M5(fo_arc::<11>(&c, info)?),
                    10 => FirstOrderArcAny::M10(fo_arc::<21>(&c, info)?),
                    MAX_HARMONICS => FirstOrderArcAny::M20(fo_arc::<41>(&c, info)?),
                    m => {
                        return Err(SimError::Inconsistent {
                            field: "controller.arc.harmonics".into(),
                            reason: format!("{m} is not supported; allowed: 1, 3, 5, 10, 20"),
                        })
                    }
                };
                Ok(FirstOrderController::Arc(Box::new(any)))
            }
            ControllerKind::Arrc => {
                let c: ArrcConfig = config_from_table("arrc", &tables.arrc)?;
                let params = FirstOrderArrcParams {
                    k_s1: c.k_s1,
                    epsilon: c.epsilon,
                    gamma: c.gamma,
                    phi_min: c.phi_min,
                    phi_max: c.phi_max,
                    phi_hat0: c.phi_hat0,
                    d_max: c.d_max,
                    h: c.h,
                    decimation: c.decimation,
                    ..Default::default()
                };
                let len = memory_len(info, c.decimation)?;
                Ok(FirstOrderController::Arrc(
                    FirstOrderArrc::new(params, memory("controller.arrc.decimation", len)?)
                        .map_err(|e| core_err("arrc", e))?,
                ))
            }
            other => Err(SimError::Inconsistent {
                field: "controller".into(),
                reason: format!(
                    "`{other}` is a motor-loop design; the first-order system (1) runs arc or arrc"
                ),
            }),
        }
    }

    /// Number of logged estimate entries (all θ̂ for ARC, φ̂_d for ARRC).
    pub fn estimate_len(&self) -> usize {
        match self {
            FirstOrderController::Arc(a) => match a.as_ref() {
                FirstOrderArcAny::M1(_) => 3,
                FirstOrderArcAny::M3(_) => 7,
                FirstOrderArcAny::M5(_) => 11,
                FirstOrderArcAny::M10(_) => 21,
                FirstOrderArcAny::M20(_) => 41,
            },
            FirstOrderController::Arrc(_) => 1,
        }
    }

    /// One sample; writes the estimates into `estimate`.
    pub fn step(
        &mut self,
        input: &FirstOrderInput<f64>,
        estimate: &mut [f64],
    ) -> ControlOutput<f64> {
        fn run<B: arrc_core::basis::Basis<f64, N>, const N: usize>(
            c: &mut FirstOrderArc<f64, B, N>,
            input: &FirstOrderInput<f64>,
            estimate: &mut [f64],
        ) -> ControlOutput<f64> {
            let out = c.step(input);
            for (e, &th) in estimate.iter_mut().zip(c.theta_hat().iter()) {
                *e = th;
            }
            out
        }
        match self {
            FirstOrderController::Arc(a) => match a.as_mut() {
                FirstOrderArcAny::M1(c) => run(c, input, estimate),
                FirstOrderArcAny::M3(c) => run(c, input, estimate),
                FirstOrderArcAny::M5(c) => run(c, input, estimate),
                FirstOrderArcAny::M10(c) => run(c, input, estimate),
                FirstOrderArcAny::M20(c) => run(c, input, estimate),
            },
            FirstOrderController::Arrc(c) => {
                let out = c.step(input);
                if let (Some(e), Status::Ok) = (estimate.first_mut(), out.status) {
                    *e = input.x_d_dot - out.u_a;
                }
                out
            }
        }
    }
}
