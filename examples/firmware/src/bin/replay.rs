//! Replays `data/trajectory.bin` (inputs recorded from the host simulator's closed loops) through
//! ARC, ARRC and DTRC in f32 and prints every output `u` as its bit pattern, with an FNV-1a
//! hash, over semihosting; then exits QEMU. `tests/firmware.rs` runs it and compares with the
//! same controllers on the host.
//!
//! Output lines:
//! `fpu cpacr=0x00f00000 enabled=true fpscr=0x00000000`, then per controller `begin <name> <samples>`,
//! `u <name> <first index> <hex bits> …` (16 values a line) and
//! `end <name> <samples> fnv1a=<hex> u0=<u[0]> ulast=<u[n-1]>`, and finally `done`.
#![no_std]
#![no_main]

use arrc_core::MotorInput;
use arrc_firmware::config::{self, Which, RECORD_BYTES};
use cortex_m_rt::entry;
use cortex_m_semihosting::{debug, hprint, hprintln};

/// The recorded inputs (see `tests/firmware.rs`, `ARRC_REGEN=1`).
static TRAJECTORY: &[u8] = include_bytes!("../../data/trajectory.bin");

/// Values per `u` line.
const PER_LINE: usize = 16;

#[entry]
fn main() -> ! {
    // FPSCR: FZ (bit 24) = 0, denormals computed as IEEE-754 says, as on the host.
    hprintln!(
        "fpu cpacr={:#010x} enabled={} fpscr={:#010x}",
        arrc_firmware::cpacr(),
        arrc_firmware::fpu_enabled(),
        cortex_m::register::fpscr::read().bits()
    );
    let mut ok = true;

    ok &= match config::arc(Which::Arc.period()) {
        Ok(mut c) => replay(Which::Arc, |i| c.step(i).u),
        Err(_) => false,
    };

    // ARRC's one-period memory and DTRC's history live in static buffers (.bss).
    let arrc_memory = cortex_m::singleton!(: [f32; config::ARRC_REGULATION_SLOTS] =
        [0.0; config::ARRC_REGULATION_SLOTS]);
    ok &= match arrc_memory.map(config::arrc) {
        Some(Ok(mut c)) => replay(Which::Arrc, |i| c.step(i).u),
        _ => false,
    };

    let dtrc_memory = cortex_m::singleton!(: [f32; config::REGULATION_PERIOD] =
        [0.0; config::REGULATION_PERIOD]);
    ok &= match dtrc_memory.map(config::dtrc) {
        Some(Ok(mut c)) => replay(Which::Dtrc, |i| c.step(i).u),
        _ => false,
    };

    hprintln!("done ok={}", ok);
    debug::exit(if ok {
        debug::EXIT_SUCCESS
    } else {
        debug::EXIT_FAILURE
    });
    loop {
        cortex_m::asm::wfi();
    }
}

/// Steps one controller through its section of the trajectory and prints its outputs; `false`
/// if the section is missing.
fn replay(which: Which, mut step: impl FnMut(&MotorInput<f32>) -> f32) -> bool {
    let Some(body) = config::section(TRAJECTORY, which) else {
        hprintln!("error {} section missing", which.name());
        return false;
    };
    let n = body.len() / RECORD_BYTES;
    hprintln!("begin {} {}", which.name(), n);
    let (mut hash, mut first, mut last) = (config::FNV_OFFSET, 0.0_f32, 0.0_f32);
    for (k, record) in body.chunks_exact(RECORD_BYTES).enumerate() {
        let Some(input) = config::decode(record) else {
            return false;
        };
        let u = step(&input);
        hash = config::fnv1a(hash, u);
        if k == 0 {
            first = u;
        }
        last = u;
        if k % PER_LINE == 0 {
            hprint!("u {} {}", which.name(), k);
        }
        hprint!(" {:08x}", u.to_bits());
        if k % PER_LINE == PER_LINE - 1 || k + 1 == n {
            hprintln!();
        }
    }
    hprintln!(
        "end {} {} fnv1a={:08x} u0={:e} ulast={:e}",
        which.name(),
        n,
        hash,
        first,
        last
    );
    true
}
