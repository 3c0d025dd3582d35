//! Design from the bounds: the gain conditions (50) of the motor-form control law (49), checked
//! against the bounding constants γ1…γ4 of the model error (47).
//!
//! With `ė1 = ξ − l1 e1` (44), the law (49) on (48) and `V = ½Mξ² + ½k_e e1²`,
//!
//! ```text
//! V̇ = −kξ² − k_e l1 e1² − k_a e1²ξ² + ξΔφ + ξ(−Φᵀθ̃ + d + u_s2)
//!    ≤ −m_k ξ² − m_e e1² − m_a e1²ξ² + ε,
//! ```
//!
//! using |Δφ| ≤ γ1|e1| + γ2 e1² + γ3|ξ| + γ4|ξ||e1| (47), `|ξ||e1| ≤ (ξ² + e1²)/2`,
//! `|ξ|e1² ≤ ξ²e1² + e1²/4`, `ξ²|e1| ≤ ξ²e1² + ξ²/4` and condition i of (42). The margins
//!
//! ```text
//! m_k = k − (γ1/2 + γ3 + γ4/4),   m_e = k_e l1 − (γ1/2 + γ2/4),   m_a = k_a − (γ2 + γ4)
//! ```
//!
//! are the three inequalities of (50): all `≥ 0` is the paper's condition, and with `m_k, m_e > 0`
//! the motor-form analogue of Theorem 2.1's (15) follows, `V̇ ≤ −λV + ε` with
//! `λ = min(2 m_k / M_max, 2 m_e / k_e)` ([`Margins::decay_rate`]).
//!
//! Everything here is `no_std`, allocation-free and panic-free, so firmware can check its gains
//! against the constants of its stage at start-up ([`require_gains`]). The constants themselves
//! come from the stage's parameter ranges (`arrc-sim design`, docs/design.md).

use crate::error::{check, ParamError};
use crate::real::{c, Real};
use crate::{ArcParams, ArrcParams};

/// The bounding constants of (47): `|Δφ| ≤ γ1|e1| + γ2 e1² + γ3|ξ| + γ4|ξ||e1|`.
///
/// Units for the motor loop (Δφ in V, e1 in m, ξ in m/s): γ1 V/m, γ2 V/m², γ3 V·s/m,
/// γ4 V·s/m².
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Gammas<T> {
    /// γ1 ≥ 0, the coefficient of |e1|.
    #[cfg_attr(feature = "serde", serde(rename = "gamma1"))]
    pub g1: T,
    /// γ2 ≥ 0, the coefficient of e1².
    #[cfg_attr(feature = "serde", serde(rename = "gamma2"))]
    pub g2: T,
    /// γ3 ≥ 0, the coefficient of |ξ|.
    #[cfg_attr(feature = "serde", serde(rename = "gamma3"))]
    pub g3: T,
    /// γ4 ≥ 0, the coefficient of |ξ||e1|.
    #[cfg_attr(feature = "serde", serde(rename = "gamma4"))]
    pub g4: T,
}

impl<T: Real> Gammas<T> {
    /// Checks that every constant is finite and `≥ 0`; the error names it (`gamma1`, ...).
    pub fn validate(&self) -> Result<(), ParamError> {
        check::non_negative("gamma1", self.g1)?;
        check::non_negative("gamma2", self.g2)?;
        check::non_negative("gamma3", self.g3)?;
        check::non_negative("gamma4", self.g4)
    }

    /// The right-hand side of (47) at `(e1, ξ)`.
    #[inline]
    pub fn bound(&self, e1: T, xi: T) -> T {
        let (e, x) = (e1.abs(), xi.abs());
        self.g1 * e + self.g2 * e * e + self.g3 * x + self.g4 * x * e
    }

    /// The smallest `k`, `k_e`, `k_a` that satisfy (50) for the error metric's `l1 > 0`:
    /// `k = γ1/2 + γ3 + γ4/4`, `k_e = (γ1/2 + γ2/4)/l1`, `k_a = γ2 + γ4`. (The control law
    /// itself needs every gain `> 0`; a zero here means any positive value satisfies (50).)
    pub fn minimal_gains(&self, l1: T) -> Result<MotorGains<T>, ParamError> {
        self.validate()?;
        check::positive("l1", l1)?;
        let (half, quarter) = (c::<T>(0.5), c::<T>(0.25));
        Ok(MotorGains {
            l1,
            k: half * self.g1 + self.g3 + quarter * self.g4,
            k_e: (half * self.g1 + quarter * self.g2) / l1,
            k_a: self.g2 + self.g4,
        })
    }
}

