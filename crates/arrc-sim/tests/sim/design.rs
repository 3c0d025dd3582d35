//! Design from the bounds: (47) along simulated runs, (50) for the paper's and the minimal
//! gains, the payload sweep, bad input and the `design` subcommand.

use arrc_sim::design::{
    design, lyapunov, lyapunov_bound, model_error, payload_sweep, scenario_gains, DesignOptions,
    ParamRange, StageBounds, RANGED,
};
use arrc_sim::{run, ControllerKind, Hooks, Reference, RunOptions, Scenario};

/// Largest |Δφ| / bound (47) over the samples of one run, asserting |Δφ| ≤ bound at every
/// sample (the bounds hold for every state, so every sample is inside the region).
fn worst_ratio(
    name: &str,
    kind: ControllerKind,
    gammas_of: impl Fn(&StageBounds, f64) -> arrc_core::Gammas<f64>,
) -> f64 {
    let scenario = Scenario::preset(name).unwrap();
    let stage = StageBounds::from_plant(&scenario.plant, 0.0).unwrap();
    worst_ratio_of(&scenario, kind, &stage, gammas_of)
}

/// [`worst_ratio`] for a given scenario and the stage bounds the gammas come from.
fn worst_ratio_of(
    scenario: &Scenario,
    kind: ControllerKind,
    stage: &StageBounds,
    gammas_of: impl Fn(&StageBounds, f64) -> arrc_core::Gammas<f64>,
) -> f64 {
    let name = &scenario.name;
    let l1 = scenario_gains(scenario, kind).unwrap().gains.l1;
    let g = gammas_of(stage, l1);
    let plant = scenario.build_plant().unwrap();
    let result = run(scenario, kind, &RunOptions::default(), Hooks::default()).unwrap();
    let tr = &result.trace;
    let col = |s: &str| tr.signal(s).unwrap();
    let (t, x1, x2) = (col("t"), col("x1"), col("x2"));
    assert_eq!(t.len() as u64, scenario.samples());
    let mut worst = 0.0_f64;
    for i in 0..t.len() {
        let r = scenario.reference.eval(t[i]);
        let e1 = x1[i] - r.y_d;
        let xi = (x2[i] - r.v_d) + l1 * e1;
        let dphi = model_error(&plant, l1, x1[i], x2[i], &r);
        let bound = g.bound(e1, xi);
        assert!(
            dphi.abs() <= bound * (1.0 + 1e-9) + 1e-12,
            "{name} {kind} t = {}: |dphi| = {:e} > bound {:e} (e1 {e1:e}, xi {xi:e})",
            t[i],
            dphi.abs(),
            bound
        );
        if bound > 0.0 {
            worst = worst.max(dphi.abs() / bound);
        }
    }
    worst
}

/// Whether |Δφ| exceeds the bound (47) of `gammas` at some sample of a run of `scenario`.
fn bound_violated(
    scenario: &Scenario,
    kind: ControllerKind,
    l1: f64,
    gammas: &arrc_core::Gammas<f64>,
) -> bool {
    let plant = scenario.build_plant().unwrap();
    let result = run(scenario, kind, &RunOptions::default(), Hooks::default()).unwrap();
    let tr = &result.trace;
    let (t, x1, x2) = (
        tr.signal("t").unwrap(),
        tr.signal("x1").unwrap(),
        tr.signal("x2").unwrap(),
    );
    (0..t.len()).any(|i| {
        let p = scenario.reference.eval(t[i]);
        let e1 = x1[i] - p.y_d;
        let xi = (x2[i] - p.v_d) + l1 * e1;
        model_error(&plant, l1, x1[i], x2[i], &p).abs() > gammas.bound(e1, xi)
    })
}

