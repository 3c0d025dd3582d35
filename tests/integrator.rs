//! The plant's integrators (docs/model.md § Plant, "Integration") on the paper's experiments:
//! `adaptive` against the default `rk4x4` (RK4, 4 sub-steps in every sample) and against a
//! reference, RK4 with [`REFERENCE_SUBSTEPS`] sub-steps in every sample, whose own convergence
//! is [`the_reference_is_converged`]'s.
//!
//! Closed loop, with the encoder's quantisation off (`sensors.resolution = 0`) the loop is a
//! continuous map of the plant's state, so the true position x1 of two integrators can be
//! compared sample by sample: within 1 nm. With the 1 µm encoder on, one flipped rounding forks
//! two closed loops, so only the table's final errors are compared (within 2 %, or the row is
//! named below). Open loop, the inputs of a closed loop are replayed through the plant alone
//! (`replayed_inputs_*`): the integrator's own accuracy, with no loop to amplify a difference.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use arrc_sim::{
    apply_override, paper_experiments, run, ControllerKind, Experiment, Hooks, Integrator, Profile,
    RunOptions, RunResult, Scenario, System,
};

/// `e`'s scenario on `profile` with `plant.integrator` and `plant.substeps` set by the path a
/// user would use (`--set`), and the encoder's quantisation off when `exact`.
fn scenario(
    e: &Experiment,
    profile: Profile,
    integrator: Integrator,
    substeps: i64,
    exact: bool,
) -> Scenario {
    let mut s = e.scenario(profile).unwrap();
    let set = |s: &mut Scenario, k: &str, v: toml::Value| {
        apply_override(s, e.controller, k, v).unwrap();
    };
    set(
        &mut s,
        "plant.integrator",
        toml::Value::String(integrator.name().into()),
    );
    set(&mut s, "plant.substeps", toml::Value::Integer(substeps));
    if exact {
        set(&mut s, "sensors.resolution", toml::Value::Float(0.0));
    }
    assert_eq!(s.plant.integrator, integrator);
    s
}

fn sim(s: &Scenario, e: &Experiment) -> RunResult {
    run(s, e.controller, &RunOptions::default(), Hooks::default()).unwrap()
}

/// max over the samples of |x1_a − x1_b|, m (NaN if either is NaN somewhere).
fn max_dx1(a: &RunResult, b: &RunResult) -> f64 {
    max_abs_diff(a.trace.signal("x1").unwrap(), b.trace.signal("x1").unwrap())
}

/// Sub-steps of the reference, RK4 in every sample: 256 (a sub-step of 0.39 µs at 10 kHz).
/// Against RK4 with 1 024 sub-steps ([`the_reference_is_converged`]) it is within 4.0e-13 m
/// closed loop on every row, and within 1.5e-14 m and 2.0e-10 m/s after one sample; RK4 with 64
/// sub-steps, the reference before, is 1.4e-9 m off closed loop (paper `regulation` DTRC) and
/// 4.8e-11 m and 5.7e-7 m/s after one sample: where the stage sticks and slips, the friction
/// sign's transition is crossed within a few of its sub-steps.
const REFERENCE_SUBSTEPS: u32 = 256;

/// The motor experiments of `arrc-sim paper` (the first-order system has its own integrator).
fn motor_experiments() -> Vec<Experiment> {
    paper_experiments()
        .into_iter()
        .filter(|e| Scenario::preset(e.scenario).unwrap().system == System::Motor)
        .collect()
}

/// Quantisation off, ideal profile, the presets without noise (the loops that do not amplify a
/// difference of integration: there `rk4x4` itself is within 1 nm of the reference,
/// except ARC, ARRC and arrc-q on `tracking-step`, 1.3-3.5 nm): every experiment's x1 within
/// 1 nm of `rk4x4` (measured: at most 1.2e-15 m; 7.3e-11 m before the sliding samples' Taylor
/// series).
#[test]
fn adaptive_x1_is_within_1_nm_of_rk4x4() {
    let mut worst = 0.0_f64;
    for e in motor_experiments() {
        if e.scenario == "noise" {
            continue;
        }
        let profile = Profile::Ideal;
        let adaptive = sim(&scenario(&e, profile, Integrator::Adaptive, 4, true), &e);
        let rk4x4 = sim(&scenario(&e, profile, Integrator::Rk4x4, 4, true), &e);
        let d = max_dx1(&adaptive, &rk4x4);
        println!("{:<16} {:<12} max |dx1| {d:.3e} m", e.scenario, e.label);
        assert!(d <= 1e-9, "{} {}: {d:e} m", e.scenario, e.label);
        worst = worst.max(d);
    }
    println!("worst: {worst:.3e} m");
}

