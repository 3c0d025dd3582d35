//! The sweep spec: a TOML file that names the runs of a sweep (see the [module docs](super)).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use serde::Deserialize;
use toml::Spanned;

use crate::error::{one_line, Result, SimError};
use crate::scenario::profile::Profile;
use crate::scenario::{Scenario, XyScenario};

use super::subject::{SweepController, SweepScenario};

/// A sweep spec (parsed, not yet validated: [`Sweep::from_spec`](super::Sweep::from_spec)
/// checks it as a whole). The file's form is [`SweepSpec::from_toml_str`]; Python's
/// `arrc.sweep` builds one from its arguments.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepSpec {
    /// The base scenario: a preset name (`arrc-sim scenarios`, X-Y ones included) or a
    /// scenario TOML file (single-axis or X-Y), relative to the spec file's folder.
    pub scenario: String,
    /// The controller of every run (`pid-cc` and `X/Y` on X-Y scenarios).
    pub controller: SweepController,
    /// Unmodelled parts applied to the base scenario before any override (default `ideal`).
    pub profile: Profile,
    /// Duration of every run, s (default: the scenario's).
    pub duration_s: Option<f64>,
    /// Seeds: a count `n` (seeds 0 … n−1) or a list of distinct seeds (`None`: the scenario's
    /// seed alone).
    pub seeds: Option<toml::Value>,
    /// Overrides of every run (`key = value`, any key `--set` accepts), applied in this order
    /// before the grid's.
    pub set: Vec<(String, toml::Value)>,
    /// The grid: `key = [values...]`, any key `--set` accepts, in the order of the runs (the
    /// first key varies slowest); the values are checked to be lists by `Sweep::from_spec`.
    pub grid: Vec<(String, toml::Value)>,
}

/// The spec file as written (keys with their place in the file, for the order).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SpecFile {
    scenario: String,
    controller: String,
    #[serde(default)]
    profile: Profile,
    #[serde(default)]
    duration_s: Option<f64>,
    #[serde(default)]
    seeds: Option<toml::Value>,
    #[serde(default)]
    set: BTreeMap<Spanned<String>, toml::Value>,
    #[serde(default)]
    grid: BTreeMap<Spanned<String>, toml::Value>,
}

/// A table's entries in file order.
fn in_file_order(table: BTreeMap<Spanned<String>, toml::Value>) -> Vec<(String, toml::Value)> {
    let mut v: Vec<_> = table.into_iter().collect();
    v.sort_by_key(|(k, _)| k.span().start);
    v.into_iter().map(|(k, x)| (k.into_inner(), x)).collect()
}

impl SweepSpec {
    /// Parses a spec from TOML text (`path`, if given, only names the file in errors).
    pub fn from_toml_str(text: &str, path: Option<&Path>) -> Result<SweepSpec> {
        let f: SpecFile = toml::from_str(text).map_err(|e| {
            let field = e
                .message()
                .split('`')
                .nth(1)
                .filter(|_| e.message().starts_with("unknown field"))
                .unwrap_or("(file)");
            SimError::sweep_spec(path, field, one_line(&e.to_string()))
        })?;
        let controller = SweepController::parse(&f.controller).map_err(|e| {
            let reason = match e {
                SimError::Inconsistent { reason, .. } => reason,
                other => one_line(&other.to_string()),
            };
            SimError::sweep_spec(path, "controller", reason)
        })?;
        Ok(SweepSpec {
            scenario: f.scenario,
            controller,
            profile: f.profile,
            duration_s: f.duration_s,
            seeds: f.seeds,
            set: in_file_order(f.set),
            grid: in_file_order(f.grid),
        })
    }

    /// Reads and parses a spec file.
    pub fn from_file(path: impl AsRef<Path>) -> Result<SweepSpec> {
        let path = path.as_ref();
        let text = crate::scenario::read_input_file(path, "cannot read the sweep spec")?;
        Self::from_toml_str(&text, Some(path))
    }
}

/// Where the base scenario of a sweep (or of one [`Point`](super::Point)) comes from.
#[derive(Debug, Clone, PartialEq)]
pub enum ScenarioSource {
    /// A preset (`Scenario::preset`).
    Preset(String),
    /// A scenario TOML file.
    File(PathBuf),
    /// A scenario given as it is (shared by the points of a sweep).
    Scenario(Arc<Scenario>),
    /// An X-Y scenario given as it is.
    Xy(Arc<XyScenario>),
}

impl ScenarioSource {
    /// A preset name if `name` is one, else a file (relative paths taken from `base_dir`, if
    /// given).
    pub fn from_name(name: &str, base_dir: Option<&Path>) -> ScenarioSource {
        if Scenario::preset_names().contains(&name) || XyScenario::preset_names().contains(&name) {
            return ScenarioSource::Preset(name.to_string());
        }
        let p = Path::new(name);
        match base_dir {
            Some(d) if p.is_relative() => ScenarioSource::File(d.join(p)),
            _ => ScenarioSource::File(p.to_path_buf()),
        }
    }

    /// The scenario, validated: an X-Y one for an X-Y preset or a file with a `[contour]`
    /// table.
    pub fn load(&self) -> Result<SweepScenario> {
        let s = match self {
            ScenarioSource::Preset(n) if XyScenario::preset_names().contains(&n.as_str()) => {
                SweepScenario::Xy(Arc::new(XyScenario::preset(n)?))
            }
            ScenarioSource::Preset(n) => SweepScenario::Axis(Arc::new(Scenario::preset(n)?)),
            ScenarioSource::File(p) if XyScenario::is_xy_file(p) => {
                SweepScenario::Xy(Arc::new(XyScenario::from_file(p)?))
            }
            ScenarioSource::File(p) => SweepScenario::Axis(Arc::new(Scenario::from_file(p)?)),
            ScenarioSource::Scenario(s) => SweepScenario::Axis(Arc::clone(s)),
            ScenarioSource::Xy(s) => SweepScenario::Xy(Arc::clone(s)),
        };
        s.validate()?;
        Ok(s)
    }

    /// The source of a scenario in memory.
    pub fn shared(scenario: &SweepScenario) -> ScenarioSource {
        match scenario {
            SweepScenario::Axis(s) => ScenarioSource::Scenario(Arc::clone(s)),
            SweepScenario::Xy(s) => ScenarioSource::Xy(Arc::clone(s)),
        }
    }

    /// The file the scenario came from, if any (a log must never replace it).
    pub fn file(&self) -> Option<&Path> {
        match self {
            ScenarioSource::File(p) => Some(p),
            _ => None,
        }
    }
}
