//! Vorticity, velocity-gradient criteria and contour circulation on a grid (spec piv.md 4.2, 4.3).

use crate::piv::grid::{Grid, ScalarField, VectorField};

/// Velocity-gradient tensor A = [[u_x, u_y], [v_x, v_y]] at one node (spec 4.2).
pub type Tensor = [[f64; 2]; 2];

/// Central-difference gradient tensor per node; valid only with four valid neighbours (spec 4.2).
#[derive(Clone, Debug)]
pub struct GradientField {
    pub grid: Grid,
    pub a: Vec<Tensor>,
    pub valid: Vec<bool>,
}

/// Second-order central gradient on the coordinate arrays, no one-sided edges (spec 4.2).
pub fn gradient(f: &VectorField) -> GradientField {
    let g = &f.grid;
    let (nx, ny) = (g.nx(), g.ny());
    let mut a = vec![[[0.0; 2]; 2]; g.len()];
    let mut valid = vec![false; g.len()];
    for iy in 1..ny.saturating_sub(1) {
        for ix in 1..nx.saturating_sub(1) {
            let (w, e, s, n) = (
                g.at(ix - 1, iy),
                g.at(ix + 1, iy),
                g.at(ix, iy - 1),
                g.at(ix, iy + 1),
            );
            if ![w, e, s, n].iter().all(|&k| f.valid[k]) {
                continue;
            }
            let hx = g.x[ix + 1] - g.x[ix - 1];
            let hy = g.y[iy + 1] - g.y[iy - 1];
            let k = g.at(ix, iy);
            a[k] = [
                [(f.u[e] - f.u[w]) / hx, (f.u[n] - f.u[s]) / hy],
                [(f.v[e] - f.v[w]) / hx, (f.v[n] - f.v[s]) / hy],
            ];
            valid[k] = true;
        }
    }
    GradientField {
        grid: g.clone(),
        a,
        valid,
    }
}

impl GradientField {
    /// A scalar criterion of the tensor at every valid node (spec 4.2).
    pub fn map(&self, criterion: fn(&Tensor) -> f64) -> ScalarField {
        ScalarField {
            grid: self.grid.clone(),
            values: self
                .a
                .iter()
                .zip(&self.valid)
                .map(|(a, ok)| if *ok { criterion(a) } else { 0.0 })
                .collect(),
            valid: self.valid.clone(),
        }
    }
}

/// Vorticity ω = v_x − u_y, counter-clockwise positive (spec 4.2).
pub fn omega(a: &Tensor) -> f64 {
    a[1][0] - a[0][1]
}

/// Q = −½(u_x² + v_y² + 2 u_y v_x) (spec 4.2).
pub fn q_criterion(a: &Tensor) -> f64 {
    -0.5 * (a[0][0] * a[0][0] + a[1][1] * a[1][1] + 2.0 * a[0][1] * a[1][0])
}

/// Swirling strength λ_ci = √(det A − (tr A/2)²) when positive, else 0 (spec 4.2, Zhou et al. 1999).
pub fn lambda_ci(a: &Tensor) -> f64 {
    let half_tr = 0.5 * (a[0][0] + a[1][1]);
    let disc = det(a) - half_tr * half_tr;
    if disc > 0.0 { disc.sqrt() } else { 0.0 }
}

/// λ₂: the larger eigenvalue of S² + Ω² (2-D reading: λ₂ < 0 iff both are negative) (spec 4.2, Jeong & Hussain 1995).
pub fn lambda2(a: &Tensor) -> f64 {
    let s = [
        [a[0][0], 0.5 * (a[0][1] + a[1][0])],
        [0.5 * (a[0][1] + a[1][0]), a[1][1]],
    ];
    let w = 0.5 * (a[0][1] - a[1][0]);
    let omega2 = [[-w * w, 0.0], [0.0, -w * w]];
    let s2 = square(&s);
    let m = [
        [s2[0][0] + omega2[0][0], s2[0][1]],
        [s2[1][0], s2[1][1] + omega2[1][1]],
    ];
    let mean = 0.5 * (m[0][0] + m[1][1]);
    let half_diff = 0.5 * (m[0][0] - m[1][1]);
    mean + half_diff.hypot(m[0][1])
}

/// Okubo–Weiss W = s_n² + s_s² − ω² (spec 4.2).
pub fn okubo_weiss(a: &Tensor) -> f64 {
    let sn = a[0][0] - a[1][1];
    let ss = a[1][0] + a[0][1];
    let w = omega(a);
    sn * sn + ss * ss - w * w
}

fn det(a: &Tensor) -> f64 {
    a[0][0] * a[1][1] - a[0][1] * a[1][0]
}

fn square(a: &Tensor) -> Tensor {
    let mut p = [[0.0; 2]; 2];
    for (i, row) in p.iter_mut().enumerate() {
        for (j, pij) in row.iter_mut().enumerate() {
            *pij = a[i][0] * a[0][j] + a[i][1] * a[1][j];
        }
    }
    p
}

