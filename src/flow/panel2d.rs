//! The 2D lumped-vortex panel method (Sections 2.2-2.3): panelling, geometry at one instant,
//! the influence matrix and the solve for the bound and shed vortex strengths.

use super::kernel::Kernel;
use crate::Vec2;
use crate::kinematics::Pose;
use faer::Mat;
use faer::linalg::solvers::Solve;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// How the body is divided into panels.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Panelling {
    /// Panels of equal length l/N.
    Uniform,
    /// Cosine ("semi-circle") spacing, finer at both edges (eqs 2.13-2.15).
    Cosine,
}

/// Material arc lengths of the N + 1 panel nodes, nose (s = 0) to tail (s = l).
#[derive(Clone, Debug)]
pub struct Panels {
    pub s: Vec<f64>,
}

impl Panels {
    /// Node arc lengths for `n` panels on a body of length `l` (eqs 2.13-2.14).
    pub fn new(n: usize, panelling: Panelling, l: f64) -> Self {
        let s = (0..=n)
            .map(|i| match panelling {
                Panelling::Uniform => l * i as f64 / n as f64,
                Panelling::Cosine => 0.5 * l * (1.0 - (i as f64 * PI / n as f64).cos()),
            })
            .collect();
        Panels { s }
    }

    pub fn n(&self) -> usize {
        self.s.len() - 1
    }

    /// Material arc length a fraction `f` along panel `j` (1/4: vortex, 3/4: collocation).
    pub fn s_at(&self, j: usize, f: f64) -> f64 {
        self.s[j] + f * (self.s[j + 1] - self.s[j])
    }

    /// Material arc lengths of the collocation points.
    pub fn s_colloc(&self) -> Vec<f64> {
        (0..self.n()).map(|j| self.s_at(j, 0.75)).collect()
    }

    /// Material length of panel `j` (eq 2.15).
    pub fn ds(&self, j: usize) -> f64 {
        self.s[j + 1] - self.s[j]
    }
}

/// The body at one instant: straight panels between the nodes, a vortex at each quarter chord
/// and a collocation point at each three-quarter chord (Section 2.2).
#[derive(Clone, Debug)]
pub struct BodyGeometry {
    pub nodes: Vec<Vec2>,
    pub vortices: Vec<Vec2>,
    pub colloc: Vec<Vec2>,
    pub tangent: Vec<Vec2>,
    /// Unit normal, the tangent turned a quarter anticlockwise (+Z for a plate along +X).
    pub normal: Vec<Vec2>,
    /// Panel lengths (Delta l)_j.
    pub dl: Vec<f64>,
    /// Body velocity at the collocation points.
    pub colloc_vel: Vec<Vec2>,
}

impl BodyGeometry {
    /// Geometry of the body in `pose` at time `t` (eqs 2.18-2.19).
    pub fn at(panels: &Panels, pose: &Pose, t: f64) -> Self {
        let nodes: Vec<Vec2> = panels.s.iter().map(|&s| pose.point(s, t).pos).collect();
        let n = panels.n();
        let mut g = BodyGeometry {
            vortices: Vec::with_capacity(n),
            colloc: Vec::with_capacity(n),
            tangent: Vec::with_capacity(n),
            normal: Vec::with_capacity(n),
            dl: Vec::with_capacity(n),
            colloc_vel: Vec::with_capacity(n),
            nodes,
        };
        for j in 0..n {
            let (a, b) = (g.nodes[j], g.nodes[j + 1]);
            let chord = b - a;
            let len = chord.norm();
            let tau = chord / len;
            g.vortices.push(a + 0.25 * chord);
            g.colloc.push(a + 0.75 * chord);
            g.tangent.push(tau);
            g.normal.push(Vec2::new(-tau.y, tau.x));
            g.dl.push(len);
            g.colloc_vel.push(pose.point(panels.s_at(j, 0.75), t).vel);
        }
        g
    }

    pub fn n(&self) -> usize {
        self.dl.len()
    }

    pub fn trailing_edge(&self) -> Vec2 {
        self.nodes[self.n()]
    }

