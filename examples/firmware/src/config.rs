//! The controllers of the firmware and their parameters, in one place.
//!
//! This file is compiled twice: into the firmware (`arrc_firmware::config`) and, through
//! `#[path]`, into the host test `tests/firmware.rs`, so the f32 controllers on the target and on
//! the host are built by the same code. It uses only `arrc_core`.
//!
//! Parameters are the paper's defaults, written as `..Default::default()` so that fields added
//! to the parameter structs later keep their defaults here.

use arrc_core::basis::{motor_regressor, MotorRegressor};
use arrc_core::{
    Arc, ArcParams, Arrc, ArrcParams, BaselineParams, DtrcLoop, DtrcParams, MotorInput, ParamError,
};

/// Sample period `Ts` (s): the 10 kHz loop of the paper.
pub const TS: f32 = 1e-4;

/// Sample rate (Hz) of the periodic handler.
pub const SAMPLE_RATE_HZ: u32 = 10_000;

/// Samples in one period of the tracking task `y_d = 0.05 (1 − cos 2πt)` (T = 1 s).
pub const TRACKING_PERIOD: usize = 10_000;

/// Samples in one period of the regulation task (the 100 Hz disturbance, T = 10 ms): DTRC's N.
pub const REGULATION_PERIOD: usize = 100;

/// ARRC learns every `ARRC_DECIMATION`-th sample; equal to `ArrcParams::default().decimation`
/// of (52) (checked by [`arrc`]), kept as a constant so that static buffers can be sized by it.
pub const ARRC_DECIMATION: usize = 4;

/// Slots of ARRC's one-period memory for a period of `period_samples` samples. Every ARRC
/// buffer of the firmware and of the host test is sized here.
pub const fn arrc_memory_len(period_samples: usize) -> usize {
    period_samples / ARRC_DECIMATION
}

/// ARRC slots of the tracking task (the firmware's static buffer).
pub const ARRC_TRACKING_SLOTS: usize = arrc_memory_len(TRACKING_PERIOD);

/// ARRC slots of the regulation task (the replay).
pub const ARRC_REGULATION_SLOTS: usize = arrc_memory_len(REGULATION_PERIOD);

/// The motor ARC of (51).
pub type MotorArc = Arc<f32, MotorRegressor<f32>, 4>;

/// The motor ARC (51) with the regressor `[1, cos ωt, sin ωt, −tanh(ẏ_d / 1 mm/s)]`,
/// `ω = 2π / (period_samples · Ts)`.
pub fn arc(period_samples: usize) -> Result<MotorArc, ParamError> {
    let params = ArcParams::<f32, 4> {
        ts: TS,
        ..Default::default()
    };
    Arc::new(params, motor_regressor(omega(period_samples)))
}

/// The motor ARRC (52) on `storage` (length [`arrc_memory_len`] of the task's period).
pub fn arrc<S: AsRef<[f32]> + AsMut<[f32]>>(storage: S) -> Result<Arrc<f32, S>, ParamError> {
    let params = ArrcParams::<f32> {
        decimation: ARRC_DECIMATION,
        ..Default::default()
    };
    if ArrcParams::<f32>::default().decimation != ARRC_DECIMATION {
        return Err(ParamError::Invalid {
            name: "decimation",
            reason: "ARRC_DECIMATION no longer equals the default of (52)",
        });
    }
    Arrc::new(params, storage)
}

/// DTRC (53) on the matched baseline (the defaults), period = `storage` length.
pub fn dtrc<S: AsRef<[f32]> + AsMut<[f32]>>(storage: S) -> Result<DtrcLoop<f32, S>, ParamError> {
    let baseline = BaselineParams::<f32> {
        ts: TS,
        ..Default::default()
    };
    DtrcLoop::new(baseline, DtrcParams::default(), storage)
}

/// `2π / (period_samples · Ts)` in rad/s.
pub fn omega(period_samples: usize) -> f32 {
    core::f32::consts::TAU / (period_samples as f32 * TS)
}

/// Time inside the period for sample `k`: `(k mod period) · Ts`.
///
/// The controllers take `t` as it is and the ARC's Fourier terms evaluate `cos ωt`; in f32 an
/// absolute time loses resolution as it grows (at t = 1 h the f32 spacing is 0.24 ms, more than
/// two samples), so firmware keeps an integer sample counter and wraps it to the period.
pub fn wrapped_time(k: u32, period_samples: usize) -> f32 {
    let n = period_samples.max(1) as u32;
    (k % n) as f32 * TS
}

/// Which controller a record of the replay belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Which {
    /// ARC (51), tracking task.
    Arc,
    /// ARRC (52), regulation task.
    Arrc,
    /// DTRC (53), regulation task.
    Dtrc,
}

impl Which {
    /// Every controller, in file order.
    pub const ALL: [Which; 3] = [Which::Arc, Which::Arrc, Which::Dtrc];

    /// Lowercase name (printed by the replay).
    pub fn name(self) -> &'static str {
        match self {
            Which::Arc => "arc",
            Which::Arrc => "arrc",
            Which::Dtrc => "dtrc",
        }
    }

    /// Samples per period of the task this controller replays.
    pub fn period(self) -> usize {
        match self {
            Which::Arc => TRACKING_PERIOD,
            Which::Arrc | Which::Dtrc => REGULATION_PERIOD,
        }
    }
}

/// Bytes of one input record: `t, y, v, y_d, v_d, a_d` as little-endian f32.
pub const RECORD_BYTES: usize = 24;

/// Magic at the start of the trajectory file.
pub const MAGIC: &[u8; 8] = b"ARRCTRJ1";

/// Decodes one record (`None` if `bytes` is shorter than [`RECORD_BYTES`]).
pub fn decode(bytes: &[u8]) -> Option<MotorInput<f32>> {
    let f = |i: usize| -> Option<f32> {
        let b = bytes.get(4 * i..4 * i + 4)?;
        Some(f32::from_le_bytes(b.try_into().ok()?))
    };
    Some(MotorInput {
        t: f(0)?,
        y: f(1)?,
        v: f(2)?,
        y_d: f(3)?,
        v_d: f(4)?,
        a_d: f(5)?,
    })
}

/// The records of controller `which` in a trajectory file: `[MAGIC][u32 count]` then, for each
/// controller in [`Which::ALL`] order, `[u32 samples][samples × RECORD_BYTES]`.
pub fn section(file: &[u8], which: Which) -> Option<&[u8]> {
    let u32_at = |at: usize| -> Option<usize> {
        let b = file.get(at..at + 4)?;
        Some(u32::from_le_bytes(b.try_into().ok()?) as usize)
    };
    if file.get(..8)? != MAGIC || u32_at(8)? != Which::ALL.len() {
        return None;
    }
    let mut at = 12;
    for w in Which::ALL {
        let n = u32_at(at)?;
        let body = file.get(at + 4..at + 4 + n * RECORD_BYTES)?;
        if w == which {
            return Some(body);
        }
        at += 4 + n * RECORD_BYTES;
    }
    None
}

/// FNV-1a (32 bit) over the bit patterns of `u`, continuing from `hash` (start at
/// [`FNV_OFFSET`]).
pub fn fnv1a(hash: u32, u: f32) -> u32 {
    u.to_bits()
        .to_le_bytes()
        .iter()
        .fold(hash, |h, &b| (h ^ u32::from(b)).wrapping_mul(0x0100_0193))
}

/// FNV-1a offset basis.
pub const FNV_OFFSET: u32 = 0x811c_9dc5;

// The demo wraps one sample counter at the tracking period for every task.
const _: () = assert!(TRACKING_PERIOD % REGULATION_PERIOD == 0);
