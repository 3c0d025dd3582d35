//! The closed loop: determinism, MCAP round trip of a run, every scenario with every controller.

use arrc_sim::mcap_log::{read_log, ReadLimits, WriteOptions};
use arrc_sim::{
    apply_override, run, run_with, ControllerKind, Hooks, Integrator, Recording, RunOptions,
    RunResult, Scenario, System,
};

fn col<'a>(r: &'a RunResult, name: &str) -> &'a [f64] {
    r.trace.signal(name).unwrap()
}

fn short(name: &str, kind: ControllerKind, duration_s: f64) -> RunResult {
    short_with(name, kind, duration_s, Integrator::default())
}

fn short_with(
    name: &str,
    kind: ControllerKind,
    duration_s: f64,
    integrator: Integrator,
) -> RunResult {
    let mut s = Scenario::preset(name).unwrap();
    s.plant.integrator = integrator;
    run(
        &s,
        kind,
        &RunOptions {
            seed: None,
            duration_s: Some(duration_s),
        },
        Hooks::default(),
    )
    .unwrap()
}

#[test]
fn same_scenario_controller_and_seed_give_bit_identical_samples_and_bytes() {
    let dir = crate::temp_dir("determinism");
    // Under both plant integrators (`adaptive` picks each sample's integration from the state).
    for (kind, integrator) in [ControllerKind::Arc, ControllerKind::Arrc]
        .into_iter()
        .flat_map(|k| Integrator::ALL.map(|i| (k, i)))
    {
        let a = short_with("noise", kind, 0.3, integrator);
        let b = short_with("noise", kind, 0.3, integrator);
        // Bitwise, not approximately: compare the bit patterns of every series.
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(col(&a, "u")), bits(col(&b, "u")));
        assert_eq!(bits(col(&a, "y")), bits(col(&b, "y")));
        let est = |r: &RunResult| bits(r.trace.estimate().unwrap().1);
        assert_eq!(est(&a), est(&b));
        assert_eq!(a.trace, b.trace);
        let name = integrator.name();
        let (pa, pb) = (
            dir.join(format!("{kind}-{name}-a.mcap")),
            dir.join(format!("{kind}-{name}-b.mcap")),
        );
        a.write_mcap(&pa, &WriteOptions::default()).unwrap();
        b.write_mcap(&pb, &WriteOptions::default()).unwrap();
        assert_eq!(std::fs::read(&pa).unwrap(), std::fs::read(&pb).unwrap());
    }
}

#[test]
fn another_seed_changes_a_noisy_run() {
    let s = Scenario::preset("noise").unwrap();
    let opts = |seed| RunOptions {
        seed: Some(seed),
        duration_s: Some(0.2),
    };
    let a = run(&s, ControllerKind::Arc, &opts(1), Hooks::default()).unwrap();
    let b = run(&s, ControllerKind::Arc, &opts(2), Hooks::default()).unwrap();
    assert_ne!(col(&a, "y"), col(&b, "y"));
    assert_eq!(a.scenario.seed, 1);
}

#[test]
fn a_run_written_to_mcap_reads_back_whole() {
    let r = short("tracking-step", ControllerKind::Arc, 0.25);
    let path = crate::temp_dir("run-roundtrip").join("run.mcap");
    r.write_mcap(&path, &WriteOptions::default()).unwrap();
    let log = read_log(&path, &ReadLimits::default()).unwrap();
    let n = r.trace.len();
    assert_eq!(n, 2500);
    // One topic: the loop's signals without `t` (the log time), the controller's, its estimate.
    assert_eq!(log.topics.keys().collect::<Vec<_>>(), ["/loop"]);
    let data = &log.topics["/loop"];
    assert_eq!(data.log_time_ns.len(), n);
    let signals: Vec<_> = arrc_sim::LOOP_SIGNALS[1..]
        .iter()
        .chain(r.signals)
        .collect();
    assert_eq!(data.fields.len(), signals.len() + 1);
    for s in signals {
        let c = data
            .fields
            .get(s.name)
            .unwrap_or_else(|| panic!("/loop.{}", s.name));
        assert_eq!(
            (c.width, c.values.as_slice()),
            (1, col(&r, s.name)),
            "/loop.{}",
            s.name
        );
    }
    let est = &log.topics["/loop"].fields["theta_hat"];
    assert_eq!(est.width, 4);
    assert_eq!(est.values.as_slice(), r.trace.estimate().unwrap().1);
    let meta = &log.metadata["arrc"];
    assert_eq!(meta.get("controller").map(String::as_str), Some("arc"));
    assert!(meta
        .get("controller_params")
        .unwrap()
        .contains("\"l1\":400"));
    assert!(meta.get("scenario").unwrap().contains("tracking-step"));
}

