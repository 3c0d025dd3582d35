//! Plausible ranges of scenario values, checked by [`Scenario::validate`](crate::Scenario::validate)
//! and the parameter structs' `validate`, so that an absurd magnitude (`plant.mass = 1e300`) is
//! refused with its range instead of producing 300-digit metrics.
//!
//! The bounds are wide (orders of magnitude around the paper's stage: M = 0.025 V·s²/m,
//! |u| ≤ 10 V, 0.1 m travel, 1 µm encoder, 10 kHz) but physical: every value a bench stage or a
//! sensible study could use passes, and every preset passes.
//!
//! | field | allowed | unit |
//! |---|---|---|
//! | `duration_s` | (0, 1e7], and 1..=1e10 samples | s |
//! | `sample_rate_hz` | [1, 1e7] | Hz |
//! | `period_s` (or the reference's period) | ≥ 2 samples, ≤ 1e6 periods in the run, ≤ 1e7 s | s |
//! | `plant.mass` | (0, 1e3] | V·s²/m |
//! | `plant.payload_mass` | [0, 1e3] | V·s²/m |
//! | `plant.viscous_friction` | [0, 1e4] | V·s/m |
//! | `plant.coulomb_friction`, `plant.stribeck_friction` | [0, 1e3] | V |
//! | `plant.stribeck_velocity` | [1e-9, 10] | m/s |
//! | `plant.sign_velocity` | [1e-9, 1] | m/s |
//! | `plant.cogging_pitch` | [1e-6, 10] | m |
//! | `plant.cogging[i].amplitude` | [-1e3, 1e3] | V |
//! | `plant.cogging[i].phase`, phases of disturbances | [-1e3, 1e3] | rad |
//! | `plant.saturation` | (0, 1e3] | V |
//! | `plant.initial_position` | [-10, 10] | m |
//! | `plant.initial_velocity` | [-100, 100] | m/s |
//! | `sensors.resolution` | [0, 1e-2] (0: no quantisation) | m |
//! | `sensors.position_noise_std` | [0, 1e-2] | m |
//! | `sensors.velocity_noise_std` | [0, 10] | m/s |
//! | `first_order.phi[i].sin`, `.cos` | [-1e3, 1e3] | 1/s |
//! | `first_order.saturation` | (0, 1e6] | 1/s |
//! | `first_order.initial_state` | [-1e3, 1e3] | 1 |
//! | `reference.value`, `reference.amplitude` | [-10, 10] | m |
//! | `reference.period` | [1e-4, 1e6] | s |
//! | `disturbances[i].amplitude` | [-1e3, 1e3] | V |
//! | `disturbances[i].frequency_hz` | [0, 1e6] | Hz |
//! | `disturbances[i].time` | [-1e7, 1e7] | s |
//! | `disturbances[i].std` | [0, 1e3] | V |
//! | `disturbances[i].cutoff_hz` | (0, 1e6] | Hz |
//! | `faults[i].t_s` | [0, 1e7] (a window after the run's end does not act) | s |
//! | `faults[i].duration_s` | [0.5/sample_rate_hz, 1e7] | s |
//! | `faults[i].offset_m` | [-1e4, 1e4] (a 32-bit counter wrap of 1 µm counts is 4295 m) | m |
//! | `faults[i].u_max` | [0, 1e3] | V |

use crate::error::{Result, SimError};
use crate::world::disturbance::Disturbance;
use crate::world::reference::Reference;

/// An interval with open or closed ends and a unit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Range {
    lo: f64,
    lo_open: bool,
    hi: f64,
    hi_open: bool,
    unit: &'static str,
}

impl Range {
    /// `[lo, hi]`.
    pub(crate) const fn closed(lo: f64, hi: f64, unit: &'static str) -> Self {
        Self {
            lo,
            lo_open: false,
            hi,
            hi_open: false,
            unit,
        }
    }

    /// `(lo, hi]`.
    pub(crate) const fn open_closed(lo: f64, hi: f64, unit: &'static str) -> Self {
        Self {
            lo,
            lo_open: true,
            hi,
            hi_open: false,
            unit,
        }
    }

    /// Whether `v` is inside (NaN never is).
    pub(crate) fn contains(&self, v: f64) -> bool {
        let above = if self.lo_open {
            v > self.lo
        } else {
            v >= self.lo
        };
        let below = if self.hi_open {
            v < self.hi
        } else {
            v <= self.hi
        };
        above && below
    }

