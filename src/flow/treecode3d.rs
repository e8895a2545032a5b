//! Fast summation of the velocity that a large 3D wake of vortex segments induces (spec
//! lattice3d.md 8, "Fast implementation"): a Barnes-Hut treecode over the segments with
//! Cartesian cluster expansions, the direct segment kernel (eqs 4.16-4.17) in the near field.
//!
//! # The expansion
//!
//! Far from a segment a -> b of strength Gamma it acts as the line of vortex particles
//! alpha = Gamma dl along it, inducing u(x) = sum alpha x G(x - y), G(r) = r / (4 pi |r|^3).
//! For a cluster of centre c, with r = x - c, d the offset of a source point from c and D_k
//! the derivative in r_k, G(r - d) = G - d_k D_k G + (1/2) d_k d_l D_k D_l G - ..., so
//!   u = M0 x G - A_k x D_k G + (1/2) B_kl x D_k D_l G,
//! with the moments of the cluster's segments integrated along each segment exactly: M0 =
//! sum alpha (monopole), A_k = sum (m - c)_k alpha (dipole, first moment, m the midpoint),
//! B_kl = sum ((m - c)_k (m - c)_l + l_k l_l / 12) alpha (second moment, l = b - a). A ring
//! lattice's monopole is nearly zero (closed rings), its dipole (the rings' moment) leads,
//! and the dipole-only truncation errs by O(R/d) of a cluster's own field; the second moment
//! makes that O((R/d)^2).
//!
//! # Opening and the core
//!
//! A cluster of radius R (a ball holding all its segments) is expanded from targets at
//! distance d with R < theta d and d - R >= r_c / theta; otherwise its halves are opened, a
//! leaf's segments summed directly with the core model. The core changes the singular law by
//! at most a relative r_c^2 / d^2 (Scully) or r_c / d (within r_c of a segment's line) beyond
//! that reach: below the expansions' own error for r_c small against the segments (the
//! default r_c = 1e-6).
//!
//! # Images
//!
//! The mirror image of the half wake in Y = 0 induces R q(RP) at P (4.18-4.22): the tree of
//! the half wake is evaluated at P and at RP, RP = (x, -y, z).
//!
//! # Accuracy and cost
//!
//! Measured on rolled-up ring wakes against the direct sum (the tests, `undulate bench`): the
//! relative rms error falls from 4.9e-3 at theta = 0.7 to 2.0e-5 at 0.2, about as theta^4;
//! at the default 0.25 it is ~5e-5 from 500 to 1e5 segments, where the tree is 88x faster
//! than the direct sum and grows as S^1.05 from 2,000 segments.

use super::kernel::Kernel;
use super::kernel3d::{RingLattice, Segments};
use crate::Vec3;
use rayon::prelude::*;
use std::f64::consts::PI;
use std::ops::Range;

/// Default opening angle: relative rms error ~5e-5 on rolled-up ring wakes of 1e3-1e5
/// segments, at a cost within ~20% of theta = 0.4's at 1e5 (whose error is 8x larger).
pub const THETA: f64 = 0.25;

/// Below this many wake segments the direct sum is faster than the tree for the roll-up
/// (measured by `undulate bench`: at theta = 0.25 the tree costs 1.1x the direct sum at 480
/// segments, as much at 976, 0.7x at 2,000). The wakes of `heave-ar8` and `swimmer3d-large` pass it late in
/// their runs; `wake.tree_segments` moves it.
pub const TREE_SEGMENTS: usize = 1_000;

/// Below this many targets the direct sum beats building the tree (a tree costs ~0.4 us a
/// segment to build, the direct sum ~5 ns a target-segment pair with images on 2 cores).
const TREE_TARGETS: usize = 128;

/// Most segments in a leaf of the tree.
const LEAF: usize = 32;

/// Targets per parallel task.
const BLOCK: usize = 64;