#[test]
fn model_error_stays_within_47_along_tracking_payload_and_step_runs() {
    let full = |s: &StageBounds, l1: f64| s.gammas(l1).unwrap();
    for name in ["tracking", "tracking-payload", "tracking-step"] {
        for kind in [ControllerKind::Arc, ControllerKind::Arrc] {
            let worst = worst_ratio(name, kind, full);
            eprintln!("{name} {kind}: max |dphi| / bound (47) = {worst:.3}");
            // The bound is tight: somewhere along each run |Δφ| reaches 90 % of it.
            assert!(worst > 0.9, "{name} {kind}: worst ratio {worst}");
        }
    }
}

#[test]
fn the_bound_fails_without_the_friction_term() {
    // Without the Stribeck residue's Lipschitz constant the bound is violated along the
    // tracking run (so the test above can fail): the friction term matters.
    let scenario = Scenario::preset("tracking").unwrap();
    let l1 = scenario_gains(&scenario, ControllerKind::Arc)
        .unwrap()
        .gains
        .l1;
    let stage = StageBounds::from_plant(&scenario.plant, 0.0).unwrap();
    let g = stage.gammas(l1).unwrap();
    let lr = stage.friction_lipschitz();
    let weak = arrc_core::Gammas {
        g1: g.g1 - l1 * lr,
        g3: g.g3 - lr,
        ..g
    };
    let violated = bound_violated(&scenario, ControllerKind::Arc, l1, &weak);
    assert!(violated);
}

#[test]
fn gammas_in_closed_form_for_the_default_stage() {
    let s = StageBounds::from_plant(&Scenario::preset("tracking").unwrap().plant, 0.0).unwrap();
    // L_R = A_s (sqrt(2/e)/v_s + 0.43923 v_eps/v_s^2), L_EM = 2 pi / p (1 * 0.02 + 2 * 0.005).
    let lr = 0.02 * (0.857_764 / 0.002 + 0.439_229 * 1e-4 / 4e-6);
    assert!(crate::close(s.friction_lipschitz(), lr, 1e-12, 1.0));
    let lem = 2.0 * std::f64::consts::PI / 0.06 * 0.03;
    assert!(crate::close(s.cogging_lipschitz(), lem, 1e-12, 1.0));
    let g = s.gammas(400.0).unwrap();
    let a = 0.025 * 400.0 - 0.1 + lr;
    assert!(crate::close(g.g1, 400.0 * a + lem, 1e-12, 1.0));
    assert!(crate::close(g.g3, a, 1e-12, 1.0));
    assert_eq!((g.g2, g.g4), (0.0, 0.0));
    // The Lipschitz constant is not loose by much: the residue's slope somewhere reaches 95 %.
    let plant = Scenario::preset("tracking").unwrap().build_plant().unwrap();
    let level = 0.12;
    let residue = |v: f64| plant.friction(v) - level * (v / 1e-4).tanh();
    let steepest = (1..4000)
        .map(|i| {
            let v = i as f64 * 2e-6;
            ((residue(v + 1e-8) - residue(v - 1e-8)) / 2e-8).abs()
        })
        .fold(0.0, f64::max);
    assert!(steepest <= lr && steepest > 0.9 * lr, "{steepest} vs {lr}");
}

