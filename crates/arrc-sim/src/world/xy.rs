//! The geometry of the two-axis X-Y stage (docs/model.md § X-Y stage): the Y axis rides on the
//! X axis, each axis is a plant (43) with its own parameters and encoder, and the stage may have
//! the imperfections a ballbar (circular test, ISO 230-4) sees: an axis squareness error, a
//! gain (scale) mismatch between the axes' encoders, and an offset of the encoders' zero.
//!
//! The controllers close their loops on the axes' encoders: they make each axis's **reading**
//! follow its command. The tool's true position follows from the axes' true positions
//! `(q_x, q_y)` through [`XyGeometry::tool`]:
//!
//! ```text
//! p = (q_x + q_y sin α,  q_y cos α)          α: squareness error (Y leans towards +X)
//! reading_x = q_x − z_x,  reading_y = (1 + g) q_y − z_y
//! ```
//!
//! With `α = g = z = 0` the tool is at the axes' positions and each encoder reads its axis's
//! position unchanged (bit for bit: `q · 1.0 − 0.0 = q`).

use serde::{Deserialize, Serialize};

use crate::error::{finite, Result, SimError};

/// Largest squareness error accepted, rad (1 mrad is already a poor machine; 0.1 rad = 5.7°).
pub const MAX_SQUARENESS_RAD: f64 = 0.1;
/// Largest gain mismatch accepted (|g| ≤ 0.1: a 10 % scale error).
pub const MAX_GAIN_MISMATCH: f64 = 0.1;
/// Largest encoder zero offset accepted, m.
pub const MAX_ENCODER_ZERO_M: f64 = 0.1;

/// The stage's imperfections, `[geometry]` of an X-Y scenario (all 0 by default).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct XyGeometry {
    /// Squareness error α, rad: the Y axis's direction is `(sin α, cos α)` (|α| ≤ 0.1).
    pub squareness_rad: f64,
    /// Gain mismatch g: the Y encoder reads `(1 + g)` times the Y axis's travel (|g| ≤ 0.1).
    pub gain_mismatch: f64,
    /// Offset of the X encoder's zero `z_x`, m: it reads `q_x − z_x` (|z| ≤ 0.1 m).
    pub encoder_zero_x: f64,
    /// Offset of the Y encoder's zero `z_y`, m.
    pub encoder_zero_y: f64,
}

/// How an axis's encoder reads its true position: `scale · q − zero`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EncoderMap {
    /// Scale of the reading (1 + the gain mismatch).
    pub scale: f64,
    /// Offset subtracted from the scaled position (the encoder zero offset), m.
    pub zero: f64,
}

impl EncoderMap {
    /// The encoder of a single axis: it reads the position itself.
    pub const IDENTITY: EncoderMap = EncoderMap {
        scale: 1.0,
        zero: 0.0,
    };

    /// The reading of true position `q`, before quantisation and noise.
    #[inline]
    pub fn read(&self, q: f64) -> f64 {
        self.scale * q - self.zero
    }
}

impl XyGeometry {
    /// Checks every value (errors name `geometry.<field>` and the allowed range).
    pub fn validate(&self) -> Result<()> {
        let check = |field: &str, v: f64, max: f64| -> Result<()> {
            finite(format!("geometry.{field}"), v)?;
            if v.abs() > max {
                return Err(SimError::Inconsistent {
                    field: format!("geometry.{field}"),
                    reason: format!("{v} is out of range; allowed [-{max}, {max}]"),
                });
            }
            Ok(())
        };
        check("squareness_rad", self.squareness_rad, MAX_SQUARENESS_RAD)?;
        check("gain_mismatch", self.gain_mismatch, MAX_GAIN_MISMATCH)?;
        check("encoder_zero_x", self.encoder_zero_x, MAX_ENCODER_ZERO_M)?;
        check("encoder_zero_y", self.encoder_zero_y, MAX_ENCODER_ZERO_M)
    }

    /// The X encoder's map.
    pub fn encoder_x(&self) -> EncoderMap {
        EncoderMap {
            scale: 1.0,
            zero: self.encoder_zero_x,
        }
    }

    /// The Y encoder's map.
    pub fn encoder_y(&self) -> EncoderMap {
        EncoderMap {
            scale: 1.0 + self.gain_mismatch,
            zero: self.encoder_zero_y,
        }
    }

    /// The tool's true position from the axes' true positions (see the module docs).
    #[inline]
    pub fn tool(&self, q_x: f64, q_y: f64) -> [f64; 2] {
        if self.squareness_rad == 0.0 {
            return [q_x, q_y];
        }
        let (s, c) = self.squareness_rad.sin_cos();
        [q_x + q_y * s, q_y * c]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn identity_reads_the_position_bit_for_bit() {
        for q in [0.0, -0.0, 1e-9, -0.0123, 0.05, f64::MIN_POSITIVE] {
            assert_eq!(EncoderMap::IDENTITY.read(q).to_bits(), q.to_bits());
            assert_eq!(
                XyGeometry::default().encoder_y().read(q).to_bits(),
                q.to_bits()
            );
        }
        assert_eq!(XyGeometry::default().tool(0.1, -0.2), [0.1, -0.2]);
    }

    #[test]
    fn out_of_range_geometry_is_refused_by_name() {
        let g = XyGeometry {
            squareness_rad: 0.2,
            ..XyGeometry::default()
        };
        let e = g.validate().unwrap_err().to_string();
        assert!(e.contains("geometry.squareness_rad"), "{e}");
        let g = XyGeometry {
            encoder_zero_y: f64::NAN,
            ..XyGeometry::default()
        };
        assert!(g
            .validate()
            .unwrap_err()
            .to_string()
            .contains("encoder_zero_y"));
    }
}
