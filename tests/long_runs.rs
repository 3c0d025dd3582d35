//! 100 periods of `arrc-q` (ARRC (52) with the recommended zero-phase Q filter on its memory,
//! docs/long-runs.md): learning that converges as the paper's law does and then holds.
//!
//! m_k is the max |e1| of period k. Medians, because on the paper profile (and with noise) a
//! single period's maximum is itself noisy. The plain ARRC keeps its tests in tests/paper.rs as
//! the paper's form (it converges in two periods and then drifts).
#![allow(clippy::unwrap_used, clippy::expect_used)]

use arrc_sim::{run_with, ControllerKind, Profile, Recording, RunOptions, RunResult, Scenario};
use ControllerKind::{Arrc, ArrcQ, Pid};

const PERIODS: usize = 100;

/// `preset` on `profile` for 100 periods, no trace.
fn sim(preset: &str, kind: ControllerKind, profile: Profile) -> RunResult {
    let mut s = profile.apply(Scenario::preset(preset).unwrap());
    s.duration_s = PERIODS as f64 * s.metrics_period();
    let r = run_with(&s, kind, &RunOptions::default(), Recording::default()).unwrap();
    assert_eq!(r.held, 0);
    r
}

#[path = "common/period_stats.rs"]
mod period_stats;
use period_stats::{best as min, median, worst as max};

/// m_k (µm) of the complete periods, all `PERIODS` of them.
fn per_period(r: &RunResult) -> Vec<f64> {
    let m = period_stats::per_period(r);
    assert_eq!(m.len(), PERIODS);
    m
}

/// The three criteria every 100-period `arrc-q` run meets; returns m_k.
fn converges_and_holds(preset: &str, profile: Profile) -> Vec<f64> {
    let m = per_period(&sim(preset, ArrcQ, profile));
    let paper = per_period(&sim(preset, Arrc, profile));
    let (settled, early) = (median(&m[3..]), median(&m[3..50]));
    println!(
        "{preset} {profile:?}: arrc-q m_0..2 {:.2?}, median m_3..99 {settled:.2}, median m_3..49 \
         {early:.2}, worst m_50..99 {:.2}; plain ARRC best period {:.2}, worst m_50..99 {:.2} (um)",
        &m[..3],
        max(&m[50..]),
        min(&paper),
        max(&paper[50..])
    );
    // Converged by period 2.
    assert!(
        m[2] <= 1.5 * settled,
        "{preset} {profile:?}: m_2 {:.2}",
        m[2]
    );
    // No drift: the last 50 periods stay at the level of periods 3..49.
    assert!(
        max(&m[50..]) <= 1.5 * early,
        "{preset} {profile:?}: worst m_50..99 {:.2} vs median m_3..49 {early:.2}",
        max(&m[50..])
    );
    // As accurate as the paper's law at its best (its best period, before it drifts).
    assert!(
        settled <= min(&paper),
        "{preset} {profile:?}: median {settled:.2} vs ARRC best {:.2}",
        min(&paper)
    );
    m
}

#[test]
fn arrc_q_tracking_converges_in_two_periods_and_holds_for_100() {
    for p in Profile::ALL {
        converges_and_holds("tracking", p);
    }
}

#[test]
fn arrc_q_regulation_converges_holds_and_stays_below_the_pd_baseline() {
    for (p, fraction) in [(Profile::Ideal, 1.0 / 3.0), (Profile::Paper, 0.5)] {
        let m = converges_and_holds("regulation", p);
        let pd = per_period(&sim("regulation", Pid, p));
        let (level, pd_level) = (median(&m[PERIODS - 10..]), median(&pd[PERIODS - 10..]));
        println!("regulation {p:?}: final level {level:.2} um, PD baseline {pd_level:.2} um");
        assert!(level < fraction * pd_level, "{p:?}");
    }
}

#[test]
fn arrc_q_chattering_does_not_grow_under_noise() {
    let r = sim("noise", ArrcQ, Profile::Ideal);
    let chat: Vec<f64> = r.metrics.per_period.iter().map(|p| p.rms_du).collect();
    let paper = sim("noise", Arrc, Profile::Ideal);
    let plain = |i: usize| paper.metrics.per_period[i].rms_du;
    println!(
        "noise: arrc-q chattering {:.1} -> {:.1} mV, plain ARRC {:.1} -> {:.1} mV",
        chat[0] * 1e3,
        chat[PERIODS - 1] * 1e3,
        plain(0) * 1e3,
        plain(PERIODS - 1) * 1e3
    );
    assert!(chat[PERIODS - 1] <= 1.5 * chat[0]);
    // The check can fail: the paper's law grows its chattering several-fold on the same run.
    assert!(plain(PERIODS - 1) > 1.5 * plain(0));
}
