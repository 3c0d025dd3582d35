//! Smooth-basis ARC in the simulator: the motor form (48)-(51) with the regressor of (51), and
//! the first-order form (38)-(39) with a Fourier basis (33) on system (1).

use std::f64::consts::PI;

use arrc_core::basis::{Basis, Fourier, MotorBasisParams, MotorRegressor};
use arrc_core::{
    Arc, ArcParams, ControlOutput, FirstOrderArc, FirstOrderArcParams, FirstOrderInput, MotorInput,
    ParamError, Status,
};
use serde::de::Error as _;
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use serde_json::{Map, Value};

use super::settings::Flat;
use super::{write_estimate, LoopInfo, Settings, SimController};
use crate::error::{Result, SimError};
use crate::signals::{sig, Estimate, Signal};

/// The signals of both ARC forms (and of ARRC, whose control law has the same parts).
pub(crate) const ARC_SIGNALS: [Signal; 5] = [
    sig(
        "u",
        "V",
        "control input u = u_a + u_s1 + u_s2 (49) (clamped to u_max if set)",
    ),
    sig(
        "u_a",
        "V",
        "model compensation u_a = -Phi^T theta_hat (51) or -phi_hat_d (52)",
    ),
    sig(
        "u_s1",
        "V",
        "stabilising feedback u_s1 = -k xi - k_e e1 - k_a e1^2 xi (49)",
    ),
    sig(
        "u_s2",
        "V",
        "robust feedback u_s2 = -(h^2 / 4 epsilon) xi (49)",
    ),
    sig(
        "xi",
        "m/s",
        "error metric xi = de1/dt + l1 e1 (44), on the measurement",
    ),
];

/// The signals of the first-order forms on system (1).
pub(crate) const FIRST_ORDER_SIGNALS: [Signal; 5] = [
    sig("u", "1", "control input u = u_a + u_s1 + u_s2 (9)/(38)"),
    sig(
        "u_a",
        "1",
        "model compensation u_a = dx_d/dt - Phi^T theta_hat (38) or dx_d/dt - phi_hat_d (9)",
    ),
    sig("u_s1", "1", "stabilising feedback u_s1 = -k_s1 z (12)"),
    sig(
        "u_s2",
        "1",
        "robust feedback u_s2 = -(h^2 / 4 epsilon) z (14)",
    ),
    sig("z", "1", "tracking error z = x - x_d on system (1)"),
];

/// Writes a [`ControlOutput`] in the order of [`ARC_SIGNALS`].
pub(crate) fn write_parts(out: &mut [f64], o: &ControlOutput<f64>) {
    for (dst, v) in out.iter_mut().zip([o.u, o.u_a, o.u_s1, o.u_s2, o.xi]) {
        *dst = v;
    }
}

/// The motor ARC's settings (`[controller.arc]`): [`ArcParams`] of (51) and the regressor's
/// [`MotorBasisParams`], read from one flat table.
pub type ArcSettings = Flat<ArcParams<f64, 4>, MotorBasisParams<f64>>;

impl Settings for ArcSettings {
    fn defaults() -> Self {
        Flat::default()
    }

    fn check(&self) -> std::result::Result<(), ParamError> {
        self.0.validate()?;
        self.1.validate()
    }

    fn build(&self, name: &str, info: &LoopInfo) -> Result<Box<dyn SimController>> {
        let params = ArcParams {
            ts: info.ts,
            ..self.0
        };
        let basis = self
            .1
            .regressor(2.0 * PI / info.period_s)
            .map_err(|e| core_err(name, e))?;
        let arc = Arc::new(params, basis).map_err(|e| core_err(name, e))?;
        Ok(Box::new(MotorArc(Box::new(arc))))
    }
}

pub(crate) fn core_err(name: &str, e: ParamError) -> SimError {
    SimError::Inconsistent {
        field: format!("controller.{name}"),
        reason: e.to_string(),
    }
}

/// The motor ARC (51).
#[derive(Debug, Clone)]
struct MotorArc(Box<Arc<f64, MotorRegressor<f64>, 4>>);

