//! The zero-phase Q filter in the ARRC learning law (issue 9):
//! `φ̂(j, k) = Proj(Σ q_i φ̂(j + i, k − 1) + Γ ξ)`.

use arrc_core::projection::proj;
use arrc_core::robust::{u_s1_first_order, u_s1_motor, u_s2, xi};
use arrc_core::{
    memory_len, Arrc, ArrcParams, FirstOrderArrc, FirstOrderArrcParams, FirstOrderInput,
    MotorInput, ParamError, PeriodMemory, QTaps,
};
use core::f64::consts::PI;

use crate::sim::Motor;

/// Deterministic pseudo-random numbers in [−1, 1).
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
}

/// Every update equals `Proj(Σ q_i φ̂(n + i − L) + increment)` computed from the sequence of
/// learned values in time order, i.e. from values at least `L − m` learning instants old (the
/// previous period) — never from a value written in the current period. Checked bit for bit,
/// with the projection active, non-finite increments (the slot keeps its value) and
/// decimation.
#[test]
fn filtered_memory_reads_only_previous_period_values() {
    let taps = [0.05, 0.1, 0.2, 0.3, 0.2, 0.1, 0.05];
    let q = QTaps::new(&taps).unwrap();
    let m = q.half_width();
    assert_eq!(m, 3);
    for (slots, decimation) in [(7usize, 1usize), (12, 3), (40, 1)] {
        let init = 0.125;
        let mut mem =
            PeriodMemory::with_filter(vec![0.0; q.storage_len(slots)], decimation, init, q)
                .unwrap();
        assert_eq!(mem.len(), slots);
        // φ̂ of every learning instant so far, in time order.
        let mut seq: Vec<f64> = Vec::new();
        let at = |seq: &Vec<f64>, n: isize| -> f64 {
            if n < 0 {
                init
            } else {
                seq[n as usize]
            }
        };
        let mut rng = Lcg(7);
        for k in 0..30 * slots * decimation {
            let inc = match k % 17 {
                5 => f64::NAN,
                11 => 3.0 * rng.next(), // drives the projection
                _ => 0.2 * rng.next(),
            };
            let before = mem.values().to_vec();
            mem.learn(inc, -1.0, 1.0);
            if k % decimation == 0 {
                let n = seq.len() as isize;
                let l = slots as isize;
                let mut acc = taps[m] * at(&seq, n - l);
                for i in 1..=m {
                    let ii = i as isize;
                    acc += taps[m + i] * (at(&seq, n - l + ii) + at(&seq, n - l - ii));
                }
                let prev = at(&seq, n - l);
                let want = if inc.is_finite() {
                    proj(acc + inc, -1.0, 1.0, prev)
                } else {
                    prev
                };
                let j = seq.len() % slots;
                assert_eq!(
                    mem.values()[j].to_bits(),
                    want.to_bits(),
                    "L {slots}, decimation {decimation}, instant {n}"
                );
                seq.push(want);
            } else {
                assert_eq!(
                    mem.values(),
                    &before[..],
                    "written between learning instants"
                );
            }
            mem.advance();
        }
    }
}

/// The paper's ARRC (52), written out here: `u = −φ̂ + u_s1 + u_s2`, slot ← Proj(slot + Γξ).
struct PaperArrc {
    p: ArrcParams<f64>,
    mem: Vec<f64>,
    k: usize,
}

impl PaperArrc {
    fn step(&mut self, i: &MotorInput<f64>) -> f64 {
        let p = &self.p;
        let e1 = i.y - i.y_d;
        let x = xi(p.l1, e1, i.v - i.v_d);
        let u_s1 = u_s1_motor(p.k, p.k_e, p.k_a, e1, x);
        let u_s2 = u_s2(p.h_value(), p.epsilon, 1.0) * x;
        let j = (self.k / p.decimation) % self.mem.len();
        if self.k % p.decimation == 0 {
            let s = self.mem[j];
            self.mem[j] = proj(s + p.gamma * x, p.phi_min, p.phi_max, s);
        }
        self.k += 1;
        -self.mem[j] + u_s1 + u_s2
    }
}

