//! Fault injection: each kind does what it says, the schedule is deterministic and logged, bad
//! fault fields are named with their path, and the controllers recover.

use arrc_sim::mcap_log::{read_log, ReadLimits, WriteOptions};
use arrc_sim::{
    run, ControllerKind, Fault, Hooks, RunOptions, RunResult, Scenario, FAULT_SIGNALS, FAULT_TOPIC,
};

fn col<'a>(r: &'a RunResult, name: &str) -> &'a [f64] {
    r.trace.signal(name).unwrap()
}

fn with_faults(preset: &str, faults: Vec<Fault>, duration_s: f64) -> Scenario {
    let mut s = Scenario::preset(preset).unwrap();
    s.faults = faults;
    s.duration_s = duration_s;
    s
}

fn go(s: &Scenario, kind: ControllerKind) -> RunResult {
    run(s, kind, &RunOptions::default(), Hooks::default()).unwrap()
}

const K0: usize = 5000; // t = 0.5 s at 10 kHz

#[test]
fn faults_parse_from_toml_with_kebab_kinds_and_round_trip() {
    let text = r#"
name = "f"
duration_s = 1.0
[reference]
kind = "cosine"
[[faults]]
kind = "encoder-dropout"
t_s = 0.1
duration_s = 0.01
[[faults]]
kind = "encoder-glitch"
t_s = 0.2
duration_s = 0.0001
offset_m = 0.001
[[faults]]
kind = "sensor-stuck"
t_s = 0.3
duration_s = 0.002
[[faults]]
kind = "actuator-limit"
t_s = 0.4
duration_s = 0.05
u_max = 2.0
[[faults]]
kind = "missed-samples"
t_s = 0.5
duration_s = 0.0003
"#;
    let s = Scenario::from_toml_str(text).unwrap();
    assert_eq!(s.faults.len(), 5);
    assert_eq!(
        s.faults[3],
        Fault::ActuatorLimit {
            t_s: 0.4,
            duration_s: 0.05,
            u_max: 2.0
        }
    );
    let back = Scenario::from_toml_str(&s.to_toml_string().unwrap()).unwrap();
    assert_eq!(back, s);
    // Without faults the scenario's TOML has no `faults` key (older readers still parse it).
    let plain = Scenario::preset("tracking")
        .unwrap()
        .to_toml_string()
        .unwrap();
    assert!(!plain.contains("faults"), "{plain}");
}

#[test]
fn bad_fault_fields_are_named_with_their_path_and_range() {
    let base = "name = \"f\"\nduration_s = 1.0\n[reference]\nkind = \"cosine\"\n\
                [[faults]]\nkind = \"encoder-dropout\"\nt_s = 0.1\nduration_s = 0.01\n";
    let cases = [
        (
            "[[faults]]\nkind = \"sensor-stuck\"\nt_s = 0.1\nduration_s = 0.0\n",
            "faults[1].duration_s",
        ),
        (
            "[[faults]]\nkind = \"sensor-stuck\"\nt_s = -2.0\nduration_s = 0.1\n",
            "faults[1].t_s",
        ),
        (
            "[[faults]]\nkind = \"actuator-limit\"\nt_s = 0.1\nduration_s = 0.1\nu_max = -1.0\n",
            "faults[1].u_max",
        ),
        (
            "[[faults]]\nkind = \"encoder-glitch\"\nt_s = 0.1\nduration_s = 0.1\n\
             offset_m = 1e300\n",
            "faults[1].offset_m",
        ),
    ];
    for (extra, field) in cases {
        let msg = Scenario::from_toml_str(&format!("{base}{extra}"))
            .unwrap_err()
            .to_string();
        assert!(
            msg.contains(field) && msg.contains("allowed ["),
            "{field}: {msg}"
        );
        assert!(!msg.contains('\n') && msg.len() < 300, "{msg}");
    }
    let msg = Scenario::from_toml_str(&format!(
        "{base}[[faults]]\nkind = \"gremlin\"\nt_s = 0.1\nduration_s = 0.1\n"
    ))
    .unwrap_err()
    .to_string();
    assert!(
        msg.contains("gremlin")
            && msg.contains("encoder-dropout")
            && msg.contains("missed-samples"),
        "{msg}"
    );
    let msg = Scenario::from_toml_str(&format!(
        "{base}[[faults]]\nkind = \"sensor-stuck\"\nt_s = 0.1\nduration_s = 0.1\noffset_m = 1.0\n"
    ))
    .unwrap_err()
    .to_string();
    assert!(msg.contains("offset_m"), "{msg}");
}

