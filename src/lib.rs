//! # arrc
//!
//! Umbrella crate of the arrc workspace: re-exports [`core`] (the `no_std` controllers) and hosts
//! the workspace's integration tests (`tests/`) and benchmarks (`benches/`).

pub use arrc_core as core;
