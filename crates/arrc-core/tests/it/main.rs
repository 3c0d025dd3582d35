//! Integration tests of `arrc-core`, one binary with one module per area (nalgebra's layout):
//! projection, bases, closed loops of system (1), DTRC, robustness to bad measurements,
//! f32 against f64, parameter validation and the ARRC memory.
//!
//! Run `cargo test -p arrc-core -- --nocapture` to read the measured numbers the tests print.

// Tests fail by panicking; `unwrap`/`expect` on a constructor is the clearest way to say so.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod basis;
mod closed_loop_first_order;
mod dtrc;
mod f32_vs_f64;
mod faults;
mod hostile;
mod memory;
mod projection;
mod qfilter;
mod robustness;
#[cfg(feature = "serde")]
mod serde_params;
mod sim;
mod validation;
