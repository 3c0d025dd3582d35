//! The controllers a run can use: one [`SimController`] trait, and one registration per
//! controller and plant form in [`FORMS`].
//!
//! A controller's settings are read from the scenario's `[controller.<name>]` table over the
//! defaults of its arrc-core parameter struct (serde; see [`settings`]), once, into a typed
//! [`ControllerSettings`] (see [`typed`]), so a parameter is declared once, in arrc-core, with
//! its default and its doc comment. Adding a controller means
//! one arrc-core type, one file here implementing [`Settings`] and [`SimController`] for it, and
//! one line in [`FORMS`] (plus its [`ControllerKind`] variant).
//!
//! The simulator runs everything in `f64`, with heap storage for the repetitive memories sized
//! from the scenario's period.

mod arc;
mod arrc;
mod cross_coupled;
mod dtrc;
mod identity;
mod pid;
pub mod settings;
pub mod typed;

use std::fmt;
use std::str::FromStr;

use arrc_core::{MotorInput, Status};
use serde::{de::DeserializeOwned, Deserialize, Serialize};
use serde_json::Value;

pub use arc::{ArcSettings, FirstOrderArcSettings, FourierSettings};
pub use arrc::{ArrcQSettings, ArrcSettings, FirstOrderArrcSettings, RECOMMENDED_Q};
pub use cross_coupled::CrossCoupling;
pub use dtrc::{DtrcLoopSettings, DtrcSettings};
pub use identity::{ControllerRef, PythonController, RunController};
pub use pid::PidSettings;
pub use settings::Flat;
pub use typed::{ControllerSettings, Controllers};

use crate::error::{Result, SimError};
use crate::signals::{Estimate, Signal};
use crate::world::system::System;

/// Which controller runs the loop (the name used by the CLI, TOML and Python).
#[derive(
    Debug,
    Clone,
    Copy,
    PartialEq,
    Eq,
    Hash,
    PartialOrd,
    Ord,
    Serialize,
    Deserialize,
    clap::ValueEnum,
)]
#[serde(rename_all = "kebab-case")]
#[value(rename_all = "kebab-case")]
pub enum ControllerKind {
    /// Smooth-basis ARC (48)-(51) (first-order form (38)-(39) on system (1)).
    Arc,
    /// Point-to-point ARRC (5), (52) (first-order form (5), (9) on system (1)).
    Arrc,
    /// ARRC (52) with the recommended zero-phase Q filter on its memory ([`RECOMMENDED_Q`]):
    /// learning that does not drift on the sampled loop (not in the paper).
    ArrcQ,
    /// DTRC (53) on its baseline PD loop.
    Dtrc,
    /// The baseline PD/PID alone.
    Pid,
}

impl ControllerKind {
    /// Every controller, in table order.
    pub const ALL: [ControllerKind; 5] = [
        ControllerKind::Dtrc,
        ControllerKind::Arrc,
        ControllerKind::ArrcQ,
        ControllerKind::Arc,
        ControllerKind::Pid,
    ];

    /// The name used by the CLI, TOML and Python.
    pub fn name(self) -> &'static str {
        match self {
            ControllerKind::Arc => "arc",
            ControllerKind::Arrc => "arrc",
            ControllerKind::ArrcQ => "arrc-q",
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
                reason: format!(
                    "unknown controller `{s}`; allowed: {}",
                    Self::ALL.map(|k| k.name()).join(", ")
                ),
            })
    }
}

/// What the loop tells a controller so that it can size and tune itself.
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
    /// Checks the loop's values against plausible ranges, naming the one that is wrong (`ts`,
    /// `period`, `nominal_mass`, `nominal_damping`: Python's loop arguments) before any
    /// controller is built from them: `ts` in [1e-7, 10] s, the period in [ts, 1e7] s, the
    /// nominal mass in [1e-6, 1e3] and the damping in [0, 1e6] (about the scenario's `plant`
    /// ranges).
    pub fn validate(&self) -> Result<()> {
        let check = |field: &str, value: f64, ok: bool, range: &str| {
            if value.is_finite() && ok {
                Ok(())
            } else {
                Err(SimError::OutOfRange {
                    field: field.into(),
                    value,
                    range: range.into(),
                })
            }
        };
        check(
            "ts",
            self.ts,
            (1e-7..=10.0).contains(&self.ts),
            "[1e-7, 10] s",
        )?;
        check(
            "period",
            self.period_s,
            self.period_s >= self.ts && self.period_s <= 1e7,
            "[ts, 1e7] s",
        )?;
        check(
            "nominal_mass",
            self.nominal_mass,
            (1e-6..=1e3).contains(&self.nominal_mass),
            "[1e-6, 1e3] V·s²/m",
        )?;
        check(
            "nominal_damping",
            self.nominal_damping,
            (0.0..=1e6).contains(&self.nominal_damping),
            "[0, 1e6] V·s/m",
        )
    }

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

