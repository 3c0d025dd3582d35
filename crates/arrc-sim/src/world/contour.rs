//! Contours of the X-Y stage (docs/model.md § Contours): the path both axes follow together, its
//! desired point at each time (each axis's `y_d, ẏ_d, ÿ_d`, as the single-axis
//! [`Reference`](crate::Reference) gives them), and the **contour error** of a position: the
//! signed shortest distance from it to the path.
//!
//! * `circle`: centre, radius, revolution period (or feed rate), CW or CCW, start angle, and a
//!   smooth start: the angular speed ramps from 0 to ω over `ramp_s` with the cubic smoothstep
//!   `3τ² − 2τ³`, so that no axis sees a velocity or acceleration step. Contour error = distance
//!   to the centre minus the radius (positive outside), exact.
//! * `figure8`: the Lissajous figure `x = c_x + A sin θ`, `y = c_y + B sin 2θ`, with the same
//!   smooth start of `θ`.
//! * `pair`: any two single-axis references, one per axis (they must share their period).
//!
//! The contour error of `figure8` and `pair` is the distance to the nearest point of the curve
//! `c(s)` (positive on the right of the direction of travel), found by [`Contour::error`]'s
//! method: from the desired point's parameter `s_d` (and, for `figure8`, from `s_d + π`, the other
//! branch through the crossing), the curve is sampled at 17 points over ±1/16 of a period, and
//! the best sample is refined by Newton's method on `g(s) = (c(s) − p)·c'(s) = 0`, safeguarded by
//! bisection within the neighbouring samples. The result agrees with a brute-force search over a
//! 2·10⁵-segment polyline to 1 nm for positions up to 0.5 mm off the path (tested in
//! `tests/sim/xy.rs`); it assumes the position is within 1/16 of a period of path from its desired
//! point, which holds for any run that tracks at all.

use std::f64::consts::{PI, TAU};

use serde::{Deserialize, Serialize};

use crate::error::{finite, positive, Result, SimError};
use crate::world::reference::{smooth_angle, Reference, ReferencePoint};

/// Direction of travel around a circle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Direction {
    /// Counter-clockwise (mathematically positive), the default.
    #[default]
    Ccw,
    /// Clockwise.
    Cw,
}

impl Direction {
    /// +1 for CCW, −1 for CW.
    pub fn sign(self) -> f64 {
        match self {
            Direction::Ccw => 1.0,
            Direction::Cw => -1.0,
        }
    }
}

fn default_radius() -> f64 {
    0.01
}
fn default_ramp() -> f64 {
    0.25
}
fn default_period() -> f64 {
    1.0
}
fn default_a() -> f64 {
    0.01
}
fn default_b() -> f64 {
    0.005
}

/// A contour, `[contour]` of an X-Y scenario; TOML `kind = "circle" | "figure8" | "pair"`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum Contour {
    /// A circle (see the module docs).
    Circle {
        /// Centre `[c_x, c_y]`, m (default the origin).
        #[serde(default)]
        centre: [f64; 2],
        /// Radius R, m (default 0.01).
        #[serde(default = "default_radius")]
        radius: f64,
        /// Revolution period T, s (default 1; give this or `feed_rate`).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        period: Option<f64>,
        /// Feed rate (tangential speed) 2πR/T, m/s, instead of `period`.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        feed_rate: Option<f64>,
        /// `"ccw"` (default) or `"cw"`.
        #[serde(default)]
        direction: Direction,
        /// Angle of the start point about the centre, rad (default 0: the +X side).
        #[serde(default)]
        start_angle: f64,
        /// Duration of the smooth start, s (default 0.25; 0: start at full speed).
        #[serde(default = "default_ramp")]
        ramp_s: f64,
    },
    /// The Lissajous figure-8 `x = c_x + A sin θ`, `y = c_y + B sin 2θ` (see the module docs).
    Figure8 {
        /// Centre (the crossing point) `[c_x, c_y]`, m (default the origin).
        #[serde(default)]
        centre: [f64; 2],
        /// Half-width A, m (default 0.01).
        #[serde(default = "default_a")]
        amplitude_x: f64,
        /// Half-height B of each lobe, m (default 0.005).
        #[serde(default = "default_b")]
        amplitude_y: f64,
        /// Period of one figure, s (default 1).
        #[serde(default = "default_period")]
        period: f64,
        /// Duration of the smooth start, s (default 0.25).
        #[serde(default = "default_ramp")]
        ramp_s: f64,
    },
    /// One single-axis reference per axis.
    Pair {
        /// The X axis's reference.
        x: Reference,
        /// The Y axis's reference.
        y: Reference,
    },
}

