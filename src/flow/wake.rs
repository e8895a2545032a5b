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
    /// How each vortex moved in the last roll-up (none for one shed since, and in checkpoints
    /// older than the two-step roll-up), and that roll-up's step.
    #[serde(default)]
    moved: Vec<Option<Moved>>,
    #[serde(default)]
    moved_dt: f64,
}

/// The velocity a vortex moved with in the last roll-up, and where it was evaluated.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
struct Moved {
    #[serde(with = "crate::serde_points::point")]
    from: Vec2,
    #[serde(with = "crate::serde_points::point")]
    velocity: Vec2,
}

impl Moved {
    /// The circulation-weighted mean of `self` (circulation `a`) and `other` (`b`).
    fn merge(self, a: f64, other: Moved, b: f64) -> Moved {
        let f = b / (a + b);
        Moved {
            from: self.from + f * (other.from - self.from),
            velocity: self.velocity + f * (other.velocity - self.velocity),
        }
    }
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
        self.keep(at, gamma, None);
    }

    /// Adds a vortex with how it last moved.
    fn keep(&mut self, at: Vec2, gamma: f64, moved: Option<Moved>) {
        self.pos.push(at);
        self.gamma.push(gamma);
        self.moved.push(moved);
    }

    /// How vortex `i` last moved.
    fn moved(&self, i: usize) -> Option<Moved> {
        self.moved.get(i).copied().flatten()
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
    /// wake itself over `dt` (eqs 2.78-2.79), by the second-order Adams-Bashforth step on the
    /// velocity of this step and the last (for steps of different lengths, the variable-step
    /// form); a vortex shed since the last roll-up has no last velocity and moves by explicit
    /// Euler, the thesis' step. The others' last velocities lack its field, so the step takes
    /// that field as grown from nothing over the step that shed it, as the sheet it lumps did.
    /// Euler's first-order error in where the wake had rolled to was the impulse thrust's: on
    /// `pitch-heave` with roll-up 5.9% low at T/dt = 160 and 3.1% at 320, with this step 0.4%
    /// high at both; taking the newest field at Euler's weight instead, the discrete wake's impulse
    /// kept exactly, leaves it 9% low (issue 16's note).
    pub fn roll_up(&mut self, kernel: &Kernel, bound_at: &[Vec2], bound: &[f64], dt: f64) {
        let from_body = kernel.velocities(&self.pos, bound_at, bound);
        let from_wake = self.velocities(kernel, &self.pos);
        let r = dt / self.moved_dt;
        let mut moved = Vec::with_capacity(self.len());
        for i in 0..self.len() {
            let now = from_body[i] + from_wake[i];
            let step = match self.moved(i) {
                Some(last) => (1.0 + 0.5 * r) * now - 0.5 * r * last.velocity,
                None => now,
            };
            moved.push(Some(Moved {
                from: self.pos[i],
                velocity: now,
            }));
            self.pos[i] += dt * step;
        }
        self.moved = moved;
        self.moved_dt = dt;
    }

    /// Merges neighbouring vortices of the same sign that are both farther than `d_a` from
    /// the trailing edge into one at their centroid of vorticity (eqs 2.80-2.82), and returns
    /// the angular impulse the merges removed. A merge keeps the circulation and the fluid
    /// impulse but not the angular impulse A = -(1/2) sum Gamma |X|^2: merging Gamma_1 at X_1
    /// and Gamma_2 at X_2 removes -(1/2) Gamma_1 Gamma_2 / (Gamma_1 + Gamma_2) |X_1 - X_2|^2.
    /// The merged vortex's last velocity is the circulation-weighted mean of the two, and the
    /// others' last velocities keep the field of the two where they were: every pair then
    /// still moves each other alike and the next roll-up keeps the impulse.
    pub fn amalgamate(&mut self, trailing_edge: Vec2, d_a: f64) -> f64 {
        let far = |p: Vec2| (p - trailing_edge).norm() > d_a;
        let mut out = Wake {
            moved_dt: self.moved_dt,
            ..Wake::default()
        };
        let mut removed = 0.0;
        for (i, (&p, &g)) in self.pos.iter().zip(&self.gamma).enumerate() {
            let moved = self.moved(i);
            if let (Some(last_p), Some(last_g), Some(last_moved)) = (
                out.pos.last_mut(),
                out.gamma.last_mut(),
                out.moved.last_mut(),
            ) && far(p)
                && far(*last_p)
                && g * *last_g > 0.0
            {
                let total = *last_g + g;
                removed -= 0.5 * *last_g * g / total * (p - *last_p).norm_squared();
                *last_p += (g / total) * (p - *last_p);
                *last_moved = last_moved.zip(moved).map(|(a, b)| a.merge(*last_g, b, g));
                *last_g = total;
                continue;
            }
            out.keep(p, g, moved);
        }
        *self = out;
        removed
    }

    /// Drops the vortices farther than `d_t` from the trailing edge, and returns them. Their
    /// field leaves the last velocities of the vortices kept (taken where it was evaluated),
    /// so that every pair left still moves each other alike and the next roll-up keeps the
    /// impulse (cut before merging: a vortex merged since the last roll-up has its parts'
    /// field in the others' last velocities, not its own). Without that, on `pitch-heave` cut
    /// 3 l behind the edge the impulse thrust was 4.9% above the pressure thrust at
    /// T/dt = 160 against the uncut 1.8% (issue 16's note): a vortex whose neighbour a step's
    /// spacing away is cut kept that neighbour's field, of the order of the wake's own
    /// velocity, in its next step.
    pub fn truncate(&mut self, kernel: &Kernel, trailing_edge: Vec2, d_t: f64) -> Wake {
        let mut kept = Wake {
            moved_dt: self.moved_dt,
            ..Wake::default()
        };
        let mut dropped = Wake::default();
        for (i, (&p, &g)) in self.pos.iter().zip(&self.gamma).enumerate() {
            let to = if (p - trailing_edge).norm() <= d_t {
                &mut kept
            } else {
                &mut dropped
            };
            to.keep(p, g, self.moved(i));
        }
        let (gone_from, gone_gamma): (Vec<Vec2>, Vec<f64>) = (dropped.moved.iter())
            .zip(&dropped.gamma)
            .filter_map(|(m, &g)| m.map(|m| (m.from, g)))
            .unzip();
        for last in kept.moved.iter_mut().flatten() {
            last.velocity -= kernel.velocity(last.from, &gone_from, &gone_gamma);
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

    fn point() -> Kernel {
        Kernel {
            model: CoreModel::Rankine,
            radius: 1e-9,
        }
    }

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
        let dropped = w.truncate(&point(), Vec2::zeros(), 11.0);
        assert_eq!(w.gamma, vec![4.0, -1.0, -1.0]);
        assert_eq!(dropped.gamma, vec![-2.0]);
    }

    /// Two vortices of circulation 1 a unit apart on the x axis.
    fn co_rotating_pair() -> Wake {
        let mut w = Wake::default();
        w.shed(Vec2::new(-0.5, 0.0), 1.0);
        w.shed(Vec2::new(0.5, 0.0), 1.0);
        w
    }

    /// A pair of equal co-rotating vortices orbits its centre at angular speed Gamma/(pi d^2).
    #[test]
    fn co_rotating_pair_orbits() {
        let kernel = point();
        let mut w = co_rotating_pair();
        let v = w.velocities(&kernel, &w.pos);
        let expect = 1.0 / (2.0 * std::f64::consts::PI);
        // Clockwise: the right vortex moves down, the left one up.
        assert!((v[1] - Vec2::new(0.0, -expect)).norm() < 1e-12);
        assert!((v[0] - Vec2::new(0.0, expect)).norm() < 1e-12);
        w.roll_up(&kernel, &[], &[], 1e-3);
        assert!((w.pos[0] + w.pos[1]).norm() < 1e-15);
    }

    /// Where the right vortex of that pair is after a revolution in steps of `dt`, or of
    /// `dt` and `dt / 2` in turn, against the exact orbit.
    fn orbit_error(dt: f64, alternate: bool) -> f64 {
        let kernel = point();
        let mut w = co_rotating_pair();
        // Angular speed Gamma / (pi d^2), clockwise.
        let omega = 1.0 / std::f64::consts::PI;
        let revolution = 2.0 * std::f64::consts::PI / omega;
        let mut t = 0.0;
        for i in 0.. {
            let h = if alternate && i % 2 == 1 {
                dt / 2.0
            } else {
                dt
            };
            if t + 0.5 * h > revolution {
                break;
            }
            w.roll_up(&kernel, &[], &[], h);
            t += h;
        }
        let exact = 0.5 * Vec2::new((omega * t).cos(), -(omega * t).sin());
        (w.pos[1] - exact).norm()
    }

    /// The roll-up is second order in its step (Adams-Bashforth), Euler's first step
    /// included, and stays so when the step changes every step (the variable-step form;
    /// the constant-step coefficients there are first order): halving the step quarters the
    /// error of a revolution of the co-rotating pair.
    #[test]
    fn roll_up_is_second_order_with_changing_steps() {
        let revolution = 2.0 * std::f64::consts::PI.powi(2);
        for alternate in [false, true] {
            let coarse = orbit_error(revolution / 100.0, alternate);
            let fine = orbit_error(revolution / 200.0, alternate);
            let order = (coarse / fine).log2();
            eprintln!("alternating {alternate}: errors {coarse:.3e}, {fine:.3e}, order {order:.3}");
            assert!(order > 1.8 && order < 2.3, "order {order}");
        }
    }

    /// A merge moves on with the centroid's velocity, and truncation keeps each vortex's.
    #[test]
    fn merges_and_cuts_keep_the_velocities_for_the_next_step() {
        let mut w = Wake::default();
        w.shed(Vec2::new(10.0, 0.0), 1.0);
        w.shed(Vec2::new(11.0, 0.0), 3.0);
        w.shed(Vec2::new(0.5, 0.0), -1.0);
        let moved = |x: f64, z: f64| {
            Some(Moved {
                from: Vec2::new(x, -z),
                velocity: Vec2::new(x, z),
            })
        };
        w.moved = vec![moved(1.0, 0.0), moved(0.0, 1.0), None];
        w.amalgamate(Vec2::zeros(), 2.0);
        assert_eq!(w.moved, vec![moved(0.25, 0.75), None]);
        let dropped = w.truncate(&point(), Vec2::zeros(), 5.0);
        assert_eq!(w.moved, vec![None]);
        assert_eq!(dropped.moved, vec![moved(0.25, 0.75)]);
    }

    /// The wake's own impulse stays through the two-step roll-up (no body) through merges and
    /// cuts: the impulse of the wake and of the vortices cut is constant to rounding.
    #[test]
    fn the_roll_up_keeps_the_impulse_through_merges_and_cuts() {
        let kernel = point();
        let mut w = Wake::default();
        let mut seed = 12345u64;
        let mut random = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        // A sheet along x with signs in runs of three.
        for i in 0..60 {
            let g = if i % 6 < 3 { 0.1 } else { -0.1 } * (0.5 + random());
            w.shed(Vec2::new(0.02 * i as f64, 0.05 * (random() - 0.5)), g);
        }
        let impulse = |w: &Wake| Impulse::of_vortices(&w.pos, &w.gamma).linear;
        let (start, mut cut, mut worst) = (impulse(&w), Vec2::zeros(), 0.0_f64);
        for step in 0..40 {
            w.roll_up(&kernel, &[], &[], 0.05);
            // Cut beyond x = 1.1 (once the first steps have moved the wake), then merge beyond
            // 0.6, in the order a step takes.
            let dropped = w.truncate(&kernel, Vec2::zeros(), if step < 4 { 9.0 } else { 1.1 });
            w.amalgamate(Vec2::zeros(), 0.6);
            cut += impulse(&dropped);
            worst = worst.max((impulse(&w) + cut - start).norm());
        }
        eprintln!("{} vortices left; impulse kept to {worst:.2e}", w.len());
        assert!(
            cut.norm() > 0.0 && w.len() > 5,
            "the wake merges and is cut"
        );
        assert!(worst < 1e-14, "impulse changed by {worst:e}");
    }
}
