//! The ARRC one-period memory: decimation, wrapping, learning instants, hold, reset.

use arrc_core::{
    Arrc, ArrcParams, FirstOrderArrc, FirstOrderArrcParams, FirstOrderInput, MotorInput,
    PeriodMemory, Status,
};

const L: usize = 5;
const DEC: usize = 4;

/// A constant tracking error e1 = 1e-4 m, no velocity error: ξ = l1·e1 = 0.02 (l1 = 200).
fn input(k: usize) -> MotorInput<f64> {
    MotorInput {
        t: k as f64 * 1e-4,
        y: 1e-4,
        v: 0.0,
        y_d: 0.0,
        v_d: 0.0,
        a_d: 0.0,
    }
}

#[test]
fn motor_arrc_decimation_4_wraps_every_4l_samples() {
    let p = ArrcParams::<f64> {
        decimation: DEC,
        ..ArrcParams::default()
    };
    let mut c = Arrc::new(p, [0.0_f64; L]).unwrap();
    assert_eq!(c.memory().samples_per_period(), DEC * L);
    let xi = p.l1 * 1e-4;
    let inc = p.gamma * xi; // 50 · 0.02 = 1 per learning instant
    let mut visits = [0usize; L];
    let mut held_u_a = None;
    for k in 0..3 * DEC * L + 3 {
        let slot = (k / DEC) % L;
        assert_eq!(c.memory().index(), slot, "sample {k}");
        assert_eq!(c.memory().is_learning_sample(), k % DEC == 0, "sample {k}");
        let before: Vec<f64> = c.memory().values().to_vec();
        let out = c.step(&input(k));
        assert_eq!(out.status, Status::Ok);
        assert!((out.xi - xi).abs() < 1e-15);
        let after = c.memory().values();
        for j in 0..L {
            if k % DEC == 0 && j == slot {
                // (5): φ̂(t) = Proj(φ̂(t − T) + Γξ), bounds ±2.
                let want = (before[j] + inc).clamp(p.phi_min, p.phi_max);
                assert!(
                    (after[j] - want).abs() < 1e-12,
                    "sample {k}, slot {j}: {} vs {want}",
                    after[j]
                );
            } else {
                assert_eq!(
                    after[j], before[j],
                    "sample {k}: slot {j} changed outside its learning instant"
                );
            }
        }
        // u_a = −φ̂ of the slot, used in the sample it is learned, held between.
        assert_eq!(out.u_a, -after[slot]);
        if k % DEC == 0 {
            visits[slot] += 1;
            held_u_a = Some(out.u_a);
        } else {
            assert_eq!(Some(out.u_a), held_u_a, "sample {k}: u_a not held");
        }
    }
    assert_eq!(visits, [4, 3, 3, 3, 3]);
    // Three passes at +1 with φmax = 2: slot 0 saturated at 2, the others too.
    assert!(c.memory().values().iter().all(|&v| v == 2.0));
    c.reset();
    assert_eq!(c.memory().index(), 0);
    assert!(c.memory().is_learning_sample());
    assert!(c.memory().values().iter().all(|&v| v == p.phi_hat0));
    assert_eq!(c.phi_hat(), p.phi_hat0);
}

/// A held sample at a learning instant does not write its slot, but time advances.
#[test]
fn held_sample_keeps_memory_aligned() {
    let p = ArrcParams::<f64> {
        decimation: DEC,
        ..ArrcParams::default()
    };
    let mut c = Arrc::new(p, [0.0_f64; L]).unwrap();
    for k in 0..DEC {
        c.step(&input(k));
    }
    // Sample 4 is the learning instant of slot 1; make it NaN.
    let bad = MotorInput {
        y: f64::NAN,
        ..input(DEC)
    };
    let out = c.step(&bad);
    assert_eq!(out.status, Status::HeldNonFinite);
    assert_eq!(out.u, 0.0);
    assert_eq!(c.memory().values()[1], 0.0);
    assert_eq!(c.memory().index(), 1);
    for k in DEC + 1..2 * DEC {
        assert_eq!(c.step(&input(k)).status, Status::Ok);
        assert_eq!(
            c.memory().values()[1],
            0.0,
            "slot 1 learned outside its instant"
        );
    }
    assert_eq!(c.memory().index(), 2);
}

#[test]
fn first_order_arrc_decimation() {
    let p = FirstOrderArrcParams::<f64> {
        k_s1: 1.0,
        epsilon: 1.0,
        gamma: 0.5,
        phi_min: -10.0,
        phi_max: 10.0,
        phi_hat0: 0.25,
        d_max: 0.0,
        h: None,
        decimation: 3,
        ..Default::default()
    };
    let mut c = FirstOrderArrc::new(p, vec![0.0_f64; 4]).unwrap();
    assert!(
        c.memory().values().iter().all(|&v| v == 0.25),
        "every slot starts at φ̂_d(0)"
    );
    let z = 0.1;
    for k in 0..2 * 3 * 4 {
        let slot = (k / 3) % 4;
        assert_eq!(c.memory().index(), slot);
        let before = c.memory().values()[slot];
        let out = c.step(&FirstOrderInput {
            t: 0.0,
            x: z,
            x_d: 0.0,
            x_d_dot: 1.5,
        });
        let after = c.memory().values()[slot];
        if k % 3 == 0 {
            assert!((after - before - p.gamma * z).abs() < 1e-15);
        } else {
            assert_eq!(after, before);
        }
        // u_a = −φ̂_d + ẋ_d (9).
        assert!((out.u_a - (-after + 1.5)).abs() < 1e-15);
    }
    // Two visits per slot: 0.25 + 2 · 0.05.
    assert!(c
        .memory()
        .values()
        .iter()
        .all(|&v| (v - 0.35).abs() < 1e-12));
    c.reset();
    assert!(c.memory().values().iter().all(|&v| v == 0.25));
    assert_eq!(c.memory().index(), 0);
}

#[test]
fn period_memory_directly() {
    let mut m = PeriodMemory::new([9.0_f32; 3], 2, 0.5).unwrap();
    assert_eq!((m.len(), m.decimation(), m.samples_per_period()), (3, 2, 6));
    assert!(!m.is_empty());
    assert!(m.values().iter().all(|&v| v == 0.5));
    let mut seen = Vec::new();
    for _ in 0..12 {
        seen.push((m.index(), m.is_learning_sample()));
        m.learn(1.0, -1.0, 1.0);
        m.advance();
    }
    let want: Vec<(usize, bool)> = (0..12).map(|k| ((k / 2) % 3, k % 2 == 0)).collect();
    assert_eq!(seen, want);
    // Each slot learned twice: 0.5 + 1 → clamped 1, then 1 + 1 → 1.
    assert!(m.values().iter().all(|&v| v == 1.0));
    m.learn(f32::NAN, -1.0, 1.0);
    m.learn(f32::NEG_INFINITY, -1.0, 1.0);
    assert_eq!(m.current(), 1.0, "non-finite increments are ignored");
    m.learn(-5.0, -1.0, 1.0);
    assert_eq!(m.current(), -1.0);
    m.reset(0.0);
    assert_eq!((m.index(), m.current()), (0, 0.0));
}
