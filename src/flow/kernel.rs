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
    /// model is chosen once, outside the loop over sources, so that the loop has no branch:
    /// the roll-up spends nearly all its time here. Where the CPU has AVX2 the loop runs
    /// four sources at a time ([`wide::velocity`]), to the same numbers.
    #[inline]
    pub fn velocity(&self, target: Vec2, sources: &[Vec2], gamma: &[f64]) -> Vec2 {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2, checked just above.
            return unsafe { wide::velocity(self, target, sources, gamma) };
        }
        self.velocity_scalar(target, sources, gamma)
    }

    /// [`Self::velocity`] on any CPU, one source after another in each of the LANES sums (the
    /// core model's branch is the same for every source: the loop unswitches).
    fn velocity_scalar(&self, target: Vec2, sources: &[Vec2], gamma: &[f64]) -> Vec2 {
        sum_over(target, sources, gamma, |r2| {
            law(self.model, self.radius, r2)
        })
    }

    /// Velocities induced at every target by a set of vortices, in parallel when it pays.
    pub fn velocities(&self, targets: &[Vec2], sources: &[Vec2], gamma: &[f64]) -> Vec<Vec2> {
        use rayon::prelude::*;
        // Below this many pairs (about 0.25 ms on one core at the AVX2 loop's ~1 ns a pair)
        // waking the pool costs more than it saves: whole runs, fastest of 5-7, against
        // 20,000 pairs, heave-garrick 0.50 -> 0.28 s, pitch-heave 0.093 -> 0.069 s, saithe-2d
        // 9.7 -> 7.9 s; against 80,000, within 3% on the small cases and 0.89 on saithe-2d.
        const PARALLEL_PAIRS: usize = 250_000;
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

/// The core model's law f(r^2), the induced speed being gamma r f / 2 pi (eqs 2.4, 2.16-2.17,
/// 2.89-2.90; r_c the core radius).
#[inline(always)]
fn law(model: CoreModel, rc: f64, r2: f64) -> f64 {
    let rc2 = rc * rc;
    match model {
        CoreModel::Rankine => 1.0 / r2.max(rc2),
        CoreModel::Scully => 1.0 / (r2 + rc2),
        CoreModel::ChorinBernard => {
            if r2 >= rc2 {
                1.0 / r2
            } else {
                1.0 / (r2.sqrt() * rc)
            }
        }
    }
}

/// One source's gamma (dz, -dx) f(r^2) at `target` (without the 1/2 pi); nothing on itself.
#[inline(always)]
fn pair(target: Vec2, p: &Vec2, g: f64, f: &impl Fn(f64) -> f64) -> (f64, f64) {
    let (dx, dz) = (target.x - p.x, target.y - p.y);
    let r2 = dx * dx + dz * dz;
    let c = if r2 > 0.0 { g * f(r2) } else { 0.0 };
    (dz * c, -dx * c)
}

/// Sum of gamma_k (dz, -dx) f(r^2) / 2 pi over the sources, f the core model's 1/r^2 law, in
/// LANES independent partial sums so that the loop vectorises (the same order every time).
/// A vortex induces nothing on itself (r = 0, where a zero core would divide by zero).
#[inline(always)]
fn sum_over(target: Vec2, sources: &[Vec2], gamma: &[f64], f: impl Fn(f64) -> f64) -> Vec2 {
    let (mut u, mut w) = ([0.0; LANES], [0.0; LANES]);
    let whole = sources.len().min(gamma.len()) / LANES * LANES;
    for (p, g) in sources[..whole]
        .chunks_exact(LANES)
        .zip(gamma[..whole].chunks_exact(LANES))
    {
        for lane in 0..LANES {
            let (du, dw) = pair(target, &p[lane], g[lane], &f);
            u[lane] += du;
            w[lane] += dw;
        }
    }
    for (p, &g) in sources[whole..].iter().zip(&gamma[whole..]) {
        let (du, dw) = pair(target, p, g, &f);
        u[0] += du;
        w[0] += dw;
    }
    Vec2::new(u.iter().sum(), w.iter().sum()) / (2.0 * PI)
}

/// The loop of [`sum_over`] in AVX2 registers, LANES sources at a time. The compiler leaves
/// the plain loop scalar (it pairs each source's two coordinates instead of the lanes), which
/// costs 2-3 times as much. Each lane does the operations of [`sum_over`]'s lane in the same
/// order, without FMA contraction, and the lanes are summed in the same order: the same
/// numbers to the last bit, which the golden digests of the built-in cases check.
#[cfg(target_arch = "x86_64")]
mod wide {
    use super::{CoreModel, Kernel, LANES, law, pair};
    use crate::Vec2;
    use std::arch::x86_64::*;
    use std::f64::consts::PI;

    /// [`Kernel::velocity`] with the core model's law on four lanes.
    #[target_feature(enable = "avx2")]
    pub fn velocity(k: &Kernel, target: Vec2, sources: &[Vec2], gamma: &[f64]) -> Vec2 {
        let (rc, rc2) = (k.radius, k.radius * k.radius);
        let (one, vrc, vrc2) = (_mm256_set1_pd(1.0), _mm256_set1_pd(rc), _mm256_set1_pd(rc2));
        match k.model {
            CoreModel::Rankine => sum(k, target, sources, gamma, |r2| {
                _mm256_div_pd(one, _mm256_max_pd(r2, vrc2))
            }),
            CoreModel::Scully => sum(k, target, sources, gamma, |r2| {
                _mm256_div_pd(one, _mm256_add_pd(r2, vrc2))
            }),
            CoreModel::ChorinBernard => sum(k, target, sources, gamma, |r2| {
                let outside = _mm256_div_pd(one, r2);
                let inside = _mm256_div_pd(one, _mm256_mul_pd(_mm256_sqrt_pd(r2), vrc));
                _mm256_blendv_pd(inside, outside, _mm256_cmp_pd::<_CMP_GE_OQ>(r2, vrc2))
            }),
        }
    }

    /// Whole chunks of LANES sources in registers, the rest one by one into lane 0; `law4`
    /// is `k`'s [`law`] on four lanes.
    #[inline(always)]
    fn sum(
        k: &Kernel,
        target: Vec2,
        sources: &[Vec2],
        gamma: &[f64],
        law4: impl Fn(__m256d) -> __m256d,
    ) -> Vec2 {
        let n = sources.len().min(gamma.len());
        let whole = n / LANES * LANES;
        // SAFETY: AVX2 is enabled in every caller (the target feature of `velocity`); the
        // loads read chunks within `sources[..whole]` (two f64 a point, x then z, as
        // nalgebra stores a Vector2) and `gamma[..whole]`.
        let (mut u, mut w) = unsafe {
            let (tx, tz, zero) = (
                _mm256_set1_pd(target.x),
                _mm256_set1_pd(target.y),
                _mm256_setzero_pd(),
            );
            let (mut u, mut w) = (zero, zero);
            let (p, g) = (sources.as_ptr() as *const f64, gamma.as_ptr());
            for base in (0..whole).step_by(LANES) {
                // [x0 z0 x1 z1], [x2 z2 x3 z3] -> x and z in the lane order 0 2 1 3.
                let a = _mm256_loadu_pd(p.add(2 * base));
                let b = _mm256_loadu_pd(p.add(2 * base + 4));
                let dx = _mm256_sub_pd(tx, _mm256_unpacklo_pd(a, b));
                let dz = _mm256_sub_pd(tz, _mm256_unpackhi_pd(a, b));
                let gk = _mm256_permute4x64_pd::<0b11_01_10_00>(_mm256_loadu_pd(g.add(base)));
                let r2 = _mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dz, dz));
                let c = _mm256_and_pd(
                    _mm256_cmp_pd::<_CMP_GT_OQ>(r2, zero),
                    _mm256_mul_pd(gk, law4(r2)),
                );
                u = _mm256_add_pd(u, _mm256_mul_pd(dz, c));
                w = _mm256_sub_pd(w, _mm256_mul_pd(dx, c));
            }
            let (mut su, mut sw) = ([0.0; LANES], [0.0; LANES]);
            _mm256_storeu_pd(su.as_mut_ptr(), u);
            _mm256_storeu_pd(sw.as_mut_ptr(), w);
            // Back to the lane order 0 1 2 3.
            ([su[0], su[2], su[1], su[3]], [sw[0], sw[2], sw[1], sw[3]])
        };
        for (p, &g) in sources[whole..n].iter().zip(&gamma[whole..n]) {
            let (du, dw) = pair(target, p, g, &|r2| law(k.model, k.radius, r2));
            u[0] += du;
            w[0] += dw;
        }
        Vec2::new(u.iter().sum(), w.iter().sum()) / (2.0 * PI)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn kernel(model: CoreModel) -> Kernel {
        Kernel { model, radius: 0.1 }
    }

    /// The AVX2 loop gives the scalar loop's numbers to the last bit, for every core model,
    /// with and without a core, for every tail length and a vortex on the target (on a CPU
    /// without AVX2 both sides are the scalar loop).
    #[test]
    fn wide_loop_gives_the_scalar_loops_numbers() {
        let mut seed = 12345u64;
        let mut next = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let sources: Vec<Vec2> = (0..1003).map(|_| Vec2::new(next(), next())).collect();
        let gamma: Vec<f64> = (0..1003).map(|_| next()).collect();
        for model in [
            CoreModel::Rankine,
            CoreModel::Scully,
            CoreModel::ChorinBernard,
        ] {
            for radius in [0.0, 0.05] {
                let k = Kernel { model, radius };
                for n in (0..=9).chain([1003]) {
                    for target in [Vec2::new(0.1, -0.2), sources[0], sources[n.max(1) - 1]] {
                        let (s, g) = (&sources[..n], &gamma[..n]);
                        let (wide, scalar) =
                            (k.velocity(target, s, g), k.velocity_scalar(target, s, g));
                        assert_eq!(
                            (wide.x.to_bits(), wide.y.to_bits()),
                            (scalar.x.to_bits(), scalar.y.to_bits()),
                            "{model:?} r_c {radius} n {n}: {wide:?} against {scalar:?}"
                        );
                    }
                }
            }
        }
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
