//! Koren's cross-coupled controller (docs/model.md § Cross-coupled PD), the classic contouring
//! baseline: each axis runs its own PD (the `pid` controller), and a PD on the **estimated**
//! contour error `ε̂` adds a correction along the path's normal to both axes.
//!
//! At sample `k`, with the desired point `p_d`, its velocity `v_d` and the right normal
//! `n = (v_d,y, −v_d,x)/|v_d|` of the direction of travel, the measured position `m` (the
//! encoder readings) and the measured velocity `v`:
//!
//! ```text
//! ε̂ = n·(m − p_d),   ε̂' = n·(v − v_d),   u_c = −(k_p ε̂ + k_d ε̂'),   u_x += u_c n_x,  u_y += u_c n_y
//! ```
//!
//! (Koren 1980's coupling gains `C_x = −sin θ`, `C_y = cos θ` are the components of this normal
//! for a line or a circle.) No correction while the desired point is at rest (`|v_d| = 0`, the
//! first sample of a smooth start).

use serde::{Deserialize, Serialize};

use crate::error::{finite, Result, SimError};
use crate::world::contour::ContourPoint;

/// The cross-coupling gains, `[cross_coupling]` of an X-Y scenario.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CrossCoupling {
    /// Proportional gain on ε̂, V/m (default 8000: four times the axis PD's `kp`).
    pub kp: f64,
    /// Derivative gain on ε̂', V·s/m (default 20: twice the axis PD's `kd`).
    pub kd: f64,
}

impl Default for CrossCoupling {
    fn default() -> Self {
        Self {
            kp: 8000.0,
            kd: 20.0,
        }
    }
}

impl CrossCoupling {
    /// Checks the gains (finite, ≥ 0, at most 10⁷).
    pub fn validate(&self) -> Result<()> {
        for (field, v) in [("kp", self.kp), ("kd", self.kd)] {
            let field = format!("cross_coupling.{field}");
            finite(field.as_str(), v)?;
            if !(0.0..=1e7).contains(&v) {
                return Err(SimError::Inconsistent {
                    field,
                    reason: format!("{v}; allowed [0, 1e7]"),
                });
            }
        }
        Ok(())
    }

    /// `(ε̂, [Δu_x, Δu_y])` of one sample (see the module docs).
    #[inline]
    pub fn correction(
        &self,
        d: &ContourPoint,
        measured: [f64; 2],
        velocity: [f64; 2],
    ) -> (f64, [f64; 2]) {
        let speed = d.x.v_d.hypot(d.y.v_d);
        if speed.is_nan() || speed <= 0.0 {
            return (0.0, [0.0; 2]);
        }
        let n = [d.y.v_d / speed, -d.x.v_d / speed];
        let eps = n[0] * (measured[0] - d.x.y_d) + n[1] * (measured[1] - d.y.y_d);
        let deps = n[0] * (velocity[0] - d.x.v_d) + n[1] * (velocity[1] - d.y.v_d);
        let u = -(self.kp * eps + self.kd * deps);
        if !u.is_finite() {
            // A dropped reading (NaN): no correction this sample; the axes' PDs hold.
            return (eps, [0.0; 2]);
        }
        (eps, [u * n[0], u * n[1]])
    }
}
