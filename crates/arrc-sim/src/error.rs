//! The simulator's one error type.
//!
//! Every variant carries structured fields; the messages name the offending field (with its path
//! inside a scenario, e.g. `plant.mass` or `disturbances[1].std`) and the values it may take, so a
//! bad scenario file is refused with a message a user can act on.

use std::path::PathBuf;

/// Errors of the simulator: invalid parameters, scenario files, metrics input and MCAP logs.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SimError {
    /// A numeric parameter is outside its allowed range (or not finite).
    #[error("invalid value {} for `{field}`: allowed {allowed}", compact(*value))]
    InvalidParameter {
        /// The parameter's name, with its path inside a scenario (`plant.mass`).
        field: String,
        /// The value that was given.
        value: f64,
        /// The allowed values, in words (`finite and > 0`).
        allowed: &'static str,
    },
    /// A numeric parameter is outside its plausible range (see the table of `ranges.rs`, in
    /// [`Scenario::validate`](crate::Scenario::validate)'s docs).
    #[error("invalid value {} for `{field}`: allowed {range}", compact(*value))]
    OutOfRange {
        /// The parameter's name, with its path inside a scenario (`plant.mass`).
        field: String,
        /// The value that was given.
        value: f64,
        /// The allowed interval with its unit (`(0, 1000] V·s²/m`).
        range: String,
    },
    /// A parameter that must be given is missing or inconsistent with another one.
    #[error("invalid `{field}`: {reason}")]
    Inconsistent {
        /// The parameter's name, with its path inside a scenario.
        field: String,
        /// What is wrong and what is allowed.
        reason: String,
    },
    /// `Scenario::preset` was given a name that is not a preset.
    #[error("unknown scenario preset `{name}`: allowed {allowed}")]
    UnknownPreset {
        /// The name that was given.
        name: String,
        /// The preset names, comma separated.
        allowed: String,
    },
    /// A scenario TOML text could not be parsed (unknown field, unknown `kind`, wrong type...).
    /// serde's message names the field and, for enums, the allowed variants. One line: the
    /// reason first, then where (file, line, column, table); the parser's excerpt of the input
    /// is left out and a long reason is elided ([`one_line`]).
    #[error(
        "{}; in scenario{}{}",
        elide(&detail.reason, 300),
        origin.as_ref().map(|p| format!(" file {}", one_line(&p.display().to_string()))).unwrap_or_default(),
        detail.location()
    )]
    ScenarioParse {
        /// The file it came from, if any.
        origin: Option<PathBuf>,
        /// The reason and where it is (boxed to keep `SimError` small).
        detail: Box<ParseDetail>,
        /// The parser's error (boxed to keep `SimError` small).
        #[source]
        source: Box<toml::de::Error>,
    },
    /// A scenario could not be written as TOML.
    #[error("cannot serialise the scenario as TOML: {0}")]
    ScenarioSerialize(#[from] toml::ser::Error),
    /// Metrics were asked of slices of different lengths.
    #[error("metrics input lengths differ: t has {t}, e1 has {e1}, u has {u} samples (they must be equal)")]
    LengthMismatch {
        /// Length of the time slice.
        t: usize,
        /// Length of the error slice.
        e1: usize,
        /// Length of the control slice.
        u: usize,
    },
    /// Metrics were asked of an empty signal.
    #[error("metrics input is empty: at least 1 sample is needed")]
    EmptyInput,
    /// A file could not be created, read, renamed or removed.
    #[error("{action} `{}`: {source}", path.display())]
    Io {
        /// What was being done (`cannot create log file`).
        action: &'static str,
        /// The file concerned.
        path: PathBuf,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// The caller stopped the run (its progress callback returned `false`, e.g. on Ctrl-C).
    #[error("interrupted after {at_sample} samples")]
    Interrupted {
        /// Samples run before the stop.
        at_sample: u64,
    },
    /// The controller failed and stopped the run ([`SimController::failed`](crate::SimController::failed):
    /// a Python controller raised; the caller holds its error).
    #[error("the controller failed at sample {at_sample}")]
    ControllerFailed {
        /// The sample whose step failed.
        at_sample: u64,
    },
    /// Memory for something the caller asked to keep (a trace) could not be had.
    #[error("out of memory: cannot allocate {what}")]
    OutOfMemory {
        /// What could not be allocated.
        what: String,
    },
    /// An MCAP log could not be written or read ([`arrc_mcap::Error`]: a refused target, a
    /// corrupt or over-limit log, an I/O error, a cancelled read).
    #[error(transparent)]
    Log(#[from] arrc_mcap::Error),
    /// A sweep spec is refused (before any run): `field` is its path in the spec
    /// (`grid.k[2]`, `seeds[1]`, `scenario`).
    #[error(
        "sweep spec{}: `{field}`: {reason}",
        path.as_ref().map(|p| format!(" `{}`", p.display())).unwrap_or_default()
    )]
    SweepSpec {
        /// The spec file, if the spec came from one.
        path: Option<PathBuf>,
        /// The field of the spec.
        field: String,
        /// What is wrong and what is allowed.
        reason: String,
    },
    /// One run of a sweep failed; the sweep stops.
    #[error("sweep run {run} ({point}): {source}")]
    SweepRun {
        /// The run's index in grid order.
        run: usize,
        /// Its grid values and seed (`k = 10.0, seed = 3`).
        point: String,
        /// Why it failed.
        #[source]
        source: Box<SimError>,
    },
    /// The caller cancelled a sweep (its progress callback returned `false`).
    #[error("sweep cancelled after {done} of {total} runs")]
    SweepCancelled {
        /// Runs completed.
        done: usize,
        /// Runs in the sweep.
        total: usize,
    },
}

