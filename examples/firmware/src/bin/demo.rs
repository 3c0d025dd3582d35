//! The firmware a user of arrc-core writes: a 10 kHz SysTick handler reads each axis, steps its
//! controller and writes `u`. ARC (51) and ARRC (52) track `y_d = 0.05 (1 − cos 2πt)` m, DTRC
//! (53) regulates `y_d = 0` against a 100 Hz disturbance. Every controller is a cargo feature
//! (`arc`, `arrc`, `dtrc`, all on by default), so that the image can be sized with and without
//! each.
//!
//! There is no motor on an emulated board: each axis is a [`SimAxis`], a linear-motor model
//! `M ÿ = u − B ẏ − A_f tanh(ẏ / 1 mm/s) + d` behind a 1 µm encoder, integrated in the handler.
//! On a real board [`SimAxis`] is replaced by the encoder timer and the DAC/PWM (README.md).
//!
//! After [`RUN_TICKS`] samples `main` prints each axis's largest |e| over the last period and
//! exits QEMU.
#![no_std]
#![no_main]

use core::cell::RefCell;

use arrc_core::MotorInput;
use arrc_firmware::config::{self, TS};
use cortex_m::interrupt::Mutex;
use cortex_m::peripheral::syst::SystClkSource;
use cortex_m_rt::{entry, exception};
use cortex_m_semihosting::{debug, hprintln};
use nalgebra::ComplexField;

/// Core clock of the board: 25 MHz on mps2-an386 (168 MHz on an STM32F407).
const SYSCLK_HZ: u32 = 25_000_000;

/// Samples to run before reporting: 2 s, two periods of the tracking task.
const RUN_TICKS: u32 = 20_000;

/// What the control loop needs from an axis: a position measurement and an actuator.
trait Axis {
    /// Measured position `y` (m) and its backward-difference velocity (m/s).
    fn read(&mut self) -> (f32, f32);
    /// Applies `u` (V) until the next sample, with the disturbance `d` (V) of the test bench.
    fn write(&mut self, u: f32, d: f32);
}

/// A simulated linear motor: M = 0.025 V s²/m, B = 0.1 V s/m, A_f = 0.1 V, 1 µm encoder,
/// 10 Euler sub-steps per sample.
struct SimAxis {
    x1: f32,
    x2: f32,
    y_prev: f32,
}

impl SimAxis {
    const fn new() -> Self {
        Self {
            x1: 0.0,
            x2: 0.0,
            y_prev: 0.0,
        }
    }
}

impl Axis for SimAxis {
    fn read(&mut self) -> (f32, f32) {
        let y = (self.x1 * 1e6) as i32 as f32 * 1e-6;
        let v = (y - self.y_prev) / TS;
        self.y_prev = y;
        (y, v)
    }

    fn write(&mut self, u: f32, d: f32) {
        const SUB: u32 = 10;
        let h = TS / SUB as f32;
        for _ in 0..SUB {
            let friction = 0.1 * (self.x2 / 1e-3).tanh();
            let acc = (u + d - 0.1 * self.x2 - friction) / 0.025;
            self.x1 += self.x2 * h;
            self.x2 += acc * h;
        }
    }
}

/// One axis, its task and the largest |e| over the current and the last period.
struct Loop<C> {
    controller: C,
    axis: SimAxis,
    /// Samples in one period of the task.
    period: usize,
    tracking: bool,
    worst: f32,
    worst_last_period: f32,
}

impl<C> Loop<C> {
    fn new(controller: C, period: usize, tracking: bool) -> Self {
        Self {
            controller,
            axis: SimAxis::new(),
            period,
            tracking,
            worst: 0.0,
            worst_last_period: 0.0,
        }
    }

    /// Sample `k`: the measurement and the reference at `t = (k mod period) Ts` (wrapped: the
    /// controllers take `t` as it is, and an absolute f32 `t` loses resolution as it grows),
    /// then `step` computes `u`, which goes to the axis.
    fn tick(&mut self, k: u32, step: impl FnOnce(&mut C, &MotorInput<f32>) -> f32) {
        let t = config::wrapped_time(k, self.period);
        let w = config::omega(self.period);
        let (y_d, v_d, a_d, d) = if self.tracking {
            let (s, c) = (w * t).sin_cos();
            (0.05 * (1.0 - c), 0.05 * w * s, 0.05 * w * w * c, 0.0)
        } else {
            (0.0, 0.0, 0.0, 0.2 * (w * t).sin())
        };
        let (y, v) = self.axis.read();
        let input = MotorInput {
            t,
            y,
            v,
            y_d,
            v_d,
            a_d,
        };
        let u = step(&mut self.controller, &input);
        self.worst = self.worst.max((self.axis.x1 - y_d).abs());
        if (k as usize + 1).is_multiple_of(self.period) {
            self.worst_last_period = self.worst;
            self.worst = 0.0;
        }
        self.axis.write(u, d);
    }
}

// Each controller is a cargo feature; without it its axis still runs (u = 0), so that the size
// difference of the image is the controller alone, not the bench around it.
#[cfg(feature = "arc")]
type ArcCtl = config::MotorArc;
#[cfg(not(feature = "arc"))]
type ArcCtl = ();
#[cfg(feature = "arrc")]
type ArrcCtl = arrc_core::Arrc<f32, &'static mut [f32; config::ARRC_TRACKING_SLOTS]>;
#[cfg(not(feature = "arrc"))]
type ArrcCtl = ();
#[cfg(feature = "dtrc")]
type DtrcCtl = arrc_core::DtrcLoop<f32, &'static mut [f32; config::REGULATION_PERIOD]>;
#[cfg(not(feature = "dtrc"))]
type DtrcCtl = ();

