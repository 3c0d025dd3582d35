//! Scenario loader, TOML text.
//!
//! Property: for any bytes (read as UTF-8, lossily), `Scenario::from_toml_str` does not panic;
//! an error is a typed `SimError` with a one-line message of at most 1200 bytes; an accepted
//! scenario validates and its own TOML reads back to an equal scenario. (`props::scenario_toml`)
#![no_main]

#[allow(dead_code)]
#[path = "../props.rs"]
mod props;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    props::scenario_toml(&String::from_utf8_lossy(data));
});
