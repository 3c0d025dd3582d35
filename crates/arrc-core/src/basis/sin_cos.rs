//! An f32-native `sin`/`cos` for the Fourier basis (33) on single-precision FPUs.
//!
//! libm's `sinf`/`cosf` (the pure-Rust port of musl, which every build of this workspace uses)
//! evaluate their kernels in `f64`; on a Cortex-M4F, whose FPU is single precision only, that
//! is software double precision, about 2 000 of the 2 450 instructions of an ARC step. This
//! kernel stays in `f32`: a Cody-Waite reduction by π/2 and Cephes' single-precision minimax
//! polynomials on `|r| ≤ π/4`. It is only plain `f32` `+`, `−`, `×` (no fused multiply-add,
//! no table), so a host and a target with IEEE-754 single precision give the same bits.

use nalgebra::ComplexField;

/// Largest `|x|` (rad) reduced here; beyond it (and for NaN, ±∞) libm's `sincosf` is used.
/// Below it the quadrant `q = round(x · 2/π)` is under 2¹³, so that `q · PIO2_HI` and
/// `q · PIO2_MID` are exact in f32. A wrapped phase `ωt ∈ [0, 2π)` is far inside.
pub const SIN_COS_F32_LIMIT: f32 = 8192.0;

/// π/2 in three parts: 8, 11 and 24 significant bits (Cephes' split of π/4, doubled; the
/// literals are the shortest that give these f32 values).
const PIO2_HI: f32 = 1.570_312_5;
const PIO2_MID: f32 = 4.837_513e-4;
const PIO2_LO: f32 = 7.549_79e-8;

/// `(sin x, cos x)` in f32 arithmetic for `|x| ≤` [`SIN_COS_F32_LIMIT`]; libm's `sincosf`
/// otherwise (so NaN and ±∞ give NaN, as libm does). `sin(−0)` is `+0` here.
///
/// Max abs error against `f64` `sin_cos` of the same f32 argument: 7.6e-8 measured over
/// `|x| ≤ 8192` (the tests below bound it by 1e-7; an f32 ulp of 1 is 1.2e-7). docs/model.md
/// § Bases gives the error of the whole basis.
#[inline]
pub fn sin_cos_f32(x: f32) -> (f32, f32) {
    // NaN compares false: it goes to libm with ±∞ and the large arguments.
    if x.abs() <= SIN_COS_F32_LIMIT {
        reduced(x)
    } else {
        ComplexField::sin_cos(x)
    }
}

/// The kernel of [`sin_cos_f32`] for a finite `|x| ≤` [`SIN_COS_F32_LIMIT`].
#[inline(always)]
fn reduced(x: f32) -> (f32, f32) {
    // Nearest quadrant (half away from zero); |x · 2/π| < 5216: the cast keeps it whole.
    let half = if x < 0.0 { -0.5 } else { 0.5 };
    let q = (x * core::f32::consts::FRAC_2_PI + half) as i32;
    let qf = q as f32;
    let r = ((x - qf * PIO2_HI) - qf * PIO2_MID) - qf * PIO2_LO;
    let z = r * r;
    // Cephes sinf.c / cosf.c (S. L. Moshier), minimax on [−π/4, π/4].
    let s = ((-1.951_529_6e-4 * z + 8.332_161e-3) * z - 1.666_665_5e-1) * z * r + r;
    let c = ((2.443_315_7e-5 * z - 1.388_731_6e-3) * z + 4.166_664_6e-2) * z * z - 0.5 * z + 1.0;
    match q & 3 {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Max abs errors of sin and cos against f64 over the f32 arguments in `[−hi, hi]`, every
    /// `stride`-th bit pattern of each sign.
    fn max_err(hi: f32, stride: u32) -> (f64, f64) {
        let (mut es, mut ec) = (0.0_f64, 0.0_f64);
        let mut b = 0_u32;
        while b <= hi.to_bits() {
            for x in [f32::from_bits(b), -f32::from_bits(b)] {
                let (s, c) = sin_cos_f32(x);
                let (s64, c64) = ComplexField::sin_cos(f64::from(x));
                es = es.max((f64::from(s) - s64).abs());
                ec = ec.max((f64::from(c) - c64).abs());
            }
            b += stride;
        }
        (es, ec)
    }

    /// Over one period (the wrapped phase of the firmware), about every 64th f32 of
    /// `[−2π, 2π]`: within 1e-7 of f64 (an f32 ulp of 1 is 1.2e-7).
    #[test]
    fn one_period_within_one_ulp_of_f64() {
        let (es, ec) = max_err(core::f32::consts::TAU, 61);
        println!("|x| <= 2 pi: max |sin - f64| = {es:.3e}, max |cos - f64| = {ec:.3e}");
        assert!(es <= 1e-7 && ec <= 1e-7, "sin {es:e}, cos {ec:e}");
    }

    /// Up to the reduction limit the error stays at the same level.
    #[test]
    fn whole_reduced_range_within_one_ulp_of_f64() {
        let (es, ec) = max_err(SIN_COS_F32_LIMIT, 997);
        println!("|x| <= 8192: max |sin - f64| = {es:.3e}, max |cos - f64| = {ec:.3e}");
        assert!(es <= 1e-7 && ec <= 1e-7, "sin {es:e}, cos {ec:e}");
    }

    /// Quadrant boundaries, signed zero, the limit and beyond (libm), NaN and ±∞.
    #[test]
    fn edges() {
        assert_eq!(sin_cos_f32(0.0), (0.0, 1.0));
        // −0 gives +0 (libm: −0); the basis never needs the sign of a zero phase.
        assert_eq!(sin_cos_f32(-0.0), (0.0, 1.0));
        for k in -8..=8 {
            let x = k as f32 * core::f32::consts::FRAC_PI_4;
            let (s, c) = sin_cos_f32(x);
            let (s64, c64) = ComplexField::sin_cos(f64::from(x));
            assert!((f64::from(s) - s64).abs() <= 1.2e-7, "sin {x}");
            assert!((f64::from(c) - c64).abs() <= 1.2e-7, "cos {x}");
        }
        for x in [SIN_COS_F32_LIMIT, -SIN_COS_F32_LIMIT, 1e5, -3e38] {
            let (s, c) = sin_cos_f32(x);
            let (s64, c64) = ComplexField::sin_cos(f64::from(x));
            assert!((f64::from(s) - s64).abs() <= 1.2e-7, "sin {x}");
            assert!((f64::from(c) - c64).abs() <= 1.2e-7, "cos {x}");
        }
        for x in [f32::NAN, f32::INFINITY, f32::NEG_INFINITY] {
            let (s, c) = sin_cos_f32(x);
            assert!(s.is_nan() && c.is_nan(), "{x}");
        }
    }
}
