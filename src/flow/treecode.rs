//! Fast summation of the velocity induced by N cored point vortices: a 2D Barnes-Hut
//! treecode with complex multipole expansions and an error-controlled, per-interaction order.
//!
//! # The expansion
//!
//! With z = target - source as a complex number, the kernel of [`Kernel::unit_velocity`]
//! outside the core, q = (dz, -dx) / 2 pi r^2, is u + i w = -i / (2 pi conj(z)); that is,
//! u - i w = (i / 2 pi) W with the analytic W(t) = sum_k Gamma_k / (t - s_k). Hence
//! u = -Im W / 2 pi and w = -Re W / 2 pi.
//!
//! For a cluster of sources within radius R of its centre c, and z = t - c with |z| = d > R,
//! W = (1/z) sum_{k>=0} b_k (R/z)^k with b_k = sum_j Gamma_j ((s_j - c)/R)^k, |b_k| <= M =
//! sum_j |Gamma_j|. Scaling by R keeps every power at most 1 (no overflow or underflow
//! whatever the size of the cluster). Truncating after p terms errs by at most
//! (M/d) rho^p / (1 - rho), rho = R/d; a cluster is expanded only if rho < `THETA`, and then
//! with the smallest p such that rho^p <= tol (1 - rho), so that its error is at most
//! tol M / d. The multipoles are stored to the order that the opening angle needs,
//! p(THETA) ~ 41 at tol = 1e-12.
//!
//! # The core
//!
//! Near clusters are summed directly with the core model's own f(r^2), the same per-pair law
//! as [`Kernel::velocity`]. A cluster is expanded only when every one of its sources is at
//! least `reach` from the target (d - R >= reach):
//! - Rankine and Chorin-Bernard are exactly 1/r^2 beyond r_c, so reach = r_c and the core
//!   never enters the far field;
//! - Scully's 1/(r^2 + r_c^2) differs from 1/r^2 everywhere, by a relative rc^2/(r^2 + rc^2)
//!   < rc^2/r^2, so reach = r_c / sqrt(tol) bounds that error by tol as well. At tight `tol`
//!   this makes Scully's far field start ~10^6 r_c away: with a core that is not tiny
//!   compared with the wake, Scully costs what the direct sum does (measured: 1e-6 ~10x
//!   faster at 20,000 wake vortices with r_c = 0.005, 1e-10 and 1e-12 no faster).
//!
//! # Accuracy
//!
//! With S = sum_j |Gamma_j| / (2 pi r_j), the sum of the contributions' magnitudes at a
//! target, and M / d <= (1 + THETA) sum_{j in cluster} |Gamma_j| / r_j, the error at a target
//! is at most 1.5 tol S (2.5 tol S for Scully, whose core adds tol S). For same-sign wakes S
//! is of the order of |v| itself. The tests check max |error| / max |v| <= tol against the
//! direct sum for random (mixed-sign) and wake-like distributions. A tolerance below ~1e-14
//! buys nothing: the direct sum's own rounding is of that order.

use super::kernel::{CoreModel, Kernel};
use crate::Vec2;
use nalgebra::Complex;
use rayon::prelude::*;
use std::f64::consts::PI;

/// A tolerance that costs ~1.3-1.5x as much as 1e-6 and matches the direct sum to rounding level.
pub const DEFAULT_TOL: f64 = 1e-12;

/// Opening angle: a cluster of radius R is a candidate for its expansion only from
/// distances d > R / THETA.
const THETA: f64 = 0.5;

/// Most sources in a leaf of the tree.
const LEAF: usize = 64;

/// Below this many target-source pairs the direct sum is faster than building a tree.
const DIRECT_PAIRS: usize = 250_000;

/// Fewer sources than this are summed directly whatever the targets. With the direct sum on
/// AVX2 lanes the tree wins a whole roll-up only from ~4,000 sources (measured on a wake, 2
/// threads: 0.36x at 1,000, 1.06x at 4,096, 2.1x at 6,000, 4.6x at 20,000), and every
/// built-in case's wake stays below it, so their recordings are the direct sum's to the
/// last bit.
const TREE_SOURCES: usize = 4096;

