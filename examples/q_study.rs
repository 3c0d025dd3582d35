//! The study behind `RECOMMENDED_Q` (docs/long-runs.md): ARRC (52) with a zero-phase Q filter on
//! its previous period's memory, over 100 periods of tracking, regulation and noise, ideal and
//! paper profiles, for moving averages, binomial and Hann windows of 3..17 taps, forgetting
//! factors (taps scaled by α < 1) and a few decimation/Γ variants.
//!
//! ```text
//! cargo run --release --example q_study              # the sweep and the trade-off table
//! cargo run --release --example q_study -- periods   # ARC/ARRC/arrc-q, periods 0..599 (tracking)
//! cargo run --release --example q_study -- csv docs/data/long-runs.csv   # the README figure's data
//! ```
//!
//! m_k is the max |e1| of period k (µm). Columns: m_0, m_1, m_2, the median of m_3..m_99, the
//! worst of m_50..m_99; chattering (RMS of u_k − u_{k−1}, mV) of the first and last period; for
//! regulation the final level (median of the last 10 periods) over the PD baseline's. A tap set
//! "converges within 3 periods" when m_2 ≤ 1.5 × median m_3..m_99 on every run; the score is the
//! largest, over the runs, of worst m_50..m_99 over plain ARRC's best period on the same run.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use arrc_sim::{
    apply_override, run_with, ControllerKind, Profile, Recording, RunOptions, RunResult, Scenario,
};

/// One controller configuration of the sweep.
#[derive(Clone)]
struct Case {
    label: String,
    kind: ControllerKind,
    q: Option<Vec<f64>>,
    decimation: Option<i64>,
    gamma: Option<f64>,
}

impl Case {
    fn plain(label: &str, kind: ControllerKind) -> Self {
        Case {
            label: label.into(),
            kind,
            q: None,
            decimation: None,
            gamma: None,
        }
    }
    fn q(label: String, q: Vec<f64>) -> Self {
        Case {
            label,
            kind: ControllerKind::ArrcQ,
            q: Some(q),
            decimation: None,
            gamma: None,
        }
    }
}

fn normalise(w: Vec<f64>) -> Vec<f64> {
    let s: f64 = w.iter().sum();
    w.into_iter().map(|x| x / s).collect()
}

fn moving_average(n: usize) -> Vec<f64> {
    vec![1.0 / n as f64; n]
}

fn binomial(n: usize) -> Vec<f64> {
    let mut c = vec![1.0_f64];
    for _ in 1..n {
        let mut next = vec![1.0; c.len() + 1];
        for i in 1..c.len() {
            next[i] = c[i - 1] + c[i];
        }
        c = next;
    }
    normalise(c)
}

/// Hann window of `n` non-zero taps (the zero end points left out).
fn hann(n: usize) -> Vec<f64> {
    let w: Vec<f64> = (1..=n)
        .map(|k| {
            (std::f64::consts::PI * k as f64 / (n + 1) as f64)
                .sin()
                .powi(2)
        })
        .collect();
    // Mirror the first half so that the taps are exactly symmetric (QTaps checks q_i = q_−i).
    let w = (0..n).map(|k| w[k.min(n - 1 - k)]).collect();
    normalise(w)
}

fn scaled(q: &[f64], a: f64) -> Vec<f64> {
    q.iter().map(|x| x * a).collect()
}

/// A scenario with the profile, 100 periods, and the case's overrides.
fn scenario(preset: &str, profile: Profile, case: &Case, periods: f64) -> Scenario {
    let mut s = profile.apply(Scenario::preset(preset).unwrap());
    s.duration_s = periods * s.metrics_period();
    if let Some(q) = &case.q {
        let v = toml::Value::Array(q.iter().map(|&x| toml::Value::Float(x)).collect());
        apply_override(&mut s, case.kind, "q", v).unwrap();
    }
    if let Some(d) = case.decimation {
        apply_override(&mut s, case.kind, "decimation", toml::Value::Integer(d)).unwrap();
    }
    if let Some(g) = case.gamma {
        apply_override(&mut s, case.kind, "gamma", toml::Value::Float(g)).unwrap();
    }
    s
}