#[test]
fn the_papers_gains_fail_50_and_the_minimal_gains_meet_it() {
    for (name, kind, k, ke) in [
        ("tracking", ControllerKind::Arc, 25.0, 25.0),
        ("tracking", ControllerKind::Arrc, 20.0, 20.0),
    ] {
        let s = Scenario::preset(name).unwrap();
        let r = design(&s, &DesignOptions::new(kind)).unwrap();
        assert_eq!((r.settings.gains.k, r.settings.gains.k_e), (k, ke));
        assert!(!r.holds && r.margins.k < 0.0, "{r:?}");
        assert!(r.margins.k_a > 0.0, "k_a >= gamma2 + gamma4 = 0 holds");
        assert!(crate::close(r.margins.k, k - r.minimal.k, 1e-12, 1.0));
        assert_eq!(r.decay_rate, 0.0);
        // The minimal gains, set on the scenario, pass with zero margins.
        let mut m = s.clone();
        for (key, v) in [("k", r.minimal.k), ("k_e", r.minimal.k_e), ("k_a", 1e-3)] {
            arrc_sim::apply_override(&mut m, kind, key, toml::Value::Float(v)).unwrap();
        }
        let rm = design(&m, &DesignOptions::new(kind)).unwrap();
        assert!(rm.holds, "{rm:?}");
        assert!(rm.margins.k.abs() < 1e-9 && rm.margins.k_e_l1.abs() < 1e-9);
    }
    // h: the formula is evaluated every sample unless overridden; an override is checked.
    let s = Scenario::preset("tracking").unwrap();
    let r = design(&s, &DesignOptions::new(ControllerKind::Arrc)).unwrap();
    assert_eq!((r.settings.h_required, r.h_margin), (5.0, None));
    let mut o = s.clone();
    arrc_sim::apply_override(&mut o, ControllerKind::Arrc, "h", toml::Value::Float(4.0)).unwrap();
    let r = design(&o, &DesignOptions::new(ControllerKind::Arrc)).unwrap();
    assert_eq!(r.h_margin, Some(-1.0));
    let r = design(&s, &DesignOptions::new(ControllerKind::Arc)).unwrap();
    let want = (48.0f64 + 0.15 * 0.15).sqrt() * 3f64.sqrt() + 1.0;
    assert!(crate::close(r.settings.h_required, want, 1e-12, 1.0));
}

#[test]
fn payload_sweep_grows_the_minimal_gains() {
    let s = Scenario::preset("tracking").unwrap();
    let kgs = [0.0, 1.0, 9.1, 20.0];
    let rows = payload_sweep(&s, &DesignOptions::new(ControllerKind::Arc), &kgs).unwrap();
    assert_eq!(rows.len(), 4);
    assert!(crate::close(rows[2].mass_max, 0.125, 1e-9, 1.0));
    for w in rows.windows(2) {
        assert!(w[1].minimal.k > w[0].minimal.k && w[1].margins.k < w[0].margins.k);
    }
    // Gains designed for 9.1 kg hold up to 9.1 kg and fail beyond.
    let mut m = s.clone();
    let g = &rows[2].minimal;
    for (key, v) in [
        ("k", g.k * 1.000_001),
        ("k_e", g.k_e * 1.000_001),
        ("k_a", 1e-3),
    ] {
        arrc_sim::apply_override(&mut m, ControllerKind::Arc, key, toml::Value::Float(v)).unwrap();
    }
    let rows = payload_sweep(&m, &DesignOptions::new(ControllerKind::Arc), &kgs).unwrap();
    let holds: Vec<bool> = rows.iter().map(|r| r.holds).collect();
    assert_eq!(holds, [true, true, true, false]);
}

#[test]
fn bad_input_is_refused_with_the_field_named() {
    let s = Scenario::preset("tracking").unwrap();
    let err = |s: &Scenario, o: DesignOptions| design(s, &o).unwrap_err().to_string();
    let e = err(&s, DesignOptions::new(ControllerKind::Dtrc));
    assert!(
        e.contains("controller") && e.contains("arc, arrc, arrc-q"),
        "{e}"
    );
    let e = err(
        &Scenario::preset("first-order").unwrap(),
        DesignOptions::new(ControllerKind::Arc),
    );
    assert!(e.contains("system") && e.contains("first-order"), "{e}");
    for (l1, field) in [(0.0, "l1"), (f64::NAN, "l1")] {
        let e = err(
            &s,
            DesignOptions {
                l1: Some(l1),
                ..DesignOptions::new(ControllerKind::Arc)
            },
        );
        assert!(e.contains(field), "{e}");
    }
    for kg in [-1.0, f64::INFINITY] {
        let e = err(
            &s,
            DesignOptions {
                payload_max_kg: Some(kg),
                ..DesignOptions::new(ControllerKind::Arc)
            },
        );
        assert!(e.contains("payload_max_kg"), "{e}");
    }
    let e = payload_sweep(&s, &DesignOptions::new(ControllerKind::Arc), &[])
        .unwrap_err()
        .to_string();
    assert!(e.contains("payload_sweep"), "{e}");
    // A constant reference has zero velocity bounds; the design still works.
    let r = design(
        &Scenario::preset("regulation").unwrap(),
        &DesignOptions::new(ControllerKind::Arc),
    )
    .unwrap();
    assert_eq!(r.reference.velocity_max, 0.0);
    assert!(matches!(
        Scenario::preset("regulation").unwrap().reference,
        Reference::Constant { .. }
    ));
}