/// Velocities induced at `targets` by vortices of strengths `gamma` at `sources` (unit
/// clockwise vortex convention of [`Kernel::unit_velocity`]; a vortex induces nothing on
/// itself), to a relative accuracy `tol` (0 < tol < 1, e.g. [`DEFAULT_TOL`]): see the module
/// documentation for what is guaranteed. Small problems go to [`Kernel::velocities`].
pub fn velocities(
    kernel: &Kernel,
    targets: &[Vec2],
    sources: &[Vec2],
    gamma: &[f64],
    tol: f64,
) -> Vec<Vec2> {
    assert_eq!(sources.len(), gamma.len(), "one strength per source");
    assert!(tol > 0.0 && tol < 1.0, "tolerance {tol} outside (0, 1)");
    if sources.len() < TREE_SOURCES || targets.len() * sources.len() <= DIRECT_PAIRS {
        kernel.velocities(targets, sources, gamma)
    } else {
        tree_velocities(kernel, targets, sources, gamma, tol)
    }
}

/// The treecode proper, whatever the size of the problem.
fn tree_velocities(
    kernel: &Kernel,
    targets: &[Vec2],
    sources: &[Vec2],
    gamma: &[f64],
    tol: f64,
) -> Vec<Vec2> {
    if sources.is_empty() {
        return vec![Vec2::zeros(); targets.len()];
    }
    let order = Order::new(tol);
    let tree = Tree::new(sources, gamma, order.max_terms);
    let (rc, rc2) = (kernel.radius, kernel.radius * kernel.radius);
    match kernel.model {
        CoreModel::Rankine => tree.velocities(targets, &order, rc, |r2| 1.0 / r2.max(rc2)),
        CoreModel::Scully => {
            tree.velocities(targets, &order, rc / tol.sqrt(), |r2| 1.0 / (r2 + rc2))
        }
        CoreModel::ChorinBernard => tree.velocities(targets, &order, rc, |r2| {
            if r2 >= rc2 {
                1.0 / r2
            } else {
                1.0 / (r2.sqrt() * rc)
            }
        }),
    }
}

/// The number of multipole terms that a separation ratio rho = R/d needs.
struct Order {
    tol: f64,
    /// Terms at rho = THETA, the most any accepted cluster needs.
    max_terms: usize,
}

impl Order {
    fn new(tol: f64) -> Self {
        let max_terms = Self::terms_for(tol, THETA);
        Order { tol, max_terms }
    }

    /// The least p >= 1 with rho^p <= tol (1 - rho), for 0 <= rho < 1.
    fn terms_for(tol: f64, rho: f64) -> usize {
        if rho == 0.0 {
            return 1;
        }
        ((tol * (1.0 - rho)).ln() / rho.ln()).ceil().max(1.0) as usize
    }

    /// Terms for an accepted cluster (rho < THETA), never more than are stored.
    #[inline]
    fn terms(&self, rho: f64) -> usize {
        Self::terms_for(self.tol, rho).min(self.max_terms)
    }
}

/// A cluster of sources: the contiguous range `start..end` of the tree's sources.
struct Node {
    /// Centre of the sources' bounding box.
    center: Complex<f64>,
    /// Largest distance from `center` to a source.
    radius: f64,
    start: usize,
    end: usize,
    /// The two halves, or `None` for a leaf.
    children: Option<[usize; 2]>,
}

/// A binary tree over the sources (split at the median of the bounding box's longer side,
/// which keeps it balanced along elongated wakes), with each node's multipole.
struct Tree {
    nodes: Vec<Node>,
    /// The sources in tree order, as separate coordinates for the direct sums.
    x: Vec<f64>,
    z: Vec<f64>,
    gamma: Vec<f64>,
    /// `terms` scaled multipole coefficients b_k per node, node after node.
    coeffs: Vec<Complex<f64>>,
    terms: usize,
}

