//! The 2D lumped-vortex panel method (Sections 2.2-2.3): panelling, geometry at one instant,
//! the influence matrix and the solve for the bound and shed vortex strengths.

use super::kernel::Kernel;
use crate::Vec2;
use crate::body::BodyGeometry;
use faer::Mat;
use faer::linalg::solvers::{PartialPivLu, Solve};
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

    /// The material points sampled each step: the N + 1 nodes, the N collocation points,
    /// then the N panel midpoints (for the body's inertia), in the order
    /// [`BodyGeometry::new`] expects.
    pub fn sample_points(&self) -> Vec<f64> {
        let n = self.n();
        let mut s = self.s.clone();
        s.extend((0..n).map(|j| self.s_at(j, 0.75)));
        s.extend((0..n).map(|j| self.s_at(j, 0.5)));
        s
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

/// Influence coefficients A_ij: normal velocity at collocation point i induced by a unit
/// vortex at bound vortex j (eq 2.20), along the midline's normal there.
pub fn influence_matrix(geom: &BodyGeometry, kernel: &Kernel) -> Mat<f64> {
    Mat::from_fn(geom.n(), geom.n(), |i, j| {
        kernel
            .unit_velocity(geom.colloc[i], geom.vortices[j])
            .dot(&geom.colloc_normal[i])
    })
}

/// Right-hand side (V_b - V_w) . n at the collocation points (eq 2.21).
pub fn normal_flow(geom: &BodyGeometry, wake_velocity: &[Vec2]) -> Vec<f64> {
    (0..geom.n())
        .map(|i| (geom.colloc_vel[i] - wake_velocity[i]).dot(&geom.colloc_normal[i]))
        .collect()
}
/// Bound vortex strengths and the strength of the vortex shed this step.
#[derive(Clone, Debug)]
pub struct Strengths {
    pub bound: Vec<f64>,
    pub shed: f64,
}

/// A dense square matrix LU-factored with partial pivoting on the calling thread, for any
/// number of solves (the 2D panels' and the 3D lattice's influence matrices).
pub struct DenseLu {
    lu: PartialPivLu<f64>,
    n: usize,
}

impl DenseLu {
    /// Factors `a` (faer on this thread only, `Par::Seq`; see [`clear_upper_vector_state`]).
    pub fn new(a: Mat<f64>) -> Self {
        faer::set_global_parallelism(faer::Par::Seq);
        let n = a.nrows();
        let lu = a.partial_piv_lu();
        clear_upper_vector_state();
        DenseLu { lu, n }
    }

    /// x with A x = b.
    pub fn solve(&self, b: &[f64]) -> Vec<f64> {
        let mut x = Mat::from_fn(self.n, 1, |i, _| b[i]);
        self.lu.solve_in_place(x.as_mut());
        clear_upper_vector_state();
        (0..self.n).map(|i| x[(i, 0)]).collect()
    }

    pub fn n(&self) -> usize {
        self.n
    }
}

/// The body-body influence matrix of eq 2.20, LU-factored (partial pivoting) once per step.
/// A rigid translation or rotation of the body leaves it unchanged (the kernel turns with
/// the body), so every recoil trial frame of the step reuses the factors.
pub struct FactoredInfluence {
    lu: DenseLu,
    n: usize,
}

/// Clears the upper halves of the vector registers (`vzeroupper`) after faer's AVX-512
/// kernels, which can leave them in use: until then every SSE instruction after them, all of
/// our scalar f64 code and libm's atan2 and log among it, pays a transition penalty, 15 to 20
/// times on this project's CPUs (`undulate bench` times the PIV sampling, all atan2 and log,
/// at 3.1 s with the state dirty and 0.2 s clean). faer runs on the calling thread only
/// (`Par::Seq`, set in [`DenseLu::new`]) so that no rayon worker is left dirty.
#[inline]
fn clear_upper_vector_state() {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx") {
        // SAFETY: the CPU has AVX; vzeroupper zeroes only the upper halves of ymm/zmm 0-15,
        // which hold no live value across this call.
        unsafe { std::arch::x86_64::_mm256_zeroupper() }
    }
}

impl FactoredInfluence {
    pub fn new(geom: &BodyGeometry, kernel: &Kernel) -> Self {
        let lu = DenseLu::new(influence_matrix(geom, kernel));
        FactoredInfluence { lu, n: geom.n() }
    }

    fn solve(&self, b: &[f64]) -> Vec<f64> {
        self.lu.solve(b)
    }