/// What a TOML parse error of a scenario is about, and where.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct ParseDetail {
    /// The parser's reason (`unknown field `foo`, expected one of ...`).
    pub reason: String,
    /// Line and column (from 1) of the error, if known.
    pub line: Option<(usize, usize)>,
    /// The key assigned on the error's line before it (`duration_s` in
    /// `duration_s = "long"`), if any.
    pub key: Option<String>,
    /// The TOML table header (`[reference]`, `[[disturbances]]`) enclosing the error, if any.
    pub table: Option<String>,
}

impl ParseDetail {
    /// ` at line 3, column 1 (key `foo`), in table [reference]`, each part when known.
    fn location(&self) -> String {
        let mut out = String::new();
        if let Some((l, c)) = self.line {
            out.push_str(&format!(" at line {l}, column {c}"));
        }
        if let Some(k) = &self.key {
            out.push_str(&format!(" (key `{}`)", elide(k, 60)));
        }
        if let Some(t) = &self.table {
            out.push_str(&format!(", in table {}", elide(t, 60)));
        }
        out
    }
}

/// `Result` with [`SimError`].
pub type Result<T> = std::result::Result<T, SimError>;

impl SimError {
    /// A sweep spec error ([`SimError::SweepSpec`]). Its field (`grid.<key>`, `set.<key>`, an
    /// unknown top-level key) and reason can quote the spec's own keys, so both are made one
    /// printable line here: control characters escaped, white space folded, the field cut at
    /// 100 characters and the reason at 600 (reasons cut at 500 where they are made stay whole).
    pub(crate) fn sweep_spec(
        path: Option<&std::path::Path>,
        field: impl Into<String>,
        reason: impl Into<String>,
    ) -> SimError {
        SimError::SweepSpec {
            path: path.map(std::path::Path::to_path_buf),
            field: elide(&printable(&field.into()), 100),
            reason: elide(&printable(&reason.into()), 600),
        }
    }
}

/// Checks that `value` is finite and strictly positive.
pub(crate) fn positive(field: impl Into<String>, value: f64) -> Result<()> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(SimError::InvalidParameter {
            field: field.into(),
            value,
            allowed: "finite and > 0",
        })
    }
}

/// Checks that `value` is finite and not negative.
pub(crate) fn non_negative(field: impl Into<String>, value: f64) -> Result<()> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(SimError::InvalidParameter {
            field: field.into(),
            value,
            allowed: "finite and >= 0",
        })
    }
}

/// Checks that `value` is finite.
pub(crate) fn finite(field: impl Into<String>, value: f64) -> Result<()> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(SimError::InvalidParameter {
            field: field.into(),
            value,
            allowed: "a finite number",
        })
    }
}

/// `v` in a short form: plain below 1e6 and above 1e-3 in magnitude (`0.025`, `1000`),
/// scientific otherwise (`1e300`, `5e-324`), so an absurd value never prints 300 digits.
pub fn compact(v: f64) -> String {
    let a = v.abs();
    if v == 0.0 || !v.is_finite() || (1e-3..1e6).contains(&a) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// Control characters (but `\n`, `\t`) as they are printed: every other control character, and
/// the invisible Unicode format characters that reorder or hide text (bidi overrides and
/// isolates, zero-width characters), is written as its escape (`\u{1b}`), so that printing a
/// scenario's name or a hostile argument cannot retitle the terminal or clear the screen.
pub fn printable(text: &str) -> String {
    let hostile = |c: char| {
        (c.is_control() && c != '\n' && c != '\t')
            || matches!(c, '\u{200b}'..='\u{200f}' | '\u{202a}'..='\u{202e}' | '\u{2066}'..='\u{2069}' | '\u{feff}')
    };
    if !text.chars().any(hostile) {
        return text.to_string();
    }
    let mut out = String::with_capacity(text.len() + 8);
    for c in text.chars() {
        if hostile(c) {
            out.extend(c.escape_unicode());
        } else {
            out.push(c);
        }
    }
    out
}

/// `text` on one line: line breaks and runs of white space folded to one space, control
/// characters escaped ([`printable`]), and anything past 500 characters elided (a parser's
/// message may quote a whole input line; a 100 MB one-line input gives a 500-character
/// message).
pub fn one_line(text: &str) -> String {
    elide(&printable(text), 500)
}

/// [`one_line`] with at most `max` characters kept.
pub(crate) fn elide(text: &str, max: usize) -> String {
    let mut kept = String::new();
    let mut count = 0usize;
    let mut total = 0usize;
    for word in text.split_whitespace() {
        let n = word.chars().count() + usize::from(total > 0);
        if count < max {
            if total > 0 {
                kept.push(' ');
            }
            kept.extend(
                word.chars()
                    .take(max.saturating_sub(count + usize::from(total > 0))),
            );
            count = kept.chars().count();
        }
        total += n;
    }
    if total <= max {
        kept
    } else {
        format!("{kept}... ({} more characters)", total - count)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn elide_folds_white_space_and_counts_what_it_drops() {
        assert_eq!(one_line(" a\n  b\tc "), "a b c");
        assert_eq!(one_line("x\u{1b}[2J\u{7}y"), "x\\u{1b}[2J\\u{7}y");
        assert_eq!(printable("a\nb\u{202e}c"), "a\nb\\u{202e}c");
        assert_eq!(elide("abc def", 7), "abc def");
        assert_eq!(elide("abc def", 5), "abc d... (2 more characters)");
        let big = "x".repeat(1_000_000);
        let e = one_line(&big);
        assert!(e.starts_with(&"x".repeat(500)) && e.ends_with("(999500 more characters)"));
        assert_eq!(compact(1e300), "1e300");
        assert_eq!(compact(0.025), "0.025");
        assert_eq!(compact(5e-324), "5e-324");
    }
}