impl Tree {
    fn new(sources: &[Vec2], gamma: &[f64], terms: usize) -> Self {
        let mut index: Vec<usize> = (0..sources.len()).collect();
        let mut nodes = Vec::with_capacity(4 * sources.len() / LEAF + 1);
        split(&mut nodes, sources, &mut index, 0);
        let x: Vec<f64> = index.iter().map(|&i| sources[i].x).collect();
        let z: Vec<f64> = index.iter().map(|&i| sources[i].y).collect();
        let gamma: Vec<f64> = index.iter().map(|&i| gamma[i]).collect();
        let mut coeffs = vec![Complex::new(0.0, 0.0); nodes.len() * terms];
        coeffs
            .par_chunks_mut(terms)
            .zip(&nodes)
            .for_each(|(b, node)| {
                let scale = if node.radius > 0.0 {
                    1.0 / node.radius
                } else {
                    1.0
                };
                for j in node.start..node.end {
                    let w = (Complex::new(x[j], z[j]) - node.center) * scale;
                    let mut term = Complex::new(gamma[j], 0.0);
                    for bk in b.iter_mut() {
                        *bk += term;
                        term *= w;
                    }
                }
            });
        Tree {
            nodes,
            x,
            z,
            gamma,
            coeffs,
            terms,
        }
    }

    /// Velocities at all targets, in parallel; `reach` is the distance beyond which the core
    /// law `f` may be taken as 1/r^2.
    fn velocities(
        &self,
        targets: &[Vec2],
        order: &Order,
        reach: f64,
        f: impl Fn(f64) -> f64 + Sync,
    ) -> Vec<Vec2> {
        targets
            .par_iter()
            .map_init(Vec::new, |stack, &t| {
                self.velocity(t, order, reach, &f, stack)
            })
            .collect()
    }

    /// Velocity at one target: expansions of the clusters that are far enough, direct sums
    /// over the rest.
    #[inline(always)]
    fn velocity(
        &self,
        t: Vec2,
        order: &Order,
        reach: f64,
        f: &impl Fn(f64) -> f64,
        stack: &mut Vec<usize>,
    ) -> Vec2 {
        let target = Complex::new(t.x, t.y);
        let mut far = Complex::new(0.0, 0.0);
        let (mut u, mut w) = (0.0, 0.0);
        stack.clear();
        stack.push(0);
        while let Some(n) = stack.pop() {
            let node = &self.nodes[n];
            let dz = target - node.center;
            let d = dz.norm();
            let count = node.end - node.start;
            if node.radius < THETA * d && d - node.radius >= reach {
                let p = order.terms(node.radius / d);
                if p < count {
                    far += self.expansion(n, dz, p);
                    continue;
                }
            } else if d + node.radius >= reach
                && let Some(children) = node.children
            {
                // Some descendant may be far enough to expand; a node wholly within
                // `reach` (Scully at a tight tolerance) is summed directly at once.
                stack.extend(children);
                continue;
            }
            let (du, dw) = self.direct(t, node.start..node.end, f);
            u += du;
            w += dw;
        }
        Vec2::new(u - far.im, w - far.re) / (2.0 * PI)
    }

    /// W = (1/z) sum_{k<p} b_k (R/z)^k of node `n` at z = target - centre, by Horner's rule.
    #[inline(always)]
    fn expansion(&self, n: usize, z: Complex<f64>, p: usize) -> Complex<f64> {
        let b = &self.coeffs[n * self.terms..n * self.terms + p];
        let inv_z = z.conj() / z.norm_sqr();
        let ratio = inv_z * self.nodes[n].radius;
        let mut acc = b[p - 1];
        for &bk in b[..p - 1].iter().rev() {
            acc = acc * ratio + bk;
        }
        acc * inv_z
    }

    /// sum Gamma_j (dz, -dx) f(r^2) over sources `range` (without the 1/2 pi), as in
    /// [`Kernel::velocity`]; no self term.
    #[inline(always)]
    fn direct(
        &self,
        t: Vec2,
        range: std::ops::Range<usize>,
        f: &impl Fn(f64) -> f64,
    ) -> (f64, f64) {
        let (x, z, g) = (
            &self.x[range.clone()],
            &self.z[range.clone()],
            &self.gamma[range],
        );
        let (mut u, mut w) = (0.0, 0.0);
        for ((&x, &z), &g) in x.iter().zip(z).zip(g) {
            let (dx, dz) = (t.x - x, t.y - z);
            let r2 = dx * dx + dz * dz;
            let c = if r2 > 0.0 { g * f(r2) } else { 0.0 };
            u += dz * c;
            w -= dx * c;
        }
        (u, w)
    }
}