impl Default for Contour {
    fn default() -> Self {
        Contour::Circle {
            centre: [0.0; 2],
            radius: default_radius(),
            period: None,
            feed_rate: None,
            direction: Direction::Ccw,
            start_angle: 0.0,
            ramp_s: default_ramp(),
        }
    }
}

/// Both axes' desired points at one instant, and how far along the path it is.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ContourPoint {
    /// The X axis's desired position, velocity and acceleration.
    pub x: ReferencePoint,
    /// The Y axis's.
    pub y: ReferencePoint,
    /// Revolutions (periods of the path) done at this instant, from 0: revolution `j` is
    /// `phase ∈ [j, j + 1)`.
    pub phase: f64,
}

/// A point of a curve and its first two derivatives in the curve's parameter.
#[derive(Clone, Copy)]
struct CurvePoint {
    c: [f64; 2],
    d1: [f64; 2],
    d2: [f64; 2],
}

fn sub(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    [a[0] - b[0], a[1] - b[1]]
}
fn dot(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}

impl Contour {
    /// The kinds accepted in TOML.
    pub const KINDS: [&'static str; 3] = ["circle", "figure8", "pair"];

    /// Checks every value (errors name `contour.<field>`).
    pub fn validate(&self) -> Result<()> {
        let bad = |field: &str, reason: String| SimError::Inconsistent {
            field: format!("contour.{field}"),
            reason,
        };
        let size = |field: &str, v: f64| -> Result<()> {
            positive(format!("contour.{field}"), v)?;
            if v > 1.0 {
                return Err(bad(field, format!("{v} m; allowed (0, 1] m")));
            }
            Ok(())
        };
        let ramp = |v: f64, period: f64| -> Result<()> {
            finite("contour.ramp_s", v)?;
            if !(0.0..=100.0 * period).contains(&v) {
                return Err(bad("ramp_s", format!("{v} s; allowed [0, 100 periods] s")));
            }
            Ok(())
        };
        match *self {
            Contour::Circle {
                centre,
                radius,
                period,
                feed_rate,
                start_angle,
                ramp_s,
                ..
            } => {
                finite("contour.centre[0]", centre[0])?;
                finite("contour.centre[1]", centre[1])?;
                size("radius", radius)?;
                finite("contour.start_angle", start_angle)?;
                match (period, feed_rate) {
                    (Some(_), Some(_)) => {
                        return Err(bad(
                            "feed_rate",
                            "give `period` or `feed_rate`, not both".into(),
                        ))
                    }
                    (Some(p), None) => positive("contour.period", p)?,
                    (None, Some(f)) => positive("contour.feed_rate", f)?,
                    (None, None) => {}
                }
                ramp(ramp_s, self.period())
            }
            Contour::Figure8 {
                centre,
                amplitude_x,
                amplitude_y,
                period,
                ramp_s,
            } => {
                finite("contour.centre[0]", centre[0])?;
                finite("contour.centre[1]", centre[1])?;
                size("amplitude_x", amplitude_x)?;
                size("amplitude_y", amplitude_y)?;
                positive("contour.period", period)?;
                ramp(ramp_s, period)
            }
            Contour::Pair { x, y } => {
                x.validate()
                    .map_err(|e| rename(e, "reference", "contour.x"))?;
                y.validate()
                    .map_err(|e| rename(e, "reference", "contour.y"))?;
                crate::world::ranges::check_reference(&x)
                    .map_err(|e| rename(e, "reference", "contour.x"))?;
                crate::world::ranges::check_reference(&y)
                    .map_err(|e| rename(e, "reference", "contour.y"))?;
                match (x.period(), y.period()) {
                    (None, None) => Err(bad(
                        "x",
                        "at least one of the pair's references must be periodic".into(),
                    )),
                    (Some(a), Some(b)) if (a - b).abs() > 1e-12 * a.max(b) => Err(bad(
                        "y.period",
                        format!("{b} s; the pair's references must share their period ({a} s)"),
                    )),
                    _ => Ok(()),
                }
            }
        }
    }

    /// The period of one revolution (one figure, one period of the pair), s.
    pub fn period(&self) -> f64 {
        match *self {
            Contour::Circle {
                radius,
                period,
                feed_rate,
                ..
            } => match (period, feed_rate) {
                (Some(p), _) => p,
                (None, Some(f)) => TAU * radius / f,
                (None, None) => default_period(),
            },
            Contour::Figure8 { period, .. } => period,
            Contour::Pair { x, y } => x.period().or(y.period()).unwrap_or(default_period()),
        }
    }

    /// The longest a revolution lasts, s: the period, plus half the smooth start for a circle
    /// or a figure-8. Their angle θ never leads the full-speed angle ωt (its speed is at most
    /// ω) and lags it by at most ω·ramp_s/2 (`θ(t) ≥ ω (t − ramp_s/2)`, equal from `ramp_s`
    /// on), so a revolution that ends at `t` began no later than `t − period − ramp_s/2`; the
    /// first one, with the whole smooth start, lasts exactly that. A pair's phase is
    /// `t / period`.
    pub fn longest_revolution(&self) -> f64 {
        match *self {
            Contour::Circle { ramp_s, .. } | Contour::Figure8 { ramp_s, .. } => {
                self.period() + 0.5 * ramp_s
            }
            Contour::Pair { .. } => self.period(),
        }
    }

    /// The circle's centre and radius, for a circle.
    pub fn circle(&self) -> Option<([f64; 2], f64)> {
        match *self {
            Contour::Circle { centre, radius, .. } => Some((centre, radius)),
            _ => None,
        }
    }

    /// The single-axis reference whose motion is this contour's X axis, bit for bit: for a
    /// CCW circle, the [`Reference::Harmonic`] of its radius, period, start angle, centre and
    /// smooth start; for a pair, its X reference; `None` otherwise (a CW circle's X axis turns
    /// the other way, a figure-8's is a sine). The single-axis loop on it is the X-Y loop's X
    /// axis alone (`benches/xy.rs`'s baseline, tested in `tests/sim/xy.rs`).
    pub fn x_reference(&self) -> Option<Reference> {
        match *self {
            Contour::Circle {
                centre,
                radius,
                direction: Direction::Ccw,
                start_angle,
                ramp_s,
                ..
            } => Some(Reference::Harmonic {
                amplitude: radius,
                period: self.period(),
                phase: start_angle,
                offset: centre[0],
                ramp_s,
            }),
            Contour::Pair { x, .. } => Some(x),
            _ => None,
        }
    }

    /// The desired points at time `t` (s).
    #[inline]
    pub fn eval(&self, t: f64) -> ContourPoint {
        match *self {
            Contour::Circle {
                centre,
                radius,
                direction,
                start_angle,
                ramp_s,
                ..
            } => {
                let omega = TAU / self.period();
                let (th, w, al) = smooth_angle(t, omega, ramp_s);
                let dir = direction.sign();
                let (s, c) = (start_angle + dir * th).sin_cos();
                let (w, al) = (dir * w, dir * al);
                ContourPoint {
                    x: ReferencePoint {
                        y_d: centre[0] + radius * c,
                        v_d: -radius * s * w,
                        a_d: -radius * (c * w * w + s * al),
                    },
                    y: ReferencePoint {
                        y_d: centre[1] + radius * s,
                        v_d: radius * c * w,
                        a_d: radius * (c * al - s * w * w),
                    },
                    phase: th / TAU,
                }
            }
            Contour::Figure8 {
                centre,
                amplitude_x: a,
                amplitude_y: b,
                period,
                ramp_s,
            } => {
                let (th, w, al) = smooth_angle(t, TAU / period, ramp_s);
                let (s1, c1) = th.sin_cos();
                let (s2, c2) = (2.0 * th).sin_cos();
                ContourPoint {
                    x: ReferencePoint {
                        y_d: centre[0] + a * s1,
                        v_d: a * c1 * w,
                        a_d: a * (c1 * al - s1 * w * w),
                    },
                    y: ReferencePoint {
                        y_d: centre[1] + b * s2,
                        v_d: 2.0 * b * c2 * w,
                        a_d: b * (2.0 * c2 * al - 4.0 * s2 * w * w),
                    },
                    phase: th / TAU,
                }
            }
            Contour::Pair { x, y } => ContourPoint {
                x: x.eval(t),
                y: y.eval(t),
                phase: t / self.period(),
            },
        }
    }

    /// The curve's parameter of the desired point at `t`, and its period (θ in rad for
    /// `figure8`, time in s for `pair`, the angle for `circle`).
    fn parameter(&self, t: f64) -> (f64, f64) {
        match *self {
            Contour::Circle { ramp_s, .. } | Contour::Figure8 { ramp_s, .. } => {
                (smooth_angle(t, TAU / self.period(), ramp_s).0, TAU)
            }
            Contour::Pair { .. } => (t, self.period()),
        }
    }

    /// The curve at parameter `s` (see [`Contour::parameter`]).
    fn curve(&self, s: f64) -> CurvePoint {
        match *self {
            Contour::Circle {
                centre,
                radius,
                direction,
                start_angle,
                ..
            } => {
                let dir = direction.sign();
                let (sn, cs) = (start_angle + dir * s).sin_cos();
                CurvePoint {
                    c: [centre[0] + radius * cs, centre[1] + radius * sn],
                    d1: [-radius * sn * dir, radius * cs * dir],
                    d2: [-radius * cs, -radius * sn],
                }
            }
            Contour::Figure8 {
                centre,
                amplitude_x: a,
                amplitude_y: b,
                ..
            } => {
                let (s1, c1) = s.sin_cos();
                let (s2, c2) = (2.0 * s).sin_cos();
                CurvePoint {
                    c: [centre[0] + a * s1, centre[1] + b * s2],
                    d1: [a * c1, 2.0 * b * c2],
                    d2: [-a * s1, -4.0 * b * s2],
                }
            }
            Contour::Pair { x, y } => {
                let (px, py) = (x.eval(s), y.eval(s));
                CurvePoint {
                    c: [px.y_d, py.y_d],
                    d1: [px.v_d, py.v_d],
                    d2: [px.a_d, py.a_d],
                }
            }
        }
    }

    /// The contour error of position `p` (m) at time `t`: its signed shortest distance to the
    /// path (see the module docs: exact for a circle, the nearest-point method otherwise).
    #[inline]
    pub fn error(&self, p: [f64; 2], t: f64) -> f64 {
        if let Contour::Circle { centre, radius, .. } = *self {
            let r = sub(p, centre);
            // √(Δx² + Δy²), not `hypot`: the same to an ulp or two at a stage's scales (no
            // overflow or underflow between 1e-150 m and 1e150 m), for a tenth of the cost.
            return (r[0] * r[0] + r[1] * r[1]).sqrt() - radius;
        }
        self.curve_error(p, t)
    }

    /// [`Contour::error`] of a curve (`figure8`, `pair`): the nearest-point method (kept out of
    /// line, so that the circle's is inlined into the loop).
    #[inline(never)]
    fn curve_error(&self, p: [f64; 2], t: f64) -> f64 {
        let (s_d, period) = self.parameter(t);
        let mut best = self.nearest_from(p, s_d, period);
        if let Contour::Figure8 { .. } = self {
            let other = self.nearest_from(p, s_d + PI, period);
            if other.1 < best.1 {
                best = other;
            }
        }
        let (s, dist2) = best;
        let cp = self.curve(s);
        let tangent = if dot(cp.d1, cp.d1) > 0.0 {
            cp.d1
        } else {
            cp.d2
        };
        let side = dot(sub(p, cp.c), [tangent[1], -tangent[0]]);
        let d = dist2.sqrt();
        if side < 0.0 {
            -d
        } else {
            d
        }
    }

    /// `(s, |c(s) − p|²)` of the nearest point of the curve around `seed` (see the module docs).
    fn nearest_from(&self, p: [f64; 2], seed: f64, period: f64) -> (f64, f64) {
        const HALF: i32 = 8;
        let h = period / 16.0 / f64::from(HALF);
        let dist2 = |s: f64| {
            let e = sub(self.curve(s).c, p);
            dot(e, e)
        };
        let mut best = (seed, dist2(seed));
        for i in -HALF..=HALF {
            let s = seed + f64::from(i) * h;
            let d = dist2(s);
            if d < best.1 {
                best = (s, d);
            }
        }
        // Newton on g(s) = (c − p)·c', kept within the neighbouring samples.
        let (mut lo, mut hi) = (best.0 - h, best.0 + h);
        let mut s = best.0;
        for _ in 0..40 {
            let cp = self.curve(s);
            let e = sub(cp.c, p);
            let g = dot(e, cp.d1);
            let dg = dot(cp.d1, cp.d1) + dot(e, cp.d2);
            if g > 0.0 {
                hi = s;
            } else {
                lo = s;
            }
            let newton = s - g / dg;
            let next = if dg > 0.0 && newton > lo && newton < hi {
                newton
            } else {
                0.5 * (lo + hi)
            };
            let step = (next - s).abs();
            s = next;
            if step <= 1e-15 * period || g == 0.0 {
                break;
            }
        }
        let d = dist2(s);
        if d < best.1 {
            (s, d)
        } else {
            best
        }
    }
}

/// `err` with the field prefix `from` replaced by `to` (a pair's references are checked by the
/// single-axis reference's checks).
fn rename(err: SimError, from: &str, to: &str) -> SimError {
    match err {
        SimError::Inconsistent { field, reason } => SimError::Inconsistent {
            field: field.replacen(from, to, 1),
            reason,
        },
        SimError::InvalidParameter {
            field,
            value,
            allowed,
        } => SimError::InvalidParameter {
            field: field.replacen(from, to, 1),
            value,
            allowed,
        },
        SimError::OutOfRange {
            field,
            value,
            range,
        } => SimError::OutOfRange {
            field: field.replacen(from, to, 1),
            value,
            range,
        },
        other => other,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn derivatives_match_finite_differences() {
        let h = 1e-6;
        let contours = [
            Contour::default(),
            Contour::Circle {
                centre: [0.01, -0.02],
                radius: 0.02,
                period: None,
                feed_rate: Some(0.05),
                direction: Direction::Cw,
                start_angle: 1.0,
                ramp_s: 0.3,
            },
            Contour::Figure8 {
                centre: [0.0; 2],
                amplitude_x: 0.01,
                amplitude_y: 0.005,
                period: 2.0,
                ramp_s: 0.25,
            },
        ];
        for c in contours {
            for &t in &[0.01, 0.1, 0.2, 0.26, 0.7, 1.3] {
                let (a, p, b) = (c.eval(t - h), c.eval(t), c.eval(t + h));
                for (a, p, b) in [(a.x, p.x, b.x), (a.y, p.y, b.y)] {
                    assert!(
                        (p.v_d - (b.y_d - a.y_d) / (2.0 * h)).abs() < 1e-7,
                        "{c:?} {t}"
                    );
                    assert!(
                        (p.a_d - (b.v_d - a.v_d) / (2.0 * h)).abs() < 1e-5,
                        "{c:?} {t}"
                    );
                }
            }
            // Smooth start: at rest, no acceleration step.
            let p = c.eval(0.0);
            assert_eq!((p.x.v_d, p.y.v_d, p.x.a_d, p.y.a_d), (0.0, 0.0, 0.0, 0.0));
        }
    }

    #[test]
    fn circle_error_is_radius_minus_nominal() {
        let c = Contour::default();
        assert!((c.error([0.0105, 0.0], 0.3) - 0.0005).abs() < 1e-15);
        assert!((c.error([0.0, -0.0099], 0.3) + 0.0001).abs() < 1e-15);
        assert!((c.period() - 1.0).abs() < 1e-15);
    }

    #[test]
    fn bad_contours_are_refused_by_field() {
        let c = Contour::Circle {
            centre: [0.0; 2],
            radius: -1.0,
            period: None,
            feed_rate: None,
            direction: Direction::Ccw,
            start_angle: 0.0,
            ramp_s: 0.25,
        };
        assert!(c
            .validate()
            .unwrap_err()
            .to_string()
            .contains("contour.radius"));
        let c = Contour::Pair {
            x: Reference::Sine {
                amplitude: 0.01,
                period: 1.0,
            },
            y: Reference::Sine {
                amplitude: 0.01,
                period: 2.0,
            },
        };
        assert!(c.validate().unwrap_err().to_string().contains("share"));
    }
}
