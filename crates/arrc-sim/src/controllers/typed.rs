//! A controller's settings as a typed value, read once: [`ControllerSettings`], and a
//! scenario's set of them, [`Controllers`].
//!
//! A `[controller.<name>]` table (or a Python keyword, a `--set KEY=VALUE`, a sweep's grid key)
//! is read into its form's settings type (the arrc-core parameter structs, see [`Settings`])
//! and checked, once, when it arrives. Everything after that reads the typed value: the build
//! of the controller, the log's metadata, Python's `controller_params`. An edit of one field
//! ([`ControllerSettings::with`]) reads the changed table again and re-checks it, so a
//! settings value is always valid.
//!
//! The fields as written are kept beside the typed value ([`ControllerSettings::given`]): a
//! scenario file writes back what it was given (a field not given follows the defaults, also
//! when another field changes their shape: the first-order ARC's `harmonics` sets the length
//! of its vectors).

use std::collections::BTreeMap;
use std::fmt;
use std::sync::Arc;

use serde::{Serialize, Serializer};
use serde_json::Value;

use super::{form, settings, ControllerKind, Form, LoopInfo, Settings, SimController};
use crate::error::Result;
use crate::world::system::System;

/// The type-erased settings of one form (any [`Settings`] type).
pub(crate) trait TypedSettings: Send + Sync + fmt::Debug {
    /// The values, defaults filled in, as JSON (`{field: value}`).
    fn to_json(&self, name: &str) -> Result<Value>;
    /// Builds the controller for `info`'s loop.
    fn build(&self, name: &str, info: &LoopInfo) -> Result<Box<dyn SimController>>;
}

impl<S: Settings> TypedSettings for S {
    fn to_json(&self, name: &str) -> Result<Value> {
        settings::to_json(name, self)
    }
    fn build(&self, name: &str, info: &LoopInfo) -> Result<Box<dyn SimController>> {
        Settings::build(self, name, info)
    }
}

/// Reads `table` as `S` over its defaults and checks it (the one parse of a table).
pub(crate) fn read<S: Settings>(name: &str, table: &toml::Table) -> Result<Arc<dyn TypedSettings>> {
    let s: S = settings::from_table(name, table, &S::defaults_for(table))?;
    s.check()
        .map_err(|e| settings::param_error(name, table, e))?;
    Ok(Arc::new(s))
}

/// One controller's settings: its form, the fields as written, and the typed, checked value.
#[derive(Clone)]
pub struct ControllerSettings {
    form: &'static Form,
    given: toml::Table,
    typed: Arc<dyn TypedSettings>,
}

impl ControllerSettings {
    /// Reads `table` (sparse: a missing field is its default) as the settings of `kind` on
    /// `system`, and checks them; the error names `controller.<name>.<field>`.
    pub fn read(kind: ControllerKind, system: System, table: toml::Table) -> Result<Self> {
        let form = form(kind, system)?;
        let typed = (form.read)(kind.name(), &table)?;
        Ok(Self {
            form,
            given: table,
            typed,
        })
    }

    /// The defaults of `kind` on `system` (the paper's values).
    pub fn defaults(kind: ControllerKind, system: System) -> Result<Self> {
        Self::read(kind, system, toml::Table::new())
    }

    /// These settings with `key` set to `value` (`None`: back to its default), read and checked
    /// again; `self` is unchanged on error.
    pub fn with(&self, key: &str, value: Option<toml::Value>) -> Result<Self> {
        let mut table = self.given.clone();
        match value {
            Some(v) => table.insert(key.to_string(), v),
            None => table.remove(key),
        };
        Self::read(self.kind(), self.system(), table)
    }

    /// The controller.
    pub fn kind(&self) -> ControllerKind {
        self.form.kind
    }

    /// The plant it runs on.
    pub fn system(&self) -> System {
        self.form.system
    }

    /// The fields as written (sparse).
    pub fn given(&self) -> &toml::Table {
        &self.given
    }

    /// The field names these settings have (the keys [`ControllerSettings::with`] takes).
    pub fn names(&self) -> Vec<String> {
        (self.form.names)()
    }

    /// The values, defaults filled in, as JSON (`{field: value}`): the log's metadata and
    /// Python's `controller_params`.
    pub fn to_json(&self) -> Result<Value> {
        self.typed.to_json(self.kind().name())
    }

    /// Builds the controller for `info`'s loop.
    pub fn build(&self, info: &LoopInfo) -> Result<Box<dyn SimController>> {
        info.validate()?;
        self.typed.build(self.kind().name(), info)
    }
}

impl fmt::Debug for ControllerSettings {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("ControllerSettings")
            .field("kind", &self.kind())
            .field("system", &self.system())
            .field("settings", &self.typed)
            .finish()
    }
}

/// Equal when the form and the fields as written are (the typed value follows from them).
impl PartialEq for ControllerSettings {
    fn eq(&self, other: &Self) -> bool {
        self.kind() == other.kind() && self.system() == other.system() && self.given == other.given
    }
}

/// Writes the fields as written (a scenario's `[controller.<name>]` table).
impl Serialize for ControllerSettings {
    fn serialize<S: Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        self.given.serialize(s)
    }
}

/// A scenario's controller settings, `[controller.<name>]`, typed for the scenario's system.
///
/// A controller without a table runs with its defaults ([`Controllers::settings`]).
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
#[serde(transparent)]
pub struct Controllers(BTreeMap<ControllerKind, ControllerSettings>);

impl Controllers {
    /// Reads every table for `system` (each checked, the error naming its field).
    pub fn read(system: System, tables: BTreeMap<ControllerKind, toml::Table>) -> Result<Self> {
        tables
            .into_iter()
            .map(|(kind, table)| Ok((kind, ControllerSettings::read(kind, system, table)?)))
            .collect::<Result<_>>()
            .map(Self)
    }

    /// Whether no controller has a table.
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    /// The settings `kind` runs with on `system`: its table's, or its defaults.
    pub fn settings(&self, kind: ControllerKind, system: System) -> Result<ControllerSettings> {
        match self.0.get(&kind) {
            Some(s) if s.system() == system => Ok(s.clone()),
            // Read for another system (a caller changed `Scenario::system` in place).
            Some(s) => ControllerSettings::read(kind, system, s.given.clone()),
            None => ControllerSettings::defaults(kind, system),
        }
    }

    /// The settings of `kind` if the scenario has a table for it.
    pub fn get(&self, kind: ControllerKind) -> Option<&ControllerSettings> {
        self.0.get(&kind)
    }

    /// Replaces the settings of their controller.
    pub fn insert(&mut self, settings: ControllerSettings) {
        self.0.insert(settings.kind(), settings);
    }

    /// The settings, by controller.
    pub fn iter(&self) -> impl Iterator<Item = &ControllerSettings> {
        self.0.values()
    }

    /// The tables as written, by controller.
    pub fn tables(&self) -> BTreeMap<ControllerKind, toml::Table> {
        self.0.iter().map(|(k, s)| (*k, s.given.clone())).collect()
    }
}
