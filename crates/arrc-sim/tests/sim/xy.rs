//! The X-Y stage: the loop is the single-axis loop twice, the contour errors are exact to 1 nm,
//! and the circular test's figures come out right on cases whose answer is known.

use arrc_sim::contour_index as ci;
use arrc_sim::{
    circular_hysteresis, run, run_xy, AxisName, AxisSpec, Contour, ContourAccumulator,
    ContourMetrics, ControllerKind, Direction, Disturbance, Fault, Hooks, Reference, RunOptions,
    Scenario, XyControllers, XyGeometry, XyRecording, XyScenario, PROFILE_BINS,
    REVERSAL_WINDOW_DEG,
};

/// An X-Y scenario whose X axis is `single` (its plant, sensors, disturbances, faults,
/// controller tables and seed) following `single`'s reference, and whose Y axis is held at 0.
fn x_as(single: &Scenario) -> XyScenario {
    XyScenario {
        name: "x-as-single".into(),
        description: String::new(),
        duration_s: single.duration_s,
        sample_rate_hz: single.sample_rate_hz,
        seed: single.seed,
        contour: Contour::Pair {
            x: single.reference,
            y: Reference::Constant { value: 0.0 },
        },
        geometry: XyGeometry::default(),
        x: AxisSpec {
            plant: single.plant.clone(),
            sensors: single.sensors.clone(),
            disturbances: single.disturbances.clone(),
            faults: single.faults.clone(),
            controller: single.controller.clone(),
        },
        y: AxisSpec::default(),
        cross_coupling: Default::default(),
    }
}

#[test]
fn with_y_at_rest_the_x_axis_is_the_single_axis_run_bit_for_bit() {
    // Noise on both sensors, a disturbance, and faults: every seeded stream and every fault
    // path of the axis is exercised.
    let mut single = Scenario::preset("noise").unwrap();
    single.duration_s = 2.0;
    single.disturbances = vec![
        Disturbance::Step {
            amplitude: 0.3,
            time: 1.2,
        },
        Disturbance::Sine {
            amplitude: 0.05,
            frequency_hz: 30.0,
            phase: 0.1,
        },
    ];
    single.faults = vec![
        Fault::EncoderGlitch {
            t_s: 0.5,
            duration_s: 1e-4,
            offset_m: 1e-4,
        },
        Fault::EncoderDropout {
            t_s: 0.9,
            duration_s: 0.002,
        },
    ];
    let xy = x_as(&single);
    for kind in ControllerKind::ALL {
        let one = run(&single, kind, &RunOptions::default(), Hooks::default()).unwrap();
        let two = run_xy(
            &xy,
            XyControllers::both(kind),
            &RunOptions::default(),
            XyRecording {
                trace_every: Some(1),
                progress: None,
                sinks: Vec::new(),
            },
        )
        .unwrap();
        let (a, b) = (&one.trace, &two.x.trace);
        assert_eq!(a.signals(), b.signals(), "{kind}");
        assert!(a.len() > 10_000);
        for s in a.signals() {
            let (ca, cb) = (a.signal(s.name).unwrap(), b.signal(s.name).unwrap());
            // The loop's reference columns come from the pair's X reference: equal as well.
            let same = ca.iter().zip(cb).all(|(p, q)| p.to_bits() == q.to_bits());
            assert!(
                same && ca.len() == cb.len(),
                "{kind}: column {} differs",
                s.name
            );
        }
        assert_eq!(a.estimate(), b.estimate(), "{kind}");
        assert_eq!(one.metrics, two.x.metrics, "{kind}");
        assert_eq!(one.faults, two.x.faults, "{kind}");
        assert_eq!(
            (one.held, one.saturated, one.rejected),
            (
                two.x.counts.held,
                two.x.counts.saturated,
                two.x.counts.rejected
            )
        );
        // The Y axis is held at its set point (within its encoder's resolution).
        let y = two.y.trace.signal("x1").unwrap();
        assert!(y.iter().all(|v| v.abs() < 5e-6), "{kind}: Y moved");
    }
}

