//! The sensors: a quantising position encoder and a backward-difference velocity estimate.
//!
//! Each sample, the true position x1 gets optional white Gaussian measurement noise, then the
//! encoder rounds it to the nearest count (`round(x/resolution)`, halves away from zero) and
//! reports `y = count · resolution`. The velocity is the average of the last `n` backward
//! differences of the quantised position, which telescopes to
//! `v_k = (y_k − y_{k−n}) / (n·Ts)` (the paper: "several" differences), plus optional white
//! velocity noise. During the first `n` samples the window is what is available:
//! `v_k = (y_k − y_0)/(k·Ts)`, and `v_0 = 0`.
//!
//! The noise is seeded ([`crate::Gaussian`], streams [`crate::POSITION_NOISE_STREAM`] and
//! [`crate::VELOCITY_NOISE_STREAM`]); the history is a ring buffer allocated once at construction,
//! so [`Sensors::measure`] allocates nothing.

use serde::{Deserialize, Serialize};

use crate::error::{positive, Result, SimError};
use crate::world::faults::ActiveFaults;
use crate::world::gaussian::{Gaussian, POSITION_NOISE_STREAM, VELOCITY_NOISE_STREAM};

/// Largest allowed velocity window.
pub const MAX_VELOCITY_WINDOW: u32 = 100_000;

/// Sensor parameters (defaults: docs/model.md § Sensors).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SensorParams {
    /// Encoder resolution, m per count (default 1e-6). 0 turns quantisation off.
    pub resolution: f64,
    /// Number n of backward differences averaged for the velocity, 1..=100 000 (default 4).
    pub velocity_window: u32,
    /// Standard deviation of white position noise added before quantisation, m (default 0).
    pub position_noise_std: f64,
    /// Standard deviation of white noise added to the velocity estimate, m/s (default 0).
    pub velocity_noise_std: f64,
}

impl Default for SensorParams {
    fn default() -> Self {
        Self {
            resolution: 1e-6,
            velocity_window: 4,
            position_noise_std: 0.0,
            velocity_noise_std: 0.0,
        }
    }
}

impl SensorParams {
    /// Checks every field; error field names are prefixed with `sensors.`.
    pub fn validate(&self) -> Result<()> {
        use crate::world::ranges::{check, Range};
        check(
            "sensors.resolution",
            self.resolution,
            Range::closed(0.0, 1e-2, "m (0: no quantisation)"),
        )?;
        if self.velocity_window == 0 || self.velocity_window > MAX_VELOCITY_WINDOW {
            return Err(SimError::InvalidParameter {
                field: "sensors.velocity_window".into(),
                value: f64::from(self.velocity_window),
                allowed: "an integer in 1..=100000",
            });
        }
        check(
            "sensors.position_noise_std",
            self.position_noise_std,
            Range::closed(0.0, 1e-2, "m"),
        )?;
        check(
            "sensors.velocity_noise_std",
            self.velocity_noise_std,
            Range::closed(0.0, 10.0, "m/s"),
        )?;
        Ok(())
    }
}

/// One sample of the measured outputs.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Measurement {
    /// Measured (noisy, quantised) position, m.
    pub y: f64,
    /// Estimated velocity, m/s.
    pub v: f64,
}

/// The encoder and velocity estimator with their history and noise generators.
#[derive(Debug, Clone)]
pub struct Sensors {
    params: SensorParams,
    ts: f64,
    seed: u64,
    /// Quantised positions in counts (or metres when resolution is 0), ring buffer of n + 1.
    history: Vec<f64>,
    /// Index of the newest entry.
    head: usize,
    /// Number of samples taken so far (saturates at the buffer length).
    filled: usize,
    /// 1 / (n Ts) for the full window.
    inv_window: f64,
    position_noise: Gaussian,
    velocity_noise: Gaussian,
    /// The frozen count of an active `sensor-stuck` fault.
    stuck: Option<f64>,
}

impl Sensors {
    /// Builds the sensors for sample time `ts` (s) and noise `seed`, after validation.
    pub fn new(params: SensorParams, ts: f64, seed: u64) -> Result<Self> {
        params.validate()?;
        positive("sample time (1 / sample_rate_hz)", ts)?;
        let len = params.velocity_window as usize + 1;
        Ok(Self {
            history: vec![0.0; len],
            head: 0,
            filled: 0,
            inv_window: 1.0 / (f64::from(params.velocity_window) * ts),
            position_noise: Gaussian::new(seed, POSITION_NOISE_STREAM),
            velocity_noise: Gaussian::new(seed, VELOCITY_NOISE_STREAM),
            params,
            ts,
            seed,
            stuck: None,
        })
    }

    /// The validated parameters.
    pub fn params(&self) -> &SensorParams {
        &self.params
    }

    /// Forgets the history and restarts the noise sequences from the seed.
    pub fn reset(&mut self) {
        self.head = 0;
        self.filled = 0;
        self.position_noise = Gaussian::new(self.seed, POSITION_NOISE_STREAM);
        self.velocity_noise = Gaussian::new(self.seed, VELOCITY_NOISE_STREAM);
        self.stuck = None;
    }

    /// The encoder's count for position `x`: `round(x / resolution)` (to nearest, halves away
    /// from zero); `x` itself when resolution is 0.
    #[inline]
    pub fn quantise_counts(&self, x: f64) -> f64 {
        if self.params.resolution > 0.0 {
            (x / self.params.resolution).round()
        } else {
            x
        }
    }

    /// Takes one sample of the true position `x1` (m); call once per sample period.
    pub fn measure(&mut self, x1: f64) -> Measurement {
        self.measure_faulty(x1, &ActiveFaults::default())
    }

    /// [`Sensors::measure`] with the reading faults of `faults` applied to the encoder's count
    /// before the velocity estimator (see [`crate::Fault`]): a stuck count repeats the one read
    /// when the fault began, a glitch adds `offset_m`, a dropout makes the count NaN (and so the
    /// velocity for the next `n` samples). The noise streams advance as without faults.
    pub fn measure_faulty(&mut self, x1: f64, faults: &ActiveFaults) -> Measurement {
        let noisy = if self.params.position_noise_std > 0.0 {
            x1 + self.params.position_noise_std * self.position_noise.sample()
        } else {
            x1
        };
        let mut counts = self.quantise_counts(noisy);
        let scale = if self.params.resolution > 0.0 {
            self.params.resolution
        } else {
            1.0
        };
        if faults.stuck {
            counts = *self.stuck.get_or_insert(counts);
        } else {
            self.stuck = None;
        }
        if faults.glitch {
            counts += faults.offset_m / scale;
        }
        if faults.dropout {
            counts = f64::NAN;
        }
        let len = self.history.len();
        self.head = if self.filled == 0 || self.head + 1 == len {
            0
        } else {
            self.head + 1
        };
        if let Some(slot) = self.history.get_mut(self.head) {
            *slot = counts;
        }
        self.filled = (self.filled + 1).min(len);
        // m = number of differences available, at most n.
        let m = self.filled - 1;
        let mut v = if m == 0 {
            0.0
        } else {
            let oldest = if self.head >= m {
                self.head - m
            } else {
                self.head + len - m
            };
            let old = self.history.get(oldest).copied().unwrap_or(counts);
            let inv_window = if m == len - 1 {
                self.inv_window
            } else {
                1.0 / (m as f64 * self.ts)
            };
            (counts - old) * scale * inv_window
        };
        if self.params.velocity_noise_std > 0.0 {
            v += self.params.velocity_noise_std * self.velocity_noise.sample();
        }
        Measurement {
            y: counts * scale,
            v,
        }
    }
}
