//! Sweep spec: `SweepSpec::from_toml_str` and `Sweep::from_spec` on any text.
//!
//! Property: no panic; an error is one bounded line; an accepted sweep has 1..=MAX_RUNS runs
//! and a point (one value per key, a seed of its seeds) for every run, none past the end.
//! (`props::sweep_spec`)
#![no_main]

#[allow(dead_code)]
#[path = "../props.rs"]
mod props;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    props::sweep_spec(&String::from_utf8_lossy(data));
});