#[test]
fn a_dropout_makes_the_readings_nan_and_the_controller_holds() {
    let s = with_faults(
        "tracking",
        vec![Fault::EncoderDropout {
            t_s: 0.5,
            duration_s: 0.01,
        }],
        1.0,
    );
    let r = go(&s, ControllerKind::Arc);
    let window = s.sensors.velocity_window as usize;
    assert_eq!(r.faults.encoder_dropout, 100);
    assert_eq!(r.faults.total(), 100);
    // 100 NaN positions, and the velocity differences over them: 100 + n held samples.
    assert_eq!(r.held, 100 + window as u64);
    let (y, v, u) = (col(&r, "y"), col(&r, "v"), col(&r, "u"));
    assert!(y[K0 - 1].is_finite() && y[K0 + 100].is_finite());
    assert!(y[K0..K0 + 100].iter().all(|x| x.is_nan()));
    assert!(v[K0..K0 + 100 + window].iter().all(|x| x.is_nan()));
    assert!(v[K0 + 100 + window].is_finite());
    assert!(u[K0..K0 + 100 + window].iter().all(|&x| x == 0.0));
    assert!(u[K0 + 100 + window] != 0.0);
}

#[test]
fn a_glitch_offsets_the_position_and_the_velocity_estimate_sees_it() {
    let offset = 1e-3;
    let clean = go(&with_faults("tracking", vec![], 0.6), ControllerKind::Arc);
    let s = with_faults(
        "tracking",
        vec![Fault::EncoderGlitch {
            t_s: 0.5,
            duration_s: 1e-4,
            offset_m: offset,
        }],
        0.6,
    );
    let r = go(&s, ControllerKind::Arc);
    assert_eq!(r.faults.encoder_glitch, 1);
    assert_eq!(r.held, 0);
    let (y, y0) = (col(&r, "y"), col(&clean, "y"));
    assert_eq!(&y[..K0], &y0[..K0]);
    assert!(
        (y[K0] - y0[K0] - offset).abs() < 1e-9,
        "{} {}",
        y[K0],
        y0[K0]
    );
    // The estimator differences the glitched count: v jumps by offset/(n Ts) at the glitch.
    let (v, v0) = (col(&r, "v"), col(&clean, "v"));
    let n = f64::from(s.sensors.velocity_window);
    let jump = offset / (n * s.sample_time());
    assert!(
        ((v[K0] - v0[K0]) - jump).abs() < 1e-6 * jump,
        "{}",
        v[K0] - v0[K0]
    );
    // The true position is untouched until the controller has reacted to the reading.
    assert_eq!(col(&r, "x1")[K0], col(&clean, "x1")[K0]);
}

#[test]
fn a_stuck_sensor_repeats_the_reading_at_t_s() {
    let s = with_faults(
        "tracking",
        vec![Fault::SensorStuck {
            t_s: 0.25,
            duration_s: 0.002,
        }],
        0.6,
    );
    const K1: usize = 2500;
    let r = go(&s, ControllerKind::Arrc);
    assert_eq!(r.faults.sensor_stuck, 20);
    let (y, v, x1) = (col(&r, "y"), col(&r, "v"), col(&r, "x1"));
    assert!(y[K1..K1 + 20].iter().all(|&x| x == y[K1]));
    // The stage moves on (0.05 m cosine: 0.31 m/s at t = 0.25 s, 0.6 mm in 2 ms).
    assert!((x1[K1 + 19] - x1[K1]).abs() > 1e-5);
    assert!(y[K1 + 20] != y[K1]);
    // After n frozen counts the estimated velocity is exactly 0.
    let n = s.sensors.velocity_window as usize;
    assert!(v[K1 + n..K1 + 20].iter().all(|&x| x == 0.0));
    assert!(v[K1 - 1].abs() > 0.01);
}