#[test]
fn design_subcommand_prints_the_verdict_and_refuses_bad_input() {
    let out = crate::cli()
        .args(["design", "--scenario", "tracking", "--controller", "arrc"])
        .args(["--payload-sweep", "0,9.1"])
        .output()
        .unwrap();
    crate::assert_success(&out);
    let text = String::from_utf8(out.stdout).unwrap();
    for want in [
        "gamma1 =",
        "minimal gains (50)",
        "FAILS by",
        "verdict: (50) fails",
        "h (49)",
    ] {
        assert!(text.contains(want), "{want} missing:\n{text}");
    }
    assert!(text.contains("at no payload listed"), "{text}");
    let out = crate::cli()
        .args(["design", "--scenario", "tracking", "--json", "--l1", "50"])
        .output()
        .unwrap();
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["design"]["l1"], 50.0);
    assert_eq!(v["design"]["controller"], "arc");
    assert!(v["design"]["gammas"]["gamma1"].as_f64().unwrap() > 0.0);
    for args in [
        &["design", "--scenario", "tracking", "--controller", "pid"][..],
        &["design", "--scenario", "tracking", "--l1", "-3"],
        &["design", "--scenario", "nope"],
    ] {
        let out = crate::cli().args(args).output().unwrap();
        assert!(!out.status.success(), "{args:?}");
        let err = String::from_utf8(out.stderr).unwrap();
        assert_eq!(err.lines().count(), 1, "{err}");
    }
}

#[test]
fn payload_limits_match_the_sweep() {
    // The closed-form limit of each inequality agrees with the sweep on either side of it.
    let s = Scenario::preset("tracking").unwrap();
    let r = design(&s, &DesignOptions::new(ControllerKind::Arrc)).unwrap();
    assert_eq!(r.payload_limits.k, None);
    let kg = r.payload_limits.k_e_l1.unwrap();
    assert!(kg > 9.1 && kg < 20.0, "{kg}");
    let rows = payload_sweep(
        &s,
        &DesignOptions::new(ControllerKind::Arrc),
        &[kg * 0.999, kg * 1.001],
    )
    .unwrap();
    assert!(
        rows[0].margins.k_e_l1 > 0.0 && rows[1].margins.k_e_l1 < 0.0,
        "{rows:?}"
    );
}

/// The ranges of the test below: damping, Stribeck level, Stribeck velocity and cogging.
fn test_ranges() -> Vec<ParamRange> {
    [
        "plant.viscous_friction=0.05..0.2",
        "plant.stribeck_friction=0.01..0.03",
        "plant.stribeck_velocity=0.0015..0.003",
        "plant.cogging_scale=0.5..1.5",
    ]
    .iter()
    .map(|r| r.parse().unwrap())
    .collect()
}