/// Quantisation off, every motor experiment on both profiles against the reference (RK4 with
/// [`REFERENCE_SUBSTEPS`] sub-steps in every sample): `adaptive` within 1 nm where `rk4x4` is,
/// and elsewhere no farther from the reference than `rk4x4` is (+5 %). The rows where `rk4x4`
/// is farther than 1 nm are the loops that amplify any difference (position and velocity noise,
/// the plain ARRC's and DTRC's high gains at high frequency; docs/model.md § Plant). About
/// 30 s: `cargo test --release --test integrator against_the_reference_is -- --ignored
/// --nocapture`.
#[test]
#[ignore]
fn adaptive_x1_against_the_reference_is_as_rk4x4() {
    let mut failed = Vec::new();
    let mut over = 0;
    let n = i64::from(REFERENCE_SUBSTEPS);
    for profile in Profile::ALL {
        for e in motor_experiments() {
            let adaptive = sim(&scenario(&e, profile, Integrator::Adaptive, 4, true), &e);
            let rk4x4 = sim(&scenario(&e, profile, Integrator::Rk4x4, 4, true), &e);
            let reference = sim(&scenario(&e, profile, Integrator::Rk4x4, n, true), &e);
            let to_ref = max_dx1(&adaptive, &reference);
            let rk4x4_to_ref = max_dx1(&rk4x4, &reference);
            let to_rk4x4 = max_dx1(&adaptive, &rk4x4);
            println!(
                "{profile:?} {:<16} {:<12} max |dx1|: adaptive to RK4x{n} {to_ref:.3e} m, rk4x4 \
                 to RK4x{n} {rk4x4_to_ref:.3e} m, adaptive to rk4x4 {to_rk4x4:.3e} m",
                e.scenario, e.label,
            );
            let ok = if rk4x4_to_ref <= 1e-9 {
                to_ref <= 1e-9 && to_rk4x4 <= 1e-9
            } else {
                over += 1;
                to_ref <= 1.05 * rk4x4_to_ref
            };
            if !ok {
                failed.push(format!("{profile:?} {} {}", e.scenario, e.label));
            }
        }
    }
    println!("rows where rk4x4 is over 1 nm from RK4x{n}: {over}");
    assert!(failed.is_empty(), "{failed:?}");
}

