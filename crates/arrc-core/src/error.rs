//! The typed error every controller constructor returns.

use core::fmt;

/// Why a parameter set was refused by a controller's `new`.
///
/// Every variant names the offending parameter (as spelled in the parameter struct) so that the
/// message can be shown to a user as it is. `index` is the component of a vector parameter.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ParamError {
    /// The parameter is NaN or infinite.
    NotFinite {
        /// Parameter name.
        name: &'static str,
    },
    /// The parameter must be strictly positive (a gain, ε, a sample period, ...).
    NotPositive {
        /// Parameter name.
        name: &'static str,
    },
    /// The parameter must be zero or positive (an adaptation rate Γ_i, d_max, ...).
    Negative {
        /// Parameter name.
        name: &'static str,
    },
    /// `min > max` for a bound pair (θmin > θmax, φmin > φmax).
    BoundsInverted {
        /// Name of the lower bound parameter.
        name: &'static str,
        /// Name of the upper bound parameter.
        upper: &'static str,
        /// Component index (0 for scalars).
        index: usize,
    },
    /// The initial estimate lies outside `[min, max]` (θ̂(0), φ̂_d(0)).
    InitialOutsideBounds {
        /// Parameter name.
        name: &'static str,
        /// Name of the lower bound parameter.
        lower: &'static str,
        /// Name of the upper bound parameter.
        upper: &'static str,
        /// Component index (0 for scalars).
        index: usize,
    },
    /// A length or count is zero or too small (period memory, decimation, DTRC period N).
    TooSmall {
        /// Parameter name.
        name: &'static str,
        /// The smallest value allowed.
        min: usize,
    },
    /// The parameter is finite but outside its plausible range ([`ranges`]): no stage this
    /// crate controls has such a value, and using it would give absurd outputs.
    OutOfRange {
        /// Parameter name.
        name: &'static str,
        /// The allowed interval with its unit (`(0, 1e9]`).
        range: &'static str,
    },
    /// Any other inconsistency, with a short reason.
    Invalid {
        /// Parameter name.
        name: &'static str,
        /// What is wrong.
        reason: &'static str,
    },
}

impl fmt::Display for ParamError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            ParamError::NotFinite { name } => write!(f, "parameter `{name}` must be finite"),
            ParamError::NotPositive { name } => write!(f, "parameter `{name}` must be > 0"),
            ParamError::Negative { name } => write!(f, "parameter `{name}` must be >= 0"),
            ParamError::BoundsInverted { name, upper, index } => write!(
                f,
                "parameter `{name}`[{index}] is greater than `{upper}`[{index}]"
            ),
            ParamError::InitialOutsideBounds {
                name,
                lower,
                upper,
                index,
            } => write!(
                f,
                "parameter `{name}`[{index}] lies outside its bounds [`{lower}`[{index}], \
                 `{upper}`[{index}]]"
            ),
            ParamError::TooSmall { name, min } => {
                write!(f, "parameter `{name}` must be at least {min}")
            }
            ParamError::OutOfRange { name, range } => {
                write!(f, "parameter `{name}` must be in {range}")
            }
            ParamError::Invalid { name, reason } => write!(f, "parameter `{name}`: {reason}"),
        }
    }
}

impl ParamError {
    /// The parameter the error is about (as spelled in the parameter struct).
    pub fn name(&self) -> &'static str {
        match *self {
            ParamError::NotFinite { name }
            | ParamError::NotPositive { name }
            | ParamError::Negative { name }
            | ParamError::BoundsInverted { name, .. }
            | ParamError::InitialOutsideBounds { name, .. }
            | ParamError::TooSmall { name, .. }
            | ParamError::OutOfRange { name, .. }
            | ParamError::Invalid { name, .. } => name,
        }
    }
}

impl core::error::Error for ParamError {}

/// The plausible ranges of the controller parameters, one per kind of parameter: a value
/// outside is refused with [`ParamError::OutOfRange`] even when it is finite (`k = 1e300` would
/// make `u` infinite, `ts = 1e-300` every rate meaningless). The paper's values and every
/// default lie well inside.
pub mod ranges {
    /// `(lo, hi, text)` of one kind of parameter; `lo = 0` with `lo_open` means `> 0`.
    #[derive(Debug, Clone, Copy, PartialEq)]
    pub struct Range {
        /// Smallest value allowed.
        pub lo: f64,
        /// Whether `lo` itself is refused.
        pub lo_open: bool,
        /// Largest value allowed.
        pub hi: f64,
        /// The interval in words, for messages and docs.
        pub text: &'static str,
    }

