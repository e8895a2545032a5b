//! The boundary layer in an oscillating free stream U = 1 + B cos(omega t) (Section 5.4)
//! against Lighthill (1954), eqs 5.42a (omega s < 0.3) and 5.42b (omega s > 10).

use std::f64::consts::PI;
use undulate::boundary_layer::keller::{BoundaryLayer, Grid, Scheme};
use undulate::validate::lighthill::SmallFrequency;

const B: f64 = 0.01;

/// The oscillating part of the reduced skin friction, (E sqrt(s) - its steady value on the
/// same grid) / B (5.45), at every station over the last of `periods` periods. Subtracting
/// the grid's own steady value leaves the unsteady response that 5.42 describes (0.332 is
/// the steady anchor's).
fn oscillation(
    grid: &Grid,
    scheme: Scheme,
    omega: f64,
    steps: usize,
    periods: usize,
) -> Vec<(f64, Vec<f64>)> {
    let n = grid.s.len();
    let base = BoundaryLayer::steady_plate(grid.clone(), scheme)
        .unwrap()
        .reduced_skin_friction();
    let dt = 2.0 * PI / omega / steps as f64;
    let edge_at = |t: f64| vec![1.0 + B * (omega * t).cos(); n];
    // Start where U equals its mean, from the mean flow's Blasius layer: a start at U = 1 + B
    // leaves a mean-shear transient that relaxes only on the convective time s / U.
    let t0 = PI / (2.0 * omega);
    let mut bl = BoundaryLayer::blasius_start(grid.clone(), &edge_at(t0), scheme);
    let mut out = Vec::new();
    for k in 1..=steps * periods {
        let t = t0 + k as f64 * dt;
        bl.advance(&edge_at(t), Some(dt), t).unwrap();
        if k > steps * (periods - 1) {
            let osc = bl
                .reduced_skin_friction()
                .iter()
                .zip(&base)
                .map(|(a, b)| (a - b) / B)
                .collect();
            out.push((t, osc));
        }
    }
    out
}

/// Largest deviation from Lighthill's oscillating part `lighthill(omega s, omega t)` =
/// (value, amplitude), on the amplitude, over the stations where `valid(omega s)`.
fn worst_error(
    grid: &Grid,
    omega: f64,
    run: &[(f64, Vec<f64>)],
    valid: impl Fn(f64) -> bool,
    lighthill: impl Fn(f64, f64) -> (f64, f64),
) -> f64 {
    let mut worst: f64 = 0.0;
    for (t, row) in run {
        for (i, &s) in grid.s.iter().enumerate() {
            let x = omega * s;
            if valid(x) {
                let (value, amplitude) = lighthill(x, omega * t);
                worst = worst.max((row[i] - value).abs() / amplitude);
            }
        }
    }
    worst
}

/// Worst error over three periods' last against `reference`, on 200 stations and 200 steps a
/// period, over the stations with omega s below `limit`.
fn small_frequency(
    scheme: Scheme,
    omega: f64,
    limit: f64,
    reference: impl Fn(f64, f64) -> (f64, f64),
) -> f64 {
    let grid = Grid::new(0.01, 1.0, 200, 10.0, 60, 4.0);
    let run = oscillation(&grid, scheme, omega, 200, 3);
    worst_error(&grid, omega, &run, |x| x < limit, reference)
}

/// Eq 5.42a: 0.332 + B (0.498 cos wt - 0.849 (w s) sin wt), Lighthill's two-term
/// small-frequency form.
fn lighthill_two_terms(x: f64, wt: f64) -> (f64, f64) {
    (
        0.498 * wt.cos() - 0.849 * x * wt.sin(),
        0.498f64.hypot(0.849 * x),
    )
}