/// The single-axis loop on the circle's X motion ([`Contour::x_reference`], the X axis's
/// scenario): the X axis of the `circle` run, bit for bit (the axes do not interact), so the
/// baseline of `benches/xy.rs` runs the very motion of the X-Y loop's X axis.
#[test]
fn the_single_axis_loop_on_the_circles_x_reference_is_its_x_axis_bit_for_bit() {
    let mut xy = XyScenario::preset("circle").unwrap();
    xy.duration_s = 1.5;
    let mut single = xy.axis(AxisName::X);
    single.reference = xy.contour.x_reference().unwrap();
    assert!(matches!(single.reference, Reference::Harmonic { .. }));
    for kind in [
        ControllerKind::Arc,
        ControllerKind::ArrcQ,
        ControllerKind::Pid,
    ] {
        let one = run(&single, kind, &RunOptions::default(), Hooks::default()).unwrap();
        let rec = XyRecording {
            trace_every: Some(1),
            progress: None,
            sinks: Vec::new(),
        };
        let two = run_xy(&xy, XyControllers::both(kind), &RunOptions::default(), rec).unwrap();
        let (a, b) = (&one.trace, &two.x.trace);
        assert_eq!(a.signals(), b.signals(), "{kind}");
        assert_eq!(a.len(), 15_000, "{kind}");
        for s in a.signals() {
            let (ca, cb) = (a.signal(s.name).unwrap(), b.signal(s.name).unwrap());
            let same = ca.iter().zip(cb).all(|(p, q)| p.to_bits() == q.to_bits());
            assert!(same && ca.len() == cb.len(), "{kind}: column {}", s.name);
        }
        // x_d is the contour's: the same column as the contour trace's.
        let xd = two.contour_column("x_d").unwrap();
        let yd = a.signal("y_d").unwrap();
        assert!(xd.iter().zip(yd).all(|(p, q)| p.to_bits() == q.to_bits()));
        assert_eq!(one.metrics, two.x.metrics, "{kind}");
        // It starts at rest on its path and moves: the circle's smooth start, then 10 mm.
        let v = a.signal("x2").unwrap();
        assert_eq!((yd[0], v[0]), (0.01, 0.0));
        assert!(yd.iter().any(|y| *y < -0.0099), "{kind}");
    }
    // The scenario file of the baseline's instruction counts is that scenario (10 s).
    let mut full = XyScenario::preset("circle").unwrap().axis(AxisName::X);
    full.reference = single.reference;
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../benches/scenarios");
    let file = Scenario::from_file(format!("{dir}/circle-x.toml")).unwrap();
    assert_eq!(file, full);
    // The earlier baseline's: the same with a plain sine.
    let sine = Scenario::from_file(format!("{dir}/circle-x-sine.toml")).unwrap();
    full.name = "circle.x-sine".into();
    full.reference = Reference::Sine {
        amplitude: 0.01,
        period: 1.0,
    };
    assert_eq!(sine, full);
    // Only a CCW circle's X axis (and a pair's) is a single-axis reference.
    let cw = Contour::Circle {
        centre: [0.0; 2],
        radius: 0.01,
        period: Some(1.0),
        feed_rate: None,
        direction: Direction::Cw,
        start_angle: 0.0,
        ramp_s: 0.25,
    };
    assert_eq!(cw.x_reference(), None);
    assert_eq!(
        XyScenario::preset("figure8").unwrap().contour.x_reference(),
        None
    );
}