/// Largest memory (ARRC slots, DTRC period) a simulated controller may ask for: 10⁷ samples
/// (80 MB), far beyond any period of these experiments; larger requests are refused instead of
/// exhausting memory.
pub const MAX_MEMORY: usize = 10_000_000;

/// A zeroed memory of `len` samples, refused above [`MAX_MEMORY`] or when it cannot be had.
/// `sized_by` says where `len` comes from (`period_s = 4000 s at 10000 Hz / decimation = 4`),
/// so that the refusal also names the keys that set it.
pub(crate) fn memory(field: &str, len: usize, sized_by: &str) -> Result<Vec<f64>> {
    let refuse = |why: String| SimError::Inconsistent {
        field: field.into(),
        reason: why,
    };
    if len > MAX_MEMORY {
        return Err(refuse(format!(
            "a memory of {len} samples ({sized_by}); allowed at most {MAX_MEMORY}"
        )));
    }
    let mut v = Vec::new();
    v.try_reserve_exact(len)
        .map_err(|_| refuse(format!("cannot allocate a memory of {len} samples")))?;
    v.resize(len, 0.0);
    Ok(v)
}

/// A controller as the simulator (and Python) runs it: f64, one sample per call, reporting its
/// own signals by name.
pub trait SimController: Send + fmt::Debug {
    /// Its signals, `u` first, then its terms in the order [`SimController::step`] writes them.
    fn signals(&self) -> &'static [Signal];

    /// Its estimate vector, if it has one.
    fn estimate(&self) -> Option<Estimate>;

    /// Number of values [`SimController::step`] writes: the signals, then the estimate entries.
    fn width(&self) -> usize {
        self.signals().len() + self.estimate().map_or(0, |e| e.len)
    }

    /// One sample. `out` (length [`SimController::width`], kept by the caller between samples)
    /// receives the signals and then the estimate; `out[0]` is `u`. A held sample writes the
    /// controller's safe output and leaves the estimate entries as they were.
    fn step(&mut self, input: &MotorInput<f64>, out: &mut [f64]) -> Status;

    /// The `u` that [`SimController::step`] would write to `out[0]` for `input`, computed
    /// without changing the controller (`None`: it has no such path, and a caller steps a copy
    /// instead). The repetitive controllers have one, so that an output evaluated several
    /// times a sample (python-control) does not copy their one-period memory.
    fn output(&self, _input: &MotorInput<f64>) -> Option<f64> {
        None
    }

    /// Back to the initial state.
    fn reset(&mut self);

    /// The repetitive memory (ARRC's φ̂_d slots, DTRC's history), empty when there is none.
    fn memory(&self) -> &[f64] {
        &[]
    }

    /// A copy, state included (`None`: this controller cannot be copied).
    fn boxed_clone(&self) -> Option<Box<dyn SimController>> {
        None
    }

    /// Visits its state ([`arrc_core::State`]: estimates, memories, integrators), so that a
    /// snapshot restored into a controller built from the same settings continues exactly;
    /// a controller without state visits nothing.
    fn visit_state(&mut self, _v: &mut dyn arrc_core::StateVisitor<f64>) {}

    /// Whether the controller has failed and asks the loop to stop (a Python controller that
    /// raised): asked only after a held sample ([`Status::HeldNonFinite`]), so the built-in
    /// controllers' loop pays nothing for it. The loop then stops at once with
    /// [`SimError::ControllerFailed`].
    fn failed(&self) -> bool {
        false
    }
}

