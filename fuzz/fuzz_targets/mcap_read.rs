//! MCAP reader.
//!
//! Property: for any bytes, `arrc_mcap::read_log_bytes` with the default limits (reading the
//! input in place: no temporary file per input) does not panic (nor abort on an allocation)
//! and either decodes the log or returns a typed `arrc_mcap::Error` with a one-line message of
//! at most 1200 bytes. (`props::mcap_read`)
#![no_main]

#[allow(dead_code)]
#[path = "../props.rs"]
mod props;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    props::mcap_read(data);
});