/// Small reduced frequency, both schemes. Eq 5.42a is the first two terms of a series in
/// i omega s (`validate::lighthill`: next coefficients -0.470, 0.368, ...), so 5.42a itself
/// is 3.5% of the oscillation off at omega s = 0.2 and 7% at 0.3: no correct solution can
/// meet it within 3% up to omega s = 0.3. Asserted instead: within 3% of the series carried
/// to eight terms for omega s < 0.3, and within 3% of 5.42a where its truncation is below 1%
/// (omega s < 0.1).
#[test]
fn small_frequency_matches_lighthill() {
    let series = SmallFrequency::new(8);
    for scheme in [Scheme::FirstOrder, Scheme::SecondOrder] {
        let full = small_frequency(scheme, 0.3, 0.3, |x, wt| series.oscillation(x, wt));
        let two_terms = small_frequency(scheme, 0.1, 0.1, lighthill_two_terms);
        let two_terms_to_03 = small_frequency(scheme, 0.3, 0.3, lighthill_two_terms);
        println!(
            "{scheme:?}: omega s < 0.3 against the 8-term series {full:.4}; against 5.42a: \
             omega s < 0.1 {two_terms:.4}, omega s < 0.3 {two_terms_to_03:.4}"
        );
        assert!(
            full < 0.03 && two_terms < 0.03,
            "{scheme:?}: {full} {two_terms}"
        );
    }
}

/// Eq 5.42b: 0.332 + B (w s)^{1/2} cos(wt + pi/4) for omega s > 10, both schemes.
#[test]
fn large_frequency_matches_lighthill() {
    let omega = 100.0;
    let grid = Grid::new(0.01, 1.0, 200, 10.0, 80, 40.0);
    let errors: Vec<(Scheme, f64)> = [Scheme::FirstOrder, Scheme::SecondOrder]
        .into_iter()
        .map(|scheme| {
            let run = oscillation(&grid, scheme, omega, 400, 3);
            let lighthill = |x: f64, wt: f64| (x.sqrt() * (wt + PI / 4.0).cos(), x.sqrt());
            (
                scheme,
                worst_error(&grid, omega, &run, |x| x > 10.0, lighthill),
            )
        })
        .collect();
    println!("5.42b, largest error on the oscillation: {errors:?}");
    assert!(errors.iter().all(|(_, e)| *e < 0.03));
}

/// Self-convergence of the unsteady schemes: halving the station ratio and the time step
/// together, the wall shear at the final time changes by factors that give the observed
/// order (omega = 20, stations coinciding between grids). Six periods: the start from the
/// mean flow's Blasius layer is not a solution of the unsteady equations, and its transient
/// (non-smooth in t at the start, so it converges slower) must first be carried off the
/// plate; after two periods it was not, and the second-order scheme observed 0.54. The
/// first-order scheme is still pre-asymptotic on the coarse pair (0.71 from 1-2-4), so its
/// order is taken from the three finer levels.
#[test]
fn unsteady_schemes_converge_at_their_order() {
    let omega = 20.0;
    for (scheme, order, levels) in [
        (Scheme::FirstOrder, 1.0, [2usize, 4, 8]),
        (Scheme::SecondOrder, 2.0, [1, 2, 4]),
    ] {
        let coarsest = levels[0];
        let finals: Vec<Vec<f64>> = levels
            .iter()
            .map(|&r| {
                let grid = Grid::new(0.01, 1.0, 40 * r + 1, 10.0, 80, 10.0);
                let run = oscillation(&grid, scheme, omega, 50 * r, 6);
                // Every (r / coarsest)-th station is on the coarsest grid; keep those clear
                // of the inflow.
                let every = r / coarsest;
                let coarse = run.last().unwrap().1.iter().step_by(every);
                coarse
                    .zip(grid.s.iter().step_by(every))
                    .filter(|(_, s)| **s >= 0.3)
                    .map(|(v, _)| *v)
                    .collect()
            })
            .collect();
        let diff = |a: &[f64], b: &[f64]| {
            a.iter()
                .zip(b)
                .map(|(x, y)| (x - y).abs())
                .fold(0.0, f64::max)
        };
        let (d1, d2) = (diff(&finals[0], &finals[1]), diff(&finals[1], &finals[2]));
        let observed = (d1 / d2).log2();
        println!("{scheme:?}: changes {d1:.3e}, {d2:.3e}: observed order {observed:.2}");
        assert!((observed - order).abs() < 0.3, "{scheme:?}: {observed}");
    }
}
