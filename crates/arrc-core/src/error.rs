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
            ParamError::Invalid { name, reason } => write!(f, "parameter `{name}`: {reason}"),
        }
    }
}

impl core::error::Error for ParamError {}

/// Validation helpers shared by the parameter structs.
pub(crate) mod check {
    use super::ParamError;
    use crate::real::{finite, Real};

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

    /// An optional limit: finite and `> 0` when given.
    pub fn optional_positive<T: Real>(name: &'static str, x: Option<T>) -> Result<(), ParamError> {
        match x {
            Some(x) => positive(name, x),
            None => Ok(()),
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
