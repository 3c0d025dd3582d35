use arrc_sim::{compute_metrics, SimError};

#[test]
fn hand_computed_example() {
    let t: Vec<f64> = (0..8).map(|k| k as f64 * 0.25).collect();
    let e1 = [4.0, -3.0, 2.0, 1.0, 0.5, -0.5, 0.25, 0.1];
    let u = [0.0, 1.0, 3.0, 3.0, 2.0, 2.0, 2.0, 4.0];
    let m = compute_metrics(&t, &e1, &u, 1.0).unwrap();
    assert_eq!(m.per_period.len(), 2);
    let (p0, p1) = (m.per_period[0], m.per_period[1]);
    assert_eq!((p0.samples, p1.samples), (4, 4));
    assert!(p0.complete && p1.complete);
    assert_eq!(p0.max_abs_e1, 4.0);
    assert!((p0.rms_e1 - 7.5f64.sqrt()).abs() < 1e-15);
    assert!((p0.rms_du - (5.0f64 / 3.0).sqrt()).abs() < 1e-15);
    assert_eq!(p1.max_abs_e1, 0.5);
    assert!((p1.rms_e1 - (0.5725f64 / 4.0).sqrt()).abs() < 1e-15);
    assert!((p1.rms_du - 1.25f64.sqrt()).abs() < 1e-15);
    assert_eq!(p1.start_time, 1.0);
    assert_eq!(m.transient, 4.0);
    assert_eq!(m.final_error, 0.5);
    assert_eq!(m.convergence_time, 0.75);
    assert!((m.chattering - (10.0f64 / 7.0).sqrt()).abs() < 1e-15);
}

#[test]
fn periods_of_a_sampled_run_are_complete() {
    // 5 s at 10 kHz, t_k = k / fs for k < 50 000: 5 complete periods of 10 000 samples.
    let n = 50_000;
    let t: Vec<f64> = (0..n).map(|k| k as f64 / 10_000.0).collect();
    let e1: Vec<f64> = t.iter().map(|&t| 1e-5 * (-3.0 * t).exp()).collect();
    let u = vec![0.0; n];
    let m = compute_metrics(&t, &e1, &u, 1.0).unwrap();
    assert_eq!(m.per_period.len(), 5);
    assert!(m
        .per_period
        .iter()
        .all(|p| p.complete && p.samples == 10_000));
    assert_eq!(m.transient, 1e-5);
    let final_error = 1e-5 * (-12.0f64).exp();
    assert!((m.final_error - final_error).abs() < 1e-20);
    // |e1| ≤ 2 final from t = 4 - ln 2 / 3 on
    let expected = 4.0 - 2f64.ln() / 3.0;
    assert!(
        (m.convergence_time - expected).abs() <= 1e-4,
        "{}",
        m.convergence_time
    );
    assert_eq!(m.chattering, 0.0);
}

#[test]
fn trailing_partial_period_is_not_complete() {
    let t: Vec<f64> = (0..15).map(|k| k as f64 * 0.1).collect();
    let e1 = vec![1.0; 15];
    let u = vec![0.0; 15];
    let m = compute_metrics(&t, &e1, &u, 1.0).unwrap();
    assert_eq!(m.per_period.len(), 2);
    assert!(m.per_period[0].complete);
    assert!(!m.per_period[1].complete);
    assert_eq!(m.per_period[1].samples, 5);
}

#[test]
fn short_and_bad_input() {
    assert!(matches!(
        compute_metrics(&[], &[], &[], 1.0),
        Err(SimError::EmptyInput)
    ));
    assert!(matches!(
        compute_metrics(&[0.0, 1.0], &[0.0], &[0.0, 1.0], 1.0),
        Err(SimError::LengthMismatch { t: 2, e1: 1, u: 2 })
    ));
    let msg = compute_metrics(&[0.0], &[0.0], &[0.0], 0.0)
        .unwrap_err()
        .to_string();
    assert!(msg.contains("period_s"), "{msg}");
    let m = compute_metrics(&[0.0], &[-2.0], &[1.0], 1.0).unwrap();
    assert_eq!(m.per_period.len(), 1);
    assert!(!m.per_period[0].complete);
    assert_eq!((m.transient, m.final_error, m.chattering), (2.0, 2.0, 0.0));
    assert_eq!(m.convergence_time, 0.0);
}

#[test]
fn metrics_serialise_to_json() {
    let m = compute_metrics(&[0.0, 0.5], &[1.0, 0.5], &[0.0, 1.0], 1.0).unwrap();
    let json = serde_json::to_string(&m).unwrap();
    assert!(json.contains("\"final_error\"") && json.contains("\"per_period\""));
}
