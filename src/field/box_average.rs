//! The exact average of point-vortex velocities over a rectangular interrogation window, as a
//! PIV measures it (spec piv.md 3.4), and the circulation the window encloses.

use crate::Vec2;
use std::f64::consts::PI;

/// Corner terms of the window average of a unit counter-clockwise vortex at the origin:
/// (G(s, c), G(c, s)) with G(s, c) = s ln(s^2 + c^2) + 2|c| atan(s/|c|) (spec 3.4; the -2s
/// terms cancel between the four corners and are left out).
#[inline]
fn corner(s: f64, c: f64) -> (f64, f64) {
    let r2 = s * s + c * c;
    if r2 == 0.0 {
        return (0.0, 0.0);
    }
    let log = r2.ln();
    // theta = atan(|s|/|c|): atan(s/|c|) = sign(s) theta, atan(c/|s|) = sign(c) (pi/2 - theta).
    let theta = s.abs().atan2(c.abs());
    (
        s * log + 2.0 * c.abs() * s.signum() * theta,
        c * log + 2.0 * s.abs() * c.signum() * (0.5 * PI - theta),
    )
}

/// Window average of the velocity of a unit clockwise vortex (undulate's sign, eq 2.4) from
/// the four corner terms at (x1, y1), (x2, y1), (x1, y2), (x2, y2) and the window area.
#[inline]
fn from_corners(
    c11: (f64, f64),
    c21: (f64, f64),
    c12: (f64, f64),
    c22: (f64, f64),
    area: f64,
) -> Vec2 {
    // Counter-clockwise: u = -[G]/(4 pi A), v = +[G~]/(4 pi A); clockwise flips both.
    let gu = c22.0 - c12.0 - c21.0 + c11.0;
    let gv = c22.1 - c12.1 - c21.1 + c11.1;
    Vec2::new(gu, -gv) / (4.0 * PI * area)
}

/// Velocity averaged over the window `half` (half-widths in X and Z) centred on each target,
/// induced by point vortices of strengths `gamma` (clockwise positive) at `sources`.
pub fn window_velocities(
    targets: &[Vec2],
    half: Vec2,
    sources: &[Vec2],
    gamma: &[f64],
) -> Vec<Vec2> {
    use rayon::prelude::*;
    let area = 4.0 * half.x * half.y;
    targets
        .par_iter()
        .map(|t| {
            sources
                .iter()
                .zip(gamma)
                .fold(Vec2::zeros(), |acc, (p, &g)| {
                    let (x1, x2) = (t.x - half.x - p.x, t.x + half.x - p.x);
                    let (y1, y2) = (t.y - half.y - p.y, t.y + half.y - p.y);
                    acc + g * from_corners(
                        corner(x1, y1),
                        corner(x2, y1),
                        corner(x1, y2),
                        corner(x2, y2),
                        area,
                    )
                })
        })
        .collect()
}