const THETA_HAT: Estimate = Estimate {
    name: "theta_hat",
    len: 4,
    unit: "V",
    description:
        "estimates theta_hat of (51): Fourier amplitudes of phi_d and the Coulomb amplitude",
};

impl SimController for MotorArc {
    fn boxed_clone(&self) -> Option<Box<dyn SimController>> {
        Some(Box::new(self.clone()))
    }

    fn visit_state(&mut self, v: &mut dyn arrc_core::StateVisitor<f64>) {
        arrc_core::State::visit_state(self.0.as_mut(), v);
    }

    fn signals(&self) -> &'static [Signal] {
        &ARC_SIGNALS
    }
    fn estimate(&self) -> Option<Estimate> {
        Some(THETA_HAT)
    }
    fn step(&mut self, input: &MotorInput<f64>, out: &mut [f64]) -> Status {
        let o = self.0.step(input);
        write_parts(out, &o);
        write_estimate(
            out,
            ARC_SIGNALS.len(),
            o.status,
            self.0.theta_hat().as_slice(),
        );
        o.status
    }
    fn reset(&mut self) {
        self.0.reset();
    }
}

/// The Fourier basis of the first-order ARC: its number of harmonics m (a compile-time size in
/// arrc-core, chosen here among the sizes the simulator is built with) and its fundamental.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FourierSettings {
    /// Number of harmonics m of the Fourier basis (33): N = 2m + 1 ∈ {3, 7, 11, 21, 41}, i.e.
    /// m ∈ {1, 3, 5, 10, 20}. The vector parameters have N entries.
    pub harmonics: usize,
    /// Fundamental ω of (33), rad/s; `None`: 2π / the scenario's period.
    pub omega: Option<f64>,
}

impl Default for FourierSettings {
    fn default() -> Self {
        Self {
            harmonics: 3,
            omega: None,
        }
    }
}

/// The first-order ARC's settings (`[controller.arc]` on system (1)): [`FourierSettings`] and
/// [`FirstOrderArcParams`] with N = 2m + 1 entries per vector.
#[derive(Debug, Clone, PartialEq)]
#[allow(clippy::large_enum_variant)] // read once per run
pub enum FirstOrderArcSettings {
    /// m = 1.
    M1(Flat<FourierSettings, FirstOrderArcParams<f64, 3>>),
    /// m = 3.
    M3(Flat<FourierSettings, FirstOrderArcParams<f64, 7>>),
    /// m = 5.
    M5(Flat<FourierSettings, FirstOrderArcParams<f64, 11>>),
    /// m = 10.
    M10(Flat<FourierSettings, FirstOrderArcParams<f64, 21>>),
    /// m = 20.
    M20(Flat<FourierSettings, FirstOrderArcParams<f64, 41>>),
}

/// Calls `$body` with `$s` bound to the settings of whichever size `$self` holds.
macro_rules! each_size {
    ($self:expr, $s:ident => $body:expr) => {
        match $self {
            FirstOrderArcSettings::M1($s) => $body,
            FirstOrderArcSettings::M3($s) => $body,
            FirstOrderArcSettings::M5($s) => $body,
            FirstOrderArcSettings::M10($s) => $body,
            FirstOrderArcSettings::M20($s) => $body,
        }
    };
}

impl Serialize for FirstOrderArcSettings {
    fn serialize<S: Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        each_size!(self, x => x.serialize(s))
    }
}

impl<'de> Deserialize<'de> for FirstOrderArcSettings {
    fn deserialize<D: Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        let map = Map::<String, Value>::deserialize(d)?;
        let m = match map.get("harmonics") {
            None => FourierSettings::default().harmonics,
            Some(v) => v.as_u64().ok_or_else(|| {
                D::Error::custom(format!(
                    "harmonics: expected one of 1, 3, 5, 10, 20, got {v}"
                ))
            })? as usize,
        };
        let v = Value::Object(map);
        let e = D::Error::custom;
        Ok(match m {
            1 => FirstOrderArcSettings::M1(Flat::deserialize(v).map_err(e)?),
            3 => FirstOrderArcSettings::M3(Flat::deserialize(v).map_err(e)?),
            5 => FirstOrderArcSettings::M5(Flat::deserialize(v).map_err(e)?),
            10 => FirstOrderArcSettings::M10(Flat::deserialize(v).map_err(e)?),
            20 => FirstOrderArcSettings::M20(Flat::deserialize(v).map_err(e)?),
            _ => {
                return Err(D::Error::custom(format!(
                    "harmonics: {m} is not supported; allowed: 1, 3, 5, 10, 20"
                )))
            }
        })
    }
}