#[test]
fn parameter_ranges_widen_the_bounds_and_hold_for_a_plant_at_their_corner() {
    let s = Scenario::preset("tracking").unwrap();
    let ranges = test_ranges();
    let own = StageBounds::from_plant(&s.plant, 0.0).unwrap();
    let wide = StageBounds::with_ranges(&s.plant, 0.0, &ranges).unwrap();
    assert_eq!((wide.viscous_min, wide.viscous_max), (0.05, 0.2));
    assert_eq!(
        (wide.stribeck_friction, wide.stribeck_velocity),
        (0.03, 0.0015)
    );
    assert!(crate::close(
        wide.cogging_order_amplitude,
        1.5 * own.cogging_order_amplitude,
        1e-12,
        1.0
    ));
    assert!(wide.friction_lipschitz() > own.friction_lipschitz());
    assert!(wide.cogging_lipschitz() > own.cogging_lipschitz());
    let r = design(
        &s,
        &DesignOptions {
            ranges: ranges.clone(),
            ..DesignOptions::new(ControllerKind::Arc)
        },
    )
    .unwrap();
    let r0 = design(&s, &DesignOptions::new(ControllerKind::Arc)).unwrap();
    assert!(r.minimal.k > r0.minimal.k && r.gammas.g1 > r0.gammas.g1);
    // A plant at the worst corner of the box (the one the bounds are built on) stays inside
    // the widened bound (47) along its run, and comes near it; the scenario's own bound
    // does not hold for it.
    let mut corner = s.clone();
    for (key, v) in [
        ("plant.viscous_friction", 0.05),
        ("plant.stribeck_friction", 0.03),
        ("plant.stribeck_velocity", 0.0015),
    ] {
        arrc_sim::apply_override(&mut corner, ControllerKind::Arc, key, toml::Value::Float(v))
            .unwrap();
    }
    for h in corner.plant.cogging.iter_mut() {
        h.amplitude *= 1.5;
    }
    let full = |st: &StageBounds, l1: f64| st.gammas(l1).unwrap();
    let worst = worst_ratio_of(&corner, ControllerKind::Arc, &wide, full);
    eprintln!("corner plant: max |dphi| / widened bound (47) = {worst:.3}");
    assert!(worst > 0.9, "{worst}");
    let l1 = r.settings.gains.l1;
    let own_gammas = own.gammas(l1).unwrap();
    let violated = bound_violated(&corner, ControllerKind::Arc, l1, &own_gammas);
    assert!(
        violated,
        "the unwidened bound should not cover the corner plant"
    );
}

#[test]
fn parameter_ranges_are_checked_with_the_parameter_named() {
    let s = Scenario::preset("tracking").unwrap();
    let err = |text: &[&str]| {
        let ranges: Vec<ParamRange> = text.iter().map(|t| t.parse().unwrap()).collect();
        design(
            &s,
            &DesignOptions {
                ranges,
                ..DesignOptions::new(ControllerKind::Arc)
            },
        )
        .unwrap_err()
        .to_string()
    };
    for (text, want) in [
        (&["plant.inertia=0..1"][..], "known: plant.mass"),
        (&["plant.viscous_friction=0.2..0.05"], "lo <= hi"),
        (&["plant.viscous_friction=0.2..0.3"], "own value 0.1"),
        (&["plant.mass=0..0.03"], "plant.mass"),
        (&["plant.mass=0.02..1e9"], "plant.mass"),
        (&["plant.cogging_scale=0..inf"], "finite"),
        (
            &["plant.mass=0.02..0.03", "plant.mass=0.02..0.04"],
            "given twice",
        ),
    ] {
        let e = err(text);
        assert!(e.contains(want), "{text:?}: {e}");
    }
    for text in ["plant.mass", "plant.mass=1", "plant.mass=a..2"] {
        let e = text.parse::<ParamRange>().unwrap_err().to_string();
        assert!(e.contains("--range") && e.contains("plant.mass"), "{e}");
    }
    // Every name of the table is accepted with its own value as a degenerate range.
    for row in RANGED.iter() {
        let v = (row.value)(&s.plant);
        let r = ParamRange {
            name: row.name.into(),
            lo: v,
            hi: v,
        };
        design(
            &s,
            &DesignOptions {
                ranges: vec![r],
                ..DesignOptions::new(ControllerKind::Arc)
            },
        )
        .unwrap();
    }
}

