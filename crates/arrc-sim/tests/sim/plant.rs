use arrc_sim::{Plant, PlantParams};

use crate::close;

/// Analytic solution of M ẍ = u − B ẋ with constant u from (x0, v0).
fn analytic(m: f64, b: f64, u: f64, x0: f64, v0: f64, t: f64) -> (f64, f64) {
    let vinf = u / b;
    let e = (-b * t / m).exp();
    let v = vinf + (v0 - vinf) * e;
    let x = x0 + vinf * t + (v0 - vinf) * (m / b) * (1.0 - e);
    (x, v)
}

#[test]
fn free_response_matches_the_analytic_solution() {
    let params = PlantParams {
        initial_position: 0.01,
        initial_velocity: 0.2,
        ..PlantParams::default().linear()
    };
    let (m, b) = (params.total_mass(), params.viscous_friction);
    let mut plant = Plant::new(params).unwrap();
    let ts = 1e-4;
    for k in 1..=10_000u32 {
        let out = plant.step(1.0, 0.0, ts);
        if k % 1000 == 0 {
            let (x, v) = analytic(m, b, 1.0, 0.01, 0.2, f64::from(k) * ts);
            assert!(close(out.x1, x, 1e-9, 0.0), "k {k}: x {} vs {x}", out.x1);
            assert!(close(out.x2, v, 1e-9, 0.0), "k {k}: v {} vs {v}", out.x2);
        }
    }
}

#[test]
fn disturbance_acts_like_input() {
    let params = PlantParams::default().linear();
    let mut a = Plant::new(params.clone()).unwrap();
    let mut b = Plant::new(params).unwrap();
    for _ in 0..500 {
        a.step(0.3, 0.2, 1e-4);
        b.step(0.5, 0.0, 1e-4);
    }
    assert!(close(a.x1(), b.x1(), 1e-12, 1e-12));
    // step_with with a constant closure is the same as step
    let mut c = Plant::new(PlantParams::default()).unwrap();
    let mut d = Plant::new(PlantParams::default()).unwrap();
    for k in 0..500 {
        let t0 = f64::from(k) * 1e-4;
        c.step(0.5, 0.1, 1e-4);
        d.step_with(0.5, t0, 1e-4, |_, _, _| 0.1);
    }
    assert_eq!((c.x1(), c.x2()), (d.x1(), d.x2()));
}

#[test]
fn rk4_is_fourth_order() {
    // Nonlinear but smooth: cogging on, friction off, large sample so errors are measurable.
    let base = PlantParams {
        coulomb_friction: 0.0,
        stribeck_friction: 0.0,
        initial_velocity: 0.5,
        ..PlantParams::default()
    };
    let run = |substeps: u32| {
        let mut p = Plant::new(PlantParams {
            substeps,
            ..base.clone()
        })
        .unwrap();
        for _ in 0..20 {
            p.step(0.2, 0.0, 5e-3);
        }
        (p.x1(), p.x2())
    };
    let reference = run(512);
    let err = |n| {
        let (x, v) = run(n);
        (x - reference.0).abs() + (v - reference.1).abs() * 5e-3
    };
    let (e1, e2) = (err(1), err(2));
    let ratio = e1 / e2;
    assert!(
        (10.0..25.0).contains(&ratio),
        "error ratio {ratio} ({e1} / {e2})"
    );
}

#[test]
fn input_is_saturated_and_held() {
    let params = PlantParams::default();
    let mut a = Plant::new(params.clone()).unwrap();
    let mut b = Plant::new(params).unwrap();
    let out = a.step(25.0, 0.0, 1e-4);
    assert_eq!(out.u_applied, 10.0);
    b.step(10.0, 0.0, 1e-4);
    assert_eq!((a.x1(), a.x2()), (b.x1(), b.x2()));
    assert_eq!(a.step(-1e9, 0.0, 1e-4).u_applied, -10.0);
    assert_eq!(a.step(3.5, 0.0, 1e-4).u_applied, 3.5);
}

#[test]
fn friction_holds_the_stage_below_breakaway() {
    // 0.05 V < A_f = 0.1 V: after the transient the stage stops (smooth sign leaves a creep of
    // about v_eps · 0.05/0.12 at most).
    let mut p = Plant::new(PlantParams::default()).unwrap();
    for _ in 0..5_000 {
        p.step(0.05, 0.0, 1e-4);
    }
    assert!(p.x2().abs() < 1e-4, "v = {}", p.x2());
    // 0.5 V > A_f: it moves at about (0.5 - 0.1)/B = 4 m/s after a few time constants... we only
    // check the direction and the order of magnitude after 0.05 s.
    let mut q = Plant::new(PlantParams::default()).unwrap();
    for _ in 0..500 {
        q.step(0.5, 0.0, 1e-4);
    }
    assert!(q.x2() > 0.5, "v = {}", q.x2());
}

#[test]
fn payload_slows_the_response() {
    let mut light = Plant::new(PlantParams::default()).unwrap();
    let mut heavy = Plant::new(PlantParams::default().with_payload_kg(9.1)).unwrap();
    for _ in 0..100 {
        light.step(1.0, 0.0, 1e-4);
        heavy.step(1.0, 0.0, 1e-4);
    }
    // initial acceleration ratio ≈ mass ratio 0.125 / 0.025 = 5
    let ratio = light.x2() / heavy.x2();
    assert!((4.0..5.5).contains(&ratio), "{ratio}");
}