    /// Influence coefficients A_ij: normal velocity at collocation point i induced by a unit
    /// vortex at bound vortex j (eq 2.20).
    pub fn influence_matrix(&self, kernel: &Kernel) -> Mat<f64> {
        Mat::from_fn(self.n(), self.n(), |i, j| {
            kernel
                .unit_velocity(self.colloc[i], self.vortices[j])
                .dot(&self.normal[i])
        })
    }

    /// Right-hand side (V_b - V_w) . n at the collocation points (eq 2.21).
    pub fn normal_flow(&self, wake_velocity: &[Vec2]) -> Vec<f64> {
        (0..self.n())
            .map(|i| (self.colloc_vel[i] - wake_velocity[i]).dot(&self.normal[i]))
            .collect()
    }
}

/// Bound vortex strengths and the strength of the vortex shed this step.
#[derive(Clone, Debug)]
pub struct Strengths {
    pub bound: Vec<f64>,
    pub shed: f64,
}

/// Unsteady solve: no flow through the body (2.21) and Kelvin's theorem (2.22) for the N bound
/// vortices and the vortex shed at `shed_at`, given the wake's velocity at the collocation
/// points and the total bound circulation of the previous step.
pub fn solve_unsteady(
    geom: &BodyGeometry,
    kernel: &Kernel,
    wake_velocity: &[Vec2],
    shed_at: Vec2,
    previous_bound_total: f64,
) -> Strengths {
    let n = geom.n();
    let a = geom.influence_matrix(kernel);
    let rhs = geom.normal_flow(wake_velocity);
    let m = Mat::from_fn(n + 1, n + 1, |i, j| match (i < n, j < n) {
        (true, true) => a[(i, j)],
        (true, false) => kernel
            .unit_velocity(geom.colloc[i], shed_at)
            .dot(&geom.normal[i]),
        (false, _) => 1.0,
    });
    let x = solve_dense(&m, |i| if i < n { rhs[i] } else { previous_bound_total });
    Strengths {
        bound: x[..n].to_vec(),
        shed: x[n],
    }
}

/// Steady solve with the starting vortex at infinity (Section 2.5): no shedding, no Kelvin row.
pub fn solve_steady(geom: &BodyGeometry, kernel: &Kernel) -> Strengths {
    let rhs = geom.normal_flow(&vec![Vec2::zeros(); geom.n()]);
    let bound = solve_dense(&geom.influence_matrix(kernel), |i| rhs[i]);
    Strengths { bound, shed: 0.0 }
}

/// Solves m x = b by LU with partial pivoting.
fn solve_dense(m: &Mat<f64>, b: impl Fn(usize) -> f64) -> Vec<f64> {
    let mut x = Mat::from_fn(m.nrows(), 1, |i, _| b(i));
    m.partial_piv_lu().solve_in_place(x.as_mut());
    (0..m.nrows()).map(|i| x[(i, 0)]).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cosine_panels_follow_the_semicircle() {
        let p = Panels::new(4, Panelling::Cosine, 1.0);
        let expect = [
            0.0,
            0.5 * (1.0 - 0.5f64.sqrt()),
            0.5,
            0.5 * (1.0 + 0.5f64.sqrt()),
            1.0,
        ];
        for (a, b) in p.s.iter().zip(expect) {
            assert!((a - b).abs() < 1e-15);
        }
    }

    /// One lumped vortex at 1/4 chord with collocation at 3/4 gives Gamma = pi l U alpha
    /// exactly (eqs 2.6-2.8).
    #[test]
    fn single_lumped_vortex_gives_thin_airfoil_circulation() {
        let mid = crate::kinematics::Translation {
            length: 1.0,
            alpha: 0.01,
        };
        let pose = Pose {
            midline: &mid,
            frame: crate::kinematics::Frame::swimming(1.0),
        };
        let geom = BodyGeometry::at(&Panels::new(1, Panelling::Uniform, 1.0), &pose, 0.0);
        let kernel = Kernel {
            model: super::super::kernel::CoreModel::Rankine,
            radius: 1e-9,
        };
        let g = solve_steady(&geom, &kernel).bound[0];
        assert!((g - PI * 0.01f64.sin()).abs() < 1e-12, "{g}");
    }
}