/// The velocities that the segments `segs` induce at `targets`, images in Y = 0 included with
/// `images`: the direct sum below `tree_from` segments or [`TREE_TARGETS`] targets, else the
/// treecode at the opening angle [`THETA`].
pub fn velocities(
    kernel: &Kernel,
    segs: &Segments,
    targets: &[Vec3],
    images: bool,
    tree_from: usize,
) -> Vec<Vec3> {
    if segs.len() < tree_from || targets.len() < TREE_TARGETS {
        segs.velocities(kernel, targets, images)
    } else {
        Tree::new(segs).velocities(kernel, targets, images, THETA)
    }
}

/// The treecode whatever the size of the problem, at the opening angle `theta` (0 opens
/// every cluster: the direct sum in another order).
pub fn tree_velocities(
    kernel: &Kernel,
    segs: &Segments,
    targets: &[Vec3],
    images: bool,
    theta: f64,
) -> Vec<Vec3> {
    if segs.is_empty() {
        return vec![Vec3::zeros(); targets.len()];
    }
    Tree::new(segs).velocities(kernel, targets, images, theta)
}

/// A cluster's moments about its centre: monopole, dipole A[k] and second moment B[k][l],
/// each a vector; and the contractions that the evaluation needs, w = eps_ijk A_kj and the
/// trace t = B_kk.
#[derive(Clone, Copy, Default)]
struct Moments {
    m0: [f64; 3],
    a: [[f64; 3]; 3],
    b: [[[f64; 3]; 3]; 3],
    w: [f64; 3],
    t: [f64; 3],
}

fn cross(u: [f64; 3], v: [f64; 3]) -> [f64; 3] {
    [
        u[1] * v[2] - u[2] * v[1],
        u[2] * v[0] - u[0] * v[2],
        u[0] * v[1] - u[1] * v[0],
    ]
}

/// eps_ijk m_kj of a 3 x 3 array of vectors m[k][j].
fn curl_of(m: &[[f64; 3]; 3]) -> [f64; 3] {
    [m[2][1] - m[1][2], m[0][2] - m[2][0], m[1][0] - m[0][1]]
}

impl Moments {
    /// The moments of segments `range` of `segs` about `c`.
    fn of(segs: &Segments, range: Range<usize>, c: [f64; 3]) -> Self {
        let mut m = Moments::default();
        for j in range {
            let a = [segs.ax[j], segs.ay[j], segs.az[j]];
            let b = [segs.bx[j], segs.by[j], segs.bz[j]];
            let l = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
            let d = [
                0.5 * (a[0] + b[0]) - c[0],
                0.5 * (a[1] + b[1]) - c[1],
                0.5 * (a[2] + b[2]) - c[2],
            ];
            let alpha = l.map(|x| segs.gamma[j] * x);
            for (i, &al) in alpha.iter().enumerate() {
                m.m0[i] += al;
                for k in 0..3 {
                    m.a[k][i] += d[k] * al;
                    for q in 0..3 {
                        m.b[k][q][i] += (d[k] * d[q] + l[k] * l[q] / 12.0) * al;
                    }
                }
            }
        }
        m.w = curl_of(&m.a);
        for k in 0..3 {
            for i in 0..3 {
                m.t[i] += m.b[k][k][i];
            }
        }
        m
    }

