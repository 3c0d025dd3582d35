//! Per-period statistics shared by tests/long_runs.rs and examples/q_study.rs (the criteria of
//! the Q study are the tests' criteria, so both read m_k the same way).

use arrc_sim::RunResult;

/// m_k: max |e1| (µm) of every complete period of `r`.
pub fn per_period(r: &RunResult) -> Vec<f64> {
    r.metrics
        .per_period
        .iter()
        .filter(|p| p.complete)
        .map(|p| p.max_abs_e1 * 1e6)
        .collect()
}

/// The median of `x` (NaN-safe ordering; the mean of the middle two for an even length).
pub fn median(x: &[f64]) -> f64 {
    let mut v = x.to_vec();
    v.sort_by(f64::total_cmp);
    let n = v.len();
    match n {
        0 => f64::NAN,
        _ if n % 2 == 1 => v[n / 2],
        _ => 0.5 * (v[n / 2 - 1] + v[n / 2]),
    }
}

/// The largest of `x` (0 for none).
pub fn worst(x: &[f64]) -> f64 {
    x.iter().copied().fold(0.0, f64::max)
}

/// The smallest of `x` (+∞ for none).
pub fn best(x: &[f64]) -> f64 {
    x.iter().copied().fold(f64::INFINITY, f64::min)
}