#[test]
fn a_dtrc_log_names_dtrc_terms() {
    let r = short("regulation", ControllerKind::Dtrc, 0.02);
    let path = crate::temp_dir("dtrc-log").join("dtrc.mcap");
    r.write_mcap(&path, &WriteOptions::default()).unwrap();
    let log = read_log(&path, &ReadLimits::default()).unwrap();
    let control = &log.topics["/loop"].fields;
    let names: Vec<&str> = r.signals.iter().map(|s| s.name).collect();
    assert_eq!(names, ["u", "u_r", "u_p", "u_i", "u_d"]);
    for n in names {
        assert!(control.contains_key(n), "{n}");
    }
    assert!(!control.keys().any(|k| k.ends_with("_hat")));
    assert_eq!(control["u_r"].values.as_slice(), col(&r, "u_r"));
    assert!(!log.topics.contains_key("/estimate"));
}

/// Every plot path of docs/foxglove-layout.json (`/topic.field` or `/topic.field[i]`) names a
/// field of the log of ARC, ARRC, DTRC or PID, within its width.
#[test]
fn the_foxglove_layout_names_logged_fields() {
    let layout = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/foxglove-layout.json"),
    )
    .unwrap();
    let layout: serde_json::Value = serde_json::from_str(&layout).unwrap();
    let dir = crate::temp_dir("foxglove-layout");
    let logs: Vec<_> = [
        ("tracking", ControllerKind::Arc),
        ("tracking", ControllerKind::Arrc),
        ("regulation", ControllerKind::Dtrc),
        ("tracking", ControllerKind::Pid),
    ]
    .into_iter()
    .map(|(scenario, kind)| {
        let path = dir.join(format!("{kind}.mcap"));
        short(scenario, kind, 0.01)
            .write_mcap(&path, &WriteOptions::default())
            .unwrap();
        read_log(&path, &ReadLimits::default()).unwrap()
    })
    .collect();
    let mut paths = 0;
    for panel in layout["configById"].as_object().unwrap().values() {
        for p in panel["paths"].as_array().unwrap() {
            let path = p["value"].as_str().unwrap();
            let (topic, field) = path.rsplit_once('.').unwrap();
            let (name, index) = match field.split_once('[') {
                Some((n, i)) => (n, i.trim_end_matches(']').parse::<usize>().unwrap()),
                None => (field, 0),
            };
            assert!(
                logs.iter()
                    .any(|l| l.field(topic, name).is_some_and(|c| index < c.width)),
                "{path} is in no log"
            );
            paths += 1;
        }
    }
    assert!(paths > 10);
}

#[test]
fn a_streamed_run_keeps_no_trace_and_the_same_metrics() {
    let s = Scenario::preset("tracking").unwrap();
    let opts = RunOptions {
        duration_s: Some(1.5),
        ..RunOptions::default()
    };
    let full = run(&s, ControllerKind::Arrc, &opts, Hooks::default()).unwrap();
    let streamed = run_with(&s, ControllerKind::Arrc, &opts, Recording::default()).unwrap();
    assert!(streamed.trace.is_empty());
    assert_eq!(streamed.metrics, full.metrics);
    let thinned = run_with(
        &s,
        ControllerKind::Arrc,
        &opts,
        Recording {
            trace_every: Some(10),
            ..Recording::default()
        },
    )
    .unwrap();
    assert_eq!(thinned.trace.len(), 1500);
    let every_tenth: Vec<f64> = col(&full, "u").iter().step_by(10).copied().collect();
    assert_eq!(thinned.trace.signal("u").unwrap(), every_tenth.as_slice());
}

#[test]
fn every_scenario_runs_with_every_controller_and_keeps_the_error_bounded() {
    for name in Scenario::preset_names() {
        let s = Scenario::preset(name).unwrap();
        let kinds: &[ControllerKind] = match s.system {
            System::Motor => &ControllerKind::ALL,
            System::FirstOrder => &[ControllerKind::Arc, ControllerKind::Arrc],
        };
        for &kind in kinds {
            let duration = match *name {
                "regulation" => 0.1,
                "regulation-faults" => 0.3,
                "tracking-faults" => 3.0,
                _ => 1.0,
            };
            let r = short(name, kind, duration);
            let e1 = col(&r, "e1");
            assert!(e1.iter().all(|e| e.is_finite()), "{name}/{kind}");
            if !s.faults.is_empty() {
                // tests/sim/faults.rs checks what the faults do.
                assert!(r.faults.total() > 0, "{name}/{kind}");
                continue;
            }
            assert_eq!(r.held, 0, "{name}/{kind}");
            let worst = e1.iter().fold(0.0_f64, |m, e| m.max(e.abs()));
            // Motor: the PD baseline alone lags the 0.05 m cosine by about 1 mm (and so does
            // DTRC in its first period, before its memory of one period acts); the adaptive
            // controllers stay far below. System (1): |x_d| = 1, the errors stay below 1 %.
            let bound = match (s.system, kind) {
                (System::FirstOrder, _) => 1e-2,
                (_, ControllerKind::Pid | ControllerKind::Dtrc) => 2e-3,
                _ => 1e-4,
            };
            assert!(
                worst < bound,
                "{name}/{kind}: max |e1| = {worst:e} >= {bound:e}"
            );
            assert!(col(&r, "u_applied").iter().all(|u| u.abs() <= 10.0));
        }
    }
}