    /// Unsteady solve: no flow through the body (2.21) and Kelvin's theorem (2.22) for the N
    /// bound vortices and the vortex shed at `shed_at`, given the wake's velocity at the
    /// collocation points and the previous step's total bound circulation. The Kelvin row and
    /// the shed column border the factored matrix: with x = A^-1 rhs and y = A^-1 a_shed,
    /// Gamma_shed = (G - sum x) / (1 - sum y) and Gamma = x - y Gamma_shed.
    pub fn solve_unsteady(
        &self,
        geom: &BodyGeometry,
        kernel: &Kernel,
        wake_velocity: &[Vec2],
        shed_at: Vec2,
        previous_bound_total: f64,
    ) -> Strengths {
        let x = self.solve(&normal_flow(geom, wake_velocity));
        let shed_column: Vec<f64> = (0..self.n)
            .map(|i| {
                kernel
                    .unit_velocity(geom.colloc[i], shed_at)
                    .dot(&geom.colloc_normal[i])
            })
            .collect();
        let y = self.solve(&shed_column);
        let shed = (previous_bound_total - x.iter().sum::<f64>()) / (1.0 - y.iter().sum::<f64>());
        Strengths {
            bound: x.iter().zip(&y).map(|(x, y)| x - y * shed).collect(),
            shed,
        }
    }

    /// Steady solve with the starting vortex at infinity (Section 2.5): no shedding, no
    /// Kelvin row.
    pub fn solve_steady(&self, geom: &BodyGeometry) -> Strengths {
        let rhs = normal_flow(geom, &vec![Vec2::zeros(); geom.n()]);
        Strengths {
            bound: self.solve(&rhs),
            shed: 0.0,
        }
    }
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
        let panels = Panels::new(1, Panelling::Uniform, 1.0);
        let samples = crate::kinematics::BodySamples::new(&mid, panels.sample_points(), 0.0);
        let frame = crate::kinematics::Frame::swimming(1.0);
        let geom = BodyGeometry::new(&samples.in_frame(&frame));
        let kernel = Kernel {
            model: super::super::kernel::CoreModel::Rankine,
            radius: 1e-9,
        };
        let g = FactoredInfluence::new(&geom, &kernel)
            .solve_steady(&geom)
            .bound[0];
        assert!((g - PI * 0.01f64.sin()).abs() < 1e-12, "{g}");
    }

    fn pitching_plate(frame: crate::kinematics::Frame) -> BodyGeometry {
        let mid = crate::kinematics::PitchHeave {
            length: 1.0,
            heave: 0.1,
            pitch: 0.3,
            axis: 0.2,
            omega: 3.0,
        };
        let panels = Panels::new(12, Panelling::Cosine, 1.0);
        let samples = crate::kinematics::BodySamples::new(&mid, panels.sample_points(), 0.4);
        BodyGeometry::new(&samples.in_frame(&frame))
    }

    const KERNEL: Kernel = Kernel {
        model: super::super::kernel::CoreModel::Rankine,
        radius: 1e-9,
    };

    /// The bordered solve equals a direct LU solve of the full (N + 1) system.
    #[test]
    fn bordered_solve_equals_the_full_system() {
        let geom = pitching_plate(crate::kinematics::Frame::swimming(1.0));
        let n = geom.n();
        let wake: Vec<Vec2> = (0..n).map(|i| Vec2::new(0.01 * i as f64, -0.02)).collect();
        let shed_at = geom.trailing_edge() + Vec2::new(0.01, 0.003);
        let s = FactoredInfluence::new(&geom, &KERNEL)
            .solve_unsteady(&geom, &KERNEL, &wake, shed_at, 0.05);
        let a = influence_matrix(&geom, &KERNEL);
        let rhs = normal_flow(&geom, &wake);
        let full = Mat::from_fn(n + 1, n + 1, |i, j| match (i < n, j < n) {
            (true, true) => a[(i, j)],
            (true, false) => KERNEL
                .unit_velocity(geom.colloc[i], shed_at)
                .dot(&geom.colloc_normal[i]),
            (false, _) => 1.0,
        });
        let mut x = Mat::from_fn(n + 1, 1, |i, _| if i < n { rhs[i] } else { 0.05 });
        full.partial_piv_lu().solve_in_place(x.as_mut());
        for i in 0..n {
            assert!((s.bound[i] - x[(i, 0)]).abs() < 1e-12);
        }
        assert!((s.shed - x[(n, 0)]).abs() < 1e-12);
    }

    /// A rigid motion of the body leaves the influence matrix unchanged.
    #[test]
    fn influence_matrix_is_invariant_under_rigid_motion() {
        let a = influence_matrix(
            &pitching_plate(crate::kinematics::Frame::swimming(1.0)),
            &KERNEL,
        );
        let moved = crate::kinematics::Frame {
            speed: 1.0,
            r: 0.3,
            theta: 0.4,
            ..Default::default()
        };
        let b = influence_matrix(&pitching_plate(moved), &KERNEL);
        let scale = (0..a.nrows()).map(|i| a[(i, i)].abs()).fold(0.0, f64::max);
        for i in 0..a.nrows() {
            for j in 0..a.ncols() {
                assert!((a[(i, j)] - b[(i, j)]).abs() < 1e-12 * scale);
            }
        }
    }
}
