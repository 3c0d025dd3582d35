//! External disturbances d(x, t) of (1) and (43), in volts (the motor) or in the units of ẋ (the
//! first-order system).
//!
//! A [`DisturbanceSet`] sums any list of [`Disturbance`]s. It is evaluated **once per sample**, at
//! the sample's start time, and the value is held constant across the plant's RK4 sub-steps (a
//! zero-order hold like the actuator's). This keeps band-limited noise a sampled process with a
//! well-defined discrete filter, makes a step land exactly on a sample, and for the sine costs at
//! most one sample of phase (1e-4 s against the 0.01 s period of the paper's 100 Hz disturbance).

use serde::{Deserialize, Serialize};

use crate::error::{finite, non_negative, positive, Result};
use crate::world::gaussian::{Gaussian, DISTURBANCE_STREAM};

/// One disturbance source; TOML `kind = "sine" | "step" | "noise"`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum Disturbance {
    /// `amplitude · sin(2π · frequency_hz · t + phase)`.
    Sine {
        /// Amplitude.
        amplitude: f64,
        /// Frequency, Hz.
        frequency_hz: f64,
        /// Phase, rad (default 0).
        #[serde(default)]
        phase: f64,
    },
    /// `amplitude` for t ≥ `time`, 0 before.
    Step {
        /// Height of the step.
        amplitude: f64,
        /// Time of the step, s.
        time: f64,
    },
    /// Band-limited Gaussian noise: white noise through a first-order low-pass, discretised
    /// exactly as `n_k = a n_{k−1} + √(1 − a²) std w_k`, `a = exp(−2π cutoff_hz Ts)`, started in
    /// its stationary distribution, so `std` is the standard deviation of the output at every
    /// sample. Seeded by the scenario's seed and ChaCha stream `1000 + seed_offset`.
    Noise {
        /// Standard deviation of the output.
        std: f64,
        /// Cut-off frequency of the low-pass, Hz.
        cutoff_hz: f64,
        /// Offset of this source's random stream (default 0); give two noise sources different
        /// offsets to make them independent.
        #[serde(default)]
        seed_offset: u64,
    },
}

impl Disturbance {
    /// The kinds accepted in TOML.
    pub const KINDS: [&'static str; 3] = ["sine", "step", "noise"];

    /// Checks the parameters; `prefix` is this source's path in the scenario
    /// (`disturbances[0]`).
    pub fn validate(&self, prefix: &str) -> Result<()> {
        match *self {
            Disturbance::Sine {
                amplitude,
                frequency_hz,
                phase,
            } => {
                finite(format!("{prefix}.amplitude"), amplitude)?;
                non_negative(format!("{prefix}.frequency_hz"), frequency_hz)?;
                finite(format!("{prefix}.phase"), phase)
            }
            Disturbance::Step { amplitude, time } => {
                finite(format!("{prefix}.amplitude"), amplitude)?;
                finite(format!("{prefix}.time"), time)
            }
            Disturbance::Noise { std, cutoff_hz, .. } => {
                non_negative(format!("{prefix}.std"), std)?;
                positive(format!("{prefix}.cutoff_hz"), cutoff_hz)
            }
        }
    }
}

/// Per-source evaluation state.
#[derive(Debug, Clone)]
enum Source {
    Sine {
        amplitude: f64,
        omega: f64,
        phase: f64,
    },
    Step {
        amplitude: f64,
        time: f64,
    },
    Noise {
        std: f64,
        a: f64,
        b: f64,
        state: Option<f64>,
        /// Boxed (allocated once at construction) to keep the enum small.
        gaussian: Box<Gaussian>,
        seed: u64,
        stream: u64,
    },
}

/// The sum of a list of disturbances, evaluated once per sample (see the module docs).
#[derive(Debug, Clone)]
pub struct DisturbanceSet {
    sources: Vec<Source>,
}

impl DisturbanceSet {
    /// Builds the set for sample time `ts` (s) and the scenario's `seed`, after validating each
    /// source (errors name `disturbances[i].field`).
    pub fn new(disturbances: &[Disturbance], ts: f64, seed: u64) -> Result<Self> {
        positive("sample time (1 / sample_rate_hz)", ts)?;
        let mut sources = Vec::with_capacity(disturbances.len());
        for (i, d) in disturbances.iter().enumerate() {
            d.validate(&format!("disturbances[{i}]"))?;
            sources.push(match *d {
                Disturbance::Sine {
                    amplitude,
                    frequency_hz,
                    phase,
                } => Source::Sine {
                    amplitude,
                    omega: 2.0 * std::f64::consts::PI * frequency_hz,
                    phase,
                },
                Disturbance::Step { amplitude, time } => Source::Step { amplitude, time },
                Disturbance::Noise {
                    std,
                    cutoff_hz,
                    seed_offset,
                } => {
                    let a = (-2.0 * std::f64::consts::PI * cutoff_hz * ts).exp();
                    let stream = DISTURBANCE_STREAM.wrapping_add(seed_offset);
                    Source::Noise {
                        std,
                        a,
                        b: (1.0 - a * a).sqrt(),
                        state: None,
                        gaussian: Box::new(Gaussian::new(seed, stream)),
                        seed,
                        stream,
                    }
                }
            });
        }
        Ok(Self { sources })
    }

    /// A set with no source (d = 0).
    pub fn none() -> Self {
        Self {
            sources: Vec::new(),
        }
    }

    /// True when the set has no source.
    pub fn is_empty(&self) -> bool {
        self.sources.is_empty()
    }

    /// Restarts the noise sources from their seeds.
    pub fn reset(&mut self) {
        for s in &mut self.sources {
            if let Source::Noise {
                state,
                gaussian,
                seed,
                stream,
                ..
            } = s
            {
                *state = None;
                **gaussian = Gaussian::new(*seed, *stream);
            }
        }
    }

    /// The summed disturbance at sample time `t` (s). Call exactly once per sample, in order:
    /// each call advances the noise sources by one sample.
    pub fn value(&mut self, t: f64) -> f64 {
        let mut d = 0.0;
        for s in &mut self.sources {
            d += match s {
                Source::Sine {
                    amplitude,
                    omega,
                    phase,
                } => *amplitude * (*omega * t + *phase).sin(),
                Source::Step { amplitude, time } => {
                    if t >= *time {
                        *amplitude
                    } else {
                        0.0
                    }
                }
                Source::Noise {
                    std,
                    a,
                    b,
                    state,
                    gaussian,
                    ..
                } => {
                    let w = gaussian.sample();
                    let next = match *state {
                        None => *std * w,
                        Some(prev) => *a * prev + *b * *std * w,
                    };
                    *state = Some(next);
                    next
                }
            };
        }
        d
    }
}