    /// `(0, 1e3] V·s²/m`.
    pub(crate) fn text(&self) -> String {
        format!(
            "{}{}, {}{} {}",
            if self.lo_open { '(' } else { '[' },
            crate::error::compact(self.lo),
            crate::error::compact(self.hi),
            if self.hi_open { ')' } else { ']' },
            self.unit
        )
    }
}

/// Checks that `value` of `field` is inside `range`.
pub(crate) fn check(field: &str, value: f64, range: Range) -> Result<()> {
    if range.contains(value) {
        Ok(())
    } else {
        Err(SimError::OutOfRange {
            field: field.to_string(),
            value,
            range: range.text(),
        })
    }
}

/// [`check`] with the field built by `field` only on error.
pub(crate) fn check_with(field: impl FnOnce() -> String, value: f64, range: Range) -> Result<()> {
    if range.contains(value) {
        Ok(())
    } else {
        check(&field(), value, range)
    }
}

/// Amplitudes and phases in the disturbances and cogging.
pub(crate) const VOLTS: Range = Range::closed(-1e3, 1e3, "V");
pub(crate) const PHASE: Range = Range::closed(-1e3, 1e3, "rad");

/// The reference's plausible ranges (see the module table).
pub(crate) fn check_reference(r: &Reference) -> Result<()> {
    const POS: Range = Range::closed(-10.0, 10.0, "m");
    match *r {
        Reference::Constant { value } => check("reference.value", value, POS),
        Reference::Cosine { amplitude, period } | Reference::Sine { amplitude, period } => {
            check("reference.amplitude", amplitude, POS)?;
            check("reference.period", period, Range::closed(1e-4, 1e6, "s"))
        }
        Reference::Harmonic {
            amplitude,
            period,
            phase,
            offset,
            ..
        } => {
            check("reference.amplitude", amplitude, POS)?;
            check("reference.offset", offset, POS)?;
            check("reference.phase", phase, PHASE)?;
            check("reference.period", period, Range::closed(1e-4, 1e6, "s"))
        }
    }
}

/// A disturbance's plausible ranges; `prefix` is its path (`disturbances[0]`).
pub(crate) fn check_disturbance(prefix: &str, d: &Disturbance) -> Result<()> {
    const HZ: Range = Range::open_closed(0.0, 1e6, "Hz");
    match *d {
        Disturbance::Sine {
            amplitude,
            frequency_hz,
            phase,
        } => {
            check_with(|| format!("{prefix}.amplitude"), amplitude, VOLTS)?;
            check_with(
                || format!("{prefix}.frequency_hz"),
                frequency_hz,
                Range::closed(0.0, 1e6, "Hz"),
            )?;
            check_with(|| format!("{prefix}.phase"), phase, PHASE)
        }
        Disturbance::Step { amplitude, time } => {
            check_with(|| format!("{prefix}.amplitude"), amplitude, VOLTS)?;
            check_with(
                || format!("{prefix}.time"),
                time,
                Range::closed(-1e7, 1e7, "s"),
            )
        }
        Disturbance::Noise { std, cutoff_hz, .. } => {
            check_with(
                || format!("{prefix}.std"),
                std,
                Range::closed(0.0, 1e3, "V"),
            )?;
            check_with(|| format!("{prefix}.cutoff_hz"), cutoff_hz, HZ)
        }
    }
}

/// Largest number of metrics periods a run may have.
pub(crate) const MAX_PERIODS: f64 = 1e6;

/// The scenario-level checks: sample rate, and a metrics period `period` (from `field`) that
/// gives at least 2 samples per period and at most [`MAX_PERIODS`] periods in `duration_s`.
pub(crate) fn check_timing(
    sample_rate_hz: f64,
    duration_s: f64,
    field: &str,
    period: f64,
) -> Result<()> {
    check(
        "sample_rate_hz",
        sample_rate_hz,
        Range::closed(1.0, 1e7, "Hz"),
    )?;
    check("duration_s", duration_s, Range::open_closed(0.0, 1e7, "s"))?;
    check(
        field,
        period,
        Range::closed(
            2.0 / sample_rate_hz,
            1e7,
            "s (at least 2 samples per period, 2/sample_rate_hz)",
        ),
    )?;
    if duration_s / period > MAX_PERIODS {
        return Err(SimError::Inconsistent {
            field: field.to_string(),
            reason: format!(
                "{} s gives {} periods in duration_s = {} s; allowed at most {} periods \
                 (period >= {} s)",
                crate::error::compact(period),
                crate::error::compact((duration_s / period).floor()),
                crate::error::compact(duration_s),
                crate::error::compact(MAX_PERIODS),
                crate::error::compact(duration_s / MAX_PERIODS)
            ),
        });
    }
    Ok(())
}