impl Settings for FirstOrderArcSettings {
    fn defaults() -> Self {
        FirstOrderArcSettings::M3(Flat::default())
    }

    fn defaults_for(table: &toml::Table) -> Self {
        let m = table.get("harmonics").and_then(toml::Value::as_integer);
        let f = |harmonics: usize| FourierSettings {
            harmonics,
            ..FourierSettings::default()
        };
        match m {
            Some(1) => FirstOrderArcSettings::M1(Flat(f(1), Default::default())),
            Some(5) => FirstOrderArcSettings::M5(Flat(f(5), Default::default())),
            Some(10) => FirstOrderArcSettings::M10(Flat(f(10), Default::default())),
            Some(20) => FirstOrderArcSettings::M20(Flat(f(20), Default::default())),
            _ => Self::defaults(),
        }
    }

    fn check(&self) -> std::result::Result<(), ParamError> {
        each_size!(self, s => s.1.validate())
    }

    fn build(&self, name: &str, info: &LoopInfo) -> Result<Box<dyn SimController>> {
        each_size!(self, s => first_order_arc(name, s, info))
    }
}

fn first_order_arc<const N: usize>(
    name: &str,
    s: &Flat<FourierSettings, FirstOrderArcParams<f64, N>>,
    info: &LoopInfo,
) -> Result<Box<dyn SimController>>
where
    Fourier<f64, N>: Basis<f64, N>,
{
    let omega = s.0.omega.unwrap_or(2.0 * PI / info.period_s);
    let params = FirstOrderArcParams { ts: info.ts, ..s.1 };
    let arc = FirstOrderArc::new(params, Fourier::new(omega)).map_err(|e| core_err(name, e))?;
    Ok(Box::new(FoArc(Box::new(arc))))
}

/// The first-order ARC (38)-(39) with N Fourier terms.
#[derive(Debug, Clone)]
struct FoArc<const N: usize>(Box<FirstOrderArc<f64, Fourier<f64, N>, N>>);

impl<const N: usize> SimController for FoArc<N>
where
    Fourier<f64, N>: Basis<f64, N>,
{
    fn boxed_clone(&self) -> Option<Box<dyn SimController>> {
        Some(Box::new(self.clone()))
    }

    fn visit_state(&mut self, v: &mut dyn arrc_core::StateVisitor<f64>) {
        arrc_core::State::visit_state(self.0.as_mut(), v);
    }

    fn signals(&self) -> &'static [Signal] {
        &FIRST_ORDER_SIGNALS
    }
    fn estimate(&self) -> Option<Estimate> {
        Some(Estimate {
            name: "theta_hat",
            len: N,
            unit: "1",
            description: "estimates theta_hat of (37)-(39): Fourier amplitudes of phi_d",
        })
    }
    fn step(&mut self, input: &MotorInput<f64>, out: &mut [f64]) -> Status {
        let o = self.0.step(&first_order_input(input));
        write_parts(out, &o);
        write_estimate(
            out,
            FIRST_ORDER_SIGNALS.len(),
            o.status,
            self.0.theta_hat().as_slice(),
        );
        o.status
    }
    fn reset(&mut self) {
        self.0.reset();
    }
}

/// System (1) read from the loop's input: `x = y`, `x_d = y_d`, `ẋ_d = v_d`.
pub(crate) fn first_order_input(i: &MotorInput<f64>) -> FirstOrderInput<f64> {
    FirstOrderInput {
        t: i.t,
        x: i.y,
        x_d: i.y_d,
        x_d_dot: i.v_d,
    }
}