/// The same on the nodes of a rectilinear grid (row-major iy * nx + ix): the corner terms of
/// each vortex are computed once on the lattice of window edges and shared by the windows
/// that meet there (with 50 % overlap, about one logarithm per node and vortex instead of
/// four).
pub fn window_velocities_on_grid(
    x: &[f64],
    y: &[f64],
    half: Vec2,
    sources: &[Vec2],
    gamma: &[f64],
) -> Vec<Vec2> {
    use rayon::prelude::*;
    // Window edges, merged where two windows share one up to rounding (a PIV grid mapped
    // into body lengths is uniform only to the last bits).
    let edges = |axis: &[f64], h: f64| -> (Vec<f64>, Vec<usize>, Vec<usize>) {
        let mut all: Vec<f64> = axis.iter().flat_map(|&a| [a - h, a + h]).collect();
        all.sort_by(f64::total_cmp);
        let tol = 1e-9 * h;
        all.dedup_by(|b, a| (*b - *a).abs() <= tol);
        let find = |v: f64| {
            let i = all.partition_point(|&e| e < v - tol);
            debug_assert!((all[i] - v).abs() <= tol);
            i
        };
        let lo = axis.iter().map(|&a| find(a - h)).collect();
        let hi = axis.iter().map(|&a| find(a + h)).collect();
        (all, lo, hi)
    };
    let (ex, xlo, xhi) = edges(x, half.x);
    let (ey, ylo, yhi) = edges(y, half.y);
    let area = 4.0 * half.x * half.y;
    let (nx, ny) = (x.len(), y.len());
    let zero = || vec![Vec2::zeros(); nx * ny];
    // Fixed blocks of vortices summed in order, so that the result does not depend on how
    // rayon shares the work (a fold and reduce would add in a different order each run).
    const BLOCK: usize = 32;
    sources
        .par_chunks(BLOCK)
        .zip(gamma.par_chunks(BLOCK))
        .map(|(ps, gs)| {
            let mut acc = zero();
            let mut lattice = Vec::with_capacity(ex.len() * ey.len());
            for (p, &g) in ps.iter().zip(gs) {
                lattice.clear();
                lattice.extend(
                    ey.iter()
                        .flat_map(|&cy| ex.iter().map(move |&cx| corner(cx - p.x, cy - p.y))),
                );
                let at = |ix: usize, iy: usize| lattice[iy * ex.len() + ix];
                for iy in 0..ny {
                    for ix in 0..nx {
                        let (x1, x2, y1, y2) = (xlo[ix], xhi[ix], ylo[iy], yhi[iy]);
                        acc[iy * nx + ix] +=
                            g * from_corners(at(x1, y1), at(x2, y1), at(x1, y2), at(x2, y2), area);
                    }
                }
            }
            acc
        })
        .collect::<Vec<_>>()
        .into_iter()
        .reduce(|mut a, b| {
            a.iter_mut().zip(b).for_each(|(a, b)| *a += b);
            a
        })
        .unwrap_or_else(zero)
}

