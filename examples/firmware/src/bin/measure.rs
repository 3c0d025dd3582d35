//! Stack and instruction probes around single `step` calls (see `measure.sh` and README.md).
//!
//! For [`STEPS`] samples of each controller's recorded inputs (from sample [`SKIP`] on, past the
//! start-up transient) it
//! * paints [`PAINT`] bytes below the stack pointer with [`PATTERN`], calls `step` once through
//!   a function pointer and finds the lowest word that changed: the stack that one call used
//!   (its frames, those of everything it calls, and the call itself);
//! * brackets the call with `arrc_probe_<controller>()` and `arrc_probe_end()`, empty
//!   `#[no_mangle]` functions whose addresses `measure.sh` finds in QEMU's execution log
//!   (`-singlestep -d exec,nochain`: one log line per executed instruction) to count the
//!   instructions of each call.
//!
//! No interrupt is enabled, so nothing else touches the stack during a measurement.
#![no_std]
#![no_main]

use arrc_core::MotorInput;
use arrc_firmware::config::{self, Which, RECORD_BYTES};
use cortex_m_rt::entry;
use cortex_m_semihosting::{debug, hprintln};

static TRAJECTORY: &[u8] = include_bytes!("../../data/trajectory.bin");

/// Samples measured per controller (25 of them ARRC learning instants).
const STEPS: usize = 100;
/// First measured sample of each trajectory.
const SKIP: usize = 1_000;
/// Bytes painted below the stack pointer.
const PAINT: usize = 8 * 1024;
/// The paint.
const PATTERN: u32 = 0xA5C3_5A3C;

/// Marks the start of an ARC step in the execution log.
#[no_mangle]
#[inline(never)]
pub extern "C" fn arrc_probe_arc() {
    cortex_m::asm::nop();
}

/// Marks the start of an ARRC step in the execution log.
#[no_mangle]
#[inline(never)]
pub extern "C" fn arrc_probe_arrc() {
    cortex_m::asm::nop();
    cortex_m::asm::nop();
}

/// Marks the start of a DTRC step in the execution log.
#[no_mangle]
#[inline(never)]
pub extern "C" fn arrc_probe_dtrc() {
    cortex_m::asm::nop();
    cortex_m::asm::nop();
    cortex_m::asm::nop();
}

/// Marks the end of a step in the execution log.
#[no_mangle]
#[inline(never)]
pub extern "C" fn arrc_probe_end() {
    cortex_m::asm::nop();
    cortex_m::asm::nop();
    cortex_m::asm::nop();
    cortex_m::asm::nop();
}

/// Fills `[lo, hi)` (word aligned) with [`PATTERN`]. Inlined into [`measure`], whose frame is
/// already allocated, so that no call frame of its own lands in the painted region.
#[inline(always)]
fn paint(lo: usize, hi: usize) {
    let mut a = lo;
    while a < hi {
        // SAFETY: `[lo, hi)` is RAM below the live stack (the stack grows down from the top of
        // the 4 MiB RAM, statics are at its bottom), not used by any frame while painted.
        unsafe { core::ptr::write_volatile(a as *mut u32, PATTERN) };
        a += 4;
    }
}

/// The lowest address in `[lo, hi)` whose word is no longer [`PATTERN`] (`hi` if none).
fn lowest_dirty(lo: usize, hi: usize) -> usize {
    let mut a = lo;
    while a < hi {
        // SAFETY: as in `paint`; the region is only read.
        if unsafe { core::ptr::read_volatile(a as *const u32) } != PATTERN {
            return a;
        }
        a += 4;
    }
    hi
}

/// Measures `STEPS` calls of `step` on `which`'s inputs; prints the largest stack use.
fn measure<C>(
    which: Which,
    c: &mut C,
    probe: extern "C" fn(),
    step: fn(&mut C, &MotorInput<f32>) -> f32,
) {
    let Some(body) = config::section(TRAJECTORY, which) else {
        hprintln!("error {} section missing", which.name());
        return;
    };
    let (mut max_stack, mut min_stack, mut n) = (0usize, usize::MAX, 0usize);
    let mut sum = 0.0_f32;
    for record in body.chunks_exact(RECORD_BYTES).skip(SKIP).take(STEPS) {
        let Some(input) = config::decode(record) else {
            return;
        };
        let sp = cortex_m::register::msp::read() as usize & !3;
        let (lo, hi) = (sp - PAINT, sp);
        paint(lo, hi);
        probe();
        let u = step(c, &input);
        arrc_probe_end();
        let used = sp - lowest_dirty(lo, hi);
        max_stack = max_stack.max(used);
        min_stack = min_stack.min(used);
        sum += u;
        n += 1;
    }
    hprintln!(
        "stack {} steps={} max_bytes={} min_bytes={} (sum u {:e})",
        which.name(),
        n,
        max_stack,
        min_stack,
        sum
    );
}

#[inline(never)]
fn step_arc(c: &mut config::MotorArc, i: &MotorInput<f32>) -> f32 {
    c.step(i).u
}

#[inline(never)]
fn step_arrc(
    c: &mut arrc_core::Arrc<f32, &'static mut [f32; config::ARRC_REGULATION_SLOTS]>,
    i: &MotorInput<f32>,
) -> f32 {
    c.step(i).u
}

#[inline(never)]
fn step_dtrc(
    c: &mut arrc_core::DtrcLoop<f32, &'static mut [f32; config::REGULATION_PERIOD]>,
    i: &MotorInput<f32>,
) -> f32 {
    c.step(i).u
}

#[entry]
fn main() -> ! {
    hprintln!("measure: fpu enabled={}", arrc_firmware::fpu_enabled());
    if let Ok(mut c) = config::arc(Which::Arc.period()) {
        measure(Which::Arc, &mut c, arrc_probe_arc, step_arc);
    }
    let arrc_memory = cortex_m::singleton!(: [f32; config::ARRC_REGULATION_SLOTS] =
        [0.0; config::ARRC_REGULATION_SLOTS]);
    if let Some(Ok(mut c)) = arrc_memory.map(config::arrc) {
        measure(Which::Arrc, &mut c, arrc_probe_arrc, step_arrc);
    }
    let dtrc_memory = cortex_m::singleton!(: [f32; config::REGULATION_PERIOD] =
        [0.0; config::REGULATION_PERIOD]);
    if let Some(Ok(mut c)) = dtrc_memory.map(config::dtrc) {
        measure(Which::Dtrc, &mut c, arrc_probe_dtrc, step_dtrc);
    }
    hprintln!("done");
    debug::exit(debug::EXIT_SUCCESS);
    loop {
        cortex_m::asm::wfi();
    }
}
