//! Phase from zero up-crossings and phase averaging (spec piv.md 3.5).

mod piv_samples;

use piv_samples::analytic;
use std::f64::consts::{PI, TAU};
use undulate::piv::grid::VectorField;
use undulate::piv::phase::{
    N_MIN, bin_of, cycle, phase_at, phase_average, up_crossings, variability,
};

#[test]
fn up_crossings_of_a_sampled_sine_recover_period_and_phase() {
    let (period, lag, dt) = (0.8, 0.13, 0.8 / 40.0);
    // Whole periods and an exact step, so the sample mean is zero to rounding.
    let t: Vec<f64> = (0..=200).map(|n| n as f64 * dt).collect();
    let z: Vec<f64> = t
        .iter()
        .map(|t| 0.3 + 0.05 * (TAU * (t - lag) / period).sin())
        .collect();
    let c = up_crossings(&t[..200], &z[..200]);
    assert_eq!(c.len(), 5);
    // Linear interpolation of a sine at its zero: error O((ω dt)³), here ≈ 1e-5 of a period.
    let bound = (TAU * dt / period).powi(3) * period;
    for (k, tc) in c.iter().enumerate() {
        assert!((tc - (lag + k as f64 * period)).abs() <= bound, "{tc}");
    }
    let (t0, t1) = cycle(&c, None).unwrap();
    assert_eq!((t0, t1), (c[3], c[4]));
    assert!((t1 - t0 - period).abs() <= 2.0 * bound);
    let phi = phase_at(&c, lag + 1.25 * period).unwrap();
    assert!(
        (phi - PI / 2.0).abs() <= 2.0 * TAU * bound / period,
        "{phi}"
    );
    assert_eq!(phase_at(&c, 0.0), None);
    assert_eq!(cycle(&c, Some(4)), None);
}

fn uniform(u: f64, v: f64) -> VectorField {
    analytic(1.0, 1, |_, _| [u, v])
}

#[test]
fn phase_binning_masks_bins_with_fewer_than_n_min_samples() {
    let a = [
        uniform(1.0, 0.0),
        uniform(2.0, 0.0),
        uniform(3.0, 2.0),
        uniform(9.0, 9.0),
        uniform(5.0, 5.0),
    ];
    let mut gap = uniform(100.0, 0.0);
    gap.valid[4] = false;
    let frames = [
        (0.1, &a[0]),
        (0.2, &a[1]),
        (TAU + 0.3, &a[2]),
        (PI + 0.1, &a[3]),
        (PI + 0.2, &a[4]),
        (0.4, &gap),
    ];
    assert_eq!(bin_of(TAU + 0.3, 2), 0);
    let bins = phase_average(&frames, 2, N_MIN).unwrap();
    let first = &bins[0];
    assert_eq!(first.count[0], 4);
    assert_eq!(first.count[4], 3);
    assert!(first.mean.valid[4] && (first.mean.u[4] - 2.0).abs() < 1e-15);
    assert!((first.mean.v[4] - 2.0 / 3.0).abs() < 1e-15);
    assert!((first.std_u[4] - (2.0f64 / 3.0).sqrt()).abs() < 1e-15);
    assert!((first.mean.u[0] - 26.5).abs() < 1e-13);
    assert!(bins[1].mean.valid.iter().all(|ok| !ok), "2 < n_min samples");
    assert_eq!(variability(&bins[1]), None);
    let calm = [uniform(1.0, 1.0), uniform(1.0, 1.0), uniform(1.0, 1.0)];
    let still: Vec<(f64, &VectorField)> = calm.iter().map(|f| (0.0, f)).collect();
    assert_eq!(
        variability(&phase_average(&still, 1, N_MIN).unwrap()[0]),
        Some(0.0)
    );
}