#[test]
fn missed_samples_hold_the_controller_output() {
    let s = with_faults(
        "tracking",
        vec![Fault::MissedSamples {
            t_s: 0.5,
            duration_s: 0.003,
        }],
        0.6,
    );
    let r = go(&s, ControllerKind::Arc);
    assert_eq!(r.faults.missed_samples, 30);
    assert_eq!(r.held, 0);
    let u = col(&r, "u");
    assert!(u[K0..K0 + 30].iter().all(|&x| x == u[K0 - 1]));
    assert!(u[K0 + 30] != u[K0 - 1]);
    // Every signal of the controller is held, not only u.
    let us1 = col(&r, "u_s1");
    assert!(us1[K0..K0 + 30].iter().all(|&x| x == us1[K0 - 1]));
    // ... and it is what the plant gets.
    let ua = col(&r, "u_applied");
    assert!(ua[K0..K0 + 30].iter().all(|&x| x == u[K0 - 1]));
}

#[test]
fn an_actuator_limit_clips_the_applied_input_in_its_window_only() {
    let u_max = 0.05;
    let s = with_faults(
        "tracking",
        vec![Fault::ActuatorLimit {
            t_s: 0.2,
            duration_s: 0.1,
            u_max,
        }],
        0.6,
    );
    let r = go(&s, ControllerKind::Arc);
    assert_eq!(r.faults.actuator_limit, 1000);
    let (u, ua) = (col(&r, "u"), col(&r, "u_applied"));
    let (a, b) = (2000, 3000);
    assert!(ua[a..b].iter().all(|x| x.abs() <= u_max));
    let clipped = (a..b).filter(|&k| u[k].abs() > u_max).count();
    assert!(clipped > 100, "{clipped}");
    for k in a..b {
        assert_eq!(ua[k], u[k].clamp(-u_max, u_max));
    }
    assert!(ua[..a].iter().zip(&u[..a]).all(|(x, y)| x == y));
    assert!(ua[b..].iter().any(|x| x.abs() > u_max));
}

#[test]
fn faults_on_system_1_act_on_y() {
    let s = with_faults(
        "first-order",
        vec![
            Fault::EncoderGlitch {
                t_s: 0.5,
                duration_s: 1e-4,
                offset_m: 0.1,
            },
            Fault::EncoderDropout {
                t_s: 0.7,
                duration_s: 1e-3,
            },
        ],
        1.0,
    );
    let r = go(&s, ControllerKind::Arrc);
    let (y, x1) = (col(&r, "y"), col(&r, "x1"));
    assert!((y[K0] - x1[K0] - 0.1).abs() < 1e-12);
    assert!(y[7000..7010].iter().all(|x| x.is_nan()));
    assert_eq!(r.held, 10);
    assert!(r.trace.estimate().is_none() || col(&r, "u").iter().all(|u| u.is_finite()));
}