fn sim(preset: &str, profile: Profile, case: &Case, periods: f64) -> RunResult {
    let s = scenario(preset, profile, case, periods);
    run_with(&s, case.kind, &RunOptions::default(), Recording::default()).unwrap()
}

#[path = "../tests/common/period_stats.rs"]
mod period_stats;
use period_stats::{best, median, per_period, worst};

/// The summary of one 100-period run.
struct Summary {
    m: Vec<f64>,
    med: f64,
    worst_late: f64,
    chat0: f64,
    chat_last: f64,
    final_level: f64,
    /// m_2 / median m_3..m_99 (test: ≤ 1.5).
    conv: f64,
    /// worst m_50..m_99 / median m_3..m_49 (test: ≤ 1.5).
    drift: f64,
}

fn summary(r: &RunResult) -> Summary {
    let m = per_period(r);
    let chat: Vec<f64> = r
        .metrics
        .per_period
        .iter()
        .map(|p| p.rms_du * 1e3)
        .collect();
    Summary {
        med: median(&m[3..100]),
        worst_late: worst(&m[50..100]),
        chat0: chat[0],
        chat_last: chat[99],
        final_level: median(&m[90..100]),
        conv: m[2] / median(&m[3..100]),
        drift: worst(&m[50..100]) / median(&m[3..50]),
        m,
    }
}

const RUNS: [(&str, Profile); 5] = [
    ("tracking", Profile::Ideal),
    ("tracking", Profile::Paper),
    ("regulation", Profile::Ideal),
    ("regulation", Profile::Paper),
    ("noise", Profile::Ideal),
];

fn cases() -> Vec<Case> {
    let mut v = vec![Case::plain("arrc [1]", ControllerKind::Arrc)];
    for n in [3, 5, 7, 9, 11, 13, 17] {
        v.push(Case::q(format!("ma{n}"), moving_average(n)));
    }
    for n in [3, 5, 7, 9, 11, 13, 17] {
        v.push(Case::q(format!("bin{n}"), binomial(n)));
    }
    for n in [3, 5, 7, 9, 11, 13, 17] {
        v.push(Case::q(format!("hann{n}"), hann(n)));
    }
    for a in [0.99, 0.995, 0.999] {
        v.push(Case::q(format!("forget {a}"), vec![a]));
    }
    for a in [0.99, 0.999] {
        v.push(Case::q(format!("{a}*bin5"), scaled(&binomial(5), a)));
        v.push(Case::q(format!("{a}*hann9"), scaled(&hann(9), a)));
    }
    for (label, q) in [
        ("bin5", binomial(5)),
        ("hann9", hann(9)),
        ("bin17", binomial(17)),
    ] {
        v.push(Case {
            decimation: Some(1),
            gamma: Some(12.5),
            ..Case::q(format!("{label} dec1 G12.5"), q)
        });
    }
    v.push(Case::q("ma15".into(), moving_average(15)));
    for n in [11, 13, 15] {
        // A moving average with half-weight end taps (trapezoid): between ma(n−2) and ma(n).
        let mut t = vec![1.0; n];
        t[0] = 0.5;
        t[n - 1] = 0.5;
        v.push(Case::q(format!("trap{n}"), normalise(t)));
    }
    for (label, q) in [
        ("bin17", binomial(17)),
        ("hann17", hann(17)),
        ("ma13", moving_average(13)),
    ] {
        for g in [25.0, 50.0] {
            v.push(Case {
                decimation: Some(1),
                gamma: Some(g),
                ..Case::q(format!("{label} dec1 G{g}"), q.clone())
            });
        }
    }
    for g in [25.0, 100.0] {
        v.push(Case {
            gamma: Some(g),
            ..Case::q(format!("bin5 G{g}"), binomial(5))
        });
        v.push(Case {
            gamma: Some(g),
            ..Case::q(format!("hann9 G{g}"), hann(9))
        });
    }
    v
}