    /// The expansion's velocity at r = x - c, times 4 pi.
    #[inline(always)]
    fn velocity(&self, r: [f64; 3]) -> [f64; 3] {
        let r2 = r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
        let inv2 = 1.0 / r2;
        let inv3 = inv2 * inv2.sqrt();
        let inv5 = inv3 * inv2;
        let inv7 = inv5 * inv2;
        // Monopole: M0 x r / r^3.
        let mono = cross(self.m0, r);
        // Dipole: -(w / r^3 - 3 (r.A) x r / r^5).
        let mut ra = [0.0; 3];
        // Second moment: (1/2) (-3 (2 v + t x r) / r^5 + 15 (r.C) x r / r^7), C_k = r_l B_kl.
        let mut c = [[0.0; 3]; 3];
        for k in 0..3 {
            for i in 0..3 {
                ra[i] += r[k] * self.a[k][i];
                c[k][i] = r[0] * self.b[k][0][i] + r[1] * self.b[k][1][i] + r[2] * self.b[k][2][i];
            }
        }
        let rc = [0, 1, 2].map(|i| r[0] * c[0][i] + r[1] * c[1][i] + r[2] * c[2][i]);
        let v = curl_of(&c);
        let (rax, rcx, tx) = (cross(ra, r), cross(rc, r), cross(self.t, r));
        [0, 1, 2].map(|i| {
            mono[i] * inv3 - self.w[i] * inv3
                + 3.0 * rax[i] * inv5
                + 0.5 * (-3.0 * (2.0 * v[i] + tx[i]) * inv5 + 15.0 * rcx[i] * inv7)
        })
    }
}

/// A cluster: the contiguous segments `start..end` of the tree, within `radius` of `center`.
struct Node {
    center: [f64; 3],
    radius: f64,
    start: usize,
    end: usize,
    /// The two halves, or `None` for a leaf.
    children: Option<[usize; 2]>,
}

/// A binary tree over the segments (split at the median midpoint along the longer side of
/// the bounding box, balanced along elongated wakes), with every node's moments.
struct Tree {
    nodes: Vec<Node>,
    moments: Vec<Moments>,
    /// The segments in tree order.
    segs: Segments,
}

impl Tree {
    fn new(segs: &Segments) -> Self {
        let mid: Vec<[f64; 3]> = (0..segs.len())
            .map(|j| {
                [
                    0.5 * (segs.ax[j] + segs.bx[j]),
                    0.5 * (segs.ay[j] + segs.by[j]),
                    0.5 * (segs.az[j] + segs.bz[j]),
                ]
            })
            .collect();
        let mut index: Vec<usize> = (0..segs.len()).collect();
        let mut nodes = Vec::with_capacity(4 * segs.len() / LEAF + 1);
        split(&mut nodes, segs, &mid, &mut index, 0);
        let mut ordered = Segments::with_capacity(segs.len());
        for &j in &index {
            ordered.push(
                Vec3::new(segs.ax[j], segs.ay[j], segs.az[j]),
                Vec3::new(segs.bx[j], segs.by[j], segs.bz[j]),
                segs.gamma[j],
            );
        }
        let moments = nodes
            .par_iter()
            .map(|n| Moments::of(&ordered, n.start..n.end, n.center))
            .collect();
        Tree {
            nodes,
            moments,
            segs: ordered,
        }
    }

    /// Velocities at every target in parallel blocks, images with `images`.
    fn velocities(&self, kernel: &Kernel, targets: &[Vec3], images: bool, theta: f64) -> Vec<Vec3> {
        let reach = if theta > 0.0 {
            kernel.radius / theta
        } else {
            f64::INFINITY
        };
        let mut out = vec![Vec3::zeros(); targets.len()];
        out.par_chunks_mut(BLOCK)
            .zip(targets.par_chunks(BLOCK))
            .for_each(|(out, targets)| {
                let mut stack = Vec::new();
                for (o, &p) in out.iter_mut().zip(targets) {
                    let mut v = self.velocity(kernel, p, theta, reach, &mut stack);
                    if images {
                        let q = self.velocity(
                            kernel,
                            Vec3::new(p.x, -p.y, p.z),
                            theta,
                            reach,
                            &mut stack,
                        );
                        v += Vec3::new(q.x, -q.y, q.z);
                    }
                    *o = v;
                }
            });
        out
    }

