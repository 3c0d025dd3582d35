//! The discontinuous projection: (6), P1 (7), the discrete P2 (8) and the rate form (40).

use arrc_core::projection::{proj, proj_rate, project_step};
use nalgebra::SVector;
use proptest::prelude::*;

const N: usize = 5;

/// Random valid bounds `lo <= hi` (width 0 allowed), a point inside them chosen by `frac`.
fn bounds_f64() -> impl Strategy<Value = (f64, f64)> {
    (-10.0..10.0_f64, prop_oneof![Just(0.0), 0.0..20.0_f64]).prop_map(|(lo, w)| (lo, lo + w))
}

fn inside(lo: f64, hi: f64, frac: f64) -> f64 {
    (lo + frac * (hi - lo)).clamp(lo, hi)
}

/// One case of the vector tests: bounds, θ̂, a θ inside the bounds, Γ, τ, Ts.
#[derive(Debug, Clone)]
struct Case {
    lo: SVector<f64, N>,
    hi: SVector<f64, N>,
    theta_hat: SVector<f64, N>,
    theta: SVector<f64, N>,
    gamma: SVector<f64, N>,
    tau: SVector<f64, N>,
    ts: f64,
}

fn case(gamma_min: f64) -> impl Strategy<Value = Case> {
    (
        proptest::collection::vec(
            (
                bounds_f64(),
                0.0..=1.0_f64,
                0.0..=1.0_f64,
                gamma_min..1e4_f64,
                prop_oneof![-1e3..1e3_f64, -1e7..1e7_f64, Just(0.0)],
            ),
            N,
        ),
        prop_oneof![1e-6..1e-1_f64, Just(1e-4)],
    )
        .prop_map(|(comps, ts)| {
            let mut c = Case {
                lo: SVector::zeros(),
                hi: SVector::zeros(),
                theta_hat: SVector::zeros(),
                theta: SVector::zeros(),
                gamma: SVector::zeros(),
                tau: SVector::zeros(),
                ts,
            };
            for (i, ((lo, hi), f_hat, f_true, g, t)) in comps.into_iter().enumerate() {
                c.lo[i] = lo;
                c.hi[i] = hi;
                c.theta_hat[i] = inside(lo, hi, f_hat);
                c.theta[i] = inside(lo, hi, f_true);
                c.gamma[i] = g;
                c.tau[i] = t;
            }
            c
        })
}

