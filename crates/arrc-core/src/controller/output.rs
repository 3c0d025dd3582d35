//! What a controller's `step` returns.

use crate::real::Real;

/// Whether the sample was computed normally, limited, held because of a non-finite input, or
/// rejected as implausible (the DTRC loop's `v_max`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Status {
    /// Normal sample.
    #[default]
    Ok,
    /// The law asked for `|u| > u_max` and `u` was clamped to `±u_max` (only with a `u_max`
    /// set in the parameters). The parts (`u_a`, `u_s1`, `u_s2`, or the PD terms) are reported
    /// as the law computed them, so a log shows what was asked for: on a saturated sample `u`
    /// is **not** their sum. Estimates and memories were updated as on a normal sample.
    Saturated,
    /// A measurement, reference or intermediate value was NaN or ±∞. The estimates and the
    /// ARRC memory were left untouched (time still advances, so the memory stays aligned with
    /// the period; DTRC's internal model records a zero error instead of the non-finite one,
    /// or, with its learning guard on, keeps the previous period's value)
    /// and the documented safe output `u = 0` (every part 0) was returned.
    /// The controller resumes normally at the next finite sample.
    HeldNonFinite,
    /// The [`DtrcLoop`](crate::DtrcLoop)'s plausibility test
    /// ([`DtrcParams::v_max`](crate::DtrcParams::v_max)) judged the finite reading one the
    /// stage cannot have produced (a velocity above its top speed, or an error that jumped
    /// further than that speed allows in one sample, as a glitch of the position reading
    /// does). The loop did not act on it: the previous output (with its parts) is returned
    /// again, the memory slot is not written (time advances), and no learning pause follows.
    Rejected,
}

/// The control input `u = u_a + u_s1 + u_s2` of (9)/(38)/(49), together with its parts
/// (`u` is clamped to `±u_max` when a limit is set; then the status is [`Status::Saturated`] and
/// `u` differs from the sum of the parts).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControlOutput<T> {
    /// Total control input (V for the motor), within `±u_max` when a limit is set.
    pub u: T,
    /// Model compensation `u_a`: `−Φᵀθ̂` (ARC) or `−φ̂_d(t)` (ARRC), plus `ẋ_d` on system (1).
    pub u_a: T,
    /// Stabilising feedback `u_s1` ((12) or (49)).
    pub u_s1: T,
    /// Robust feedback `u_s2` ((14) or (49)).
    pub u_s2: T,
    /// The error metric: `ξ` of (44) for the motor, `z = x − x_d` for system (1).
    pub xi: T,
    /// Normal or held sample.
    pub status: Status,
}

impl<T: Real> ControlOutput<T> {
    /// The safe output of a held sample: every part zero, status [`Status::HeldNonFinite`].
    pub fn held() -> Self {
        Self {
            u: T::zero(),
            u_a: T::zero(),
            u_s1: T::zero(),
            u_s2: T::zero(),
            xi: T::zero(),
            status: Status::HeldNonFinite,
        }
    }
}

/// Clamps `u` to `±u_max`: `(u, Ok)` when no limit is set or `|u| ≤ u_max`, else the bound with
/// [`Status::Saturated`]. Without a limit `u` is returned untouched (bit for bit).
#[inline]
pub(crate) fn saturate<T: Real>(u: T, u_max: Option<T>) -> (T, Status) {
    match u_max {
        Some(m) if u > m => (m, Status::Saturated),
        Some(m) if u < -m => (-m, Status::Saturated),
        _ => (u, Status::Ok),
    }
}
