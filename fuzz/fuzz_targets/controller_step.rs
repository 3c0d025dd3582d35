//! Controller `step` on arbitrary inputs, f64 and f32.
//!
//! Input: 48 bytes per sample, six little-endian f64 (t, y, v, y_d, v_d, a_d; any bit pattern),
//! up to 512 samples; the same sequence is cast to f32 for the f32 controllers.
//! Property: ARC, ARRC, DTRC (with its PD) and first-order ARRC do not panic; a non-finite input
//! is held (`HeldNonFinite`, u = 0); an `Ok` output is finite; ARC's θ̂ and ARRC's φ̂ memory stay
//! finite and inside [min, max]; DTRC's memory stays finite; a calm sample afterwards is `Ok`.
//! (`props::controllers_f64`, `props::controllers_f32`)
#![no_main]

#[allow(dead_code)]
#[path = "../props.rs"]
mod props;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let seq = props::samples_from_bytes(data);
    props::controllers_f64(&seq);
    props::controllers_f32(&seq);
});
