//! Scenario loader, `--set KEY=VALUE` through `apply_override`.
//!
//! Input: byte 0 picks the preset, byte 1 the controller, the rest is up to 8 `KEY=VALUE` lines
//! (the value read as the CLI reads it: a TOML value, else a string).
//! Property: `apply_override` does not panic; an error is one line of at most 1200 bytes and
//! leaves the scenario unchanged; after every accepted override the scenario validates.
//! (`props::scenario_set`)
#![no_main]

#[allow(dead_code)]
#[path = "../props.rs"]
mod props;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    if let [p, c, rest @ ..] = data {
        props::scenario_set(usize::from(*p), usize::from(*c), &String::from_utf8_lossy(rest));
    }
});