/// The reference is converged: with the quantisation off, every motor experiment on both
/// profiles, RK4 with [`REFERENCE_SUBSTEPS`] sub-steps against RK4 with 1 024, closed loop
/// (x1 within 1e-12 m over the run; measured 4.0e-13 m, paper `regulation` ARRC) and over one
/// sample from every state of the `rk4x4` closed loop (x1 within 1e-13 m and x2 within 1e-9 m/s;
/// measured 1.5e-14 m and 2.0e-10 m/s, paper `regulation` DTRC). On the two stiffest rows,
/// paper `regulation` DTRC and ARRC, RK4 with 1 024 sub-steps is itself within 1e-15 m and
/// 1e-11 m/s of RK4 with 4 096 over one sample (measured 4.2e-17 m and 7.5e-13 m/s). Printed
/// beside: `rk4x4`'s and RK4 with 16 and 64 sub-steps' distances to the same. About 5 min:
/// `cargo test --release --test integrator converged -- --ignored --nocapture`.
#[test]
#[ignore]
fn the_reference_is_converged() {
    const FINE: u32 = 1024;
    // Over the bound, or NaN.
    let over = |d: f64, bound: f64| d.is_nan() || d > bound;
    let mut failed = Vec::new();
    let (mut closed_worst, mut x1_worst, mut x2_worst) = (0.0_f64, 0.0_f64, 0.0_f64);
    for profile in Profile::ALL {
        for e in motor_experiments() {
            let x1_of = |n: u32| {
                let s = scenario(&e, profile, Integrator::Rk4x4, i64::from(n), true);
                sim(&s, &e).trace.signal("x1").unwrap().to_vec()
            };
            let fine = x1_of(FINE);
            let closed = |n| max_abs_diff(&x1_of(n), &fine);
            let s = scenario(&e, profile, Integrator::Rk4x4, 4, true);
            let recorded = sim(&s, &e);
            let c4 = max_abs_diff(recorded.trace.signal("x1").unwrap(), &fine);
            let (c64, c_ref) = (closed(64), closed(REFERENCE_SUBSTEPS));
            // One sample from every state of the rk4x4 closed loop.
            let one = |n| replay(&s, Integrator::Rk4x4, n, &recorded, 1);
            let fine_one = one(FINE);
            let dist = |n| {
                let a = one(n);
                let dx1 = max_abs_diff(&a.0, &fine_one.0);
                (dx1, max_abs_diff(&a.1, &fine_one.1))
            };
            let ((o4, v4), (o16, v16), (o64, v64)) = (dist(4), dist(16), dist(64));
            let (o_ref, v_ref) = dist(REFERENCE_SUBSTEPS);
            let stiffest = profile == Profile::Paper
                && e.scenario == "regulation"
                && matches!(e.controller, ControllerKind::Dtrc | ControllerKind::Arrc);
            if stiffest {
                let finest = one(4 * FINE);
                let dx1 = max_abs_diff(&fine_one.0, &finest.0);
                let dx2 = max_abs_diff(&fine_one.1, &finest.1);
                println!(
                    "RK4x{FINE} to RK4x{} over one sample: {dx1:.1e} m, {dx2:.1e} m/s",
                    4 * FINE
                );
                if over(dx1, 1e-15) || over(dx2, 1e-11) {
                    failed.push(format!(
                        "{profile:?} {} {}: RK4x{FINE}",
                        e.scenario, e.label
                    ));
                }
            }
            println!(
                "{profile:?} {:<16} {:<12} to RK4x{FINE}: closed loop x1: rk4x4 {c4:.1e}, RK4x64 \
                 {c64:.1e}, RK4x{REFERENCE_SUBSTEPS} {c_ref:.1e} m | one sample x1, x2: rk4x4 \
                 {o4:.1e} m {v4:.1e} m/s, RK4x16 {o16:.1e} {v16:.1e}, RK4x64 {o64:.1e} \
                 {v64:.1e}, RK4x{REFERENCE_SUBSTEPS} {o_ref:.1e} {v_ref:.1e}",
                e.scenario, e.label,
            );
            if over(c_ref, 1e-12) || over(o_ref, 1e-13) || over(v_ref, 1e-9) {
                failed.push(format!("{profile:?} {} {}", e.scenario, e.label));
            }
            closed_worst = closed_worst.max(c_ref);
            x1_worst = x1_worst.max(o_ref);
            x2_worst = x2_worst.max(v_ref);
        }
    }
    println!(
        "worst RK4x{REFERENCE_SUBSTEPS} to RK4x{FINE}: closed loop {closed_worst:.2e} m, one \
         sample {x1_worst:.2e} m and {x2_worst:.2e} m/s"
    );
    assert!(failed.is_empty(), "not converged: {failed:?}");
}

/// The 1 µm encoder on (the paper table as `arrc-sim paper` prints it): `adaptive`'s final
/// errors against `rk4x4`'s, row by row, on both profiles. One flipped count forks two closed
/// loops, so a final error (a maximum over the last period of a loop that sees 1 µm counts)
/// moves with any change of the integration at the 1e-12 m level: the same rows move as much
/// between `rk4x4` and RK4 with 8 sub-steps in every sample (printed beside). A row may move by
/// more than 2 % only by less than one encoder count (1 µm), or, for the plain ARRC whose
/// learning amplifies such differences over the run (README, "Why ARRC does not converge
/// here"), by less than 20 %.
#[test]
fn adaptive_moves_the_paper_tables_final_errors_by_at_most_2_percent_or_a_count() {
    let mut failed = Vec::new();
    for profile in Profile::ALL {
        for e in motor_experiments() {
            let run = |i, n| {
                sim(&scenario(&e, profile, i, n, false), &e)
                    .metrics
                    .final_error
            };
            let (new, old) = (run(Integrator::Adaptive, 4), run(Integrator::Rk4x4, 4));
            let finer = run(Integrator::Rk4x4, 8);
            let moved = new / old - 1.0;
            println!(
                "{profile:?} {:<16} {:<12} final {:.3} um, rk4x4 {:.3} um: {:+.2} % ({:+.3} um); \
                 RK4x8 {:.3} um: {:+.2} %",
                e.scenario,
                e.label,
                new * 1e6,
                old * 1e6,
                100.0 * moved,
                (new - old) * 1e6,
                finer * 1e6,
                100.0 * (finer / old - 1.0),
            );
            let plain_arrc = e.controller == ControllerKind::Arrc;
            let ok = moved.abs() <= 0.02
                || (new - old).abs() < 1e-6
                || (plain_arrc && moved.abs() <= 0.2);
            if !ok {
                failed.push(format!("{profile:?} {} {}", e.scenario, e.label));
            }
        }
    }
    assert!(
        failed.is_empty(),
        "moved by more than 2 % and a count: {failed:?}"
    );
}

