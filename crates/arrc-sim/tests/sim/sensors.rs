use arrc_sim::{SensorParams, Sensors};

#[test]
fn quantiser_and_velocity_on_a_ramp() {
    let ts = 1e-4;
    let mut s = Sensors::new(SensorParams::default(), ts, 0).unwrap();
    let mut counts = Vec::new();
    for k in 0..40i64 {
        // 0.4 µm per sample: 0.4 k never lies on a rounding boundary.
        let m = s.measure(k as f64 * 0.4e-6);
        let expected = (4 * k + 5).div_euclid(10); // round(0.4 k)
        assert_eq!((m.y / 1e-6).round() as i64, expected, "k {k}");
        assert!((m.y - expected as f64 * 1e-6).abs() < 1e-18);
        counts.push(expected);
        let n = k.min(4);
        let v = if n == 0 {
            0.0
        } else {
            (expected - counts[(k - n) as usize]) as f64 * 1e-6 / (n as f64 * ts)
        };
        assert!((m.v - v).abs() < 1e-12, "k {k}: {} vs {v}", m.v);
    }
}

#[test]
fn velocity_of_an_exact_count_ramp() {
    let ts = 1e-4;
    let mut s = Sensors::new(SensorParams::default(), ts, 0).unwrap();
    for k in 0..20 {
        let m = s.measure(k as f64 * 3e-6);
        if k > 0 {
            assert!((m.v - 0.03).abs() < 1e-12, "k {k}: {}", m.v);
        } else {
            assert_eq!(m.v, 0.0);
        }
    }
}

#[test]
fn window_of_one_is_the_backward_difference() {
    let params = SensorParams {
        velocity_window: 1,
        ..SensorParams::default()
    };
    let mut s = Sensors::new(params, 1e-3, 0).unwrap();
    s.measure(0.0);
    s.measure(5e-6);
    let m = s.measure(12e-6);
    assert!((m.v - 7e-3).abs() < 1e-12);
    assert_eq!(m.y, 12e-6);
}

#[test]
fn rounding_is_to_nearest() {
    let mut s = Sensors::new(SensorParams::default(), 1e-4, 0).unwrap();
    assert_eq!(s.measure(1.49e-6).y, 1e-6);
    assert_eq!(s.measure(1.51e-6).y, 2e-6);
    assert_eq!(s.measure(-1.51e-6).y, -2e-6);
}

#[test]
fn position_noise_is_seeded_and_has_its_std() {
    let params = SensorParams {
        resolution: 0.0,
        position_noise_std: 1e-6,
        ..SensorParams::default()
    };
    let run = |seed| {
        let mut s = Sensors::new(params.clone(), 1e-4, seed).unwrap();
        (0..20_000).map(|_| s.measure(0.0).y).collect::<Vec<_>>()
    };
    let a = run(3);
    assert_eq!(a, run(3));
    assert_ne!(a, run(4));
    let std = (a.iter().map(|y| y * y).sum::<f64>() / a.len() as f64).sqrt();
    assert!((std / 1e-6 - 1.0).abs() < 0.03, "{std}");
}

#[test]
fn velocity_noise_is_added() {
    let params = SensorParams {
        velocity_noise_std: 1e-3,
        ..SensorParams::default()
    };
    let mut s = Sensors::new(params, 1e-4, 1).unwrap();
    let v: Vec<f64> = (0..20_000).map(|_| s.measure(0.0).v).collect();
    let std = (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt();
    assert!((std / 1e-3 - 1.0).abs() < 0.03, "{std}");
}

#[test]
fn bad_sensor_parameters_are_named() {
    let bad = SensorParams {
        velocity_window: 0,
        ..SensorParams::default()
    };
    let msg = Sensors::new(bad, 1e-4, 0).unwrap_err().to_string();
    assert!(msg.contains("sensors.velocity_window"), "{msg}");
    let bad = SensorParams {
        position_noise_std: -1.0,
        ..SensorParams::default()
    };
    let msg = Sensors::new(bad, 1e-4, 0).unwrap_err().to_string();
    assert!(
        msg.contains("sensors.position_noise_std") && msg.contains("[0, 0.01] m"),
        "{msg}"
    );
}