    /// Feedback gains (`l1`, `k`, `k_e`, `k_a`, `k_s1`, `kp`, `k_r`): `(0, 1e9]`.
    pub const GAIN: Range = Range {
        lo: 0.0,
        lo_open: true,
        hi: 1e9,
        text: "(0, 1e9]",
    };
    /// Gains that may be zero (`ki`, `kd`, `kd_ref`), adaptation rates Γ, `d_max`, `h`,
    /// `integral_limit`: `[0, 1e9]`.
    pub const GAIN0: Range = Range {
        lo: 0.0,
        lo_open: false,
        hi: 1e9,
        text: "[0, 1e9]",
    };
    /// The robust term's ε (49): `[1e-6, 1e9]`.
    pub const EPSILON: Range = Range {
        lo: 1e-6,
        lo_open: false,
        hi: 1e9,
        text: "[1e-6, 1e9]",
    };
    /// A sample period `ts`, s: `[1e-7, 10]` (10 MHz to 0.1 Hz).
    pub const TS: Range = Range {
        lo: 1e-7,
        lo_open: false,
        hi: 10.0,
        text: "[1e-7, 10] s",
    };
    /// An output limit `u_max`: `(0, 1e6]`.
    pub const U_MAX: Range = Range {
        lo: 0.0,
        lo_open: true,
        hi: 1e6,
        text: "(0, 1e6]",
    };
    /// A speed, a velocity scale, a frequency (`v_max`, `sign_velocity_scale`, `omega`):
    /// `[1e-9, 1e9]`.
    pub const SCALE: Range = Range {
        lo: 1e-9,
        lo_open: false,
        hi: 1e9,
        text: "[1e-9, 1e9]",
    };
    /// The learning guard's ratio: finite and `>= 1` (a huge ratio is the guard off).
    pub const RATIO: Range = Range {
        lo: 1.0,
        lo_open: false,
        hi: f64::MAX,
        text: "[1, 1.8e308] (finite)",
    };
}

/// Validation helpers shared by the parameter structs.
pub(crate) mod check {
    use super::ranges::Range;
    use super::ParamError;
    use crate::real::{c, finite, Real};

    /// `x` finite and in `range`.
    pub fn in_range<T: Real>(name: &'static str, x: T, range: Range) -> Result<(), ParamError> {
        finite_val(name, x)?;
        let lo: T = c(range.lo);
        // Zero and negative values keep their own errors (`> 0`, `>= 0`).
        let must_be_positive = range.lo_open || range.lo > 0.0;
        if x < T::zero() || (x == T::zero() && must_be_positive) {
            return Err(if must_be_positive {
                ParamError::NotPositive { name }
            } else {
                ParamError::Negative { name }
            });
        }
        let below = if range.lo_open { x <= lo } else { x < lo };
        if below || x > c(range.hi) {
            return Err(ParamError::OutOfRange {
                name,
                range: range.text,
            });
        }
        Ok(())
    }

    /// An optional value: in `range` when given.
    pub fn optional_in_range<T: Real>(
        name: &'static str,
        x: Option<T>,
        range: Range,
    ) -> Result<(), ParamError> {
        match x {
            Some(x) => in_range(name, x, range),
            None => Ok(()),
        }
    }

    /// `x` finite.
    pub fn finite_val<T: Real>(name: &'static str, x: T) -> Result<(), ParamError> {
        if finite(x) {
            Ok(())
        } else {
            Err(ParamError::NotFinite { name })
        }
    }

    /// `x` finite and `> 0`.
    pub fn positive<T: Real>(name: &'static str, x: T) -> Result<(), ParamError> {
        finite_val(name, x)?;
        if x > T::zero() {
            Ok(())
        } else {
            Err(ParamError::NotPositive { name })
        }
    }

    /// `x` finite and `>= 0`.
    pub fn non_negative<T: Real>(name: &'static str, x: T) -> Result<(), ParamError> {
        finite_val(name, x)?;
        if x >= T::zero() {
            Ok(())
        } else {
            Err(ParamError::Negative { name })
        }
    }

    /// Bounds `min <= max` and `min <= init <= max`, all finite.
    pub fn bounds<T: Real>(
        names: (&'static str, &'static str, &'static str),
        index: usize,
        min: T,
        max: T,
        init: T,
    ) -> Result<(), ParamError> {
        finite_val(names.0, min)?;
        finite_val(names.1, max)?;
        finite_val(names.2, init)?;
        if min > max {
            return Err(ParamError::BoundsInverted {
                name: names.0,
                upper: names.1,
                index,
            });
        }
        if init < min || init > max {
            return Err(ParamError::InitialOutsideBounds {
                name: names.2,
                lower: names.0,
                upper: names.1,
                index,
            });
        }
        Ok(())
    }
}