/// Counter-clockwise circulation enclosed by the window around each target divided by its
/// area: the window-averaged vorticity of point vortices (Stokes; spec 3.2 b), -sum Gamma / A
/// in undulate's clockwise sign. A vortex on an edge counts half, on a corner a quarter.
pub fn window_vorticity(targets: &[Vec2], half: Vec2, sources: &[Vec2], gamma: &[f64]) -> Vec<f64> {
    let weight = |d: f64, h: f64| match d.abs().partial_cmp(&h) {
        Some(std::cmp::Ordering::Less) => 1.0,
        Some(std::cmp::Ordering::Equal) => 0.5,
        _ => 0.0,
    };
    let area = 4.0 * half.x * half.y;
    targets
        .iter()
        .map(|t| {
            -sources
                .iter()
                .zip(gamma)
                .map(|(p, g)| g * weight(p.x - t.x, half.x) * weight(p.y - t.y, half.y))
                .sum::<f64>()
                / area
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Gauss-Legendre nodes and weights on [-1, 1] (20 points), by Newton on P_20.
    fn gauss() -> Vec<(f64, f64)> {
        let n = 20;
        (0..n)
            .map(|i| {
                let mut x = (PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
                loop {
                    let (mut p0, mut p1) = (1.0, x);
                    for k in 2..=n {
                        let k = k as f64;
                        (p0, p1) = (p1, ((2.0 * k - 1.0) * x * p1 - (k - 1.0) * p0) / k);
                    }
                    let dp = n as f64 * (x * p1 - p0) / (x * x - 1.0);
                    let step = p1 / dp;
                    x -= step;
                    if step.abs() < 1e-16 {
                        return (x, 2.0 / ((1.0 - x * x) * dp * dp));
                    }
                }
            })
            .collect()
    }

    /// Independent reference: the integral of a unit clockwise vortex's velocity over the
    /// rectangle spanned by the vortex and the corner (a, b), in polar coordinates about the
    /// vortex (the 1/r singularity cancels against r dr), by Gauss-Legendre in the angle over
    /// the two triangles either side of the diagonal.
    fn corner_integral(a: f64, b: f64) -> Vec2 {
        let (sx, sz, la, lb) = (a.signum(), b.signum(), a.abs(), b.abs());
        let diagonal = lb.atan2(la);
        let mut int = Vec2::zeros(); // integral of (z, x) / r^2 over [0, |a|] x [0, |b|]
        for (lo, hi, reach) in [
            (
                0.0,
                diagonal,
                Box::new(move |t: f64| la / t.cos()) as Box<dyn Fn(f64) -> f64>,
            ),
            (diagonal, 0.5 * PI, Box::new(move |t: f64| lb / t.sin())),
        ] {
            for (x, w) in gauss() {
                let t = 0.5 * (lo + hi) + 0.5 * (hi - lo) * x;
                int += 0.5 * (hi - lo) * w * reach(t) * Vec2::new(t.sin(), t.cos());
            }
        }
        // Reflect back; clockwise unit vortex: q = (z, -x) / (2 pi r^2).
        sx * sz * Vec2::new(sz * int.x, -sx * int.y) / (2.0 * PI)
    }

    fn quadrature(t: Vec2, half: Vec2, p: Vec2) -> Vec2 {
        let (x1, x2) = (t.x - half.x - p.x, t.x + half.x - p.x);
        let (y1, y2) = (t.y - half.y - p.y, t.y + half.y - p.y);
        (corner_integral(x2, y2) - corner_integral(x1, y2) - corner_integral(x2, y1)
            + corner_integral(x1, y1))
            / (4.0 * half.x * half.y)
    }

    /// Spec 7 C2: the closed form against quadrature, boxes outside, inside and straddling.
    #[test]
    fn closed_form_equals_quadrature() {
        let half = Vec2::new(0.05, 0.03);
        let p = Vec2::new(0.3, -0.2);
        for t in [
            Vec2::new(0.5, 0.1),
            Vec2::new(0.31, -0.21),
            Vec2::new(0.34, -0.2),
            Vec2::new(0.3, -0.23),
            Vec2::new(0.33, -0.17),
        ] {
            let exact = window_velocities(&[t], half, &[p], &[1.0])[0];
            let quad = quadrature(t, half, p);
            let err = (exact - quad).norm() / quad.norm();
            assert!(
                err < 1e-12,
                "window at {t:?}: closed form {exact:?}, quadrature {quad:?}, relative {err:e}"
            );
        }
    }

    /// The lattice version is the per-point version, reorganised.
    #[test]
    fn grid_and_points_agree() {
        let x: Vec<f64> = (0..13).map(|i| -0.3 + 0.05 * i as f64).collect();
        let y: Vec<f64> = (0..9).map(|i| -0.2 + 0.05 * i as f64).collect();
        let sources = [
            Vec2::new(0.013, 0.021),
            Vec2::new(-0.1, -0.05),
            Vec2::new(0.2, 0.0),
        ];
        let gamma = [0.3, -0.7, 1.1];
        for half in [Vec2::new(0.05, 0.05), Vec2::new(0.04, 0.06)] {
            let points: Vec<Vec2> = y
                .iter()
                .flat_map(|&b| x.iter().map(move |&a| Vec2::new(a, b)))
                .collect();
            let a = window_velocities(&points, half, &sources, &gamma);
            let b = window_velocities_on_grid(&x, &y, half, &sources, &gamma);
            let worst = a
                .iter()
                .zip(&b)
                .map(|(a, b)| (a - b).norm())
                .fold(0.0, f64::max);
            // Edges that coincide up to rounding are merged on the grid, and the four-corner
            // sums cancel: agreement to 1e-13 of the largest velocity (measured 1.3e-14).
            let max = a.iter().map(|a| a.norm()).fold(0.0, f64::max);
            assert!(worst < 1e-13 * max, "{worst:e} of {max:e}");
        }
    }

    /// Far from the window the average tends to the point value.
    #[test]
    fn a_small_far_window_sees_the_point_value() {
        let (t, p) = (Vec2::new(1.0, 0.5), Vec2::zeros());
        let k = crate::flow::kernel::Kernel {
            model: crate::flow::kernel::CoreModel::Rankine,
            radius: 0.0,
        };
        let point = k.unit_velocity(t, p);
        let avg = window_velocities(&[t], Vec2::new(1e-3, 1e-3), &[p], &[1.0])[0];
        assert!((avg - point).norm() / point.norm() < 1e-6);
    }
}