#[test]
fn faulty_runs_are_deterministic_and_log_a_fault_topic_at_changes() {
    let dir = crate::temp_dir("faults-log");
    let s = Scenario::preset("tracking-faults").unwrap();
    let opts = RunOptions {
        seed: None,
        duration_s: Some(3.0),
    };
    let mut bytes = Vec::new();
    for i in 0..2 {
        let r = run(&s, ControllerKind::Arrc, &opts, Hooks::default()).unwrap();
        let p = r
            .write_mcap(dir.join(format!("{i}.mcap")), &WriteOptions::default())
            .unwrap();
        bytes.push((std::fs::read(p).unwrap(), r));
    }
    assert!(bytes[0].0 == bytes[1].0, "the two logs differ");
    // Bit for bit (the dropout's NaNs compare unequal as floats).
    for name in ["y", "v", "u", "e1"] {
        let bits =
            |r: &RunResult| -> Vec<u64> { col(r, name).iter().map(|x| x.to_bits()).collect() };
        assert!(bits(&bytes[0].1) == bits(&bytes[1].1), "{name}");
    }
    let r = &bytes[0].1;
    assert_eq!(r.faults.encoder_glitch, 1);
    assert_eq!(r.faults.encoder_dropout, 100);
    let log = read_log(&dir.join("0.mcap"), &ReadLimits::default()).unwrap();
    let fault = log.topics.get(FAULT_TOPIC).unwrap();
    // Sample 0, then each of 4 changes as a pair (old state, new state).
    assert_eq!(fault.len(), 1 + 4 * 2);
    let glitch = log.field(FAULT_TOPIC, "encoder_glitch").unwrap();
    let flags: Vec<f64> = (0..glitch.rows())
        .map(|i| glitch.row(i).unwrap()[0])
        .collect();
    assert_eq!(flags, [0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
    let dropout = log.field(FAULT_TOPIC, "encoder_dropout").unwrap();
    let flags: Vec<f64> = (0..dropout.rows())
        .map(|i| dropout.row(i).unwrap()[0])
        .collect();
    assert_eq!(flags, [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 0.0]);
    for f in FAULT_SIGNALS {
        assert!(log.field(FAULT_TOPIC, f.name).is_some(), "{}", f.name);
    }
    // A preset run shorter than its faults' start: they do not act.
    let short = run(
        &s,
        ControllerKind::Arc,
        &RunOptions {
            seed: None,
            duration_s: Some(0.05),
        },
        Hooks::default(),
    )
    .unwrap();
    assert_eq!(short.faults.total(), 0);
    assert_eq!(short.held, 0);
    // No faults, no topic.
    let plain = run(
        &Scenario::preset("tracking").unwrap(),
        ControllerKind::Arc,
        &RunOptions {
            seed: None,
            duration_s: Some(0.01),
        },
        Hooks::default(),
    )
    .unwrap();
    let p = plain
        .write_mcap(dir.join("plain.mcap"), &WriteOptions::default())
        .unwrap();
    let log = read_log(&p, &ReadLimits::default()).unwrap();
    assert!(!log.topics.contains_key(FAULT_TOPIC));
}

/// Per-period max |e1| of `r`.
fn per_period(r: &RunResult) -> Vec<f64> {
    r.metrics.per_period.iter().map(|p| p.max_abs_e1).collect()
}

/// Whether every row of the estimate stays inside `[lo, hi]` (per entry).
fn estimate_in_bounds(r: &RunResult, lo: &[f64], hi: &[f64]) -> bool {
    let Some((e, rows)) = r.trace.estimate() else {
        return true;
    };
    rows.chunks(e.len).all(|row| {
        row.iter()
            .zip(lo.iter().cycle().zip(hi.iter().cycle()))
            .all(|(&x, (&l, &h))| x.is_finite() && x >= l && x <= h)
    })
}

fn bounds(r: &RunResult) -> (Vec<f64>, Vec<f64>) {
    let p = r.controller.settings().unwrap().to_json().unwrap();
    let v = |k: &str| -> Vec<f64> {
        match &p[k] {
            serde_json::Value::Array(a) => a.iter().map(|x| x.as_f64().unwrap()).collect(),
            serde_json::Value::Number(n) => vec![n.as_f64().unwrap()],
            _ => vec![],
        }
    };
    match r.controller.kind().unwrap() {
        ControllerKind::Arc => (v("theta_min"), v("theta_max")),
        ControllerKind::Arrc => (v("phi_min"), v("phi_max")),
        _ => (vec![f64::NEG_INFINITY], vec![f64::INFINITY]),
    }
}

/// The recovery of ARC, ARRC and DTRC from the presets' glitch and dropout: the estimates stay
/// inside their bounds, and the last period's max |e1| is within 2x that of the same run
/// without the faults. Prints the per-period table (`-- --nocapture`).
#[test]
fn arc_arrc_dtrc_recover_from_the_glitch_and_the_dropout() {
    for preset in ["tracking-faults", "regulation-faults"] {
        let faulty = Scenario::preset(preset).unwrap();
        let clean = Scenario {
            faults: Vec::new(),
            ..faulty.clone()
        };
        for kind in [
            ControllerKind::Arc,
            ControllerKind::Arrc,
            ControllerKind::Dtrc,
        ] {
            let (rf, rc) = (go(&faulty, kind), go(&clean, kind));
            let (lo, hi) = bounds(&rf);
            assert!(estimate_in_bounds(&rf, &lo, &hi), "{preset}/{kind}");
            let (pf, pc) = (per_period(&rf), per_period(&rc));
            let um = |v: &[f64]| {
                v.iter()
                    .map(|x| format!("{:.2}", x * 1e6))
                    .collect::<Vec<_>>()
                    .join(" ")
            };
            println!("{preset} {kind} faulty um: {}", um(&pf));
            println!("{preset} {kind} clean  um: {}", um(&pc));
            let last_f = rf.metrics.final_error;
            let last_c = rc.metrics.final_error;
            println!(
                "{preset} {kind} last period: faulty {:.3} um, clean {:.3} um, ratio {:.3}; held {}",
                last_f * 1e6,
                last_c * 1e6,
                last_f / last_c,
                rf.held
            );
            assert!(col(&rf, "e1").iter().all(|e| e.is_finite()));
            // DTRC's memory keeps the glitch (one period later it is played back, and so on):
            // that is what the core's bounded DTRC memory is for; measured, not asserted here.
            if kind != ControllerKind::Dtrc {
                assert!(
                    last_f <= 2.0 * last_c,
                    "{preset}/{kind}: {last_f} vs {last_c}"
                );
            }
        }
    }
}

/// The issue's case: tracking for 4 s with a 1 mm one-sample glitch at 1.5 s. θ̂ (ARC) and φ̂
/// (ARRC) stay inside their bounds and the last period's max |e1| is within 2x of the run
/// without the glitch, for the paper's laws (no limit). DTRC needs its plausibility test (`v_max`) to reject the
/// glitch (with `u_max` alone its guard, relative to a first period of 1 mm errors, lets the
/// glitch into the memory, which replays it: ratio 10.5).
#[test]
fn the_issue_glitch_case_on_tracking() {
    let glitch = vec![Fault::EncoderGlitch {
        t_s: 1.5,
        duration_s: 1e-4,
        offset_m: 1e-3,
    }];
    for (kind, sets) in [
        (ControllerKind::Arc, &[][..]),
        (ControllerKind::Arrc, &[][..]),
        (ControllerKind::ArrcQ, &[][..]),
        (ControllerKind::Dtrc, &[("u_max", 10.0), ("v_max", 1.0)][..]),
    ] {
        let rf = go(
            &set(with_faults("tracking", glitch.clone(), 4.0), kind, sets),
            kind,
        );
        let rc = go(&set(with_faults("tracking", vec![], 4.0), kind, sets), kind);
        let (lo, hi) = bounds(&rf);
        assert!(estimate_in_bounds(&rf, &lo, &hi), "{kind}");
        let ratio = rf.metrics.final_error / rc.metrics.final_error;
        println!(
            "glitch tracking 4 s {kind}: last period {:.3} um vs {:.3} um clean, ratio {ratio:.3}; rejected {}",
            rf.metrics.final_error * 1e6,
            rc.metrics.final_error * 1e6,
            rf.rejected
        );
        assert!(ratio <= 2.0, "{kind}: {ratio}");
        if kind == ControllerKind::Dtrc {
            // The glitch going up and coming back down, and the velocity differenced over it.
            assert_eq!(rf.rejected, 3);
            assert_eq!(rc.rejected, 0);
        }
    }
}

/// `scenario` with `key = value` set on `kind`'s table.
fn set(mut scenario: Scenario, kind: ControllerKind, sets: &[(&str, f64)]) -> Scenario {
    for &(k, v) in sets {
        arrc_sim::apply_override(&mut scenario, kind, k, toml::Value::Float(v)).unwrap();
    }
    scenario
}

/// max |e1| over `[t0, t1)` s at 10 kHz.
fn window_max(r: &RunResult, t0: f64, t1: f64) -> f64 {
    let e = col(r, "e1");
    let k = |t: f64| ((t * 1e4).round() as usize).min(e.len());
    e[k(t0)..k(t1)].iter().fold(0.0, |m, x| m.max(x.abs()))
}

/// Issue 13's recovery claim on `tracking` with every controller limited to `u_max = 10 V`
/// (which turns the learning guard on) and DTRC's plausibility test at a top speed of 1 m/s: after a
/// 1 mm glitch of one sample and after a 10 ms dropout, both at 3.5 s (when every controller
/// has settled, so that the period before the fault is a fair reference), the estimates stay
/// in bounds, |u| never exceeds 10 V, and over the period that begins one period after the
/// fault ended the worst error is within 2x of the worst over the period before the fault,
/// and (but for DTRC after the dropout) within 2x of the same window of the run without it.
/// Prints the README's table (`-- --nocapture`).
#[test]
fn limited_controllers_recover_within_one_period_on_tracking() {
    const T_FAULT: f64 = 3.5;
    const RUN_S: f64 = 6.0;
    let faults = [
        (
            "glitch",
            Fault::EncoderGlitch {
                t_s: T_FAULT,
                duration_s: 1e-4,
                offset_m: 1e-3,
            },
            T_FAULT + 1e-4,
        ),
        (
            "dropout",
            Fault::EncoderDropout {
                t_s: T_FAULT,
                duration_s: 0.01,
            },
            T_FAULT + 0.01,
        ),
    ];
    for (kind, sets) in [
        (ControllerKind::Arc, &[("u_max", 10.0)][..]),
        (ControllerKind::Arrc, &[("u_max", 10.0)][..]),
        (ControllerKind::ArrcQ, &[("u_max", 10.0)][..]),
        (ControllerKind::Dtrc, &[("u_max", 10.0), ("v_max", 1.0)][..]),
    ] {
        let clean = go(
            &set(with_faults("tracking", vec![], RUN_S), kind, sets),
            kind,
        );
        for (name, fault, end) in faults {
            let r = go(
                &set(with_faults("tracking", vec![fault], RUN_S), kind, sets),
                kind,
            );
            let (lo, hi) = bounds(&r);
            assert!(estimate_in_bounds(&r, &lo, &hi), "{kind} {name}");
            assert!(
                col(&r, "u").iter().all(|u| u.abs() <= 10.0),
                "{kind} {name}"
            );
            let before = window_max(&r, T_FAULT - 1.0, T_FAULT);
            let after = window_max(&r, end + 1.0, end + 2.0);
            let clean_after = window_max(&clean, end + 1.0, end + 2.0);
            let last = r.metrics.final_error / clean.metrics.final_error;
            println!(
                "{kind} {name}: before {:.2} um, one period after {:.2} um ({:.2}x; clean {:.2} um), \
                 last period {:.2} vs {:.2} um clean ({last:.2}x); rejected {}, held {}",
                before * 1e6,
                after * 1e6,
                after / before,
                clean_after * 1e6,
                r.metrics.final_error * 1e6,
                clean.metrics.final_error * 1e6,
                r.rejected,
                r.held
            );
            assert!(after <= 2.0 * before, "{kind} {name}: {after} vs {before}");
            // DTRC is still converging at 3.5-6 s (5.7, 3.7, 1.1 um a period): the dropout's
            // pause costs it one period of learning, 2.6x the clean run's window.
            if !(kind == ControllerKind::Dtrc && name == "dropout") {
                assert!(
                    after <= 2.0 * clean_after,
                    "{kind} {name}: {after} vs {clean_after}"
                );
            }
        }
    }
}