proptest! {
    /// P1 (7): after one sample of (39) every component lies in [θmin_i, θmax_i], exactly.
    #[test]
    fn p1_project_step_stays_in_bounds_f64(c in case(0.0)) {
        let mut th = c.theta_hat;
        project_step(&mut th, &c.gamma, &c.tau, c.ts, &c.lo, &c.hi);
        for i in 0..N {
            prop_assert!(th[i] >= c.lo[i] && th[i] <= c.hi[i], "component {i}: {} not in [{}, {}]", th[i], c.lo[i], c.hi[i]);
        }
        // And it is the Euler step whenever that step stays inside.
        for i in 0..N {
            let euler = c.theta_hat[i] + c.ts * c.gamma[i] * c.tau[i];
            if euler >= c.lo[i] && euler <= c.hi[i] {
                prop_assert_eq!(th[i], euler);
            } else if euler > c.hi[i] {
                prop_assert_eq!(th[i], c.hi[i]);
            } else {
                prop_assert_eq!(th[i], c.lo[i]);
            }
        }
    }

    /// P1 in f32 (the firmware type): bounds hold exactly too.
    #[test]
    fn p1_project_step_stays_in_bounds_f32(c in case(0.0)) {
        let cast = |v: &SVector<f64, N>| v.map(|x| x as f32);
        let (lo, hi) = (cast(&c.lo), cast(&c.hi));
        let mut th = cast(&c.theta_hat).zip_zip_map(&lo, &hi, |t, l, h| t.clamp(l, h));
        for _ in 0..3 {
            project_step(&mut th, &cast(&c.gamma), &cast(&c.tau), c.ts as f32, &lo, &hi);
            for i in 0..N {
                prop_assert!(th[i] >= lo[i] && th[i] <= hi[i]);
            }
        }
    }

    /// The discrete P2 (8): with the effective gain Γ_eff = Ts·Γ of `project_step`,
    /// `θ̃ᵀ(Γ_eff⁻¹(Proj(θ̂ + Γ_eff τ) − θ̂) − τ) ≤ 0` for every θ inside the bounds, where
    /// θ̃ = Proj(θ̂ + Γ_eff τ) − θ (the estimate after the update, as in (8)).
    ///
    /// Tolerance: when a component is not clamped the bracket is 0 up to the rounding of
    /// `(θ̂ + Γ_eff τ) − θ̂`, i.e. a few ulps of `|θ̂| + |Γ_eff τ|` divided by Γ_eff.
    #[test]
    fn p2_discrete(c in case(1e-3)) {
        let mut th = c.theta_hat;
        project_step(&mut th, &c.gamma, &c.tau, c.ts, &c.lo, &c.hi);
        let mut sum = 0.0;
        let mut tol_sum = 0.0;
        for i in 0..N {
            let g = c.ts * c.gamma[i];
            let bracket = (th[i] - c.theta_hat[i]) / g - c.tau[i];
            let tilde = th[i] - c.theta[i];
            let term = tilde * bracket;
            let tol = tilde.abs() * 8.0 * f64::EPSILON
                * (c.theta_hat[i].abs() + c.lo[i].abs() + c.hi[i].abs() + (g * c.tau[i]).abs()) / g;
            prop_assert!(term <= tol, "component {i}: {term} > {tol}");
            sum += term;
            tol_sum += tol;
        }
        prop_assert!(sum <= tol_sum);
    }

    /// The scalar projection (6).
    #[test]
    fn scalar_proj((lo, hi) in bounds_f64(), value in -100.0..100.0_f64, fb in -1.0..1.0_f64) {
        let p = proj(value, lo, hi, fb);
        prop_assert!(p >= lo && p <= hi);
        if value > hi {
            prop_assert_eq!(p, hi);
        } else if value < lo {
            prop_assert_eq!(p, lo);
        } else {
            prop_assert_eq!(p, value);
        }
        prop_assert_eq!(proj(f64::NAN, lo, hi, fb), fb);
        prop_assert_eq!(proj(f64::INFINITY, lo, hi, fb), hi);
        prop_assert_eq!(proj(f64::NEG_INFINITY, lo, hi, fb), lo);
    }

    /// (40): a component of τ is zeroed exactly when θ̂_i sits on a bound and τ_i points outward.
    #[test]
    fn proj_rate_zeroes_outward_components(
        comps in proptest::collection::vec((bounds_f64(), 0usize..3, 0.0..=1.0_f64, prop_oneof![-5.0..5.0_f64, Just(0.0)]), N)
    ) {
        let (mut lo, mut hi, mut th, mut tau) =
            (SVector::<f64, N>::zeros(), SVector::zeros(), SVector::zeros(), SVector::zeros());
        for (i, ((l, h), where_, f, t)) in comps.iter().copied().enumerate() {
            lo[i] = l;
            hi[i] = h;
            th[i] = match where_ { 0 => l, 1 => h, _ => inside(l, h, f) };
            tau[i] = t;
        }
        let out = proj_rate(&th, &tau, &lo, &hi);
        for i in 0..N {
            let outward = (th[i] == hi[i] && tau[i] > 0.0) || (th[i] == lo[i] && tau[i] < 0.0);
            if outward {
                prop_assert_eq!(out[i], 0.0, "component {} should be stopped", i);
            } else {
                prop_assert_eq!(out[i], tau[i], "component {} should pass", i);
            }
            // Consequence: from a bound, a step along the projected rate never leaves the box.
            if th[i] == hi[i] {
                prop_assert!(th[i] + out[i] <= hi[i]);
            }
            if th[i] == lo[i] {
                prop_assert!(th[i] + out[i] >= lo[i]);
            }
        }
    }
}

/// The values that must never enter an estimate: NaN and ±∞ increments (from τ or from an
/// overflowing product) leave the component as it was; a huge finite increment is clamped.
#[test]
fn non_finite_increments() {
    let lo = SVector::<f64, 4>::repeat(-1.0);
    let hi = SVector::<f64, 4>::repeat(1.0);
    let start = SVector::<f64, 4>::new(0.1, -0.2, 0.3, 0.4);
    let gamma = SVector::<f64, 4>::new(1.0, 1.0, 0.0, 1e300);
    let mut th = start;
    let tau = SVector::<f64, 4>::new(f64::NAN, f64::INFINITY, f64::INFINITY, 1e300);
    project_step(&mut th, &gamma, &tau, 1.0, &lo, &hi);
    assert_eq!(th[0], start[0], "NaN increment must leave θ̂ unchanged");
    assert_eq!(th[1], start[1], "+∞ increment must leave θ̂ unchanged");
    assert_eq!(
        th[2], start[2],
        "0·∞ = NaN increment must leave θ̂ unchanged"
    );
    assert_eq!(
        th[3], start[3],
        "overflowing increment (1e600 = ∞) must leave θ̂ unchanged"
    );
    let tau = SVector::<f64, 4>::new(f64::NEG_INFINITY, 1e300, -1e300, -1e10);
    let gamma = SVector::<f64, 4>::repeat(1.0);
    let mut th = start;
    project_step(&mut th, &gamma, &tau, 1.0, &lo, &hi);
    assert_eq!(th, SVector::<f64, 4>::new(start[0], 1.0, -1.0, -1.0));

    // f32: the same, where overflow comes much sooner.
    let mut th32 = start.map(|x| x as f32);
    let tau32 = SVector::<f32, 4>::new(f32::NAN, 1e30, -1e30, 1e20);
    let g32 = SVector::<f32, 4>::new(1.0, 1e10, 1e10, 1.0);
    project_step(
        &mut th32,
        &g32,
        &tau32,
        1.0,
        &lo.map(|x| x as f32),
        &hi.map(|x| x as f32),
    );
    assert_eq!(th32, SVector::<f32, 4>::new(0.1, -0.2, 0.3, 1.0));
    assert!(th32.iter().all(|x| x.is_finite()));
}
