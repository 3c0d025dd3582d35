//! What a run names as its controller, in its result and its log: a built-in controller
//! ([`ControllerKind`], with its settings), or a user's own controller written in Python
//! ([`PythonController`]), which the simulator steps through [`SimController`](super::SimController)
//! but neither builds nor knows the parameters of.
//!
//! The log's metadata (`controller`, `controller_params`) is written from here alone
//! ([`RunController::name`], [`RunController::params_json`]): a built-in controller is
//! its kind's name and its settings as JSON (as before this type existed, so those logs are
//! unchanged byte for byte); a Python controller is `python:<module>.<qualname>` and `{}`.

use super::{ControllerKind, ControllerSettings};
use crate::error::Result;

/// A user's own controller written in Python (`arrc.simulate(scenario, f)`), as a run names
/// it: `python:<module>.<qualname>` of the callable (`python:__main__.pd`,
/// `python:mylib.PD.step`).
///
/// The name is the callable's qualified name, not its `repr` (which holds a memory address,
/// so two equal runs would log different bytes). It is kept on one line (control characters
/// become `?`) and elided past [`PythonController::MAX_NAME`] characters (`... (n more
/// characters)`), so a log's metadata stays small whatever the callable is called.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct PythonController {
    /// The whole name, `python:` included.
    name: String,
}

impl PythonController {
    /// The kind of every Python controller: the part of its name before `:`.
    pub const KIND: &'static str = "python";

    /// Most characters of the qualified name kept (longer names are elided in the middle).
    pub const MAX_NAME: usize = 200;

    /// The controller named by `qualname` (the callable's `module.qualname`; empty: no name).
    pub fn new(qualname: &str) -> Self {
        let clean: String = qualname
            .chars()
            .map(|c| if c.is_control() { '?' } else { c })
            .collect();
        let clean = crate::error::elide(&clean, Self::MAX_NAME);
        let name = if clean.is_empty() {
            Self::KIND.to_string()
        } else {
            format!("{}:{clean}", Self::KIND)
        };
        Self { name }
    }

    /// `python:<module>.<qualname>`, as the result and the log's metadata name it.
    pub fn name(&self) -> &str {
        &self.name
    }
}

/// The controller of a run, as its result and its log name it.
#[derive(Debug, Clone, PartialEq)]
pub enum RunController {
    /// A built-in controller: its settings as run (the kind is theirs).
    Builtin(ControllerSettings),
    /// A user's controller written in Python: a name, no settings.
    Python(PythonController),
}

impl RunController {
    /// The name the result and the log's metadata `controller` give: the kind's name
    /// (`arc`, ...) or `python:<module>.<qualname>`.
    pub fn name(&self) -> &str {
        self.as_ref().name()
    }

    /// The built-in controller's kind (`None`: a Python controller).
    pub fn kind(&self) -> Option<ControllerKind> {
        match self {
            RunController::Builtin(s) => Some(s.kind()),
            RunController::Python(_) => None,
        }
    }

    /// The built-in controller's settings as run (`None`: a Python controller, whose
    /// parameters the simulator does not know).
    pub fn settings(&self) -> Option<&ControllerSettings> {
        match self {
            RunController::Builtin(s) => Some(s),
            RunController::Python(_) => None,
        }
    }

    /// The parameters as the log's metadata `controller_params` records them: the settings
    /// with the defaults filled in, as JSON text ([`ControllerSettings::to_json`]), or `{}` for
    /// a Python controller.
    pub fn params_json(&self) -> Result<String> {
        match self {
            RunController::Builtin(s) => Ok(s.to_json()?.to_string()),
            RunController::Python(_) => Ok("{}".to_string()),
        }
    }

    /// A borrowed view, as a [`Layout`](crate::Layout) tells the sinks.
    pub fn as_ref(&self) -> ControllerRef<'_> {
        match self {
            RunController::Builtin(s) => ControllerRef::Builtin(s.kind()),
            RunController::Python(p) => ControllerRef::Python(p),
        }
    }
}

impl From<ControllerSettings> for RunController {
    fn from(s: ControllerSettings) -> Self {
        RunController::Builtin(s)
    }
}

/// [`RunController`] borrowed: what a sink is told the controller is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ControllerRef<'a> {
    /// A built-in controller.
    Builtin(ControllerKind),
    /// A user's controller written in Python.
    Python(&'a PythonController),
}

impl<'a> ControllerRef<'a> {
    /// The name the log's metadata `controller` gives ([`RunController::name`]).
    pub fn name(self) -> &'a str {
        match self {
            ControllerRef::Builtin(k) => k.name(),
            ControllerRef::Python(p) => p.name(),
        }
    }
}

impl From<ControllerKind> for ControllerRef<'_> {
    fn from(k: ControllerKind) -> Self {
        ControllerRef::Builtin(k)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn python_names_are_one_bounded_line() {
        assert_eq!(PythonController::new("m.pd").name(), "python:m.pd");
        assert_eq!(PythonController::new("").name(), "python");
        assert_eq!(PythonController::new("a\nb\u{7}").name(), "python:a?b?");
        let long = PythonController::new(&"x".repeat(10_000));
        assert!(long.name().chars().count() <= PythonController::MAX_NAME + 40);
        let r = RunController::Python(PythonController::new("m.pd"));
        assert_eq!((r.name(), r.kind()), ("python:m.pd", None));
        assert_eq!(r.params_json().unwrap(), "{}");
        assert!(r.settings().is_none());
    }

    #[test]
    fn builtin_names_and_params_are_the_settings() {
        let s = ControllerSettings::defaults(ControllerKind::Pid, crate::System::Motor).unwrap();
        let r = RunController::from(s.clone());
        assert_eq!((r.name(), r.kind()), ("pid", Some(ControllerKind::Pid)));
        assert_eq!(r.params_json().unwrap(), s.to_json().unwrap().to_string());
        assert_eq!(r.as_ref(), ControllerRef::from(ControllerKind::Pid));
    }
}
