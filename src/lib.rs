//! # arrc
//!
//! Umbrella crate of the arrc workspace: re-exports [`core`] (the `no_std` controllers) and [`sim`] (the simulator) and hosts
//! the workspace's integration tests (`tests/`) and benchmarks (`benches/`).

pub use arrc_core as core;
pub use arrc_sim as sim;
