//! MCAP reader.
//!
//! Property: for any bytes written to a file, `arrc_sim::mcap_log::read_log` with the default
//! limits does not panic (nor abort on an allocation) and either decodes the log or returns a
//! typed `SimError` with a one-line message of at most 1200 bytes. (`props::mcap_read`)
#![no_main]

#[allow(dead_code)]
#[path = "../props.rs"]
mod props;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    props::mcap_read(data);
});
