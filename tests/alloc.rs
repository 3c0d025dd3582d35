//! Zero heap allocations per sample: every controller's `step` over 10⁵ samples, and the
//! simulator's inner loop without logging.
//!
//! The counting global allocator is `allocation-counter`'s (this binary links it; the workspace
//! forbids `unsafe_code`, which a hand-written `GlobalAlloc` would need). Its counts are per
//! thread, so the other tests of this binary running in parallel do not pollute a measurement.
//! Every controller and its storage are built before the measured region; only the steps are
//! inside it.

use std::hint::black_box;

use allocation_counter::{measure, AllocationInfo};
use arrc::core::MotorInput;
use arrc::sim::{
    loop_info, run, ControllerKind, ControllerSettings, Hooks, RunOptions, Scenario, System,
};

#[path = "../benches/common/mod.rs"]
mod common;
use common::{arc_fourier, arc_motor, arrc, dtrc, motor_inputs, INPUTS};

/// Samples per controller (the 10⁵; about a second per controller in a debug build).
const STEPS: usize = 100_000;

fn assert_none(what: &str, info: AllocationInfo) {
    assert_eq!(
        (info.count_total, info.bytes_total),
        (0, 0),
        "{what}: {} allocations ({} bytes) in the measured steps",
        info.count_total,
        info.bytes_total
    );
}

/// Steps a motor controller `STEPS` times on the seeded inputs and checks nothing allocated.
macro_rules! check_motor {
    ($what:expr, $t:ty, $ctrl:expr) => {{
        let mut ctrl = $ctrl;
        let inputs = motor_inputs::<$t>(7);
        let info = measure(|| {
            for k in 0..STEPS {
                black_box(ctrl.step(black_box(&inputs[k & (INPUTS - 1)])));
            }
        });
        assert_none($what, info);
    }};
}

#[test]
fn the_counter_counts() {
    // Guard against a vacuous pass: the allocator must be the active global one.
    let info = measure(|| {
        black_box(vec![1.0_f64; 16]);
    });
    assert_eq!(
        info.count_total, 1,
        "allocation-counter is not the global allocator"
    );
}

#[test]
fn arc_steps_do_not_allocate() {
    check_motor!("ARC f32 N=4", f32, arc_motor::<f32>());
    check_motor!("ARC f64 N=4", f64, arc_motor::<f64>());
    check_motor!("ARC f32 N=21", f32, arc_fourier::<f32, 21>());
    check_motor!("ARC f64 N=21", f64, arc_fourier::<f64, 21>());
    check_motor!("ARC f32 N=41", f32, arc_fourier::<f32, 41>());
    check_motor!("ARC f64 N=41", f64, arc_fourier::<f64, 41>());
}

#[test]
fn arrc_steps_do_not_allocate() {
    for len in [2_500, 10_000, 100_000] {
        check_motor!(&format!("ARRC f32 L={len}"), f32, arrc::<f32>(len));
        check_motor!(&format!("ARRC f64 L={len}"), f64, arrc::<f64>(len));
    }
}

#[test]
fn dtrc_steps_do_not_allocate() {
    for n in [100, 1_000] {
        check_motor!(&format!("DTRC f32 N={n}"), f32, dtrc::<f32>(n));
        check_motor!(&format!("DTRC f64 N={n}"), f64, dtrc::<f64>(n));
    }
}

fn preset(name: &str) -> Scenario {
    match Scenario::preset(name) {
        Ok(s) => s,
        Err(e) => panic!("preset {name}: {e}"),
    }
}

#[test]
fn simulator_controllers_do_not_allocate() {
    // The simulator's own wrappers (f64, heap memories sized at build time), including the
    // baseline PID and the first-order forms of ARC (every harmonic count) and ARRC.
    let scenario = preset("tracking");
    let info = loop_info(&scenario);
    let inputs = motor_inputs::<f64>(11);
    for kind in ControllerKind::ALL {
        let built = ControllerSettings::defaults(kind, System::Motor).and_then(|s| s.build(&info));
        let mut ctrl = match built {
            Ok(c) => c,
            Err(e) => panic!("{kind}: {e}"),
        };
        let mut out = vec![0.0_f64; ctrl.width()];
        let counted = measure(|| {
            for k in 0..STEPS {
                black_box(ctrl.step(black_box(&inputs[k & (INPUTS - 1)]), &mut out));
            }
        });
        assert_none(&format!("sim motor {kind}"), counted);
    }
    let first_order = preset("first-order");
    let info = loop_info(&first_order);
    let cases = [(ControllerKind::Arrc, 0)]
        .into_iter()
        .chain([1, 3, 5, 10, 20].map(|m| (ControllerKind::Arc, m)));
    for (kind, harmonics) in cases {
        let mut table = toml::Table::new();
        if harmonics > 0 {
            table.insert("harmonics".into(), toml::Value::Integer(harmonics));
        }
        let built =
            ControllerSettings::read(kind, System::FirstOrder, table).and_then(|s| s.build(&info));
        let mut ctrl = match built {
            Ok(c) => c,
            Err(e) => panic!("first-order {kind}: {e}"),
        };
        let mut out = vec![0.0_f64; ctrl.width()];
        let counted = measure(|| {
            for k in 0..STEPS {
                let t = (k as f64 * 1e-4) % 1.0;
                let x_d = (2.0 * std::f64::consts::PI * t).sin();
                let input = MotorInput {
                    t,
                    y: x_d + 1e-3 * ((k % 7) as f64 - 3.0),
                    v: 0.0,
                    y_d: x_d,
                    v_d: 2.0 * std::f64::consts::PI * (2.0 * std::f64::consts::PI * t).cos(),
                    a_d: 0.0,
                };
                black_box(ctrl.step(black_box(&input), &mut out));
            }
        });
        assert_none(&format!("sim first-order {kind} m={harmonics}"), counted);
    }
}

#[test]
fn simulator_inner_loop_does_not_allocate() {
    // `run` allocates its trace (sized for the whole run), the controller's memory and the
    // metrics once, before and after the loop; the loop itself allocates nothing, so the count
    // does not depend on the number of samples. Checked on every controller and on the presets
    // with noise (sensor Gaussians), a step and a sine disturbance.
    let cases = [
        ("tracking", ControllerKind::Arc),
        ("tracking", ControllerKind::Arrc),
        ("tracking", ControllerKind::Dtrc),
        ("tracking", ControllerKind::Pid),
        ("noise", ControllerKind::Arc),
        ("tracking-step", ControllerKind::Arrc),
        ("regulation", ControllerKind::Dtrc),
        ("first-order", ControllerKind::Arc),
        ("first-order", ControllerKind::Arrc),
    ];
    for (name, kind) in cases {
        let scenario = preset(name);
        let period = scenario.metrics_period();
        let count = |periods: f64| {
            let options = RunOptions {
                seed: None,
                duration_s: Some(periods * period),
            };
            measure(|| match run(&scenario, kind, &options, Hooks::default()) {
                Ok(r) => {
                    black_box(r);
                }
                Err(e) => panic!("{name} {kind}: {e}"),
            })
        };
        // 1 and 3 periods: the same allocations (the metrics' per-period list allocates once for
        // up to 4 periods), 2 × 10⁴ more samples of the loop on the tracking presets.
        let (short, long) = (count(1.0), count(3.0));
        assert_eq!(
            short.count_total, long.count_total,
            "{name} {kind}: {} allocations for 1 period, {} for 3: the loop allocates",
            short.count_total, long.count_total
        );
    }
}