/// The gains of the stabilising feedback `u_s1 = −kξ − k_e e1 − k_a e1² ξ` of (49) and the `l1`
/// of ξ (44): what (50) constrains.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct MotorGains<T> {
    /// `l1 > 0` (1/s) of ξ = ė1 + l1 e1 (44).
    pub l1: T,
    /// `k` (V·s/m), the gain on ξ.
    pub k: T,
    /// `k_e` (V/m), the gain on e1.
    pub k_e: T,
    /// `k_a` (V·s/m³), the gain on e1² ξ.
    pub k_a: T,
}

impl<T: Real> MotorGains<T> {
    /// Checks that `l1` is finite and `> 0` and the gains finite and `≥ 0`.
    pub fn validate(&self) -> Result<(), ParamError> {
        check::positive("l1", self.l1)?;
        check::non_negative("k", self.k)?;
        check::non_negative("k_e", self.k_e)?;
        check::non_negative("k_a", self.k_a)
    }
}

impl<T: Copy, const N: usize> From<&ArcParams<T, N>> for MotorGains<T> {
    fn from(p: &ArcParams<T, N>) -> Self {
        MotorGains {
            l1: p.l1,
            k: p.k,
            k_e: p.k_e,
            k_a: p.k_a,
        }
    }
}

impl<T: Copy> From<&ArrcParams<T>> for MotorGains<T> {
    fn from(p: &ArrcParams<T>) -> Self {
        MotorGains {
            l1: p.l1,
            k: p.k,
            k_e: p.k_e,
            k_a: p.k_a,
        }
    }
}

/// The margin of each inequality of (50): left side minus right side (`≥ 0`: it holds).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Margins<T> {
    /// `k − (γ1/2 + γ3 + γ4/4)`, V·s/m.
    pub k: T,
    /// `k_e l1 − (γ1/2 + γ2/4)`, V/m.
    pub k_e_l1: T,
    /// `k_a − (γ2 + γ4)`, V·s/m³.
    pub k_a: T,
}

impl<T: Real> Margins<T> {
    /// `true` when all three inequalities of (50) hold.
    #[inline]
    pub fn holds(&self) -> bool {
        self.k >= T::zero() && self.k_e_l1 >= T::zero() && self.k_a >= T::zero()
    }

    /// The rate λ of `V̇ ≤ −λV + ε` for `V = ½Mξ² + ½k_e e1²` (the module docs), for a mass
    /// `M ≤ mass_max`: `min(2 m_k / mass_max, 2 m_e / k_e)`, or 0 when a margin is not positive
    /// (then only `V̇ ≤ ε`, or nothing when (50) fails). Refuses a non-positive `mass_max` or
    /// `k_e`.
    pub fn decay_rate(&self, k_e: T, mass_max: T) -> Result<T, ParamError> {
        check::positive("mass_max", mass_max)?;
        check::positive("k_e", k_e)?;
        let two = c::<T>(2.0);
        if self.k <= T::zero() || self.k_e_l1 <= T::zero() || self.k_a < T::zero() {
            return Ok(T::zero());
        }
        Ok((two * self.k / mass_max).min(two * self.k_e_l1 / k_e))
    }
}

/// The margins of `gains` against (50) for the constants `gammas` (see [`Margins`]). Refuses
/// non-finite or negative constants, a non-positive `l1` or negative gains (typed error naming
/// the value); never panics.
pub fn check_gains<T: Real>(
    gammas: &Gammas<T>,
    gains: &MotorGains<T>,
) -> Result<Margins<T>, ParamError> {
    gains.validate()?;
    let min = gammas.minimal_gains(gains.l1)?;
    Ok(Margins {
        k: gains.k - min.k,
        k_e_l1: (gains.k_e - min.k_e) * gains.l1,
        k_a: gains.k_a - min.k_a,
    })
}

