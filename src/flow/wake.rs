//! The free vortex wake (Section 2.7): shedding, roll-up, amalgamation and truncation.

use super::kernel::Kernel;
use super::treecode;
use crate::Vec2;

/// Free point vortices in the order they were shed (oldest first).
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Wake {
    #[serde(with = "crate::serde_points::points")]
    pub pos: Vec<Vec2>,
    pub gamma: Vec<f64>,
}

impl Wake {
    pub fn len(&self) -> usize {
        self.pos.len()
    }

    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }

    /// Adds the vortex shed this step.
    pub fn shed(&mut self, at: Vec2, gamma: f64) {
        self.pos.push(at);
        self.gamma.push(gamma);
    }

    /// Velocity the wake induces at each target point (V_w of eq 2.21).
    /// A wake of thousands of vortices is summed by the treecode, to 1e-12 of the direct sum.
    pub fn velocities(&self, kernel: &Kernel, targets: &[Vec2]) -> Vec<Vec2> {
        treecode::velocities(
            kernel,
            targets,
            &self.pos,
            &self.gamma,
            treecode::DEFAULT_TOL,
        )
    }

    /// Total circulation in the wake.
    pub fn circulation(&self) -> f64 {
        self.gamma.iter().sum()
    }

    /// Moves every free vortex with the local velocity induced by the bound vortices and the
    /// wake itself, by explicit Euler over `dt` (eqs 2.78-2.79).
    pub fn roll_up(&mut self, kernel: &Kernel, bound_at: &[Vec2], bound: &[f64], dt: f64) {
        let from_body = kernel.velocities(&self.pos, bound_at, bound);
        let from_wake = self.velocities(kernel, &self.pos);
        for ((p, vb), vw) in self.pos.iter_mut().zip(from_body).zip(from_wake) {
            *p += dt * (vb + vw);
        }
    }

    /// Merges neighbouring vortices of the same sign that are both farther than `d_a` from
    /// the trailing edge into one at their centroid of vorticity (eqs 2.80-2.82), and returns
    /// the angular impulse the merges removed. A merge keeps the circulation and the fluid
    /// impulse but not the angular impulse A = -(1/2) sum Gamma |X|^2: merging Gamma_1 at X_1
    /// and Gamma_2 at X_2 removes -(1/2) Gamma_1 Gamma_2 / (Gamma_1 + Gamma_2) |X_1 - X_2|^2.
    pub fn amalgamate(&mut self, trailing_edge: Vec2, d_a: f64) -> f64 {
        let far = |p: Vec2| (p - trailing_edge).norm() > d_a;
        let mut out = Wake::default();
        let mut removed = 0.0;
        for (&p, &g) in self.pos.iter().zip(&self.gamma) {
            if let (Some(last_p), Some(last_g)) = (out.pos.last_mut(), out.gamma.last_mut())
                && far(p)
                && far(*last_p)
                && g * *last_g > 0.0
            {
                let total = *last_g + g;
                removed -= 0.5 * *last_g * g / total * (p - *last_p).norm_squared();
                *last_p += (g / total) * (p - *last_p);
                *last_g = total;
                continue;
            }
            out.shed(p, g);
        }
        *self = out;
        removed
    }

    /// Drops the vortices farther than `d_t` from the trailing edge, and returns them.
    pub fn truncate(&mut self, trailing_edge: Vec2, d_t: f64) -> Wake {
        let mut kept = Wake::default();
        let mut dropped = Wake::default();
        for (&p, &g) in self.pos.iter().zip(&self.gamma) {
            let to = if (p - trailing_edge).norm() <= d_t {
                &mut kept
            } else {
                &mut dropped
            };
            to.shed(p, g);
        }
        *self = kept;
        dropped
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::flow::Impulse;
    use crate::flow::kernel::CoreModel;

    #[test]
    fn amalgamation_keeps_circulation_and_centroid_and_respects_sign() {
        let mut w = Wake::default();
        w.shed(Vec2::new(10.0, 0.0), 1.0);
        w.shed(Vec2::new(11.0, 0.0), 3.0);
        w.shed(Vec2::new(12.0, 0.0), -2.0);
        w.shed(Vec2::new(0.5, 0.0), -1.0);
        w.shed(Vec2::new(0.4, 0.0), -1.0);
        let before = Impulse::of_vortices(&w.pos, &w.gamma);
        let removed = w.amalgamate(Vec2::zeros(), 2.0);
        assert_eq!(w.gamma, vec![4.0, -2.0, -1.0, -1.0]);
        assert!((w.pos[0] - Vec2::new(10.75, 0.0)).norm() < 1e-14);
        // The fluid impulse stays; the angular impulse loses what the merge returns.
        let after = Impulse::of_vortices(&w.pos, &w.gamma);
        assert!((after.linear - before.linear).norm() < 1e-13);
        assert_eq!(removed, -0.5 * 1.0 * 3.0 / 4.0);
        assert!((after.angular + removed - before.angular).abs() < 1e-13);
        let dropped = w.truncate(Vec2::zeros(), 11.0);
        assert_eq!(w.gamma, vec![4.0, -1.0, -1.0]);
        assert_eq!(dropped.gamma, vec![-2.0]);
    }

    /// A pair of equal co-rotating vortices orbits its centre at angular speed Gamma/(pi d^2).
    #[test]
    fn co_rotating_pair_orbits() {
        let kernel = Kernel {
            model: CoreModel::Rankine,
            radius: 1e-9,
        };
        let mut w = Wake::default();
        w.shed(Vec2::new(-0.5, 0.0), 1.0);
        w.shed(Vec2::new(0.5, 0.0), 1.0);
        let v = w.velocities(&kernel, &w.pos);
        let expect = 1.0 / (2.0 * std::f64::consts::PI);
        // Clockwise: the right vortex moves down, the left one up.
        assert!((v[1] - Vec2::new(0.0, -expect)).norm() < 1e-12);
        assert!((v[0] - Vec2::new(0.0, expect)).norm() < 1e-12);
        w.roll_up(&kernel, &[], &[], 1e-3);
        assert!((w.pos[0] + w.pos[1]).norm() < 1e-15);
    }
}