/// Central-difference vorticity on the coordinate arrays (spec 4.2).
pub fn vorticity(f: &VectorField) -> ScalarField {
    gradient(f).map(omega)
}

/// A rectangle of grid nodes, corners (ix0, iy0) and (ix1, iy1) inclusive, ix0 < ix1, iy0 < iy1 (spec 4.3).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct NodeRect {
    pub ix0: usize,
    pub iy0: usize,
    pub ix1: usize,
    pub iy1: usize,
}

impl NodeRect {
    /// The square of half-width r cells about node (ix, iy), if it fits in the grid (spec 4.2, 4.3).
    pub fn around(g: &Grid, ix: usize, iy: usize, r: usize) -> Option<NodeRect> {
        (r > 0 && ix >= r && iy >= r && ix + r < g.nx() && iy + r < g.ny()).then_some(NodeRect {
            ix0: ix - r,
            iy0: iy - r,
            ix1: ix + r,
            iy1: iy + r,
        })
    }

    /// Node indices of the closed counter-clockwise boundary, first node repeated at the end.
    fn boundary(&self, g: &Grid) -> Vec<usize> {
        let bottom = (self.ix0..self.ix1).map(|ix| g.at(ix, self.iy0));
        let right = (self.iy0..self.iy1).map(|iy| g.at(self.ix1, iy));
        let top = (self.ix0 + 1..=self.ix1).rev().map(|ix| g.at(ix, self.iy1));
        let left = (self.iy0 + 1..=self.iy1).rev().map(|iy| g.at(self.ix0, iy));
        let mut path: Vec<usize> = bottom.chain(right).chain(top).chain(left).collect();
        path.push(path[0]);
        path
    }
}

/// Γ = ∮ q·dl around a node rectangle, trapezoid rule along each edge, ccw positive; None if a boundary node is invalid (spec 4.3).
pub fn contour_circulation(f: &VectorField, rect: NodeRect) -> Option<f64> {
    contour_circulation_with_gaps(f, rect, 0.0)
}

/// The same with up to `max_missing` (a fraction) of the boundary vectors invalid, each
/// replaced by linear interpolation along the contour between its valid neighbours (PIV
/// dropouts); None beyond that.
pub fn contour_circulation_with_gaps(
    f: &VectorField,
    rect: NodeRect,
    max_missing: f64,
) -> Option<f64> {
    let path = rect.boundary(&f.grid);
    let ring = &path[..path.len() - 1];
    let n = ring.len();
    let missing = ring.iter().filter(|&&k| !f.valid[k]).count();
    if missing as f64 > max_missing * n as f64 || missing == n {
        return None;
    }
    // Velocity at each boundary node, gaps filled between the nearest valid nodes either way.
    let q: Vec<[f64; 2]> = (0..n)
        .map(|i| {
            if f.valid[ring[i]] {
                return f.q(ring[i]);
            }
            let back = (1..n)
                .find(|d| f.valid[ring[(i + n - d) % n]])
                .expect("one is valid");
            let ahead = (1..n)
                .find(|d| f.valid[ring[(i + d) % n]])
                .expect("one is valid");
            let (a, b) = (f.q(ring[(i + n - back) % n]), f.q(ring[(i + ahead) % n]));
            let w = back as f64 / (back + ahead) as f64;
            [a[0] + w * (b[0] - a[0]), a[1] + w * (b[1] - a[1])]
        })
        .collect();
    Some(
        (0..n)
            .map(|i| {
                let j = (i + 1) % n;
                let ((xa, ya), (xb, yb)) = (f.grid.position(ring[i]), f.grid.position(ring[j]));
                0.5 * ((q[i][0] + q[j][0]) * (xb - xa) + (q[i][1] + q[j][1]) * (yb - ya))
            })
            .sum(),
    )
}

/// Circulation-method vorticity ω = Γ_□/A on the (2r+1)² square (trapezoid weights ½,1,…,1,½) (spec 4.2, Raffel et al.).
pub fn circulation_vorticity(f: &VectorField, r: usize) -> ScalarField {
    let g = &f.grid;
    let mut values = vec![0.0; g.len()];
    let mut valid = vec![false; g.len()];
    for k in 0..g.len() {
        let (ix, iy) = g.node(k);
        let Some(rect) = NodeRect::around(g, ix, iy, r) else {
            continue;
        };
        if let Some(gamma) = contour_circulation(f, rect) {
            let area = (g.x[rect.ix1] - g.x[rect.ix0]) * (g.y[rect.iy1] - g.y[rect.iy0]);
            values[k] = gamma / area;
            valid[k] = true;
        }
    }
    ScalarField {
        grid: g.clone(),
        values,
        valid,
    }
}