/// As [`check_gains`], and an error naming the first gain that violates (50) (`k`, `k_e`,
/// `k_a`): the start-up assertion of a firmware that knows its stage's constants.
pub fn require_gains<T: Real>(
    gammas: &Gammas<T>,
    gains: &MotorGains<T>,
) -> Result<Margins<T>, ParamError> {
    let m = check_gains(gammas, gains)?;
    let fail = |name, reason| Err(ParamError::Invalid { name, reason });
    if m.k < T::zero() {
        return fail("k", "below (50): k >= gamma1/2 + gamma3 + gamma4/4");
    }
    if m.k_e_l1 < T::zero() {
        return fail("k_e", "below (50): k_e l1 >= gamma1/2 + gamma2/4");
    }
    if m.k_a < T::zero() {
        return fail("k_a", "below (50): k_a >= gamma2 + gamma4");
    }
    Ok(m)
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::panic)]
mod tests {
    use super::*;

    const G: Gammas<f64> = Gammas {
        g1: 100.0,
        g2: 8.0,
        g3: 3.0,
        g4: 4.0,
    };

    #[test]
    fn minimal_gains_meet_50_with_zero_margins() {
        let min = G.minimal_gains(20.0).unwrap();
        assert_eq!((min.k, min.k_e, min.k_a), (54.0, 2.6, 12.0));
        let m = check_gains(&G, &min).unwrap();
        assert!(m.holds());
        assert_eq!((m.k, m.k_e_l1, m.k_a), (0.0, 0.0, 0.0));
        assert!(require_gains(&G, &min).is_ok());
    }

    #[test]
    fn each_violated_inequality_is_named() {
        let min = G.minimal_gains(20.0).unwrap();
        for (gains, name) in [
            (MotorGains { k: 53.0, ..min }, "k"),
            (MotorGains { k_e: 2.5, ..min }, "k_e"),
            (MotorGains { k_a: 11.0, ..min }, "k_a"),
        ] {
            let m = check_gains(&G, &gains).unwrap();
            assert!(!m.holds());
            match require_gains(&G, &gains) {
                Err(ParamError::Invalid { name: n, .. }) => assert_eq!(n, name),
                other => panic!("{other:?}"),
            }
        }
        let m = check_gains(&G, &MotorGains { k_e: 2.5, ..min }).unwrap();
        assert!((m.k_e_l1 + 2.0).abs() < 1e-12, "{m:?}");
    }

    #[test]
    fn bad_input_is_a_typed_error() {
        let gains = MotorGains {
            l1: 0.0,
            k: 1.0,
            k_e: 1.0,
            k_a: 1.0,
        };
        assert_eq!(
            check_gains(&G, &gains),
            Err(ParamError::NotPositive { name: "l1" })
        );
        let bad = Gammas { g3: f64::NAN, ..G };
        assert_eq!(
            check_gains(&bad, &MotorGains { l1: 1.0, ..gains }),
            Err(ParamError::NotFinite { name: "gamma3" })
        );
        let neg = Gammas { g2: -1.0, ..G };
        assert_eq!(
            neg.minimal_gains(1.0),
            Err(ParamError::Negative { name: "gamma2" })
        );
    }

    #[test]
    fn bound_and_decay_rate() {
        assert_eq!(G.bound(-0.5, 2.0), 50.0 + 2.0 + 6.0 + 4.0);
        let gains = MotorGains {
            l1: 20.0,
            k: 64.0,
            k_e: 3.1,
            k_a: 12.0,
        };
        let m = check_gains(&G, &gains).unwrap();
        let lambda = m.decay_rate(gains.k_e, 0.1).unwrap();
        assert!((lambda - (20.0f64 / 0.1).min(2.0 * 10.0 / 3.1)).abs() < 1e-9);
        let tight = check_gains(&G, &G.minimal_gains(20.0).unwrap()).unwrap();
        assert_eq!(tight.decay_rate(2.6, 0.1), Ok(0.0));
    }

    #[test]
    fn f32_and_the_paper_structs() {
        let g = Gammas::<f32> {
            g1: 10.0,
            g2: 0.0,
            g3: 1.0,
            g4: 0.0,
        };
        let p = ArcParams::<f32, 4>::default();
        let m = check_gains(&g, &MotorGains::from(&p)).unwrap();
        assert!(m.holds());
        let m = check_gains(&g, &MotorGains::from(&ArrcParams::<f32>::default())).unwrap();
        assert_eq!(m.k, 20.0 - 6.0);
    }
}
