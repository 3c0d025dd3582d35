//! The performance metrics of SPEC §3, one definition used by the CLI table, Python and tests.
//!
//! Input: sample times `t` (s), tracking error `e1 = y − y_d` (m) and control `u` (V), all of the
//! same length, and the period `T` (s) of the reference (or of the disturbance for regulation).
//!
//! * Samples are split into periods by time: sample i belongs to period
//!   `j = floor((t_i − t_0)/T)` (with a 1e-9 relative guard against rounding, so `t = 0.7`,
//!   `T = 0.1` falls in period 7).
//! * A period is **complete** when its last sample is within one sample spacing of its end,
//!   i.e. `t_last + dt ≥ t_0 + (j + 1) T − dt/2` with `dt = (t_{n−1} − t_0)/(n − 1)`; a 5 s
//!   run sampled at `k/fs`, k < 5 fs, has 5 complete periods of 1 s.
//! * Per period: max |e1|, RMS e1, and the RMS of the control increment `u_k − u_{k−1}`
//!   (chattering) over the increments whose later sample lies in the period (the very first
//!   sample has no increment).
//! * `transient` = max |e1| over the first period (complete or not).
//! * `final_error` = max |e1| over the last complete period; if no period is complete, over all
//!   samples.
//! * `convergence_time` = the time of the first sample from which on |e1| ≤ 2·final_error at
//!   every later sample (`t_0` if the bound always holds; `t_last` if even the last sample
//!   breaks it, which can happen only when a trailing incomplete period is worse than the last
//!   complete one).
//! * `chattering` = RMS of all control increments (0 with fewer than 2 samples).
//!
//! Empty input, slices of unequal length and a period that is not finite and positive are
//! errors; a single sample gives valid metrics (one incomplete period).

use serde::{Deserialize, Serialize};

use crate::error::{positive, Result, SimError};

/// Metrics of one period of the reference.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PeriodMetrics {
    /// Period index j, from 0.
    pub index: usize,
    /// Start time of the period, `t_0 + j T`, s.
    pub start_time: f64,
    /// Number of samples in the period.
    pub samples: usize,
    /// Whether the period is complete (see the module docs).
    pub complete: bool,
    /// max |e1| over the period, m.
    pub max_abs_e1: f64,
    /// RMS of e1 over the period, m.
    pub rms_e1: f64,
    /// RMS of the control increments u_k − u_{k−1} in the period, V (0 if there is none).
    pub rms_du: f64,
}

/// The SPEC §3 metrics of one run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Metrics {
    /// The period used, s.
    pub period_s: f64,
    /// One entry per (possibly incomplete, last) period.
    pub per_period: Vec<PeriodMetrics>,
    /// max |e1| over the first period, m.
    pub transient: f64,
    /// max |e1| over the last complete period, m.
    pub final_error: f64,
    /// First time from which on |e1| ≤ 2 · final_error, s.
    pub convergence_time: f64,
    /// RMS of all control increments, V.
    pub chattering: f64,
}

/// Computes the metrics (see the module docs for the exact definitions).
pub fn compute_metrics(t: &[f64], e1: &[f64], u: &[f64], period_s: f64) -> Result<Metrics> {
    if t.len() != e1.len() || t.len() != u.len() {
        return Err(SimError::LengthMismatch {
            t: t.len(),
            e1: e1.len(),
            u: u.len(),
        });
    }
    positive("period_s", period_s)?;
    let n = t.len();
    let (Some(&t0), Some(&t_last)) = (t.first(), t.last()) else {
        return Err(SimError::EmptyInput);
    };
    let dt = if n > 1 {
        (t_last - t0) / (n - 1) as f64
    } else {
        0.0
    };

    let mut per_period: Vec<PeriodMetrics> = Vec::new();
    // Accumulators of the current period.
    let mut sum_e2 = 0.0;
    let mut sum_du2 = 0.0;
    let mut n_du = 0usize;
    let mut total_du2 = 0.0;
    let mut prev_u: Option<f64> = None;
    let close = |pm: &mut PeriodMetrics, sum_e2: f64, sum_du2: f64, n_du: usize| {
        pm.rms_e1 = (sum_e2 / pm.samples as f64).sqrt();
        pm.rms_du = if n_du > 0 {
            (sum_du2 / n_du as f64).sqrt()
        } else {
            0.0
        };
    };
    for ((&ti, &ei), &ui) in t.iter().zip(e1).zip(u) {
        let j = ((ti - t0) / period_s * (1.0 + 1e-9) + 1e-9)
            .floor()
            .max(0.0) as usize;
        let new_period = per_period.last().is_none_or(|p| p.index != j);
        if new_period {
            if let Some(last) = per_period.last_mut() {
                close(last, sum_e2, sum_du2, n_du);
            }
            sum_e2 = 0.0;
            sum_du2 = 0.0;
            n_du = 0;
            per_period.push(PeriodMetrics {
                index: j,
                start_time: t0 + j as f64 * period_s,
                samples: 0,
                complete: false,
                max_abs_e1: 0.0,
                rms_e1: 0.0,
                rms_du: 0.0,
            });
        }
        if let Some(pm) = per_period.last_mut() {
            pm.samples += 1;
            pm.max_abs_e1 = pm.max_abs_e1.max(ei.abs());
            sum_e2 += ei * ei;
            if let Some(p) = prev_u {
                let du = ui - p;
                sum_du2 += du * du;
                total_du2 += du * du;
                n_du += 1;
            }
        }
        prev_u = Some(ui);
    }
    if let Some(last) = per_period.last_mut() {
        close(last, sum_e2, sum_du2, n_du);
    }
    for pm in &mut per_period {
        let end = t0 + (pm.index as f64 + 1.0) * period_s;
        pm.complete = dt > 0.0 && t_last + dt >= end - 0.5 * dt;
    }

    let transient = per_period.first().map_or(0.0, |p| p.max_abs_e1);
    let final_error = match per_period.iter().rev().find(|p| p.complete) {
        Some(p) => p.max_abs_e1,
        None => e1.iter().fold(0.0_f64, |m, e| m.max(e.abs())),
    };
    let bound = 2.0 * final_error;
    let convergence_time = match e1.iter().rposition(|e| e.abs() > bound || e.is_nan()) {
        None => t0,
        Some(k) => t.get(k + 1).copied().unwrap_or(t_last),
    };
    let chattering = if n > 1 {
        (total_du2 / (n - 1) as f64).sqrt()
    } else {
        0.0
    };
    Ok(Metrics {
        period_s,
        per_period,
        transient,
        final_error,
        convergence_time,
        chattering,
    })
}