/// Distance from `p` to the segment `a`–`b`, and the signed side (right of a → b positive).
fn segment(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> (f64, f64) {
    let d = [b[0] - a[0], b[1] - a[1]];
    let l2 = d[0] * d[0] + d[1] * d[1];
    let s = if l2 > 0.0 {
        (((p[0] - a[0]) * d[0] + (p[1] - a[1]) * d[1]) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let q = [a[0] + s * d[0], a[1] + s * d[1]];
    let e = [p[0] - q[0], p[1] - q[1]];
    let cross = d[0] * e[1] - d[1] * e[0];
    (e[0].hypot(e[1]), -cross)
}

/// Brute force: the nearest of the 2·10⁵ segments of the contour's steady-state period.
fn brute(contour: &Contour, start: f64, p: [f64; 2]) -> (f64, f64) {
    const N: usize = 200_000;
    let period = contour.period();
    let at = |i: usize| {
        let d = contour.eval(start + period * i as f64 / N as f64);
        [d.x.y_d, d.y.y_d]
    };
    let mut best = (f64::INFINITY, 0.0);
    let mut a = at(0);
    for i in 1..=N {
        let b = at(i);
        let s = segment(p, a, b);
        if s.0 < best.0 {
            best = s;
        }
        a = b;
    }
    best
}

#[test]
fn contour_errors_agree_with_a_brute_force_nearest_point_search_to_1_nm() {
    let contours = [
        Contour::default(),
        Contour::Circle {
            centre: [0.002, -0.001],
            radius: 0.015,
            period: Some(2.0),
            feed_rate: None,
            direction: Direction::Cw,
            start_angle: 0.7,
            ramp_s: 0.25,
        },
        XyScenario::preset("figure8").unwrap().contour,
        Contour::Pair {
            x: Reference::Sine {
                amplitude: 0.01,
                period: 1.0,
            },
            y: Reference::Cosine {
                amplitude: 0.004,
                period: 1.0,
            },
        },
    ];
    // A deterministic stream in [0, 1).
    let mut state = 0x2545_f491_4f6c_dd1d_u64;
    let mut uniform = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    for contour in contours {
        let start = 1.0; // after the smooth start: one whole period of the path
        let mut worst: f64 = 0.0;
        for i in 0..60 {
            // Desired points anywhere on the path, and near the figure-8's crossing.
            let t = if i % 4 == 0 {
                start + 0.5 * contour.period() * (i % 8 / 4) as f64 + 1e-3 * uniform()
            } else {
                start + contour.period() * uniform()
            };
            let d = contour.eval(t);
            let off = 5e-4;
            let p = [
                d.x.y_d + off * (2.0 * uniform() - 1.0),
                d.y.y_d + off * (2.0 * uniform() - 1.0),
            ];
            let got = contour.error(p, t);
            let (dist, side) = brute(&contour, start, p);
            worst = worst.max((got.abs() - dist).abs());
            assert!(
                (got.abs() - dist).abs() < 1e-9,
                "{contour:?} at t = {t}: {got} vs brute force {dist}"
            );
            if dist > 1e-7 && contour.circle().is_none() {
                assert_eq!(got > 0.0, side > 0.0, "{contour:?} sign at t = {t}");
            }
        }
        assert!(worst < 1e-9);
    }
}

/// Pushes one revolution of `path(φ)` (φ the nominal angle, `dir` the direction) sampled at
/// 10⁴ points into `acc` as revolution `rev`.
fn push_revolution(
    acc: &mut ContourAccumulator,
    rev: usize,
    dir: f64,
    path: impl Fn(f64) -> [f64; 2],
) {
    let n = 10_000;
    for i in 0..n {
        let phase = rev as f64 + i as f64 / n as f64;
        let phi = dir * std::f64::consts::TAU * phase;
        let p = path(phi);
        let e = p[0].hypot(p[1]) - 0.01;
        acc.push(phase, phase, p, e, 0.0, 0.0);
    }
}

fn synthetic(dir: f64, path: impl Fn(f64) -> [f64; 2] + Copy) -> ContourMetrics {
    let mut acc = ContourAccumulator::new(&Contour::default(), 10_000.0).unwrap();
    for rev in 0..3 {
        push_revolution(&mut acc, rev, dir, path);
    }
    acc.finish()
}

/// Orientation (degrees, in [0, 180)) of a profile's ellipse: the phase of its 2φ harmonic.
fn ellipse_axis_deg(profile: &[f64]) -> f64 {
    let (mut a, mut b) = (0.0, 0.0);
    for (i, r) in profile.iter().enumerate().filter(|(_, r)| r.is_finite()) {
        let phi = (i as f64 + 0.5).to_radians();
        a += r * (2.0 * phi).sin();
        b += r * (2.0 * phi).cos();
    }
    let deg = 0.5 * a.atan2(b).to_degrees();
    if deg < 0.0 {
        deg + 180.0
    } else {
        deg
    }
}

#[test]
fn a_pure_squareness_error_is_an_ellipse_at_45_degrees_without_hysteresis() {
    let alpha = 1e-3;
    let g = XyGeometry {
        squareness_rad: alpha,
        ..XyGeometry::default()
    };
    // The axes on a perfect circle; the tool through the out-of-square geometry.
    let square = |phi: f64| g.tool(0.01 * phi.cos(), 0.01 * phi.sin());
    let (ccw, cw) = (synthetic(1.0, square), synthetic(-1.0, square));
    for m in [&ccw, &cw] {
        let last = m.per_revolution.iter().rfind(|r| r.complete).unwrap();
        let c = last.circle.unwrap();
        // r ≈ R (1 + (α/2) sin 2φ): circular deviation R α, extremes at 45° and 135°.
        assert!(
            (c.circular_deviation - 0.01 * alpha).abs() < 0.01 * 0.01 * alpha,
            "{c:?}"
        );
        assert!((c.radial_max - 0.005 * alpha).abs() < 1e-8, "{c:?}");
        assert!((c.radial_min + 0.005 * alpha).abs() < 1e-8, "{c:?}");
        let profile = m.last_profile.as_ref().unwrap();
        assert_eq!(profile.len(), PROFILE_BINS);
        assert!((ellipse_axis_deg(profile) - 45.0).abs() < 0.5);
    }
    let h = circular_hysteresis(&cw, &ccw).unwrap();
    assert!(
        h < 1e-3 * 0.01 * alpha,
        "geometry alone has no hysteresis: {h}"
    );

    // A lag that shrinks one direction's circle and grows the other's by δ: hysteresis 2δ.
    let delta = 2e-6;
    let shrunk = |phi: f64| [(0.01 - delta) * phi.cos(), (0.01 - delta) * phi.sin()];
    let grown = |phi: f64| [(0.01 + delta) * phi.cos(), (0.01 + delta) * phi.sin()];
    let h = circular_hysteresis(&synthetic(-1.0, shrunk), &synthetic(1.0, grown)).unwrap();
    assert!((h - 2.0 * delta).abs() < 1e-12, "{h}");
}

/// Amplitude of a profile's 2φ harmonic, m.
fn harmonic2(profile: &[f64]) -> f64 {
    let (mut a, mut b, mut n) = (0.0, 0.0, 0.0);
    for (i, r) in profile.iter().enumerate().filter(|(_, r)| r.is_finite()) {
        let phi = (i as f64 + 0.5).to_radians();
        a += r * (2.0 * phi).sin();
        b += r * (2.0 * phi).cos();
        n += 1.0;
    }
    2.0 * a.hypot(b) / n
}

#[test]
fn a_simulated_out_of_square_stage_shows_its_ellipse_at_45_degrees() {
    let mut s = XyScenario::preset("circle").unwrap();
    s.duration_s = 3.0;
    let mut hysteresis = Vec::new();
    for alpha in [0.0, 1e-3] {
        s.geometry.squareness_rad = alpha;
        let mut figures = Vec::new();
        for dir in [Direction::Cw, Direction::Ccw] {
            if let Contour::Circle { direction, .. } = &mut s.contour {
                *direction = dir;
            }
            let r = run_xy(
                &s,
                XyControllers::both(ControllerKind::Arc),
                &RunOptions::default(),
                XyRecording::default(),
            )
            .unwrap();
            if alpha > 0.0 {
                let last = r.contour.last_profile.clone().unwrap();
                let axis = ellipse_axis_deg(&last);
                assert!((axis - 45.0).abs() < 5.0, "{dir:?}: ellipse at {axis}°");
                // The 2φ harmonic of the radial profile: R α / 2 = 5 µm from the geometry
                // (the controller's own contour error has little of it).
                let amplitude = harmonic2(&last);
                assert!(
                    (amplitude - 5e-6).abs() < 1e-6,
                    "{dir:?}: 2φ amplitude {amplitude}"
                );
            }
            figures.push(r.contour);
        }
        hysteresis.push(circular_hysteresis(&figures[0], &figures[1]).unwrap());
    }
    // The axes move the same with or without the squareness error (it is in the tool's
    // geometry only), and the ellipse is the same both ways: the hysteresis is the loop's own.
    assert!(
        (hysteresis[1] - hysteresis[0]).abs() < 1e-6,
        "hysteresis {hysteresis:?}"
    );
}

/// The first revolution, which the smooth start makes the longest (1.125 s on the preset), is
/// in its figures whole: its radial profile has every 1° bin (it lacked 315°-359° when the
/// accumulator kept a period's samples), and the first profile is that revolution's.
#[test]
fn the_first_revolution_with_its_smooth_start_keeps_every_sample() {
    let mut s = XyScenario::preset("circle").unwrap();
    s.duration_s = 2.5;
    let rec = XyRecording {
        trace_every: Some(1),
        ..XyRecording::default()
    };
    let r = run_xy(
        &s,
        XyControllers::both(ControllerKind::Arc),
        &RunOptions::default(),
        rec,
    )
    .unwrap();
    let m = &r.contour;
    assert_eq!(m.per_revolution[0].samples, 11_250);
    let first = m.first_profile.as_ref().unwrap();
    let missing: Vec<usize> = (0..first.len())
        .filter(|&b| !first[b].is_finite())
        .collect();
    assert!(missing.is_empty(), "bins without samples: {missing:?}");
    // Its 0° spike sees the window's both sides: the largest |error − median| within 5° of
    // +X over the revolution's samples, from the trace.
    let c = &r.contour_trace;
    let (xt, yt, eps) = (&c[ci::X_TOOL], &c[ci::Y_TOOL], &c[ci::CONTOUR_ERROR]);
    let centre = s.contour.circle().unwrap().0;
    let fig = m.per_revolution[0].circle.unwrap();
    let angle = |k: usize| (yt[k] - centre[1]).atan2(xt[k] - centre[0]).to_degrees();
    let spike = (0..11_250)
        .filter(|&k| angle(k).abs() <= REVERSAL_WINDOW_DEG)
        .map(|k| eps[k] - fig.median_error)
        .fold(0.0_f64, |m, e| if e.abs() > m.abs() { e } else { m });
    assert_eq!(fig.reversal_spikes[0].to_bits(), spike.to_bits());
}

#[test]
fn the_circle_preset_tracks_and_learning_reduces_the_contour_error() {
    let mut s = XyScenario::preset("circle").unwrap();
    s.duration_s = 4.0;
    let run = |c: XyControllers| {
        run_xy(&s, c, &RunOptions::default(), XyRecording::default())
            .unwrap()
            .contour
    };
    let pd = run(XyControllers::both(ControllerKind::Pid));
    let arc = run(XyControllers::both(ControllerKind::Arc));
    let cc = run(XyControllers::cross_coupled_pd());
    let last = |m: &ContourMetrics| m.per_revolution[2].max_contour_error;
    assert!(last(&arc) < last(&pd), "{} {}", last(&arc), last(&pd));
    assert!(
        last(&cc) < last(&pd),
        "cross-coupling: {} vs {}",
        last(&cc),
        last(&pd)
    );
    // 4 s less the smooth start's 1/8 revolution: 3 complete revolutions and a partial one.
    assert_eq!(pd.per_revolution.len(), 4);
    assert!(pd.per_revolution[2].complete && !pd.per_revolution[3].complete);
}

#[test]
fn x_y_controller_names_parse_and_bad_ones_are_refused() {
    assert_eq!(
        XyControllers::parse("pid-cc").unwrap(),
        XyControllers::cross_coupled_pd()
    );
    let c = XyControllers::parse("arc/pid").unwrap();
    assert_eq!(
        (c.x, c.y, c.cross_coupled),
        (ControllerKind::Arc, ControllerKind::Pid, false)
    );
    assert_eq!(c.to_string(), "arc/pid");
    let e = XyControllers::parse("nope").unwrap_err().to_string();
    assert!(e.contains("pid-cc") && e.contains("nope"), "{e}");
}

#[test]
fn the_example_x_y_scenario_loads_and_its_faults_name_their_axis() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/examples/scenarios/circle-cw.toml"
    );
    let s = XyScenario::from_file(path).unwrap();
    assert_eq!(s.contour.period(), 2.0);
    assert!(s.x.faults.is_empty() && s.y.faults.len() == 1);
    let r = run_xy(
        &s,
        XyControllers::both(ControllerKind::ArrcQ),
        &RunOptions {
            seed: None,
            duration_s: Some(3.5),
        },
        XyRecording::default(),
    )
    .unwrap();
    assert_eq!(r.x.faults.total(), 0);
    assert_eq!(r.y.faults.total(), 1, "the glitch is on Y only");
    // A bad value names its axis.
    let text = std::fs::read_to_string(path)
        .unwrap()
        .replace("t_s = 3.0", "t_s = -3.0");
    let e = XyScenario::from_toml_str(&text).unwrap_err().to_string();
    assert!(e.contains("y.faults[0]"), "{e}");
    // A mistyped field is named, at the axis's table, as on a single axis.
    let text = std::fs::read_to_string(path)
        .unwrap()
        .replace("t_s = 3.0", "t_s = \"3\"");
    let e = XyScenario::from_toml_str(&text).unwrap_err().to_string();
    assert!(
        e.contains("[[y.faults]]") && e.contains("faults[0].t_s"),
        "{e}"
    );
    // A feed rate whose period is no whole number of samples: refused for a learning
    // controller, naming the contour's period.
    let mut s = s;
    s.contour = Contour::Circle {
        centre: [0.0; 2],
        radius: 0.02,
        period: None,
        feed_rate: Some(0.05),
        direction: Direction::Cw,
        start_angle: 0.0,
        ramp_s: 0.5,
    };
    let e = run_xy(
        &s,
        XyControllers::both(ControllerKind::ArrcQ),
        &RunOptions::default(),
        XyRecording::default(),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("contour.period"), "{e}");
}