/// The settings of one controller form: the arrc-core parameters read from a table.
pub trait Settings:
    Serialize + DeserializeOwned + Clone + Send + Sync + fmt::Debug + 'static
{
    /// The defaults (the paper's values).
    fn defaults() -> Self;

    /// The defaults a table is read over: [`Settings::defaults`], unless the table chooses a
    /// shape (the first-order ARC's number of harmonics sets the length of its vectors).
    fn defaults_for(_table: &toml::Table) -> Self {
        Self::defaults()
    }

    /// Checks the parameters that do not depend on the loop.
    fn check(&self) -> std::result::Result<(), arrc_core::ParamError>;

    /// Builds the controller for `info`'s loop. `name` is for error messages.
    fn build(&self, name: &str, info: &LoopInfo) -> Result<Box<dyn SimController>>;
}

/// One registered controller form: a [`ControllerKind`] on a [`System`], with its settings
/// type erased behind [`ControllerSettings`].
#[derive(Clone, Copy)]
pub struct Form {
    /// The controller.
    pub kind: ControllerKind,
    /// The plant it runs on.
    pub system: System,
    /// Its defaults as JSON (`{field: value}`).
    pub defaults: fn(&str) -> Result<Value>,
    /// Reads and checks a table into the typed settings ([`ControllerSettings::read`]).
    pub(crate) read: fn(&str, &toml::Table) -> Result<std::sync::Arc<dyn typed::TypedSettings>>,
    /// The field names a table may hold.
    pub names: fn() -> Vec<String>,
}

fn defaults_of<S: Settings>(name: &str) -> Result<Value> {
    settings::to_json(name, &S::defaults())
}

fn names_of<S: Settings>() -> Vec<String> {
    settings::keys_of(&S::defaults())
}

impl Form {
    const fn of<S: Settings>(kind: ControllerKind, system: System) -> Form {
        Form {
            kind,
            system,
            defaults: defaults_of::<S>,
            read: typed::read::<S>,
            names: names_of::<S>,
        }
    }
}

/// Every controller form the simulator runs: the one registration of each.
pub const FORMS: [Form; 7] = [
    Form::of::<ArcSettings>(ControllerKind::Arc, System::Motor),
    Form::of::<ArrcSettings>(ControllerKind::Arrc, System::Motor),
    Form::of::<ArrcQSettings>(ControllerKind::ArrcQ, System::Motor),
    Form::of::<DtrcSettings>(ControllerKind::Dtrc, System::Motor),
    Form::of::<PidSettings>(ControllerKind::Pid, System::Motor),
    Form::of::<FirstOrderArcSettings>(ControllerKind::Arc, System::FirstOrder),
    Form::of::<FirstOrderArrcSettings>(ControllerKind::Arrc, System::FirstOrder),
];

/// The form of `kind` on `system`, or an error naming the controller.
pub fn form(kind: ControllerKind, system: System) -> Result<&'static Form> {
    FORMS
        .iter()
        .find(|f| f.kind == kind && f.system == system)
        .ok_or_else(|| SimError::Inconsistent {
            field: "controller".into(),
            reason: match system {
                System::FirstOrder => format!(
                    "`{kind}` is a motor-loop design; the first-order system (1) runs {}",
                    kinds_on(system).join(", ")
                ),
                System::Motor => format!("`{kind}` does not run on the motor"),
            },
        })
}

/// The controllers that run on `system`.
pub fn kinds_on(system: System) -> Vec<&'static str> {
    FORMS
        .iter()
        .filter(|f| f.system == system)
        .map(|f| f.kind.name())
        .collect()
}

/// The parameter names `kind` accepts on `system` (its settings' fields).
pub fn parameter_names(kind: ControllerKind, system: System) -> Result<Vec<String>> {
    Ok((form(kind, system)?.names)())
}