#[test]
#[ignore = "throughput measurement: cargo test --release -p arrc-sim --test sim -- --ignored throughput --nocapture"]
fn throughput() {
    use arrc_sim::{Reference, Scenario};
    let s = Scenario::preset("tracking").unwrap();
    let mut plant = s.build_plant().unwrap();
    let mut sensors = s.build_sensors().unwrap();
    let mut dist = s.build_disturbances().unwrap();
    let reference: Reference = s.reference;
    let ts = s.sample_time();
    let n = 2_000_000u64;
    let start = std::time::Instant::now();
    let mut acc = 0.0;
    let mut m = sensors.measure(plant.x1());
    for k in 0..n {
        let t = s.time(k);
        let r = reference.eval(t);
        // crude PD so that the plant moves like in tracking
        let u = -2000.0 * (m.y - r.y_d) - 30.0 * (m.v - r.v_d) + 0.025 * r.a_d;
        let d = dist.value(t);
        let out = plant.step(u, d, ts);
        m = sensors.measure(out.x1);
        acc += out.x1;
    }
    let el = start.elapsed().as_secs_f64();
    println!(
        "plant+sensors+reference+disturbance: {:.1} ns/sample, {:.0}x real time (acc {acc:e})",
        el / n as f64 * 1e9,
        n as f64 * ts / el
    );
}

#[test]
fn integrator_is_read_once_from_toml_and_set_and_an_unknown_name_is_refused() {
    use arrc_sim::{apply_override, ControllerKind, Integrator, Scenario};
    let mut s = Scenario::preset("tracking").unwrap();
    assert_eq!(s.plant.integrator, Integrator::Rk4x4);
    apply_override(
        &mut s,
        ControllerKind::Arc,
        "plant.integrator",
        toml::Value::String("adaptive".into()),
    )
    .unwrap();
    assert_eq!(s.plant.integrator, Integrator::Adaptive);
    // The TOML form names it, and reads back to the same scenario.
    let text = toml::to_string(&s).unwrap();
    assert!(text.contains("integrator = \"adaptive\""), "{text}");
    assert_eq!(Scenario::from_toml_str(&text).unwrap(), s);
    let err = apply_override(
        &mut s,
        ControllerKind::Arc,
        "plant__integrator",
        toml::Value::String("euler".into()),
    )
    .unwrap_err()
    .to_string();
    assert!(
        err.contains("euler") && err.contains("rk4x4") && err.contains("adaptive"),
        "{err}"
    );
    assert_eq!(
        s.plant.integrator,
        Integrator::Adaptive,
        "unchanged on error"
    );
    for i in Integrator::ALL {
        let v: Integrator = toml::Value::String(i.name().into()).try_into().unwrap();
        assert_eq!(v, i);
    }
}

/// `adaptive` against RK4 with 64 sub-steps: one step per sample in fast motion, and exactly
/// `rk4x4` through a velocity reversal.
#[test]
fn adaptive_is_one_accurate_step_in_fast_motion_and_rk4x4_near_a_reversal() {
    use arrc_sim::Integrator;
    let plant = |integrator, substeps, v0| {
        Plant::new(PlantParams {
            integrator,
            substeps,
            initial_velocity: v0,
            ..PlantParams::default()
        })
        .unwrap()
    };
    // Fast motion: from 0.1 m/s, 1000 samples pushed by 0.2 V (to about 0.4 m/s).
    let (mut a, mut r) = (
        plant(Integrator::Adaptive, 4, 0.1),
        plant(Integrator::Rk4x4, 64, 0.1),
    );
    for _ in 0..1000 {
        a.step(0.2, 0.0, 1e-4);
        r.step(0.2, 0.0, 1e-4);
    }
    assert!(a.x2() > 0.05, "still fast: {}", a.x2());
    assert!((a.x1() - r.x1()).abs() < 1e-14, "{} vs {}", a.x1(), r.x1());
    assert!((a.x2() - r.x2()).abs() < 1e-12, "{} vs {}", a.x2(), r.x2());
    // Through a reversal: from 5 mm/s pushed back by −0.3 V. From the same state, a sample near
    // the reversal is bit-equal to rk4x4's; over the whole run the answers agree to 1e-14 m.
    let (mut a, mut b, mut same) = (
        plant(Integrator::Adaptive, 4, 0.005),
        plant(Integrator::Rk4x4, 4, 0.005),
        plant(Integrator::Rk4x4, 4, 0.005),
    );
    let (mut equal_steps, mut near) = (0, 0);
    for _ in 0..400 {
        same.set_state(a.x1(), a.x2());
        if a.x2().abs() < 1e-3 {
            near += 1;
        }
        a.step(-0.3, 0.0, 1e-4);
        same.step(-0.3, 0.0, 1e-4);
        b.step(-0.3, 0.0, 1e-4);
        if (a.x1(), a.x2()) == (same.x1(), same.x2()) {
            equal_steps += 1;
        }
    }
    assert!(b.x2() < -0.01, "reversed: {}", b.x2());
    assert!(
        near > 0 && equal_steps >= near,
        "{equal_steps} bit-equal, {near} near"
    );
    assert!(equal_steps < 400, "some samples are one step");
    assert!((a.x1() - b.x1()).abs() < 1e-14, "{} vs {}", a.x1(), b.x1());
}
