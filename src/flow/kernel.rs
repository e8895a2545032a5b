//! The 2D point vortex (eq 2.4, clockwise positive) and its core models.

use crate::Vec2;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// How the induced velocity is regularised close to a vortex.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum CoreModel {
    /// Solid-body rotation inside r_c (eqs 2.16-2.17).
    Rankine,
    /// Scully's distributed vortex, q = -Gamma r / 2 pi (r^2 + r_c^2) everywhere (eq 2.90).
    Scully,
    /// Constant speed -Gamma / 2 pi r_c inside the core (Chorin and Bernard, eq 2.89).
    ChorinBernard,
}

/// A point-vortex kernel: core model and radius.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Kernel {
    pub model: CoreModel,
    pub radius: f64,
}

impl Kernel {
    /// Velocity induced at `target` by a unit clockwise vortex at `source` (eqs 2.4, 2.16-2.17,
    /// 2.89-2.90): q = (dz, -dx) f(r) / 2 pi.
    #[inline]
    pub fn unit_velocity(&self, target: Vec2, source: Vec2) -> Vec2 {
        self.velocity(target, &[source], &[1.0])
    }

    /// Velocity induced at `target` by vortices of strengths `gamma` at `sources`. The core
    /// model is chosen once, outside the loop over sources, so that the loop has no branch
    /// and vectorises: the roll-up spends nearly all its time here.
    #[inline]
    pub fn velocity(&self, target: Vec2, sources: &[Vec2], gamma: &[f64]) -> Vec2 {
        let (rc, rc2) = (self.radius, self.radius * self.radius);
        match self.model {
            CoreModel::Rankine => sum_over(target, sources, gamma, |r2| 1.0 / r2.max(rc2)),
            CoreModel::Scully => sum_over(target, sources, gamma, |r2| 1.0 / (r2 + rc2)),
            CoreModel::ChorinBernard => sum_over(target, sources, gamma, |r2| {
                if r2 >= rc2 {
                    1.0 / r2
                } else {
                    1.0 / (r2.sqrt() * rc)
                }
            }),
        }
    }

    /// Velocities induced at every target by a set of vortices, in parallel when it pays.
    pub fn velocities(&self, targets: &[Vec2], sources: &[Vec2], gamma: &[f64]) -> Vec<Vec2> {
        use rayon::prelude::*;
        const PARALLEL_PAIRS: usize = 20_000;
        if targets.len() * sources.len() < PARALLEL_PAIRS {
            targets
                .iter()
                .map(|&t| self.velocity(t, sources, gamma))
                .collect()
        } else {
            targets
                .par_iter()
                .map(|&t| self.velocity(t, sources, gamma))
                .collect()
        }
    }
}

/// Partial sums the velocity loop keeps apart (vector lanes), as in the 3D kernel.
const LANES: usize = 4;

/// Sum of gamma_k (dz, -dx) f(r^2) / 2 pi over the sources, f the core model's 1/r^2 law, in
/// LANES independent partial sums so that the loop vectorises (the same order every time).
/// A vortex induces nothing on itself (r = 0, where a zero core would divide by zero).
#[inline(always)]
fn sum_over(target: Vec2, sources: &[Vec2], gamma: &[f64], f: impl Fn(f64) -> f64) -> Vec2 {
    let term = |p: &Vec2, g: f64| {
        let (dx, dz) = (target.x - p.x, target.y - p.y);
        let r2 = dx * dx + dz * dz;
        let c = if r2 > 0.0 { g * f(r2) } else { 0.0 };
        (dz * c, -dx * c)
    };
    let (mut u, mut w) = ([0.0; LANES], [0.0; LANES]);
    let whole = sources.len().min(gamma.len()) / LANES * LANES;
    for (p, g) in sources[..whole]
        .chunks_exact(LANES)
        .zip(gamma[..whole].chunks_exact(LANES))
    {
        for lane in 0..LANES {
            let (du, dw) = term(&p[lane], g[lane]);
            u[lane] += du;
            w[lane] += dw;
        }
    }
    for (p, &g) in sources[whole..].iter().zip(&gamma[whole..]) {
        let (du, dw) = term(p, g);
        u[0] += du;
        w[0] += dw;
    }
    Vec2::new(u.iter().sum(), w.iter().sum()) / (2.0 * PI)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn kernel(model: CoreModel) -> Kernel {
        Kernel { model, radius: 0.1 }
    }

    #[test]
    fn clockwise_vortex_moves_fluid_above_it_downstream() {
        let k = kernel(CoreModel::Rankine);
        let v = k.unit_velocity(Vec2::new(0.0, 1.0), Vec2::zeros());
        assert!((v - Vec2::new(1.0 / (2.0 * PI), 0.0)).norm() < 1e-15);
    }

    #[test]
    fn core_models_agree_outside_and_differ_inside() {
        let far = Vec2::new(3.0, 4.0);
        let exact = Vec2::new(4.0, -3.0) / (25.0 * 2.0 * PI);
        for m in [CoreModel::Rankine, CoreModel::ChorinBernard] {
            assert!((kernel(m).unit_velocity(far, Vec2::zeros()) - exact).norm() < 1e-15);
        }
        let scully = kernel(CoreModel::Scully).unit_velocity(far, Vec2::zeros());
        assert!((scully - exact).norm() / exact.norm() < 1e-3);
        // Inside the core: Rankine rotates as a solid body, Chorin-Bernard keeps the edge speed.
        let near = Vec2::new(0.05, 0.0);
        let speed_at_edge = 1.0 / (2.0 * PI * 0.1);
        let rankine = kernel(CoreModel::Rankine).unit_velocity(near, Vec2::zeros());
        let chorin = kernel(CoreModel::ChorinBernard).unit_velocity(near, Vec2::zeros());
        assert!((rankine.norm() - 0.5 * speed_at_edge).abs() < 1e-12);
        assert!((chorin.norm() - speed_at_edge).abs() < 1e-12);
        assert_eq!(
            kernel(CoreModel::Scully).unit_velocity(Vec2::zeros(), Vec2::zeros()),
            Vec2::zeros()
        );
    }
}
