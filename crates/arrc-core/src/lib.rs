//! # arrc-core
//!
//! The controllers of Xu & Yao, *On the design of adaptive robust repetitive controllers*, as
//! `no_std`, heap-free, panic-free sampled-data controllers generic over `f32`/`f64`. Equation
//! numbers in the docs are the paper's.
//!
//! | controller | paper | adapts | memory |
//! |---|---|---|---|
//! | [`Arc`] (motor), [`FirstOrderArc`] | (33)-(40), (48)-(51) | amplitudes θ̂ of N basis functions | O(N), in the type |
//! | [`Arrc`] (motor), [`FirstOrderArrc`] | (5)-(9), (52) | φ̂_d at every learning instant of a period | O(L), caller's storage |
//! | [`DtrcLoop`] = [`Dtrc`] + [`Baseline`] | (53) | nothing (internal model q⁻ᴺ) | O(N), caller's storage |
//!
//! Shared pieces: the discontinuous [`projection`] (6)/(40), the [`basis`] functions (33)/(35),
//! the [`robust`] feedback (12)-(14)/(49), and the gain conditions (50) of the motor law against
//! the bounds (47) in [`design`] ([`require_gains`]: a start-up check for firmware). Every
//! controller is built from a parameter struct whose `Default` is the paper's values, validated once by `new` (a typed [`ParamError`] names the bad
//! parameter), and stepped once per sample with the newest measurement. `step` never allocates or
//! panics; a non-finite input never reaches an estimate or the memory (the sample is held:
//! `u = 0`, [`Status::HeldNonFinite`]).
//!
//! Beyond the paper (off by default, so the defaults are its laws bit for bit): every
//! controller takes an output limit `u_max` (`|u|` clamped, [`Status::Saturated`]), and the
//! learning controllers a guard (`outlier_ratio`, on with ratio 4 once `u_max` is set) that
//! keeps a one-off outlier, a dropout and the transients they cause out of the repetitive
//! memory: see [`ArrcParams::outlier_ratio`].
//!
//! ## One ARC loop
//!
//! The motor ARC of (51) tracking `y_d = 0.05 (1 − cos 2πt)` on the plant
//! `M ÿ = u − B ẏ − A_f sgn(ẏ)` (M = 0.025, B = 0.1, A_f = 0.1), integrated by explicit Euler
//! here for brevity:
//!
//! ```
//! use arrc_core::{basis::motor_regressor, Arc, ArcParams, MotorInput, Status};
//! use core::f64::consts::PI;
//!
//! let params = ArcParams::<f64, 4>::default(); // (51), 10 kHz
//! let mut arc = Arc::new(params, motor_regressor(2.0 * PI)).unwrap();
//! let (m, b, ts) = (0.025, 0.1, 1e-4);
//! let (mut y, mut v) = (0.0_f64, 0.0_f64);
//! let mut worst_last_period = 0.0_f64;
//! for k in 0..30_000 {
//!     let t = k as f64 * ts;
//!     let w = 2.0 * PI;
//!     let (y_d, v_d, a_d) = (0.05 * (1.0 - (w * t).cos()), 0.05 * w * (w * t).sin(), 0.05 * w * w * (w * t).cos());
//!     let out = arc.step(&MotorInput { t, y, v, y_d, v_d, a_d });
//!     assert_eq!(out.status, Status::Ok);
//!     assert!((out.u - (out.u_a + out.u_s1 + out.u_s2)).abs() <= 1e-12 * out.u.abs().max(1.0));
//!     if k >= 20_000 {
//!         worst_last_period = worst_last_period.max((y - y_d).abs());
//!     }
//!     // plant, 10 Euler sub-steps per sample
//!     for _ in 0..10 {
//!         let acc = (out.u - b * v - 0.1 * (v / 1e-4).tanh()) / m;
//!         y += v * ts / 10.0;
//!         v += acc * ts / 10.0;
//!     }
//! }
//! // The estimates never leave their bounds, and the error is small after adaptation.
//! let p = arc.params();
//! for i in 0..4 {
//!     assert!(arc.theta_hat()[i] >= p.theta_min[i] && arc.theta_hat()[i] <= p.theta_max[i]);
//! }
//! assert!(worst_last_period < 2e-6, "final error {worst_last_period}");
//! ```
//!
//! ## Features
//!
//! - `std` (off by default): conveniences for host builds only; nothing in `step` uses it.
//! - `serde` (off by default): `Serialize`/`Deserialize` for every parameter struct
//!   ([`ArcParams`], [`FirstOrderArcParams`], [`ArrcParams`], [`FirstOrderArrcParams`],
//!   [`DtrcParams`], [`BaselineParams`]) and the motor basis settings
//!   ([`basis::MotorBasisParams`]), still `no_std` and heap-free. Missing fields take the
//!   `Default` (the paper's values), unknown fields are refused, vectors are flat lists of `N`
//!   numbers, and the sample period `ts` is not serialized (it belongs to the loop).
#![cfg_attr(not(any(test, feature = "std")), no_std)]
#![deny(missing_docs)]

pub mod basis;
pub mod controller;
pub mod design;
mod error;
pub mod memory;
pub mod projection;
mod real;
pub mod robust;
#[cfg(feature = "serde")]
mod serde_vec;
pub mod state;

pub use controller::*;
pub use design::{check_gains, require_gains, Gammas, Margins, MotorGains};
pub use error::{ranges, ParamError};
pub use memory::{memory_len, PeriodMemory, QTaps};
pub use real::{c, finite, plausible, Real, SignFn, MAX_SIGNAL};
pub use state::{State, StateVisitor};