fn sweep(filter: Option<&str>) {
    let pd = Case::plain("pid", ControllerKind::Pid);
    let pd_level: Vec<f64> = RUNS[2..4]
        .iter()
        .map(|&(p, prof)| summary(&sim(p, prof, &pd, 100.0)).final_level)
        .collect();
    let arrc = Case::plain("arrc", ControllerKind::Arrc);
    let arrc_best: Vec<f64> = RUNS
        .iter()
        .map(|&(p, prof)| best(&per_period(&sim(p, prof, &arrc, 100.0))))
        .collect();
    println!(
        "PD baseline regulation final level (median m_90..m_99, um): ideal {:.2}, paper {:.2}",
        pd_level[0], pd_level[1]
    );
    println!(
        "plain ARRC best period (um): {}",
        RUNS.iter()
            .zip(&arrc_best)
            .map(|((p, prof), b)| format!("{p}/{} {b:.2}", prof.name()))
            .collect::<Vec<_>>()
            .join(", ")
    );
    println!();
    println!(
        "{:<18} {:<17} {:>6} {:>6} {:>6} {:>7} {:>8} {:>7} {:>7} {:>6} {:>5} {:>5} {:>5}",
        "taps",
        "run",
        "m_0",
        "m_1",
        "m_2",
        "med3-99",
        "max50-99",
        "chat0mV",
        "chat99",
        "fin/PD",
        "conv",
        "drift",
        "acc"
    );
    let mut scores = Vec::new();
    let mut markdown = Vec::new();
    for case in cases() {
        if let Some(f) = filter {
            if !f.split(',').any(|f| case.label.contains(f)) {
                continue;
            }
        }
        let mut converged = true;
        let mut score = 0.0_f64;
        let mut fails = Vec::new();
        let mut runs = Vec::new();
        for (i, &(p, prof)) in RUNS.iter().enumerate() {
            let s = summary(&sim(p, prof, &case, 100.0));
            let run = format!("{p}/{}", prof.name());
            converged &= s.conv <= 1.5;
            score = score.max(s.worst_late / arrc_best[i]);
            let acc = s.med / arrc_best[i];
            let mut fail = |ok: bool, what: &str| {
                if !ok {
                    fails.push(format!("{what}@{run}"));
                }
            };
            fail(s.conv <= 1.5, "conv");
            fail(s.drift <= 1.5, "drift");
            fail(acc <= 1.0, "acc");
            let rel = if p == "regulation" {
                let r = s.final_level / pd_level[i - 2];
                fail(
                    r < if prof == Profile::Ideal {
                        1.0 / 3.0
                    } else {
                        0.5
                    },
                    "final",
                );
                format!("{r:.3}")
            } else {
                String::new()
            };
            if p == "noise" {
                fail(s.chat_last <= 1.5 * s.chat0, "chat");
            }
            println!(
                "{:<18} {:<17} {:>6.2} {:>6.2} {:>6.2} {:>7.2} {:>8.2} {:>7.1} {:>7.1} {:>6} {:>5.2} {:>5.2} {:>5.2}",
                case.label,
                run,
                s.m[0],
                s.m[1],
                s.m[2],
                s.med,
                s.worst_late,
                s.chat0,
                s.chat_last,
                rel,
                s.conv,
                s.drift,
                acc
            );
            runs.push(s);
        }
        println!(
            "{:<18} score {score:.3}; converges within 3 periods: {converged}; long-run criteria failed: {}",
            case.label,
            if fails.is_empty() { "none".to_string() } else { fails.join(" ") }
        );
        scores.push((case.label.clone(), converged, score, fails.len()));
        let (ti, tp, ri, rp, ni) = (&runs[0], &runs[1], &runs[2], &runs[3], &runs[4]);
        markdown.push(format!(
            "| {} | {:.2} / {:.2} / {:.2} | {:.2} / {:.2} | {:.2} / {:.2} | {:.2} / {:.2} / {:.2} | {:.3} | {:.2} / {:.2} | {:.3} | {:.0} / {:.0} | {:.2} | {} |",
            case.label,
            ti.m[0], ti.m[1], ti.m[2], ti.med, ti.worst_late,
            tp.med, tp.worst_late,
            ri.m[2], ri.med, ri.worst_late, ri.final_level / pd_level[0],
            rp.med, rp.worst_late, rp.final_level / pd_level[1],
            ni.chat0, ni.chat_last,
            score,
            if fails.is_empty() { "none".to_string() } else { fails.join(", ") }
        ));
    }
    println!();
    scores.sort_by(|a, b| a.2.total_cmp(&b.2));
    println!("ranking (score = max over runs of worst m_50..m_99 / plain ARRC's best period):");
    for (label, conv, score, fails) in &scores {
        println!(
            "  {label:<18} {score:>7.3}  converges within 3: {conv:<5}  criteria failed: {fails}"
        );
    }
    if let Some((label, _, score, _)) = scores.iter().find(|s| s.1) {
        println!("best that converges within 3 periods: {label} ({score:.3})");
    }
    if let Some((label, _, score, _)) = scores.iter().find(|s| s.3 == 0) {
        println!("best that meets every long-run criterion (RECOMMENDED_Q): {label} ({score:.3})");
    }
    println!();
    println!("| taps | tracking ideal m_0 / m_1 / m_2 | med m_3..99 / worst m_50..99 | tracking paper med / worst | regulation ideal m_2 / med / worst | final/PD | regulation paper med / worst | final/PD | noise chattering first / last mV | score | criteria failed |");
    println!("|---|---|---|---|---|---|---|---|---|---|---|");
    for row in &markdown {
        println!("{row}");
    }
}

