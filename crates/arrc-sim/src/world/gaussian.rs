//! Seeded, deterministic Gaussian noise for the sensor and disturbance models.
//!
//! A [`ChaCha8Rng`] (portable, platform-independent output) seeded with the scenario's seed, and a
//! separate ChaCha *stream* per noise source so that sources never share random numbers and adding
//! one source does not change the others. Normal variates come from the Box–Muller transform
//! (both values of each pair are used), so the sequence depends on nothing but (seed, stream).

use rand_chacha::rand_core::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// ChaCha stream of the sensors' position-measurement noise.
pub const POSITION_NOISE_STREAM: u64 = 1;

/// ChaCha stream of the sensors' velocity-measurement noise.
pub const VELOCITY_NOISE_STREAM: u64 = 2;

/// First ChaCha stream of the disturbance noise sources: source with `seed_offset = k` uses
/// stream `DISTURBANCE_STREAM + k`.
pub const DISTURBANCE_STREAM: u64 = 1000;

/// A seeded source of standard normal numbers N(0, 1).
#[derive(Debug, Clone)]
pub struct Gaussian {
    rng: ChaCha8Rng,
    spare: Option<f64>,
}

impl Gaussian {
    /// A generator for `(seed, stream)`; equal arguments give equal sequences.
    pub fn new(seed: u64, stream: u64) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(stream);
        Self { rng, spare: None }
    }

    /// A uniform number in [0, 1) with 53 random bits.
    #[inline]
    pub fn uniform(&mut self) -> f64 {
        (self.rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// The next standard normal number (Box–Muller).
    #[inline]
    pub fn sample(&mut self) -> f64 {
        if let Some(z) = self.spare.take() {
            return z;
        }
        // 1 − U lies in (0, 1], so the logarithm is finite.
        let u1 = 1.0 - self.uniform();
        let u2 = self.uniform();
        let r = (-2.0 * u1.ln()).sqrt();
        let (s, c) = (2.0 * std::f64::consts::PI * u2).sin_cos();
        self.spare = Some(r * s);
        r * c
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn moments_are_standard_normal() {
        let mut g = Gaussian::new(7, 3);
        let n = 200_000;
        let xs: Vec<f64> = (0..n).map(|_| g.sample()).collect();
        let mean = xs.iter().sum::<f64>() / n as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64;
        assert!(mean.abs() < 0.01, "{mean}");
        assert!((var - 1.0).abs() < 0.01, "{var}");
    }

    #[test]
    fn streams_differ_and_seeds_repeat() {
        let a: Vec<f64> = {
            let mut g = Gaussian::new(1, 1);
            (0..8).map(|_| g.sample()).collect()
        };
        let b: Vec<f64> = {
            let mut g = Gaussian::new(1, 1);
            (0..8).map(|_| g.sample()).collect()
        };
        let c: Vec<f64> = {
            let mut g = Gaussian::new(1, 2);
            (0..8).map(|_| g.sample()).collect()
        };
        assert_eq!(a, b);
        assert_ne!(a, c);
    }
}