    /// Velocity at one target: expansions of the clusters far enough, the segment kernel
    /// over the leaves of the rest.
    fn velocity(
        &self,
        kernel: &Kernel,
        p: Vec3,
        theta: f64,
        reach: f64,
        stack: &mut Vec<usize>,
    ) -> Vec3 {
        let mut far = [0.0; 3];
        let mut near = Vec3::zeros();
        stack.clear();
        stack.push(0);
        while let Some(n) = stack.pop() {
            let node = &self.nodes[n];
            let r = [
                p.x - node.center[0],
                p.y - node.center[1],
                p.z - node.center[2],
            ];
            let d = (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]).sqrt();
            if node.radius < theta * d && d - node.radius >= reach {
                let u = self.moments[n].velocity(r);
                for i in 0..3 {
                    far[i] += u[i];
                }
            } else if let Some(children) = node.children {
                stack.extend(children);
            } else {
                near += self
                    .segs
                    .velocity_of(kernel, p, false, node.start..node.end);
            }
        }
        near + Vec3::new(far[0], far[1], far[2]) / (4.0 * PI)
    }
}

/// Appends the node over the segments `index` (which start at `start` in tree order) and,
/// recursively, its descendants, reordering `index` into tree order; returns its number.
fn split(
    nodes: &mut Vec<Node>,
    segs: &Segments,
    mid: &[[f64; 3]],
    index: &mut [usize],
    start: usize,
) -> usize {
    let ends = |j: usize| {
        [
            [segs.ax[j], segs.ay[j], segs.az[j]],
            [segs.bx[j], segs.by[j], segs.bz[j]],
        ]
    };
    let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for &j in index.iter() {
        for e in ends(j) {
            for i in 0..3 {
                lo[i] = lo[i].min(e[i]);
                hi[i] = hi[i].max(e[i]);
            }
        }
    }
    let center = [0, 1, 2].map(|i| 0.5 * (lo[i] + hi[i]));
    let dist = |e: [f64; 3]| {
        ((e[0] - center[0]).powi(2) + (e[1] - center[1]).powi(2) + (e[2] - center[2]).powi(2))
            .sqrt()
    };
    // A ball around both end points holds the whole straight segment.
    let radius = index
        .iter()
        .flat_map(|&j| ends(j))
        .map(dist)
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
        let extent = [0, 1, 2].map(|i| hi[i] - lo[i]);
        let axis = (0..3)
            .max_by(|&a, &b| extent[a].total_cmp(&extent[b]))
            .expect("three axes");
        let half = index.len() / 2;
        index.select_nth_unstable_by(half, |&a, &b| mid[a][axis].total_cmp(&mid[b][axis]));
        let (left, right) = index.split_at_mut(half);
        let l = split(nodes, segs, mid, left, start);
        let r = split(nodes, segs, mid, right, start + half);
        nodes[n].children = Some([l, r]);
    }
    n
}