#[cfg(feature = "arc")]
fn arc() -> Option<ArcCtl> {
    config::arc(config::TRACKING_PERIOD).ok()
}
#[cfg(feature = "arrc")]
fn arrc() -> Option<ArrcCtl> {
    // The one-period memory: 2 500 f32 slots (10 kB) in a static buffer (.bss).
    let memory = cortex_m::singleton!(: [f32; config::ARRC_TRACKING_SLOTS] =
        [0.0; config::ARRC_TRACKING_SLOTS])?;
    config::arrc(memory).ok()
}
#[cfg(feature = "dtrc")]
fn dtrc() -> Option<DtrcCtl> {
    let memory = cortex_m::singleton!(: [f32; config::REGULATION_PERIOD] =
        [0.0; config::REGULATION_PERIOD])?;
    config::dtrc(memory).ok()
}
#[cfg(not(feature = "arc"))]
fn arc() -> Option<()> {
    Some(())
}
#[cfg(not(feature = "arrc"))]
fn arrc() -> Option<()> {
    Some(())
}
#[cfg(not(feature = "dtrc"))]
fn dtrc() -> Option<()> {
    Some(())
}

/// Everything the SysTick handler owns.
struct App {
    /// Sample index inside the tracking period, `< TRACKING_PERIOD` (a multiple of
    /// `REGULATION_PERIOD`, so it wraps every task's period at once): the integer phase
    /// counter from which each axis computes its wrapped `t`. It never overflows.
    k: u32,
    /// Samples since start (saturating), for the run length only.
    samples: u32,
    arc: Loop<ArcCtl>,
    arrc: Loop<ArrcCtl>,
    dtrc: Loop<DtrcCtl>,
}

impl App {
    /// Builds the enabled controllers; `None` if one refuses its parameters or a buffer is
    /// taken twice.
    fn new() -> Option<Self> {
        Some(Self {
            k: 0,
            samples: 0,
            arc: Loop::new(arc()?, config::TRACKING_PERIOD, true),
            arrc: Loop::new(arrc()?, config::TRACKING_PERIOD, true),
            dtrc: Loop::new(dtrc()?, config::REGULATION_PERIOD, false),
        })
    }

    /// One 10 kHz sample of every axis.
    fn tick(&mut self) {
        let k = self.k;
        #[cfg(feature = "arc")]
        self.arc.tick(k, |c, i| c.step(i).u);
        #[cfg(feature = "arrc")]
        self.arrc.tick(k, |c, i| c.step(i).u);
        #[cfg(feature = "dtrc")]
        self.dtrc.tick(k, |c, i| c.step(i).u);
        #[cfg(not(feature = "arc"))]
        self.arc.tick(k, |_, _| 0.0);
        #[cfg(not(feature = "arrc"))]
        self.arrc.tick(k, |_, _| 0.0);
        #[cfg(not(feature = "dtrc"))]
        self.dtrc.tick(k, |_, _| 0.0);
        self.k = if k as usize + 1 >= config::TRACKING_PERIOD {
            0
        } else {
            k + 1
        };
        self.samples = self.samples.saturating_add(1);
    }
}

static APP: Mutex<RefCell<Option<App>>> = Mutex::new(RefCell::new(None));

#[entry]
fn main() -> ! {
    let Some(mut core) = cortex_m::Peripherals::take() else {
        halt()
    };
    let Some(app) = App::new() else {
        hprintln!("a controller refused its parameters");
        halt()
    };
    cortex_m::interrupt::free(|cs| APP.borrow(cs).replace(Some(app)));
    hprintln!(
        "demo: fpu enabled={}, SysTick {} Hz",
        arrc_firmware::fpu_enabled(),
        config::SAMPLE_RATE_HZ
    );

    // The 10 kHz timer: SysTick from the core clock. On an STM32 a TIMx update interrupt at
    // 10 kHz (or the ADC/encoder sampling trigger) does the same.
    core.SYST.set_clock_source(SystClkSource::Core);
    core.SYST.set_reload(SYSCLK_HZ / config::SAMPLE_RATE_HZ - 1);
    core.SYST.clear_current();
    core.SYST.enable_interrupt();
    core.SYST.enable_counter();

    loop {
        cortex_m::asm::wfi();
        let done = cortex_m::interrupt::free(|cs| {
            APP.borrow(cs)
                .borrow()
                .as_ref()
                .is_some_and(|a| a.samples >= RUN_TICKS)
        });
        if done {
            break;
        }
    }
    core.SYST.disable_interrupt();
    core.SYST.disable_counter();
    cortex_m::interrupt::free(|cs| {
        if let Some(a) = APP.borrow(cs).borrow().as_ref() {
            hprintln!("samples {}", a.samples);
            hprintln!(
                "arc  (enabled={}) max |e| last period {:e} m",
                cfg!(feature = "arc"),
                a.arc.worst_last_period
            );
            hprintln!(
                "arrc (enabled={}) max |e| last period {:e} m",
                cfg!(feature = "arrc"),
                a.arrc.worst_last_period
            );
            hprintln!(
                "dtrc (enabled={}) max |e| last period {:e} m",
                cfg!(feature = "dtrc"),
                a.dtrc.worst_last_period
            );
        }
    });
    debug::exit(debug::EXIT_SUCCESS);
    halt()
}

#[exception]
fn SysTick() {
    cortex_m::interrupt::free(|cs| {
        if let Some(app) = APP.borrow(cs).borrow_mut().as_mut() {
            app.tick();
        }
    });
}

fn halt() -> ! {
    loop {
        cortex_m::asm::wfi();
    }
}
