//! Sensor/plant profiles: the parts of the stage the paper does not give.
//!
//! The paper reports a final ARC tracking error of 6-7 µm (Fig 5) but gives no plant numbers, no
//! noise levels and no cogging amplitude. With SPEC §3's defaults and only the 1 µm encoder
//! quantisation (the **ideal** profile, what every preset uses), ARC's final tracking error on
//! the simulator is about 1.6 µm: the simulated stage is cleaner than the real one. The
//! **paper** profile adds the unmodelled parts a real iron-core linear-motor stage has, chosen so
//! that ARC's final tracking error lands in the paper's range without touching any controller
//! parameter of (51) or (52):
//!
//! | part | ideal | paper | why |
//! |---|---|---|---|
//! | cogging, 1st harmonic of the 60 mm pitch | 0.02 V | 0.1 V (≈ 9 N at 91 N/V) | a position-periodic force the one-harmonic basis of (51) cannot represent; the dominant residual of ARC |
//! | cogging, 2nd harmonic | 0.005 V | 0.02 V | ripple at half the pitch |
//! | position noise (before quantisation) | 0 | 1 µm std | encoder interpolation and mounting vibration |
//! | velocity-estimate noise | 0 | 1 mm/s std | what differences of a noisy encoder give beyond quantisation |
//!
//! Calibration (tracking scenario, ARC, seed 0, 5 s): cogging 0.1 V alone gives a final error of
//! 4.7 µm, with 1 µm position noise 5.1 µm; the profile above gives the number the README table
//! shows. The levels were picked by hand from a small sweep (`arrc-sim run --scenario tracking
//! --controller arc --set plant.cogging=[...] --set sensors.position_noise_std=...`), not fitted.

use serde::{Deserialize, Serialize};

use crate::plant::CoggingHarmonic;
use crate::scenario::Scenario;
use crate::system::System;

/// Which unmodelled parts a run has.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
#[value(rename_all = "lowercase")]
pub enum Profile {
    /// The preset as it is: SPEC §3's plant, 1 µm quantisation, no added noise.
    #[default]
    Ideal,
    /// The calibrated stage of the module docs.
    Paper,
}

impl Profile {
    /// Every profile, by name.
    pub const ALL: [Profile; 2] = [Profile::Ideal, Profile::Paper];

    /// The lowercase name.
    pub fn name(self) -> &'static str {
        match self {
            Profile::Ideal => "ideal",
            Profile::Paper => "paper",
        }
    }

    /// Parses `ideal` or `paper`.
    pub fn from_name(name: &str) -> Option<Profile> {
        Self::ALL.into_iter().find(|p| p.name() == name)
    }

    /// `scenario` with this profile's plant and sensor parts (motor scenarios only; the
    /// first-order system (1) has no encoder or cogging and is returned unchanged). Noise levels
    /// already higher in the scenario (the `noise` preset) are kept.
    pub fn apply(self, mut scenario: Scenario) -> Scenario {
        if self == Profile::Ideal || scenario.system != System::Motor {
            return scenario;
        }
        scenario.plant.cogging = vec![
            CoggingHarmonic {
                order: 1,
                amplitude: 0.1,
                phase: 0.0,
            },
            CoggingHarmonic {
                order: 2,
                amplitude: 0.02,
                phase: 0.0,
            },
        ];
        let s = &mut scenario.sensors;
        s.position_noise_std = s.position_noise_std.max(1e-6);
        s.velocity_noise_std = s.velocity_noise_std.max(1e-3);
        scenario
    }
}