/// The true position x1 and velocity x2 at the end of every sample when the plant of `s`,
/// integrated by `integrator` with `substeps`, is driven open loop by the inputs and
/// disturbances of the `recorded` run, one pair a sample: [`Plant::step`](arrc_sim::Plant)
/// exactly as the closed loop calls it (`Axis::advance`: the disturbance `d` at `t_k` and the
/// input `u_applied`, after saturation and an active `actuator-limit`, both held over the
/// sample). At the start of every `window` samples the state is set back to the recorded one
/// (`x1`, `x2`), so that an error of integration has at most `window` samples to grow: open
/// loop the position is an integrator and the sticking near a reversal is sensitive to the
/// velocity, so over a whole run an open loop drifts (measured: by up to 0.17 m between `rk4x4`
/// and the reference).
fn replay(
    s: &Scenario,
    integrator: Integrator,
    substeps: u32,
    recorded: &RunResult,
    window: usize,
) -> (Vec<f64>, Vec<f64>) {
    let signal = |name| recorded.trace.signal(name).unwrap();
    let (u, d, x1, x2) = (signal("u_applied"), signal("d"), signal("x1"), signal("x2"));
    let mut s = s.clone();
    s.plant.integrator = integrator;
    s.plant.substeps = substeps;
    let mut plant = s.build_plant().unwrap();
    let ts = s.sample_time();
    (0..u.len())
        .map(|k| {
            if k % window == 0 {
                plant.set_state(x1[k], x2[k]);
            }
            let out = plant.step(u[k], d[k], ts);
            (out.x1, out.x2)
        })
        .unzip()
}

/// max over the samples of |a − b|, NaN if either is NaN somewhere (`f64::max` would skip a
/// NaN, and a run gone NaN would pass every bound).
fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter().zip(b).fold(0.0_f64, |m, (p, q)| {
        let d = (p - q).abs();
        if m.is_nan() || d.is_nan() {
            f64::NAN
        } else {
            m.max(d)
        }
    })
}

/// Window of samples up to which the replay is within 1 nm of `rk4x4` (0.1 s at 10 kHz).
const REPLAY_WINDOW: usize = 1000;

