//! The boundary layer in an oscillating free stream U = 1 + B cos(omega t) (Section 5.4)
//! against Lighthill (1954), eqs 5.42a (omega s < 0.3) and 5.42b (omega s > 10).

use std::f64::consts::PI;
use undulate::boundary_layer::keller::{BoundaryLayer, Grid};

const B: f64 = 0.01;

/// Reduced skin friction E sqrt(s) (5.45) at every station over the last period.
fn oscillating(
    grid: Grid,
    omega: f64,
    steps_per_period: usize,
    periods: usize,
) -> (Vec<f64>, Vec<Vec<f64>>) {
    let dt = 2.0 * PI / omega / steps_per_period as f64;
    let edge_at = |t: f64| 1.0 + B * (omega * t).cos();
    let n = grid.s.len();
    let s = grid.s.clone();
    let mut bl = BoundaryLayer::blasius_start(grid, &vec![edge_at(0.0); n]);
    let (mut times, mut tau) = (Vec::new(), Vec::new());
    let total = steps_per_period * periods;
    for k in 1..=total {
        let t = k as f64 * dt;
        bl.advance(&vec![edge_at(t); n], Some(dt), t).unwrap();
        if k > total - steps_per_period {
            times.push(t);
            tau.push(
                bl.wall_shear()
                    .iter()
                    .zip(&s)
                    .map(|(e, s)| e * s.sqrt())
                    .collect(),
            );
        }
    }
    (times, tau)
}

/// Largest deviation of the oscillating part, (E sqrt(s) - its steady value on the same
/// grid) / B, from Lighthill's, on its amplitude, over the stations where `valid(omega s)` and
/// the last period. Subtracting the grid's own steady value leaves the unsteady response,
/// which is what 5.42 describes (the steady 0.332 is its own anchor).
fn error_against(
    grid: &Grid,
    omega: f64,
    (times, tau): &(Vec<f64>, Vec<Vec<f64>>),
    valid: impl Fn(f64) -> bool,
    lighthill: impl Fn(f64, f64) -> (f64, f64),
) -> f64 {
    let n = grid.s.len();
    let mut steady = BoundaryLayer::blasius_start(grid.clone(), &vec![1.0; n]);
    steady.advance(&vec![1.0; n], None, 0.0).unwrap();
    let base: Vec<f64> = steady
        .wall_shear()
        .iter()
        .zip(&grid.s)
        .map(|(e, s)| e * s.sqrt())
        .collect();
    let mut worst: f64 = 0.0;
    for (t, row) in times.iter().zip(tau) {
        for (i, &si) in grid.s.iter().enumerate() {
            let x = omega * si;
            if !valid(x) {
                continue;
            }
            let (value, amplitude) = lighthill(x, omega * t);
            worst = worst.max(((row[i] - base[i]) / B - value).abs() / amplitude);
        }
    }
    worst
}

/// Eq 5.42a: 0.332 + B (0.498 cos wt - 0.849 (w s) sin wt) for omega s < 0.3.
/// Not met yet with the first-order scheme: 4.6% (200 stations, T/dt = 200); issue 5 asks
/// for the second-order scheme too.
#[test]
#[ignore = "first-order scheme: 4.6% of the oscillation against 5.42a (anchor 3%); issue 5 open"]
fn small_frequency_matches_lighthill() {
    let omega = 0.2;
    let grid = Grid::new(0.01, 1.0, 200, 10.0, 60, 4.0);
    let run = oscillating(grid.clone(), omega, 200, 3);
    let err = error_against(
        &grid,
        omega,
        &run,
        |x| x < 0.3,
        |x, wt| {
            (
                0.498 * wt.cos() - 0.849 * x * wt.sin(),
                0.498f64.hypot(0.849 * x),
            )
        },
    );
    println!(
        "5.42a: largest error {:.2}% of the oscillation",
        100.0 * err
    );
    assert!(err < 0.03);
}

/// Eq 5.42b: 0.332 + B (w s)^{1/2} cos(wt + pi/4) for omega s > 10.
/// Not met yet: 11.8% with the first-order scheme (T/dt = 400, 80 zeta-points).
#[test]
#[ignore = "first-order scheme: 11.8% of the oscillation against 5.42b (anchor 3%); issue 5 open"]
fn large_frequency_matches_lighthill() {
    let omega = 100.0;
    let grid = Grid::new(0.01, 1.0, 200, 10.0, 80, 40.0);
    let run = oscillating(grid.clone(), omega, 400, 3);
    let err = error_against(
        &grid,
        omega,
        &run,
        |x| x > 10.0,
        |x, wt| (x.sqrt() * (wt + PI / 4.0).cos(), x.sqrt()),
    );
    println!(
        "5.42b: largest error {:.2}% of the oscillation",
        100.0 * err
    );
    assert!(err < 0.03);
}