/// Appends the node over the sources `index` (which start at `start` in tree order) and,
/// recursively, its descendants, reordering `index` into tree order; returns its number.
fn split(nodes: &mut Vec<Node>, sources: &[Vec2], index: &mut [usize], start: usize) -> usize {
    let (mut lo, mut hi) = (sources[index[0]], sources[index[0]]);
    for &i in index.iter() {
        lo = lo.inf(&sources[i]);
        hi = hi.sup(&sources[i]);
    }
    let mid = (lo + hi) / 2.0;
    let center = Complex::new(mid.x, mid.y);
    let radius = index
        .iter()
        .map(|&i| (sources[i] - mid).norm())
        .fold(0.0, f64::max);
    let n = nodes.len();
    nodes.push(Node {
        center,
        radius,
        start,
        end: start + index.len(),
        children: None,
    });
    if index.len() > LEAF {
        let axis = if hi.x - lo.x >= hi.y - lo.y { 0 } else { 1 };
        let half = index.len() / 2;
        index.select_nth_unstable_by(half, |&a, &b| sources[a][axis].total_cmp(&sources[b][axis]));
        let (left, right) = index.split_at_mut(half);
        let l = split(nodes, sources, left, start);
        let r = split(nodes, sources, right, start + half);
        nodes[n].children = Some([l, r]);
    }
    n
}

#[cfg(test)]
mod tests {
    use super::*;

    const MODELS: [CoreModel; 3] = [
        CoreModel::Rankine,
        CoreModel::Scully,
        CoreModel::ChorinBernard,
    ];

