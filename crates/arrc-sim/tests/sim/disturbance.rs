use arrc_sim::{Disturbance, DisturbanceSet, Scenario};

#[test]
fn sine_value() {
    let mut set = DisturbanceSet::new(
        &[Disturbance::Sine {
            amplitude: 0.2,
            frequency_hz: 100.0,
            phase: 0.0,
        }],
        1e-4,
        0,
    )
    .unwrap();
    assert_eq!(set.value(0.0), 0.0);
    assert!((set.value(0.0025) - 0.2).abs() < 1e-15);
    assert!((set.value(0.0075) + 0.2).abs() < 1e-15);
    let t = 0.123_f64;
    let expected = 0.2 * (2.0 * std::f64::consts::PI * 100.0 * t).sin();
    assert!((set.value(t) - expected).abs() < 1e-15);
}

#[test]
fn step_lands_on_its_sample() {
    let scenario = Scenario::preset("tracking-step").unwrap();
    let mut set = scenario.build_disturbances().unwrap();
    assert_eq!(set.value(scenario.time(39_999)), 0.0);
    assert_eq!(set.value(scenario.time(40_000)), 0.5);
    assert_eq!(set.value(scenario.time(59_999)), 0.5);
}

#[test]
fn sources_add_up() {
    let mut set = DisturbanceSet::new(
        &[
            Disturbance::Step {
                amplitude: 1.0,
                time: 0.0,
            },
            Disturbance::Sine {
                amplitude: 0.5,
                frequency_hz: 1.0,
                phase: std::f64::consts::FRAC_PI_2,
            },
        ],
        1e-3,
        0,
    )
    .unwrap();
    assert!((set.value(0.0) - 1.5).abs() < 1e-15);
    assert!(DisturbanceSet::none().is_empty());
}

fn noise_run(seed: u64, offset: u64, n: usize) -> Vec<f64> {
    let mut set = DisturbanceSet::new(
        &[Disturbance::Noise {
            std: 0.05,
            cutoff_hz: 50.0,
            seed_offset: offset,
        }],
        1e-4,
        seed,
    )
    .unwrap();
    (0..n).map(|k| set.value(k as f64 * 1e-4)).collect()
}

#[test]
fn noise_is_deterministic_per_seed_and_differs_across_seeds() {
    let a = noise_run(11, 0, 1000);
    assert_eq!(a, noise_run(11, 0, 1000));
    assert_ne!(a, noise_run(12, 0, 1000));
    assert_ne!(a, noise_run(11, 1, 1000));
    // reset restarts the sequence
    let mut set = DisturbanceSet::new(
        &[Disturbance::Noise {
            std: 0.05,
            cutoff_hz: 50.0,
            seed_offset: 0,
        }],
        1e-4,
        11,
    )
    .unwrap();
    let first: Vec<f64> = (0..10).map(|k| set.value(k as f64)).collect();
    set.reset();
    let again: Vec<f64> = (0..10).map(|k| set.value(k as f64)).collect();
    assert_eq!(first, again);
    assert_eq!(&first[..], &a[..10]);
}

#[test]
fn noise_std_and_bandwidth_are_right() {
    let x = noise_run(5, 0, 400_000);
    let n = x.len() as f64;
    let mean = x.iter().sum::<f64>() / n;
    let std = (x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n).sqrt();
    assert!((std / 0.05 - 1.0).abs() < 0.1, "std {std}");
    // lag-1 correlation of the AR(1) filter: a = exp(-2π 50 Ts) ≈ 0.969
    let c1 = x
        .windows(2)
        .map(|w| (w[0] - mean) * (w[1] - mean))
        .sum::<f64>()
        / (n - 1.0);
    let a = (-2.0 * std::f64::consts::PI * 50.0 * 1e-4).exp();
    assert!(
        (c1 / (std * std) - a).abs() < 0.01,
        "rho {}",
        c1 / (std * std)
    );
}

#[test]
fn bad_disturbances_are_named() {
    let err = DisturbanceSet::new(
        &[
            Disturbance::Step {
                amplitude: 1.0,
                time: 0.0,
            },
            Disturbance::Noise {
                std: -1.0,
                cutoff_hz: 10.0,
                seed_offset: 0,
            },
        ],
        1e-4,
        0,
    )
    .unwrap_err()
    .to_string();
    assert!(err.contains("disturbances[1].std"), "{err}");
    let err = DisturbanceSet::new(
        &[Disturbance::Noise {
            std: 1.0,
            cutoff_hz: 0.0,
            seed_offset: 0,
        }],
        1e-4,
        0,
    )
    .unwrap_err()
    .to_string();
    assert!(
        err.contains("disturbances[0].cutoff_hz") && err.contains("> 0"),
        "{err}"
    );
}