/// Every motor experiment on both profiles, with the encoder's quantisation off (`exact`) or
/// on, run closed loop with `rk4x4`, then its inputs replayed ([`replay`]) in each of
/// `windows` (samples; 0 = the whole run) with `adaptive` and `rk4x4`, and with the reference
/// (RK4 over [`REFERENCE_SUBSTEPS`] sub-steps) when `with_reference`. Prints, per window,
/// adaptive's distance to the reference and rk4x4's to the reference (when `with_reference`)
/// and adaptive's to rk4x4 (max over the samples of |Δx1|, m), and returns the rows where adaptive is farther than 1 nm from
/// `rk4x4` within a window of at most [`REPLAY_WINDOW`] samples.
fn replay_rows(exact: bool, windows: &[usize], with_reference: bool) -> Vec<String> {
    let mut failed = Vec::new();
    let mut worst = vec![(0.0_f64, 0.0_f64, 0.0_f64); windows.len()];
    for profile in Profile::ALL {
        for e in motor_experiments() {
            let s = scenario(&e, profile, Integrator::Rk4x4, 4, exact);
            let closed = sim(&s, &e);
            let x1 = closed.trace.signal("x1").unwrap();
            let row = format!("{profile:?} {} {}", e.scenario, e.label);
            let mut line = format!(
                "{:<5} {:<16} {:<12}",
                format!("{profile:?}"),
                e.scenario,
                e.label
            );
            for (&w, worst) in windows.iter().zip(&mut worst) {
                let window = if w == 0 { x1.len() } else { w };
                let rk4x4 = replay(&s, Integrator::Rk4x4, 4, &closed, window).0;
                assert!(
                    rk4x4[..x1.len() - 1] == x1[1..],
                    "{row}: the replay is not the closed loop's plant",
                );
                let adaptive = replay(&s, Integrator::Adaptive, 4, &closed, window).0;
                let to_rk4x4 = max_abs_diff(&adaptive, &rk4x4);
                if window <= REPLAY_WINDOW && (to_rk4x4.is_nan() || to_rk4x4 > 1e-9) {
                    failed.push(format!("{row} (window {window})"));
                }
                worst.2 = worst.2.max(to_rk4x4);
                if with_reference {
                    let reference =
                        replay(&s, Integrator::Rk4x4, REFERENCE_SUBSTEPS, &closed, window).0;
                    let to_ref = max_abs_diff(&adaptive, &reference);
                    let rk4x4_to_ref = max_abs_diff(&rk4x4, &reference);
                    line += &format!(" | {w}: {to_ref:.1e} {rk4x4_to_ref:.1e} {to_rk4x4:.1e}");
                    worst.0 = worst.0.max(to_ref);
                    worst.1 = worst.1.max(rk4x4_to_ref);
                } else {
                    line += &format!(" | {w}: {to_rk4x4:.1e}");
                }
            }
            println!("{line}");
        }
    }
    for (w, (a, b, c)) in windows.iter().zip(worst) {
        if with_reference {
            println!(
                "worst, window {w}: adaptive to the reference {a:.2e} m, rk4x4 to the reference \
                 {b:.2e} m, adaptive to rk4x4 {c:.2e} m"
            );
        } else {
            println!("worst, window {w}: adaptive to rk4x4 {c:.2e} m");
        }
    }
    failed
}

/// The accuracy of the integrator itself, where it is well defined: no feedback to amplify
/// a difference of rounding. With the encoder's quantisation off, the inputs of every motor
/// experiment's `rk4x4` closed loop on both profiles are replayed open loop through
/// [`Plant::step`](arrc_sim::Plant) from the recorded state every 1, 10 and 1000 samples:
/// `adaptive` is within 1 nm of `rk4x4` (measured: at most 8.8e-14 m; 8.9e-13 m before the
/// sliding samples' Taylor series). Against the reference, where `rk4x4` itself is farther
/// than 1 nm on 13 of the 38 rows after one sample and on 22 after 10 (its sub-step is 1.2
/// times the friction sign's time constant, so the sticking near a reversal is integrated to a
/// few %), and `adaptive`, which integrates those samples exactly as `rk4x4`, as far, see
/// [`replayed_inputs_against_the_reference`] (docs/model.md § Plant). A few seconds.
#[test]
fn replayed_inputs_adaptive_x1_is_within_1_nm_of_rk4x4() {
    let failed = replay_rows(true, &[1, 10, REPLAY_WINDOW], false);
    assert!(failed.is_empty(), "over 1 nm from rk4x4: {failed:?}");
}

/// As [`replayed_inputs_adaptive_x1_is_within_1_nm_of_rk4x4`], with the quantisation off and
/// with the 1 µm encoder on, with windows up to the whole run (asserted only up to
/// [`REPLAY_WINDOW`]: open loop, two integrators drift apart), and with `adaptive`'s and
/// `rk4x4`'s distances to the reference printed beside (the table of docs/model.md § Plant).
/// About 5 min: `cargo test --release --test integrator replayed -- --ignored --nocapture`.
#[test]
#[ignore]
fn replayed_inputs_against_the_reference() {
    let windows = [1, 10, 100, REPLAY_WINDOW, 10_000, 0];
    let mut failed = replay_rows(true, &windows, true);
    failed.extend(replay_rows(false, &windows, true));
    assert!(failed.is_empty(), "over 1 nm from rk4x4: {failed:?}");
}