#[test]
fn first_order_runs_refuse_motor_only_controllers() {
    let s = Scenario::preset("first-order").unwrap();
    let err = run(
        &s,
        ControllerKind::Dtrc,
        &RunOptions::default(),
        Hooks::default(),
    )
    .unwrap_err()
    .to_string();
    assert!(err.contains("dtrc") && err.contains("first-order"), "{err}");
}

#[test]
fn overrides_reach_the_controller_and_the_scenario() {
    let mut s = Scenario::preset("tracking").unwrap();
    apply_override(&mut s, ControllerKind::Arc, "k", toml::Value::Float(30.0)).unwrap();
    apply_override(
        &mut s,
        ControllerKind::Arc,
        "plant__mass",
        toml::Value::Float(0.03),
    )
    .unwrap();
    apply_override(
        &mut s,
        ControllerKind::Arc,
        "sensors.velocity_window",
        toml::Value::Integer(2),
    )
    .unwrap();
    assert_eq!(
        s.controller
            .get(ControllerKind::Arc)
            .and_then(|c| c.given().get("k")),
        Some(&toml::Value::Float(30.0))
    );
    assert_eq!(s.plant.mass, 0.03);
    assert_eq!(s.sensors.velocity_window, 2);
    let r = run(
        &s,
        ControllerKind::Arc,
        &RunOptions {
            duration_s: Some(0.01),
            ..RunOptions::default()
        },
        Hooks::default(),
    )
    .unwrap();
    let params = r.controller.settings().unwrap().to_json().unwrap();
    assert_eq!(params["k"], serde_json::json!(30.0), "{params}");
}

#[test]
fn bad_overrides_are_refused_by_name_and_change_nothing() {
    let s0 = Scenario::preset("tracking").unwrap();
    let mut s = s0.clone();
    let e = apply_override(&mut s, ControllerKind::Arc, "gain", toml::Value::Float(1.0))
        .unwrap_err()
        .to_string();
    assert!(e.contains("gain") && e.contains("l1"), "{e}");
    let e = apply_override(
        &mut s,
        ControllerKind::Arc,
        "plant.mass",
        toml::Value::Float(-1.0),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("plant.mass"), "{e}");
    let e = apply_override(
        &mut s,
        ControllerKind::Arrc,
        "decimation",
        toml::Value::Float(0.5),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("decimation"), "{e}");
    assert_eq!(s, s0);
    // A value the controller's parameter struct refuses is refused when it is set, with its
    // path, the rule and the value.
    let e = apply_override(&mut s, ControllerKind::Arc, "k", toml::Value::Float(-2.0))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("controller.arc.k") && e.contains("> 0") && e.contains("-2"),
        "{e}"
    );
    // So is a bad table of another controller than the one that runs.
    let e = apply_override(
        &mut s,
        ControllerKind::Pid,
        "controller.arrc.decimation",
        toml::Value::Integer(0),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("controller.arrc.decimation"), "{e}");
    assert_eq!(s, s0);
    let mut s = s0.clone();
    apply_override(
        &mut s,
        ControllerKind::Arrc,
        "decimation",
        toml::Value::Integer(3),
    )
    .unwrap();
    let e = run(
        &s,
        ControllerKind::Arrc,
        &RunOptions::default(),
        Hooks::default(),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("decimation") && e.contains("10000"), "{e}");
}

#[test]
fn progress_hook_sees_every_thousand_samples() {
    let s = Scenario::preset("tracking").unwrap();
    let mut seen = Vec::new();
    let mut hook = |done: u64, total: u64| {
        seen.push((done, total));
        true
    };
    run(
        &s,
        ControllerKind::Pid,
        &RunOptions {
            duration_s: Some(0.35),
            ..RunOptions::default()
        },
        Hooks {
            progress: Some(&mut hook),
        },
    )
    .unwrap();
    assert_eq!(seen, vec![(1000, 3500), (2000, 3500), (3000, 3500)]);
}

#[test]
fn a_progress_hook_can_stop_the_run() {
    let s = Scenario::preset("tracking").unwrap();
    let mut hook = |done: u64, _: u64| done < 2000;
    let e = run(
        &s,
        ControllerKind::Arc,
        &RunOptions::default(),
        Hooks {
            progress: Some(&mut hook),
        },
    )
    .unwrap_err();
    assert!(
        matches!(e, arrc_sim::SimError::Interrupted { at_sample: 2000 }),
        "{e}"
    );
}