    /// A reproducible uniform deviate in [0, 1) (64-bit LCG, top 53 bits).
    struct Lcg(u64);
    impl Lcg {
        fn next(&mut self) -> f64 {
            self.0 = self
                .0
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (self.0 >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    /// n vortices uniform in the unit square with strengths of both signs.
    fn random(n: usize, seed: u64) -> (Vec<Vec2>, Vec<f64>) {
        let mut r = Lcg(seed);
        let pos = (0..n).map(|_| Vec2::new(r.next(), r.next())).collect();
        let gamma = (0..n).map(|_| r.next() - 0.5).collect();
        (pos, gamma)
    }

    /// A wagner-like wake: three quarters of the vortices along a wavy line 400 long, the
    /// rest rolled up into a spiral at its far end carrying most of the (same-sign) strength.
    fn wake(n: usize) -> (Vec<Vec2>, Vec<f64>) {
        let n_line = 3 * n / 4;
        let n_spiral = n - n_line;
        let mut pos = Vec::with_capacity(n);
        let mut gamma = Vec::with_capacity(n);
        for k in 0..n_line {
            let s = k as f64 / n_line as f64;
            pos.push(Vec2::new(400.0 * s, 0.05 * (s * 300.0).sin()));
            gamma.push(1e-4 * (1.0 + 0.5 * (s * 50.0).cos()));
        }
        for k in 0..n_spiral {
            let s = (k as f64 + 0.5) / n_spiral as f64;
            let (r, angle) = (0.5 * s * s, 60.0 * s.sqrt());
            pos.push(Vec2::new(400.0 + r * angle.cos(), r * angle.sin()));
            gamma.push(0.5 / n_spiral as f64);
        }
        (pos, gamma)
    }

    /// max |treecode - direct| / max |direct|.
    fn relative_error(
        kernel: &Kernel,
        t: &[Vec2],
        s: &[Vec2],
        g: &[f64],
        tol: f64,
        exact: &[Vec2],
    ) -> f64 {
        let fast = tree_velocities(kernel, t, s, g, tol);
        let err = fast
            .iter()
            .zip(exact)
            .map(|(a, b)| (a - b).norm())
            .fold(0.0, f64::max);
        let scale = exact.iter().map(|v| v.norm()).fold(0.0, f64::max);
        err / scale
    }

    /// Checks every tolerance and core model against the direct sum, printing the errors.
    fn check(name: &str, targets: &[Vec2], sources: &[Vec2], gamma: &[f64], radius: f64) {
        for model in MODELS {
            let kernel = Kernel { model, radius };
            let exact = kernel.velocities(targets, sources, gamma);
            for tol in [1e-6, 1e-10, 1e-12] {
                let e = relative_error(&kernel, targets, sources, gamma, tol, &exact);
                println!(
                    "{name:>14} n={:>6} {model:?} tol={tol:e}: {e:.2e}",
                    sources.len()
                );
                assert!(e <= tol, "{name} {model:?} tol {tol}: error {e}");
            }
        }
    }

    #[test]
    fn random_mixed_sign_matches_direct_sum() {
        for n in [1_000, 10_000] {
            let (p, g) = random(n, n as u64);
            check("random", &p, &p, &g, 0.005);
        }
    }

    #[test]
    fn wake_matches_direct_sum() {
        for n in [1_000, 20_000] {
            let (p, g) = wake(n);
            check("wake", &p, &p, &g, 0.005);
        }
    }

    #[test]
    fn large_wake_matches_direct_sum() {
        let (p, g) = wake(50_000);
        let kernel = Kernel {
            model: CoreModel::Rankine,
            radius: 0.005,
        };
        let exact = kernel.velocities(&p, &p, &g);
        for tol in [1e-6, 1e-10, 1e-12] {
            let e = relative_error(&kernel, &p, &p, &g, tol, &exact);
            println!("wake n=50000 Rankine tol={tol:e}: {e:.2e}");
            assert!(e <= tol, "tol {tol}: error {e}");
        }
    }

    #[test]
    fn zero_core_and_duplicates_match_direct_sum() {
        // Every vortex twice, and a point core: coincident pairs induce nothing on each other.
        let (p, g) = random(3_000, 7);
        let (p, g): (Vec<Vec2>, Vec<f64>) = (p.repeat(2), g.repeat(2));
        check("duplicates", &p, &p, &g, 0.0);
    }

    #[test]
    fn targets_other_than_sources_match_direct_sum() {
        let (s, g) = wake(5_000);
        // A grid over the wake, plus a few of the sources themselves.
        let mut t: Vec<Vec2> = (0..4_000)
            .map(|k| {
                Vec2::new(
                    -5.0 + 410.0 * (k % 200) as f64 / 199.0,
                    -2.0 + 0.2 * (k / 200) as f64,
                )
            })
            .collect();
        t.extend(s.iter().step_by(50));
        check("off-source", &t, &s, &g, 0.005);
    }

    #[test]
    fn self_term_and_coincident_vortices_induce_nothing() {
        let kernel = Kernel {
            model: CoreModel::Rankine,
            radius: 0.0,
        };
        let p = vec![Vec2::new(1.0, 2.0); 5_000];
        let g = vec![1.0; 5_000];
        assert!(
            tree_velocities(&kernel, &p, &p, &g, 1e-12)
                .iter()
                .all(|v| *v == Vec2::zeros())
        );
        let one = tree_velocities(&kernel, &p[..1], &p[..1], &g[..1], 1e-12);
        assert_eq!(one, vec![Vec2::zeros()]);
    }

    #[test]
    fn empty_inputs() {
        let kernel = Kernel {
            model: CoreModel::Scully,
            radius: 0.1,
        };
        let p = [Vec2::new(0.0, 1.0)];
        assert!(velocities(&kernel, &[], &p, &[1.0], 1e-12).is_empty());
        assert!(tree_velocities(&kernel, &[], &p, &[1.0], 1e-12).is_empty());
        assert_eq!(
            tree_velocities(&kernel, &p, &[], &[], 1e-12),
            vec![Vec2::zeros()]
        );
        assert_eq!(
            velocities(&kernel, &p, &[], &[], 1e-12),
            vec![Vec2::zeros()]
        );
    }
}