/// A rolled-up-like half wake of `rows` x `cols` rings, for the tests and `undulate bench`: a
/// heaving sheet 0.05 a row long behind a half span of 1, its outer 30% curling into a tip
/// vortex that tightens downstream; ring strengths periodic along the wake with an elliptic
/// spanwise loading and a 10% irregular part.
pub fn rolled_up_wake(rows: usize, cols: usize) -> (RingLattice, Vec<f64>) {
    let mut nodes = Vec::with_capacity((rows + 1) * (cols + 1));
    for r in 0..=rows {
        for c in 0..=cols {
            let (s, x) = (c as f64 / cols as f64, 0.05 * r as f64);
            let heave = 0.2 * (0.5 * x).sin();
            let curl = ((s - 0.7) / 0.3).max(0.0);
            let angle = 3.0 * PI * curl * (x / 2.0).min(1.0);
            let rho = 0.3 * (1.0 - 0.8 * curl);
            let (y, z) = if curl > 0.0 {
                (0.7 + rho * angle.sin(), heave + rho * (1.0 - angle.cos()))
            } else {
                (s, heave)
            };
            nodes.push(Vec3::new(x, y.max(1e-3), z));
        }
    }
    let gamma = (0..rows * cols)
        .map(|k| {
            let (r, s) = ((k / cols) as f64, (k % cols) as f64 / cols as f64);
            let irregular = (12.9898 * k as f64).sin() * 43758.5453;
            (0.3 * r).sin() * (1.0 - s * s).sqrt() * (0.9 + 0.2 * irregular.fract().abs())
        })
        .collect();
    (RingLattice { rows, cols, nodes }, gamma)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::flow::kernel::CoreModel;

    const KERNEL: Kernel = Kernel {
        model: CoreModel::Rankine,
        radius: 1e-6,
    };

    /// (rms |tree - direct| / rms |direct|, max |tree - direct| / max |direct|).
    fn errors(fast: &[Vec3], exact: &[Vec3]) -> (f64, f64) {
        let rms = |v: &mut dyn Iterator<Item = f64>| {
            let (s, n) = v.fold((0.0, 0.0), |(s, n), x| (s + x * x, n + 1.0));
            (s / n).sqrt()
        };
        let diff = || fast.iter().zip(exact).map(|(a, b)| (a - b).norm());
        let largest = exact.iter().map(|v| v.norm()).fold(0.0, f64::max);
        (
            rms(&mut diff()) / rms(&mut exact.iter().map(|v| v.norm())),
            diff().fold(0.0, f64::max) / largest,
        )
    }

    /// The roll-up's velocities on a 400 x 16 ring wake (13,216 segments, 6,817 nodes,
    /// images on) against the direct sum: the error falls with theta, and at the default is
    /// below 1e-4 rms and 1e-3 at worst.
    #[test]
    fn tree_matches_the_direct_sum_on_a_rolled_up_wake() {
        let (lattice, gamma) = rolled_up_wake(400, 16);
        let segs = lattice.segments(&gamma);
        let targets = &lattice.nodes;
        let exact = segs.velocities(&KERNEL, targets, true);
        let found: Vec<(f64, f64, f64)> = [0.7, 0.55, 0.4, 0.3, 0.2]
            .into_iter()
            .map(|theta| {
                let tree = tree_velocities(&KERNEL, &segs, targets, true, theta);
                let (rms, max) = errors(&tree, &exact);
                println!("theta {theta}: rms {rms:.2e}, max {max:.2e}");
                (theta, rms, max)
            })
            .collect();
        for w in found.windows(2) {
            assert!(w[1].1 < w[0].1 && w[1].2 < w[0].2, "{w:?}");
        }
        let tree = tree_velocities(&KERNEL, &segs, targets, true, THETA);
        let (rms, max) = errors(&tree, &exact);
        println!("default theta {THETA}: rms {rms:.2e}, max {max:.2e}");
        assert!(rms < 1e-4 && max < 1e-3, "{rms} {max}");
    }

    /// With theta = 0 every cluster is opened: the direct sum, to rounding, for every core.
    #[test]
    fn opening_everything_is_the_direct_sum() {
        let (lattice, gamma) = rolled_up_wake(60, 8);
        let segs = lattice.segments(&gamma);
        for model in [
            CoreModel::Rankine,
            CoreModel::Scully,
            CoreModel::ChorinBernard,
        ] {
            let kernel = Kernel {
                model,
                radius: 0.02,
            };
            for images in [false, true] {
                let exact = segs.velocities(&kernel, &lattice.nodes, images);
                let tree = tree_velocities(&kernel, &segs, &lattice.nodes, images, 0.0);
                let (_, max) = errors(&tree, &exact);
                println!("{model:?} images {images}: {max:.2e}");
                assert!(max < 1e-13, "{model:?} {images}: {max}");
            }
        }
    }

    /// A cluster's expansion is truncated after the second moment: from one cluster of 64
    /// segments, doubling the distance divides its absolute error by about 2^5 = 32 (the
    /// third derivative of G; a dipole-only truncation would give 16; at least 24 asked).
    #[test]
    fn expansion_errs_at_third_order() {
        let (lattice, gamma) = rolled_up_wake(4, 8);
        let segs = lattice.segments(&gamma);
        let tree = Tree::new(&segs);
        let (c, radius) = (tree.nodes[0].center, tree.nodes[0].radius);
        let dir = Vec3::new(0.3, -0.5, 0.8).normalize();
        let error = |d: f64| {
            let p = Vec3::new(c[0], c[1], c[2]) + d * radius * dir;
            let u = tree.moments[0].velocity([p.x - c[0], p.y - c[1], p.z - c[2]]);
            (Vec3::new(u[0], u[1], u[2]) / (4.0 * PI) - segs.velocity(&KERNEL, p, false)).norm()
        };
        for d in [4.0, 8.0, 16.0] {
            let ratio = error(d) / error(2.0 * d);
            println!(
                "R/d 1/{d}: error {:.2e}, ratio {ratio:.1} on doubling d",
                error(d)
            );
            assert!(ratio > 24.0, "d {d}: {ratio}");
        }
    }

    /// The images: the tree with images in Y = 0 equals the tree over the half wake and its
    /// explicitly mirrored copy (strength -Gamma) without, to the tree's accuracy, and gives
    /// mirrored targets the mirrored velocity exactly (no Y velocity on Y = 0).
    #[test]
    fn images_are_the_mirrored_wake() {
        let (lattice, gamma) = rolled_up_wake(200, 12);
        let segs = lattice.segments(&gamma);
        let mut both = segs.clone();
        both.append(&Segments {
            ay: segs.ay.iter().map(|y| -y).collect(),
            by: segs.by.iter().map(|y| -y).collect(),
            gamma: segs.gamma.iter().map(|g| -g).collect(),
            ..segs.clone()
        });
        let mut targets = lattice.nodes.clone();
        targets.extend(lattice.nodes.iter().map(|p| Vec3::new(p.x, -p.y, p.z)));
        targets.extend(
            lattice
                .nodes
                .iter()
                .step_by(7)
                .map(|p| Vec3::new(p.x, 0.0, p.z)),
        );
        let with = tree_velocities(&KERNEL, &segs, &targets, true, THETA);
        let exact = both.velocities(&KERNEL, &targets, false);
        let (rms, max) = errors(&with, &exact);
        println!("images against the mirrored wake: rms {rms:.2e}, max {max:.2e}");
        assert!(rms < 1e-4 && max < 1e-3, "{rms} {max}");
        let n = lattice.nodes.len();
        for k in 0..n {
            let (a, b) = (with[k], with[n + k]);
            assert_eq!(Vec3::new(a.x, -a.y, a.z), b, "node {k}");
        }
        assert!(with[2 * n..].iter().all(|v| v.y == 0.0));
    }

    /// Below the threshold the switch is the direct sum, bit for bit, above it the tree; an
    /// empty wake induces nothing.
    #[test]
    fn small_wakes_take_the_direct_sum() {
        let (lattice, gamma) = rolled_up_wake(20, 8);
        let segs = lattice.segments(&gamma);
        assert!(segs.len() < TREE_SEGMENTS);
        let direct = segs.velocities(&KERNEL, &lattice.nodes, true);
        assert_eq!(
            velocities(&KERNEL, &segs, &lattice.nodes, true, TREE_SEGMENTS),
            direct
        );
        // Past it (and with enough targets), the tree.
        let (lattice, gamma) = rolled_up_wake(100, 8);
        let segs = lattice.segments(&gamma);
        let direct = segs.velocities(&KERNEL, &lattice.nodes, true);
        let tree = tree_velocities(&KERNEL, &segs, &lattice.nodes, true, THETA);
        assert_eq!(
            velocities(&KERNEL, &segs, &lattice.nodes, true, TREE_SEGMENTS),
            tree
        );
        assert_ne!(tree, direct);
        let empty = tree_velocities(&KERNEL, &Segments::default(), &lattice.nodes, true, THETA);
        assert!(empty.iter().all(|v| *v == Vec3::zeros()));
    }
}