/// The frequency-domain view: per harmonic n of the period, the growth per period of e1 under
/// the plain law, λ_n = |E_{k+1}(n)| / |E_k(n)| (geometric mean over `from..to`), in bands, and
/// the gain |Q(ω_n)| of candidate filters at the learning rate. The learning of (5) diverges
/// where λ_n > 1; the Q-filtered law holds where |Q(ω_n)| λ_n < 1.
fn spectrum(preset: &str, from: usize, to: usize, band: usize) {
    let case = Case::plain("arrc", ControllerKind::Arrc);
    let s = scenario(preset, Profile::Ideal, &case, (to + 1) as f64);
    let r = run_with(
        &s,
        case.kind,
        &RunOptions::default(),
        Recording {
            trace_every: Some(4),
            ..Recording::default()
        },
    )
    .unwrap();
    let e1 = r.trace.signal("e1").unwrap();
    let per = e1.len() / (to + 1);
    let dt = 4.0 / s.sample_rate_hz;
    let period = s.metrics_period();
    let dft = |k: usize, n: usize| -> f64 {
        let x = &e1[k * per..(k + 1) * per];
        let (mut re, mut im) = (0.0, 0.0);
        for (i, v) in x.iter().enumerate() {
            let a = 2.0 * std::f64::consts::PI * (n * i) as f64 / per as f64;
            re += v * a.cos();
            im -= v * a.sin();
        }
        (re * re + im * im).sqrt()
    };
    let filters = [
        ("bin3", binomial(3)),
        ("ma7", moving_average(7)),
        ("bin7", binomial(7)),
        ("hann9", hann(9)),
        ("trap13", arrc_sim::RECOMMENDED_Q.to_vec()),
    ];
    let q_gain = |q: &[f64], f: f64| -> f64 {
        let m = (q.len() / 2) as f64;
        q.iter()
            .enumerate()
            .map(|(i, c)| c * (2.0 * std::f64::consts::PI * f * (i as f64 - m) * dt).cos())
            .sum::<f64>()
            .abs()
    };
    println!(
        "{preset}: plain ARRC growth per period of e1 (geometric mean, periods {from}..{to}), harmonics of {:.0} Hz, learning slots {dt:e} s",
        1.0 / period
    );
    print!("{:>16} {:>8} {:>10}", "band Hz", "lambda", "|E| um·s");
    for (name, _) in &filters {
        print!(" {name:>7}");
    }
    println!();
    let nyq = per / 2;
    let mut n0 = 1;
    while n0 < nyq {
        let n1 = (n0 + band).min(nyq);
        let (mut lsum, mut cnt, mut mag) = (0.0, 0usize, 0.0);
        for n in n0..n1 {
            for k in from..to {
                let (a, b) = (dft(k, n), dft(k + 1, n));
                if a > 0.0 && b > 0.0 {
                    lsum += (b / a).ln();
                    cnt += 1;
                }
            }
            mag += dft(to, n) * dt * 1e6;
        }
        let lambda = (lsum / cnt.max(1) as f64).exp();
        let fc = 0.5 * (n0 + n1 - 1) as f64 / period;
        print!(
            "{:>7.0}-{:<8.0} {:>8.3} {:>10.3}",
            n0 as f64 / period,
            (n1 - 1) as f64 / period,
            lambda,
            mag
        );
        for (_, q) in &filters {
            print!(" {:>7.3}", q_gain(q, fc));
        }
        println!();
        n0 = n1;
    }
}

