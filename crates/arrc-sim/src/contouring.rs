//! The contouring comparison (docs/model.md § Contour metrics): the `circle` preset run with
//! each of the contouring controllers (PD, cross-coupled PD, ARC, ARRC, ARRC with its Q filter),
//! and its table, revolution by revolution, of the max contour error and the largest reversal
//! spike. `arrc-sim contouring` prints it; the README's copy is checked against it by
//! `tests/contouring.rs` (`ARRC_REGEN=1 cargo test --test contouring` rewrites it).

use std::fmt::Write as _;

use crate::controllers::ControllerKind;
use crate::error::Result;
use crate::run::{run_xy, RunOptions, XyControllers, XyRecording, XyRunResult};
use crate::scenario::XyScenario;

/// The controllers of the comparison, in table order.
pub fn contouring_controllers() -> [XyControllers; 5] {
    [
        XyControllers::both(ControllerKind::Pid),
        XyControllers::cross_coupled_pd(),
        XyControllers::both(ControllerKind::Arc),
        XyControllers::both(ControllerKind::Arrc),
        XyControllers::both(ControllerKind::ArrcQ),
    ]
}

/// Runs `scenario` (an X-Y scenario) with each of [`contouring_controllers`], in parallel.
pub fn contouring_runs(scenario: &XyScenario) -> Result<Vec<XyRunResult>> {
    use rayon::prelude::*;
    contouring_controllers()
        .par_iter()
        .map(|&c| run_xy(scenario, c, &RunOptions::default(), XyRecording::default()))
        .collect()
}

/// The markdown table of `runs`: one row per revolution (complete ones only, at most
/// `revolutions`), for each run the max contour error and the largest reversal spike, µm.
pub fn format_contouring_table(runs: &[XyRunResult], revolutions: usize) -> String {
    let mut out = String::from("| rev |");
    for r in runs {
        let _ = write!(out, " {c} max µm | {c} spike µm |", c = r.controllers);
    }
    out.push_str("\n|---:|");
    for _ in runs {
        out.push_str("---:|---:|");
    }
    out.push('\n');
    for j in 0..revolutions {
        let cells: Vec<Option<String>> = runs
            .iter()
            .map(|r| {
                let rev = r.contour.per_revolution.get(j).filter(|v| v.complete)?;
                let spike = rev.circle.map_or(f64::NAN, |c| c.largest_spike());
                Some(format!(
                    " {:.2} | {:+.2} |",
                    rev.max_contour_error * 1e6,
                    spike * 1e6
                ))
            })
            .collect();
        if cells.iter().all(Option::is_none) {
            break;
        }
        let _ = write!(out, "| {j} |");
        for c in cells {
            out.push_str(c.as_deref().unwrap_or(" | |"));
        }
        out.push('\n');
    }
    out
}

/// The comparison's table on the `circle` preset run for `revolutions` + 1 s (the smooth start
/// takes 1/8 of a revolution, so `revolutions` complete ones), with the command that prints it.
pub fn contouring_table(revolutions: usize) -> Result<String> {
    let mut s = XyScenario::preset("circle")?;
    s.duration_s = s.contour.period() * (revolutions as f64 + 1.0);
    let runs = contouring_runs(&s)?;
    Ok(format_contouring_table(&runs, revolutions))
}
