//! The sweep spec: a TOML file that names the runs of a sweep (see the [module docs](super)).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use serde::Deserialize;
use toml::Spanned;

use crate::controllers::ControllerKind;
use crate::error::{one_line, Result, SimError};
use crate::scenario::profile::Profile;

/// A sweep spec (parsed, not yet validated: [`Sweep::from_spec`](super::Sweep::from_spec)
/// checks it as a whole). The file's form is [`SweepSpec::from_toml_str`]; Python's
/// `arrc.sweep` builds one from its arguments.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepSpec {
    /// The base scenario: a preset name (`arrc-sim scenarios`) or a scenario TOML file, relative
    /// to the spec file's folder.
    pub scenario: String,
    /// The controller of every run.
    pub controller: ControllerKind,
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
    controller: ControllerKind,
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
        let f: SpecFile = toml::from_str(text).map_err(|e| SimError::SweepSpec {
            path: path.map(Path::to_path_buf),
            field: e
                .message()
                .split('`')
                .nth(1)
                .filter(|_| e.message().starts_with("unknown field"))
                .unwrap_or("(file)")
                .to_string(),
            reason: one_line(&e.to_string()),
        })?;
        Ok(SweepSpec {
            scenario: f.scenario,
            controller: f.controller,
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
    Scenario(Arc<crate::scenario::Scenario>),
}

impl ScenarioSource {
    /// A preset name if `name` is one, else a file (relative paths taken from `base_dir`, if
    /// given).
    pub fn from_name(name: &str, base_dir: Option<&Path>) -> ScenarioSource {
        if crate::scenario::Scenario::preset_names().contains(&name) {
            return ScenarioSource::Preset(name.to_string());
        }
        let p = Path::new(name);
        match base_dir {
            Some(d) if p.is_relative() => ScenarioSource::File(d.join(p)),
            _ => ScenarioSource::File(p.to_path_buf()),
        }
    }

    /// The scenario, validated.
    pub fn load(&self) -> Result<crate::scenario::Scenario> {
        match self {
            ScenarioSource::Preset(n) => crate::scenario::Scenario::preset(n),
            ScenarioSource::File(p) => crate::scenario::Scenario::from_file(p),
            ScenarioSource::Scenario(s) => {
                s.validate()?;
                Ok((**s).clone())
            }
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
