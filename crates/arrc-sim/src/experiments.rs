//! The paper's experiments (section 4) as a list of runs, and the table `arrc-sim paper` prints.

use std::fmt::Write as _;

use crate::controllers::ControllerKind;
use crate::error::Result;
use crate::run::closed_loop::{run, Hooks, RunOptions, RunResult};
use crate::scenario::profile::Profile;
use crate::scenario::Scenario;

/// One run of the paper's comparison.
#[derive(Debug, Clone, PartialEq)]
pub struct Experiment {
    /// Preset scenario name.
    pub scenario: &'static str,
    /// Controller.
    pub controller: ControllerKind,
    /// Label in the table (e.g. `arrc@10kHz`).
    pub label: &'static str,
    /// Controller overrides `(key, value)` applied on top of the preset.
    pub overrides: &'static [(&'static str, i64)],
    /// What the paper reports for this case (figure and numbers), or what the scenario tests
    /// (docs/model.md § Scenarios).
    pub paper: &'static str,
}

/// Every run of `arrc-sim paper`: the presets of docs/model.md § Scenarios, plus the baseline PD
/// where the comparison needs what the feedback alone leaves, and `arrc-q` (ARRC with the
/// recommended Q filter, not in the paper; docs/long-runs.md) after the paper's rows of
/// regulation, tracking, payload, step and noise.
pub fn paper_experiments() -> Vec<Experiment> {
    use ControllerKind::*;
    let e = |scenario, controller, label, overrides, paper| Experiment {
        scenario,
        controller,
        label,
        overrides,
        paper,
    };
    vec![
        e("regulation", Pid, "pid", &[], "(baseline alone)"),
        e(
            "regulation",
            Dtrc,
            "dtrc",
            &[],
            "Fig 2: removed after several periods",
        ),
        e(
            "regulation",
            Arrc,
            "arrc",
            &[],
            "Fig 3: better transient than DTRC",
        ),
        e(
            "regulation",
            Arc,
            "arc",
            &[],
            "Fig 4: smallest transient, fastest",
        ),
        e(
            "regulation",
            ArrcQ,
            "arrc-q",
            &[],
            "(not in paper) ARRC + Q filter",
        ),
        e("tracking", Pid, "pid", &[], "(baseline alone)"),
        e(
            "tracking",
            Arrc,
            "arrc",
            &[],
            "Fig 5: converges in 2 periods",
        ),
        e(
            "tracking",
            Arc,
            "arc",
            &[],
            "Fig 5: transient <20 um, final 6-7 um",
        ),
        e(
            "tracking",
            ArrcQ,
            "arrc-q",
            &[],
            "(not in paper) ARRC + Q filter",
        ),
        e(
            "tracking-payload",
            Arrc,
            "arrc",
            &[],
            "Fig 6: almost as without load",
        ),
        e(
            "tracking-payload",
            Arc,
            "arc",
            &[],
            "Fig 6: almost as without load",
        ),
        e(
            "tracking-payload",
            ArrcQ,
            "arrc-q",
            &[],
            "(not in paper) ARRC + Q filter",
        ),
        e(
            "tracking-step",
            Arrc,
            "arrc",
            &[],
            "Fig 7: >50 um at the step, then quick",
        ),
        e(
            "tracking-step",
            Arc,
            "arc",
            &[],
            "Figs 7-8: >50 um, estimates absorb it",
        ),
        e(
            "tracking-step",
            ArrcQ,
            "arrc-q",
            &[],
            "(not in paper) ARRC + Q filter",
        ),
        e(
            "noise",
            Arrc,
            "arrc@10kHz",
            &[("decimation", 1)],
            "chatters most",
        ),
        e(
            "noise",
            Arrc,
            "arrc@2.5kHz",
            &[("decimation", 4)],
            "chatters less",
        ),
        e("noise", Arc, "arc", &[], "no chattering growth"),
        e(
            "noise",
            ArrcQ,
            "arrc-q",
            &[],
            "(not in paper) ARRC + Q filter",
        ),
        e(
            "first-order",
            Arrc,
            "arrc",
            &[],
            "Thm 2.1: bound (15), z -> 0",
        ),
        e(
            "first-order",
            Arc,
            "arc",
            &[],
            "Thm 3.1: bound (15), z -> 0",
        ),
    ]
}

impl Experiment {
    /// The preset with `profile` and this experiment's overrides applied.
    pub fn scenario(&self, profile: Profile) -> Result<Scenario> {
        let mut s = profile.apply(Scenario::preset(self.scenario)?);
        for &(k, v) in self.overrides {
            crate::scenario::overrides::apply_override(
                &mut s,
                self.controller,
                k,
                toml::Value::Integer(v),
            )?;
        }
        Ok(s)
    }

    /// Runs it.
    pub fn run(
        &self,
        profile: Profile,
        options: &RunOptions,
        hooks: Hooks<'_>,
    ) -> Result<RunResult> {
        run(&self.scenario(profile)?, self.controller, options, hooks)
    }

    /// File name of its log: `<scenario>-<label>.mcap` with `@` and `.` made file-safe.
    pub fn file_name(&self) -> String {
        let label: String = self
            .label
            .chars()
            .map(|c| if c.is_ascii_alphanumeric() { c } else { '-' })
            .collect();
        format!("{}-{}.mcap", self.scenario, label)
    }
}

/// `true` when the run did not converge, `!r.metrics.converged` (the one rule of
/// [`Metrics::converged`](crate::Metrics::converged)): the last full period's error is more
/// than 1.5 times the first period's (or NaN), so the convergence time (0 whenever |e1| never
/// exceeds twice the final value) would read as instant convergence.
pub fn diverges(r: &RunResult) -> bool {
    !r.metrics.converged
}

/// The table of `arrc-sim paper`: one row per run, errors in µm, chattering in mV; the
/// convergence column reads `n/c` (not converged) where [`diverges`] holds.
pub fn format_table(rows: &[(Experiment, RunResult)]) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{:<17} {:<12} {:>13} {:>10} {:>10} {:>14}  paper (section 4)",
        "scenario", "controller", "transient um", "final um", "conv. s", "chattering mV"
    );
    for (e, r) in rows {
        let m = &r.metrics;
        let conv = if diverges(r) {
            "n/c".to_string()
        } else {
            format!("{:.3}", m.convergence_time)
        };
        let _ = writeln!(
            out,
            "{:<17} {:<12} {:>13.2} {:>10.2} {:>10} {:>14.3}  {}",
            e.scenario,
            e.label,
            m.transient * 1e6,
            m.final_error * 1e6,
            conv,
            m.chattering * 1e3,
            e.paper
        );
    }
    let _ = writeln!(
        out,
        "n/c: not converged, the last period's error is over 1.5x the first period's"
    );
    out
}