/// Copies `status`-aware outputs: the estimate entries are written only for a normal sample, so
/// that a held sample keeps the previous row rather than logging a false estimate.
pub(crate) fn write_estimate(out: &mut [f64], from: usize, status: Status, values: &[f64]) {
    if status == Status::HeldNonFinite {
        return;
    }
    if let Some(dst) = out.get_mut(from..from + values.len()) {
        dst.copy_from_slice(values);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every form reads its own defaults back and builds on a 10 kHz, 1 s loop.
    #[test]
    fn every_form_builds_from_defaults() {
        let info = LoopInfo {
            ts: 1e-4,
            period_s: 1.0,
            nominal_mass: 0.025,
            nominal_damping: 0.1,
        };
        for f in FORMS {
            let name = f.kind.name();
            let d = (f.defaults)(name).unwrap();
            assert!(d.as_object().is_some_and(|m| !m.is_empty()), "{name}");
            let c = ControllerSettings::defaults(f.kind, f.system)
                .unwrap()
                .build(&info)
                .unwrap();
            assert_eq!(c.signals()[0].name, "u");
            assert!(!(f.names)().is_empty());
        }
    }

    /// Reads a state into a list, or writes one back (the two passes of `visit_state`).
    enum Pass<'a> {
        Read(Vec<f64>),
        Write(std::slice::Iter<'a, f64>),
    }

    impl arrc_core::StateVisitor<f64> for Pass<'_> {
        fn real(&mut self, x: &mut f64) {
            match self {
                Pass::Read(v) => v.push(*x),
                Pass::Write(it) => *x = *it.next().unwrap(),
            }
        }
        fn index(&mut self, i: &mut usize, bound: usize) {
            let mut x = *i as f64;
            self.real(&mut x);
            assert!(x < bound as f64);
            *i = x as usize;
        }
        fn flag(&mut self, b: &mut bool) {
            let mut x = f64::from(u8::from(*b));
            self.real(&mut x);
            *b = x == 1.0;
        }
    }

    /// Every form: a state read mid-run and written into a fresh controller continues exactly,
    /// and a copy (`boxed_clone`) does too.
    #[test]
    fn every_form_restores_its_state_exactly() {
        let info = LoopInfo {
            ts: 1e-4,
            period_s: 0.05,
            nominal_mass: 0.025,
            nominal_damping: 0.1,
        };
        let input = |k: usize| {
            let t = k as f64 * 1e-4;
            let w = 2.0 * std::f64::consts::PI / 0.05;
            MotorInput {
                t,
                y: 0.01 * (w * t).sin() + 1e-5 * ((k * 7919) % 13) as f64,
                v: 0.01 * w * (w * t).cos(),
                y_d: 0.01 * (w * t).sin() + 1e-4,
                v_d: 0.01 * w * (w * t).cos(),
                a_d: -0.01 * w * w * (w * t).sin(),
            }
        };
        for f in FORMS {
            let settings = ControllerSettings::defaults(f.kind, f.system).unwrap();
            let mut a = settings.build(&info).unwrap();
            let mut out = vec![0.0; a.width()];
            for k in 0..1234 {
                a.step(&input(k), &mut out);
            }
            let mut read = Pass::Read(Vec::new());
            a.visit_state(&mut read);
            let Pass::Read(state) = read else {
                unreachable!()
            };
            let mut b = settings.build(&info).unwrap();
            b.visit_state(&mut Pass::Write(state.iter()));
            let mut c = a.boxed_clone().unwrap();
            let (mut ob, mut oc) = (out.clone(), out.clone());
            let mut peeked = 0;
            for k in 1234..3000 {
                // `output` is the u of the step that follows, and changes nothing (b, stepped
                // without it, stays equal).
                let mut nan = input(k);
                nan.y = f64::NAN;
                let u = a.output(&input(k));
                let held = a.output(&nan);
                peeked += usize::from(u.is_some());
                a.step(&input(k), &mut out);
                if let (Some(u), Some(h)) = (u, held) {
                    assert_eq!(u.to_bits(), out[0].to_bits(), "{} output at {k}", f.kind);
                    assert_eq!(h, 0.0, "{} held output at {k}", f.kind);
                }
                b.step(&input(k), &mut ob);
                c.step(&input(k), &mut oc);
                assert_eq!(out[0].to_bits(), ob[0].to_bits(), "{} at {k}", f.kind);
                assert_eq!(out[0].to_bits(), oc[0].to_bits(), "{} at {k}", f.kind);
            }
            let repetitive = f.kind == ControllerKind::Arrc || f.kind == ControllerKind::ArrcQ;
            assert_eq!(peeked > 0, repetitive, "{}", f.kind);
        }
    }
}