/// With the default taps `[1]` (and with `[1]` given explicitly) the ARRC is the paper's law
/// bit for bit over 200 periods of a closed loop, motor and first-order forms.
#[test]
fn default_taps_are_the_papers_law_bit_for_bit() {
    const L: usize = 125; // T = 50 ms at 10 kHz, learning every 4th sample
    let ts = 1e-4;
    let w = 2.0 * PI / 0.05;
    for p in [
        ArrcParams::<f64>::default(),
        ArrcParams {
            q: QTaps::new(&[1.0]).unwrap(),
            ..ArrcParams::default()
        },
    ] {
        assert_eq!(p.storage_len(L), L);
        let mut c = Arrc::new(p, vec![0.0; L]).unwrap();
        let mut r = PaperArrc {
            p,
            mem: vec![0.0; L],
            k: 0,
        };
        let mut plant = Motor::paper();
        for k in 0..200 * L * p.decimation {
            let t = k as f64 * ts;
            let i = MotorInput {
                t,
                y: plant.y,
                v: plant.v,
                y_d: 1e-3 * (w * t).sin(),
                v_d: 1e-3 * w * (w * t).cos(),
                a_d: -1e-3 * w * w * (w * t).sin(),
            };
            let (a, b) = (c.step(&i).u, r.step(&i));
            assert_eq!(a.to_bits(), b.to_bits(), "sample {k}: {a} vs {b}");
            plant.advance(a, |t| 0.3 * (w * t).cos(), t, ts, 1);
        }
        assert_eq!(c.memory().values(), &r.mem[..]);
    }
    // First-order form, learning at every sample.
    let p = FirstOrderArrcParams::<f64>::default();
    let mut c = FirstOrderArrc::new(p, vec![0.0; L]).unwrap();
    let mut mem = vec![0.0; L];
    let mut x = 0.0_f64;
    let gain = u_s2(p.h_value(), p.epsilon, 1.0);
    for k in 0..200 * L {
        let t = k as f64 * ts;
        let (x_d, x_d_dot) = ((w * t).sin(), w * (w * t).cos());
        let z = x - x_d;
        let j = k % L;
        mem[j] = proj(mem[j] + p.gamma * z, p.phi_min, p.phi_max, mem[j]);
        let want = -mem[j] + x_d_dot + u_s1_first_order(p.k_s1, z) + gain * z;
        let got = c.step(&FirstOrderInput { t, x, x_d, x_d_dot }).u;
        assert_eq!(got.to_bits(), want.to_bits(), "sample {k}");
        x += ts * (got + 0.5 * (w * t).cos() - x.sin());
    }
}

/// Taps are refused by name unless odd in number, at most 17, finite, symmetric, Σ|q| ≤ 1.
#[test]
fn taps_validation() {
    let invalid = |r: Result<QTaps<f64>, ParamError>| match r {
        Err(ParamError::Invalid { name: "q", reason }) => reason,
        other => panic!("{other:?}"),
    };
    assert!(invalid(QTaps::new(&[])).contains("odd"));
    assert!(invalid(QTaps::new(&[0.5, 0.5])).contains("odd"));
    assert!(invalid(QTaps::new(&[0.05; 19])).contains("17"));
    assert!(invalid(QTaps::new(&[0.2, 0.5, 0.3])).contains("symmetric"));
    assert!(invalid(QTaps::new(&[0.3, 0.5, 0.3])).contains("sum"));
    assert!(invalid(QTaps::new(&[-0.3, 0.5, -0.3])).contains("sum"));
    assert_eq!(
        QTaps::new(&[0.25, f64::NAN, 0.25]).unwrap_err(),
        ParamError::NotFinite { name: "q" }
    );
    for ok in [
        &[1.0][..],
        &[0.99],
        &[0.25, 0.5, 0.25],
        &[1.0 / 3.0; 3],
        &[0.2; 5],
        &[1.0 / 17.0; 17],
        &[-0.1, 0.8, -0.1],
    ] {
        let q = QTaps::new(ok).unwrap();
        assert_eq!(q.as_slice(), ok);
        assert_eq!(q.half_width(), ok.len() / 2);
    }
    assert!(QTaps::<f64>::default().is_identity());
}

/// A storage is `L + m` values for `L` slots, and `L ≥ 2m + 1`: a smaller one is refused.
#[test]
fn storage_size_is_checked() {
    const LEN: usize = memory_len(2500, 3); // usable in a `static` buffer's type
    assert_eq!(LEN, 2501);
    let q = QTaps::new(&[0.1, 0.2, 0.4, 0.2, 0.1]).unwrap(); // m = 2
    let p = ArrcParams {
        q,
        ..ArrcParams::<f64>::default()
    };
    assert_eq!(p.storage_len(100), 102);
    assert_eq!(
        Arrc::new(p, [0.0; 6]).map(|_| ()),
        Err(ParamError::TooSmall {
            name: "memory",
            min: 7
        })
    );
    let c = Arrc::new(p, [0.0; 7]).unwrap();
    assert_eq!(c.memory().len(), 5);
    assert_eq!(c.memory().values().len(), 5);
    assert_eq!(c.memory().samples_per_period(), 5 * p.decimation);
    let fp = FirstOrderArrcParams {
        q,
        ..FirstOrderArrcParams::<f64>::default()
    };
    assert_eq!(
        FirstOrderArrc::new(fp, [0.0; 2]).map(|_| ()),
        Err(ParamError::TooSmall {
            name: "memory",
            min: 7
        })
    );
}

/// The filter is a low-pass on the memory: a memory that learned a one-slot spike spreads and
/// shrinks it over the following periods (Σ|q| < 1 here), while the plain law keeps it.
#[test]
fn filter_smooths_and_forgets_a_spike() {
    let run = |taps: &[f64]| {
        let q = QTaps::new(taps).unwrap();
        let mut mem = PeriodMemory::with_filter(vec![0.0; q.storage_len(10)], 1, 0.0, q).unwrap();
        for k in 0..50 {
            mem.learn(if k == 3 { 1.0 } else { 0.0 }, -2.0, 2.0);
            mem.advance();
        }
        mem.values().iter().fold(0.0_f64, |a, &v| a.max(v.abs()))
    };
    assert_eq!(run(&[1.0]), 1.0);
    let smoothed = run(&[0.24, 0.5, 0.24]);
    assert!(smoothed < 0.5, "{smoothed}");
}
