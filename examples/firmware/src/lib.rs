//! Support code of the arrc firmware images (`src/bin/*.rs`) for a Cortex-M4F
//! (`thumbv7em-none-eabihf`): the controller configuration shared with the host test
//! ([`config`]), the FPU check and the panic handler.
#![no_std]

pub mod config;

/// Address of the Coprocessor Access Control Register (ARMv7-M SCB).
const CPACR: usize = 0xE000_ED88;

/// CP10 and CP11 (the FPU) set to full access in CPACR.
const CPACR_FPU_FULL: u32 = 0b1111 << 20;

/// The CPACR value. cortex-m-rt's reset handler sets CP10/CP11 to full access on an `eabihf`
/// target before `main`; with them cleared the first floating-point instruction would raise a
/// NOCP UsageFault (QEMU models this), so a run that prints results also proves the FPU is on.
pub fn cpacr() -> u32 {
    // SAFETY: CPACR is an always-present, 4-byte aligned System Control Block register of
    // ARMv7-M; reading it has no side effect.
    unsafe { core::ptr::read_volatile(CPACR as *const u32) }
}

/// `true` when CPACR gives full access to CP10 and CP11.
pub fn fpu_enabled() -> bool {
    cpacr() & CPACR_FPU_FULL == CPACR_FPU_FULL
}

/// Halts: interrupts off, then sleep forever. The controllers' `step` never panics; this is only
/// the required handler of a `no_std` image.
#[panic_handler]
fn panic(_: &core::panic::PanicInfo<'_>) -> ! {
    cortex_m::interrupt::disable();
    loop {
        cortex_m::asm::wfi();
    }
}