/// The gains of (50) at `l1`, 25 % above the minimal k and k_e (so that λ > 0), on `scenario`.
fn with_margin_gains(scenario: &Scenario, kind: ControllerKind, l1: f64) -> Scenario {
    let r = design(
        scenario,
        &DesignOptions {
            l1: Some(l1),
            ..DesignOptions::new(kind)
        },
    )
    .unwrap();
    let mut m = scenario.clone();
    for (key, v) in [
        ("l1", l1),
        ("k", 1.25 * r.minimal.k),
        ("k_e", 1.25 * r.minimal.k_e),
        ("k_a", 1e-3),
    ] {
        arrc_sim::apply_override(&mut m, kind, key, toml::Value::Float(v)).unwrap();
    }
    m
}

#[test]
fn lyapunov_bound_15_holds_along_runs_with_gains_that_meet_50() {
    // Theorem 2.1's (15), motor form: V(t) <= exp(-lambda t) V(0) + eps/lambda (1 - exp(-lambda t))
    // for V = M xi^2/2 + k_e e1^2/2, on the true state, at every sample, for runs that start
    // 1 mm off the reference (so V(0) > 0), with gains 25 % above the minimal ones at l1 = 20
    // (sampled gain well below 1, docs/design.md).
    for kind in [ControllerKind::Arc, ControllerKind::Arrc] {
        let mut s = Scenario::preset("tracking").unwrap();
        s.duration_s = 2.0;
        arrc_sim::apply_override(
            &mut s,
            kind,
            "plant.initial_position",
            toml::Value::Float(1e-3),
        )
        .unwrap();
        let m = with_margin_gains(&s, kind, 20.0);
        let d = design(&m, &DesignOptions::new(kind)).unwrap();
        assert!(d.holds && d.decay_rate > 0.0, "{d:?}");
        assert!(d.sampled_gain < 0.9, "{}", d.sampled_gain);
        let g = d.settings.gains;
        let eps = d.settings.epsilon;
        let result = run(&m, kind, &RunOptions::default(), Hooks::default()).unwrap();
        let tr = &result.trace;
        let (t, x1, x2) = (
            tr.signal("t").unwrap(),
            tr.signal("x1").unwrap(),
            tr.signal("x2").unwrap(),
        );
        let mass = m.plant.total_mass();
        let v_at = |i: usize| {
            let p = m.reference.eval(t[i]);
            lyapunov(&g, mass, x1[i] - p.y_d, x2[i] - p.v_d)
        };
        let v0 = v_at(0);
        assert!(v0 > 0.0);
        let (mut worst, mut decays_alone) = (0.0_f64, false);
        for (i, &ti) in t.iter().enumerate() {
            let v = v_at(i);
            let bound = lyapunov_bound(d.decay_rate, eps, v0, ti);
            assert!(
                v <= bound,
                "{kind} t = {ti}: V = {v:e} > bound (15) {bound:e}"
            );
            if i > 0 {
                // (At t = 0 the bound is V(0) itself.)
                worst = worst.max(v / bound);
            }
            // Without the eps term (exact adaptation, no uncertainty), the bound would not hold.
            decays_alone |= v > (-d.decay_rate * ti).exp() * v0;
        }
        eprintln!(
            "{kind}: lambda = {:.3} 1/s, eps = {eps}, V(0) = {v0:.3e}, max V / bound (15) = {worst:.3e}, \
             final ball {:.3e} m",
            d.decay_rate,
            d.final_ball.unwrap()
        );
        assert!(decays_alone, "{kind}: V never exceeded its pure decay");
        // The ball |e1| -> sqrt(2 eps / (lambda k_e)) contains the measured final error.
        let ball = d.final_ball.unwrap();
        assert!(
            result.metrics.final_error < ball,
            "{} vs {ball}",
            result.metrics.final_error
        );
    }
}