/// The issue's per-period table on the ideal tracking run, seed 0, 600 periods.
fn periods() {
    let at = [0, 1, 2, 3, 4, 5, 10, 50, 100, 599];
    print!("| period |");
    for k in at {
        print!(" {k} |");
    }
    println!();
    println!("|---|{}", "---|".repeat(at.len()));
    for case in [
        Case::plain("ARC", ControllerKind::Arc),
        Case::plain("ARRC", ControllerKind::Arrc),
        Case::plain("arrc-q", ControllerKind::ArrcQ),
    ] {
        let r = sim("tracking", Profile::Ideal, &case, 600.0);
        let m = per_period(&r);
        let chat: Vec<f64> = r
            .metrics
            .per_period
            .iter()
            .map(|p| p.rms_du * 1e3)
            .collect();
        print!("| {} |", case.label);
        for k in at {
            print!(" {:.2} |", m[k]);
        }
        println!("  (chattering {:.0} mV -> {:.0} mV)", chat[0], chat[599]);
    }
}

/// Per-period max |e1| (µm) of ARC, ARRC and arrc-q, tracking and regulation, ideal, 100 periods.
fn csv(path: &str) {
    let mut out = String::from("scenario,period,arc_um,arrc_um,arrc_q_um,pid_um\n");
    for preset in ["tracking", "regulation"] {
        let cols: Vec<Vec<f64>> = [
            ControllerKind::Arc,
            ControllerKind::Arrc,
            ControllerKind::ArrcQ,
            ControllerKind::Pid,
        ]
        .iter()
        .map(|&k| per_period(&sim(preset, Profile::Ideal, &Case::plain("", k), 100.0)))
        .collect();
        for k in 0..100 {
            let row: Vec<String> = cols.iter().map(|c| format!("{:.4}", c[k])).collect();
            out.push_str(&format!("{preset},{k},{}\n", row.join(",")));
        }
    }
    std::fs::write(path, out).unwrap();
    println!("wrote {path}");
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.first().map(String::as_str) {
        Some("periods") => periods(),
        Some("csv") => csv(args
            .get(1)
            .map_or("docs/data/long-runs.csv", String::as_str)),
        Some("spectrum") => {
            spectrum("tracking", 2, 6, 50);
            spectrum("regulation", 3, 12, 1);
        }
        Some("only") => sweep(args.get(1).map(String::as_str)),
        _ => sweep(None),
    }
}
