//! Running built-in cases in the simulation tests.

// Each test crate uses only some of them.
#![allow(dead_code)]

use undulate::case::Case;
use undulate::record::StepRecord;
use undulate::sim::run_collect;

/// Loads built-in case `name` with `key=value` overrides and runs it to the end.
pub fn run(name: &str, set: &[&str]) -> (Case, Vec<StepRecord>) {
    let set: Vec<String> = set.iter().map(|s| s.to_string()).collect();
    let case = Case::load(name, &set).unwrap();
    let recs = run_collect(&case).unwrap();
    (case, recs)
}

/// Steps in one period of the case's motion.
pub fn steps_per_period(case: &Case) -> usize {
    let (dt, _) = case.timing().unwrap();
    (case.midline().period().unwrap() / dt).round() as usize
}

/// The mean thrust over the last period, [from the pressure jump and suction, from the fluid
/// impulse], of built-in case `name` with `set`, at each (N, T/dt) of `grid`.
pub fn thrust_means(name: &str, grid: &[(usize, usize)], set: &[&str]) -> Vec<[f64; 2]> {
    grid.iter()
        .map(|&(n, spp)| {
            let (n_set, t_set) = (
                format!("body.N={n}"),
                format!("time.steps_per_period={spp}"),
            );
            let mut all = vec![n_set.as_str(), t_set.as_str()];
            all.extend(set);
            let (_, recs) = run(name, &all);
            let last = &recs[recs.len() - spp..];
            let mean =
                |f: &dyn Fn(&StepRecord) -> f64| last.iter().map(f).sum::<f64>() / spp as f64;
            [mean(&|r| r.loads.thrust), mean(&|r| r.loads.thrust_impulse)]
        })
        .collect()
}

/// Issue 16's goal on a refinement series of three `means` (from [`thrust_means`], each grid
/// twice the last): both figures converge (successive changes fall at least 1.5 times, or are
/// below 0.1%), their limits agree within 0.5% (Richardson's with the observed order; the
/// finest figure where the changes are below 0.1% and do not fall),
/// the case's default (`means[default]`) is within 1% of each, and its two figures within 2%
/// of each other. Returns the extrapolated [pressure, impulse] thrust.
pub fn assert_thrust_converged(name: &str, means: &[[f64; 2]], default: usize) -> [f64; 2] {
    let limit = |k: usize| {
        let v: Vec<f64> = means.iter().map(|m| m[k]).collect();
        let (d1, d2) = (v[0] - v[1], v[1] - v[2]);
        let ratio = d1 / d2;
        if ratio > 1.5 {
            (v[2] + (v[2] - v[1]) / (ratio - 1.0), ratio)
        } else {
            let settled = d1.abs().max(d2.abs()) < 1e-3 * v[2].abs();
            assert!(settled, "{name}: not converging: {means:?}");
            (v[2], ratio)
        }
    };
    let ((pressure, rp), (impulse, ri)) = (limit(0), limit(1));
    let [p, i] = means[default];
    println!(
        "{name} (pressure, impulse): {means:?}; extrapolated {pressure:.5e} (changes fall \
         {rp:.2}x), {impulse:.5e} ({ri:.2}x); the default {:+.2}% and {:+.2}% from them, {:.2}% \
         apart",
        100.0 * (p / pressure - 1.0),
        100.0 * (i / impulse - 1.0),
        100.0 * (p / i - 1.0)
    );
    assert!(
        (pressure / impulse - 1.0).abs() < 0.005,
        "{name}: {pressure} vs {impulse}"
    );
    assert!(
        (p / pressure - 1.0).abs() < 0.01 && (i / impulse - 1.0).abs() < 0.01,
        "{name}: the default {p}, {i} against {pressure}, {impulse}"
    );
    assert!((p / i - 1.0).abs() < 0.02, "{name}: {p} vs {i}");
    [pressure, impulse]
}
