//! The straight vortex segment in 3D (eq 4.16) with the thesis' core models applied on the
//! distance from its line (4.17), the mirror image system in the plane Y = 0 (4.18-4.22),
//! and vortex-ring lattices as lists of unique segments (the segment sharing of 4.23).
//!
//! Segments are held as structure-of-arrays and summed by one branch-free loop per target,
//! the image target RP = (x, -y, z) in the same pass: the image of a segment (mirrored end
//! points, strength -Gamma) induces R q(RP) at P, R = diag(1, -1, 1).

use super::kernel::{CoreModel, Kernel};
use crate::Vec3;
use rayon::prelude::*;
use std::f64::consts::PI;
use std::ops::Range;

/// End points closer than this fraction of the segment's length induce nothing (a lattice
/// node always sits on its own segments).
const END_POINT: f64 = 1e-12;

/// Partial sums the velocity loop keeps apart (vector lanes).
const LANES: usize = 4;

/// Target-segment pairs above which the sums over targets run in parallel.
const PARALLEL_PAIRS: usize = 20_000;

/// Straight vortex segments from a to b of strength gamma (positive by the right-hand rule
/// about a -> b), structure-of-arrays.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Segments {
    pub ax: Vec<f64>,
    pub ay: Vec<f64>,
    pub az: Vec<f64>,
    pub bx: Vec<f64>,
    pub by: Vec<f64>,
    pub bz: Vec<f64>,
    pub gamma: Vec<f64>,
}

impl Segments {
    pub fn with_capacity(n: usize) -> Self {
        let v = || Vec::with_capacity(n);
        Segments {
            ax: v(),
            ay: v(),
            az: v(),
            bx: v(),
            by: v(),
            bz: v(),
            gamma: v(),
        }
    }

    pub fn push(&mut self, a: Vec3, b: Vec3, gamma: f64) {
        self.ax.push(a.x);
        self.ay.push(a.y);
        self.az.push(a.z);
        self.bx.push(b.x);
        self.by.push(b.y);
        self.bz.push(b.z);
        self.gamma.push(gamma);
    }

    pub fn append(&mut self, other: &Segments) {
        self.ax.extend_from_slice(&other.ax);
        self.ay.extend_from_slice(&other.ay);
        self.az.extend_from_slice(&other.az);
        self.bx.extend_from_slice(&other.bx);
        self.by.extend_from_slice(&other.by);
        self.bz.extend_from_slice(&other.bz);
        self.gamma.extend_from_slice(&other.gamma);
    }

    pub fn len(&self) -> usize {
        self.gamma.len()
    }

    pub fn is_empty(&self) -> bool {
        self.gamma.is_empty()
    }

    /// Segment k's end points.
    fn ends(&self, k: usize) -> (Vec3, Vec3) {
        (
            Vec3::new(self.ax[k], self.ay[k], self.az[k]),
            Vec3::new(self.bx[k], self.by[k], self.bz[k]),
        )
    }

    /// Every segment's midpoint.
    pub fn midpoints(&self) -> Vec<Vec3> {
        (0..self.len())
            .map(|k| {
                let (a, b) = self.ends(k);
                0.5 * (a + b)
            })
            .collect()
    }

    /// The Kutta-Joukowski force and its moment about the origin, (rho = 1) sum of
    /// Gamma_k u_k ^ (b_k - a_k), with `velocity[k]` the velocity at segment k's midpoint.
    pub fn kutta_joukowski(&self, velocity: &[Vec3]) -> (Vec3, Vec3) {
        (0..self.len()).fold((Vec3::zeros(), Vec3::zeros()), |(f, m), k| {
            let (a, b) = self.ends(k);
            let fk = self.gamma[k] * velocity[k].cross(&(b - a));
            (f + fk, m + (0.5 * (a + b)).cross(&fk))
        })
    }

    /// Velocity induced at `p` by every segment (eq 4.16 with the core law on d, 4.17), and
    /// with `images` by their mirror images in Y = 0 as well (4.18-4.22).
    pub fn velocity(&self, kernel: &Kernel, p: Vec3, images: bool) -> Vec3 {
        self.velocity_of(kernel, p, images, 0..self.len())
    }

    /// [`Self::velocity`] induced by the segments `range` only.
    pub fn velocity_of(&self, kernel: &Kernel, p: Vec3, images: bool, range: Range<usize>) -> Vec3 {
        let mut out = [0.0; 3];
        self.sum(kernel, p, images, None, range, &mut out);
        Vec3::new(out[0], out[1], out[2])
    }

    /// Velocities at every target, in parallel when it pays.
    pub fn velocities(&self, kernel: &Kernel, targets: &[Vec3], images: bool) -> Vec<Vec3> {
        if targets.len() * self.len() < PARALLEL_PAIRS {
            targets
                .iter()
                .map(|&p| self.velocity(kernel, p, images))
                .collect()
        } else {
            targets
                .par_iter()
                .map(|&p| self.velocity(kernel, p, images))
                .collect()
        }
    }

    /// Normal velocity n . q_k at `p` induced by each segment k at unit strength (images
    /// included with `images`), written to `out` (one per segment): a row of 4.23 before the
    /// segments are scattered into the rings' columns.
    pub fn unit_normal_velocities(
        &self,
        kernel: &Kernel,
        p: Vec3,
        n: Vec3,
        images: bool,
        out: &mut [f64],
    ) {
        self.sum(kernel, p, images, Some(n), 0..self.len(), out);
    }

    /// The sum of [`Self::sum_with`] with the kernel's core law chosen outside the loop.
    fn sum(
        &self,
        kernel: &Kernel,
        p: Vec3,
        images: bool,
        normal: Option<Vec3>,
        range: Range<usize>,
        out: &mut [f64],
    ) {
        let (rc, rc2) = (kernel.radius, kernel.radius * kernel.radius);
        // The core law as the inverse of the regularised denominator, from c2 = |r1 x r2|^2
        // and r02 = |r0|^2 (d^2 = c2 / r02): Rankine |r0|^2 max(d^2, r_c^2), Scully
        // |r0|^2 (d^2 + r_c^2), Chorin-Bernard |r0|^2 d max(d, r_c); zero where it vanishes.
        let inv = |den: f64| if den > 0.0 { 1.0 / den } else { 0.0 };
        match (kernel.model, images) {
            (CoreModel::Rankine, false) => {
                self.sum_fastest::<false>(p, normal, range, out, |c2, r02| inv(c2.max(rc2 * r02)))
            }
            (CoreModel::Rankine, true) => {
                self.sum_fastest::<true>(p, normal, range, out, |c2, r02| inv(c2.max(rc2 * r02)))
            }
            (CoreModel::Scully, false) => {
                self.sum_fastest::<false>(p, normal, range, out, |c2, r02| inv(c2 + rc2 * r02))
            }
            (CoreModel::Scully, true) => {
                self.sum_fastest::<true>(p, normal, range, out, |c2, r02| inv(c2 + rc2 * r02))
            }
            (CoreModel::ChorinBernard, false) => {
                self.sum_fastest::<false>(p, normal, range, out, |c2, r02| {
                    let c = c2.sqrt();
                    inv(c * c.max(rc * r02.sqrt()))
                })
            }
            (CoreModel::ChorinBernard, true) => {
                self.sum_fastest::<true>(p, normal, range, out, |c2, r02| {
                    let c = c2.sqrt();
                    inv(c * c.max(rc * r02.sqrt()))
                })
            }
        }
    }

    /// [`Self::sum_with`] built for AVX2 as well as for the baseline target and chosen at run
    /// time, so that a binary for any x86-64 runs the wide loop where the CPU has it: the
    /// same operations in the same order (no FMA contraction), so the same numbers.
    #[inline(always)]
    fn sum_fastest<const IMAGES: bool>(
        &self,
        p: Vec3,
        normal: Option<Vec3>,
        range: Range<usize>,
        out: &mut [f64],
        law: impl Fn(f64, f64) -> f64,
    ) {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2, checked just above.
            return unsafe { self.sum_avx2::<IMAGES>(p, normal, range, out, law) };
        }
        self.sum_with::<IMAGES>(p, normal, range, out, law)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn sum_avx2<const IMAGES: bool>(
        &self,
        p: Vec3,
        normal: Option<Vec3>,
        range: Range<usize>,
        out: &mut [f64],
        law: impl Fn(f64, f64) -> f64,
    ) {
        self.sum_with::<IMAGES>(p, normal, range, out, law)
    }

    /// The loop over segments: q = (Gamma / 4 pi) (r1 x r2) r0 . (r1/|r1| - r2/|r2|) f, with
    /// f the core model's 1/|r1 x r2|^2 law (eqs 4.16-4.17), at P and (with IMAGES) at RP.
    /// No branch: masks select zero at the end points and where the law vanishes. LANES
    /// segments at a time from fixed-size chunks, so that each lane's arithmetic is the same
    /// and the compiler packs the lanes into vector registers.
    #[inline(always)]
    fn sum_with<const IMAGES: bool>(
        &self,
        p: Vec3,
        normal: Option<Vec3>,
        range: Range<usize>,
        out: &mut [f64],
        law: impl Fn(f64, f64) -> f64,
    ) {
        let n = range.len();
        let columns = [
            &self.ax[range.clone()],
            &self.ay[range.clone()],
            &self.az[range.clone()],
            &self.bx[range.clone()],
            &self.by[range.clone()],
            &self.bz[range.clone()],
        ];
        let g = &self.gamma[range];
        let eps2 = END_POINT * END_POINT;
        let scale = 1.0 / (4.0 * PI);
        let p = [p.x, p.y, p.z];
        let chunk = |v: &[f64], base: usize| -> [f64; LANES] {
            v[base..base + LANES].try_into().expect("a whole chunk")
        };
        let whole = n / LANES * LANES;
        match normal {
            None => {
                // LANES independent partial sums; the same order every time.
                let mut acc = [[0.0; LANES]; 3];
                for base in (0..whole).step_by(LANES) {
                    // Written out: an array `map` here is left as a call with copies.
                    let c = [
                        chunk(columns[0], base),
                        chunk(columns[1], base),
                        chunk(columns[2], base),
                        chunk(columns[3], base),
                        chunk(columns[4], base),
                        chunk(columns[5], base),
                    ];
                    let gk = chunk(g, base);
                    for lane in 0..LANES {
                        let q = with_image::<IMAGES>(
                            [c[0][lane], c[1][lane], c[2][lane]],
                            [c[3][lane], c[4][lane], c[5][lane]],
                            p,
                            eps2,
                            &law,
                        );
                        for (a, qc) in acc.iter_mut().zip(q) {
                            a[lane] += gk[lane] * qc;
                        }
                    }
                }
                for k in whole..n {
                    let q = with_image::<IMAGES>(
                        [columns[0][k], columns[1][k], columns[2][k]],
                        [columns[3][k], columns[4][k], columns[5][k]],
                        p,
                        eps2,
                        &law,
                    );
                    for (a, qc) in acc.iter_mut().zip(q) {
                        a[0] += g[k] * qc;
                    }
                }
                for (o, a) in out.iter_mut().zip(&acc) {
                    *o = scale * a.iter().sum::<f64>();
                }
            }
            Some(nn) => {
                let out = &mut out[..n];
                for (k, o) in out.iter_mut().enumerate() {
                    let q = with_image::<IMAGES>(
                        [columns[0][k], columns[1][k], columns[2][k]],
                        [columns[3][k], columns[4][k], columns[5][k]],
                        p,
                        eps2,
                        &law,
                    );
                    *o = scale * (nn.x * q[0] + nn.y * q[1] + nn.z * q[2]);
                }
            }
        }
    }
}

/// The segment a -> b's (r1 x r2) times its coefficient at p (eqs 4.16-4.17), zero within
/// END_POINT of its end points.
#[inline(always)]
fn induced(
    a: [f64; 3],
    b: [f64; 3],
    p: [f64; 3],
    eps2: f64,
    law: &impl Fn(f64, f64) -> f64,
) -> [f64; 3] {
    let (r1x, r1y, r1z) = (p[0] - a[0], p[1] - a[1], p[2] - a[2]);
    let (r2x, r2y, r2z) = (p[0] - b[0], p[1] - b[1], p[2] - b[2]);
    let (r0x, r0y, r0z) = (b[0] - a[0], b[1] - a[1], b[2] - a[2]);
    let cx = r1y * r2z - r1z * r2y;
    let cy = r1z * r2x - r1x * r2z;
    let cz = r1x * r2y - r1y * r2x;
    let c2 = cx * cx + cy * cy + cz * cz;
    let r02 = r0x * r0x + r0y * r0y + r0z * r0z;
    let n1 = r1x * r1x + r1y * r1y + r1z * r1z;
    let n2 = r2x * r2x + r2y * r2y + r2z * r2z;
    let d1 = r0x * r1x + r0y * r1y + r0z * r1z;
    let d2 = r0x * r2x + r0y * r2y + r0z * r2z;
    let along = d1 / n1.sqrt() - d2 / n2.sqrt();
    let ok = n1 > eps2 * r02 && n2 > eps2 * r02;
    let coef = if ok { along * law(c2, r02) } else { 0.0 };
    [coef * cx, coef * cy, coef * cz]
}

/// q at P plus R q(RP), the image's, with IMAGES.
#[inline(always)]
fn with_image<const IMAGES: bool>(
    a: [f64; 3],
    b: [f64; 3],
    p: [f64; 3],
    eps2: f64,
    law: &impl Fn(f64, f64) -> f64,
) -> [f64; 3] {
    let q = induced(a, b, p, eps2, law);
    if IMAGES {
        let r = induced(a, b, [p[0], -p[1], p[2]], eps2, law);
        [q[0] + r[0], q[1] - r[1], q[2] + r[2]]
    } else {
        q
    }
}

/// A lattice of vortex rings on a grid of `rows` x `cols` quadrilaterals whose nodes are held
/// row-major, (rows + 1) x (cols + 1); ring (r, c) is number r cols + c (eq 4.11). Each ring is
/// traversed as in 4.23: front leg node (r, c) -> (r, c + 1), outboard leg -> (r + 1, c + 1),
/// aft leg -> (r + 1, c), inboard leg back to (r, c). With rows along +s_X and columns along
/// +s_Y, a positive ring has its front leg along +Y and induces -n inside.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RingLattice {
    pub rows: usize,
    pub cols: usize,
    pub nodes: Vec<Vec3>,
}

/// One unique segment of a lattice and the rings it belongs to, with the sense in which each
/// traverses it (+1 along a -> b).
#[derive(Clone, Copy, Debug)]
struct Shared {
    a: usize,
    b: usize,
    rings: [(usize, f64); 2],
    count: usize,
}

impl RingLattice {
    pub fn node(&self, r: usize, c: usize) -> Vec3 {
        self.nodes[r * (self.cols + 1) + c]
    }

    pub fn n_rings(&self) -> usize {
        self.rows * self.cols
    }

    /// Every segment once: the spanwise legs of node row r (front of ring row r, aft of
    /// ring row r - 1) and the chordwise legs of node column c (outboard of ring column
    /// c - 1, inboard of ring column c).
    fn shared(&self) -> Vec<Shared> {
        let (rows, cols) = (self.rows, self.cols);
        let id = |r: usize, c: usize| r * (cols + 1) + c;
        let ring = |r: usize, c: usize| r * cols + c;
        let mut out = Vec::with_capacity((rows + 1) * cols + rows * (cols + 1));
        let mut add = |a, b, first: Option<(usize, f64)>, second: Option<(usize, f64)>| {
            let mut s = Shared {
                a,
                b,
                rings: [(0, 0.0); 2],
                count: 0,
            };
            for x in [first, second].into_iter().flatten() {
                s.rings[s.count] = x;
                s.count += 1;
            }
            out.push(s);
        };
        for r in 0..=rows {
            for c in 0..cols {
                add(
                    id(r, c),
                    id(r, c + 1),
                    (r < rows).then(|| (ring(r, c), 1.0)),
                    (r > 0).then(|| (ring(r - 1, c), -1.0)),
                );
            }
        }
        for r in 0..rows {
            for c in 0..=cols {
                add(
                    id(r, c),
                    id(r + 1, c),
                    (c > 0).then(|| (ring(r, c - 1), 1.0)),
                    (c < cols).then(|| (ring(r, c), -1.0)),
                );
            }
        }
        out
    }

    /// The lattice's unique segments carrying the net strengths of the rings `gamma` (one
    /// per ring) on either side: each shared leg is evaluated once.
    pub fn segments(&self, gamma: &[f64]) -> Segments {
        let shared = self.shared();
        let mut s = Segments::with_capacity(shared.len());
        for sh in &shared {
            let g: f64 = sh.rings[..sh.count]
                .iter()
                .map(|&(k, e)| e * gamma[k])
                .sum();
            s.push(self.nodes[sh.a], self.nodes[sh.b], g);
        }
        s
    }

    /// The influence matrix (eq 4.23): normal velocity at `targets[i]` along `normals[i]`
    /// induced by each unknown at unit strength, ring k belonging to unknown `column[k]`
    /// (several rings may share one). Each unique segment is evaluated once per target and
    /// scattered into its rings' columns; row-major, targets x `n_cols`. With `own`, target i
    /// leaves out the segment between the nodes `own[i]` but not its image (a target on a
    /// leg of the lattice: on its own line the kernel gives rounding noise of order
    /// eps / r_c^2).
    #[allow(clippy::too_many_arguments)]
    pub fn influence(
        &self,
        kernel: &Kernel,
        targets: &[Vec3],
        normals: &[Vec3],
        column: &[usize],
        n_cols: usize,
        images: bool,
        own: Option<&[(usize, usize)]>,
    ) -> Vec<f64> {
        let shared = self.shared();
        let mut unit = Segments::with_capacity(shared.len());
        for sh in &shared {
            unit.push(self.nodes[sh.a], self.nodes[sh.b], 1.0);
        }
        let own: Vec<Option<usize>> = match own {
            Some(pairs) => {
                let index: std::collections::HashMap<(usize, usize), usize> = (shared.iter())
                    .enumerate()
                    .map(|(k, sh)| ((sh.a, sh.b), k))
                    .collect();
                pairs.iter().map(|pair| index.get(pair).copied()).collect()
            }
            None => vec![None; targets.len()],
        };
        let mut a = vec![0.0; targets.len() * n_cols];
        let row = |(i, row): (usize, &mut [f64])| {
            let mut v = vec![0.0; unit.len()];
            unit.unit_normal_velocities(kernel, targets[i], normals[i], images, &mut v);
            if let Some(k) = own[i] {
                // The segment's image alone, R q(RP) (the segment's own term is the noise).
                v[k] = if images {
                    let (p, mut one) = (targets[i], Segments::default());
                    one.push(self.nodes[shared[k].a], self.nodes[shared[k].b], 1.0);
                    let q = one.velocity(kernel, Vec3::new(p.x, -p.y, p.z), false);
                    Vec3::new(q.x, -q.y, q.z).dot(&normals[i])
                } else {
                    0.0
                };
            }
            for (sh, &vk) in shared.iter().zip(&v) {
                for &(ring, sense) in &sh.rings[..sh.count] {
                    row[column[ring]] += sense * vk;
                }
            }
        };
        if targets.len() * unit.len() < PARALLEL_PAIRS {
            a.chunks_mut(n_cols).enumerate().for_each(&row);
        } else {
            a.par_chunks_mut(n_cols).enumerate().for_each(row);
        }
        a
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn kernel(model: CoreModel, radius: f64) -> Kernel {
        Kernel { model, radius }
    }

    const SINGULAR: Kernel = Kernel {
        model: CoreModel::Rankine,
        radius: 0.0,
    };

    fn one(a: Vec3, b: Vec3, gamma: f64) -> Segments {
        let mut s = Segments::default();
        s.push(a, b, gamma);
        s
    }

    fn rel(a: Vec3, b: Vec3) -> f64 {
        (a - b).norm() / b.norm()
    }

    /// A finite segment induces Gamma (cos theta1 - cos theta2) / (4 pi d) about its line,
    /// along r0 x r1 (spec criterion 1).
    #[test]
    fn segment_matches_the_closed_form() {
        let (a, b, g) = (Vec3::new(-0.3, 0.2, 0.1), Vec3::new(0.9, -0.4, 0.5), 1.7);
        let seg = one(a, b, g);
        let mut worst: f64 = 0.0;
        for p in [
            Vec3::new(0.1, 0.7, -0.2),
            Vec3::new(2.0, 1.0, 3.0),
            Vec3::new(-1.5, -0.3, 0.4),
            Vec3::new(0.3, -0.1, 0.3001),
        ] {
            let (r0, r1, r2) = (b - a, p - a, p - b);
            let cos1 = r0.dot(&r1) / (r0.norm() * r1.norm());
            let cos2 = r0.dot(&r2) / (r0.norm() * r2.norm());
            let d = r0.cross(&r1).norm() / r0.norm();
            let exact = g * (cos1 - cos2) / (4.0 * PI * d) * r0.cross(&r1).normalize();
            worst = worst.max(rel(seg.velocity(&SINGULAR, p, false), exact));
        }
        println!("segment against the closed form: {worst:.2e}");
        assert!(worst < 1e-12, "{worst}");
    }

    fn square(side: f64) -> RingLattice {
        let h = side / 2.0;
        RingLattice {
            rows: 1,
            cols: 1,
            nodes: vec![
                Vec3::new(-h, -h, 0.0),
                Vec3::new(-h, h, 0.0),
                Vec3::new(h, -h, 0.0),
                Vec3::new(h, h, 0.0),
            ],
        }
    }

    /// A square ring of side a induces 2 sqrt 2 Gamma / (pi a) at its centre, along -n for
    /// the lattice's traversal (spec criterion 1).
    #[test]
    fn square_ring_at_its_centre() {
        let (a, g) = (0.37, 1.3);
        let v = square(a)
            .segments(&[g])
            .velocity(&SINGULAR, Vec3::zeros(), false);
        let exact = Vec3::new(0.0, 0.0, -2.0 * 2f64.sqrt() * g / (PI * a));
        println!("square ring at its centre: {:.2e}", rel(v, exact));
        assert!(rel(v, exact) < 1e-12, "{v} vs {exact}");
    }

    /// Far away a ring is a dipole of moment Gamma S m, m = -z here (spec criterion 1).
    #[test]
    fn ring_far_field_is_a_dipole() {
        let (a, g) = (0.5, 0.8);
        let segs = square(a).segments(&[g]);
        let m = Vec3::new(0.0, 0.0, -g * a * a);
        let mut worst: f64 = 0.0;
        for dir in [
            Vec3::new(1.0, 2.0, 3.0),
            Vec3::new(0.0, 0.0, 1.0),
            Vec3::new(-1.0, 0.5, 0.1),
        ] {
            let rhat = dir.normalize();
            let r = 100.0 * a;
            let dipole = (3.0 * m.dot(&rhat) * rhat - m) / (4.0 * PI * r.powi(3));
            worst = worst.max(rel(segs.velocity(&SINGULAR, r * rhat, false), dipole));
        }
        println!("ring at 100 a against the dipole: {worst:.2e}");
        assert!(worst < 1e-3, "{worst}");
    }

    /// A curved, uneven lattice: 3 x 4 rings.
    fn warped() -> RingLattice {
        let (rows, cols) = (3, 4);
        let mut nodes = Vec::new();
        for r in 0..=rows {
            for c in 0..=cols {
                let (x, y) = (
                    0.3 * r as f64 + 0.01 * (c * c) as f64,
                    0.2 * c as f64 + 0.05,
                );
                nodes.push(Vec3::new(x, y, 0.1 * x * x - 0.05 * y + 0.02 * x * y));
            }
        }
        RingLattice { rows, cols, nodes }
    }

    /// The same lattice summed ring by ring, four legs each, mirrored explicitly.
    fn naive_influence(l: &RingLattice, kernel: &Kernel, p: Vec3, n: Vec3) -> Vec<f64> {
        let mirror = |v: Vec3| Vec3::new(v.x, -v.y, v.z);
        (0..l.rows)
            .flat_map(|r| (0..l.cols).map(move |c| (r, c)))
            .map(|(r, c)| {
                let corners = [
                    l.node(r, c),
                    l.node(r, c + 1),
                    l.node(r + 1, c + 1),
                    l.node(r + 1, c),
                ];
                let mut s = Segments::default();
                for k in 0..4 {
                    let (a, b) = (corners[k], corners[(k + 1) % 4]);
                    s.push(a, b, 1.0);
                    s.push(mirror(a), mirror(b), -1.0);
                }
                s.velocity(kernel, p, false).dot(&n)
            })
            .collect()
    }

    /// The segment-shared influence matrix equals the naive four-legs-per-ring sum with
    /// explicit images (spec criterion 3), and images equal mirrored segments of -Gamma.
    #[test]
    fn shared_segments_equal_four_legs_per_ring() {
        let l = warped();
        let k = kernel(CoreModel::Rankine, 1e-9);
        let targets = [Vec3::new(0.45, 0.35, 0.02), Vec3::new(0.2, 0.61, -0.1)];
        let normals = [
            Vec3::new(0.1, 0.0, 1.0).normalize(),
            Vec3::new(-0.2, 0.1, 1.0).normalize(),
        ];
        let n = l.n_rings();
        let cols: Vec<usize> = (0..n).collect();
        let a = l.influence(&k, &targets, &normals, &cols, n, true, None);
        let mut worst: f64 = 0.0;
        let scale = a.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for i in 0..targets.len() {
            let naive = naive_influence(&l, &k, targets[i], normals[i]);
            for j in 0..n {
                worst = worst.max((a[i * n + j] - naive[j]).abs() / scale);
            }
        }
        println!("shared against naive influence: {worst:.2e}");
        assert!(worst < 1e-13, "{worst}");
    }

    /// Off the segments the induced field is divergence-free and curl-free: fourth-order
    /// central differences (spec criterion 3).
    #[test]
    fn induced_field_is_solenoidal_and_irrotational() {
        let l = warped();
        let gamma: Vec<f64> = (0..l.n_rings()).map(|k| 0.3 + 0.1 * k as f64).collect();
        let segs = l.segments(&gamma);
        let v = |p: Vec3| segs.velocity(&SINGULAR, p, true);
        let p = Vec3::new(0.41, 0.33, 0.27);
        let h = 1e-3;
        let grad = |e: Vec3| {
            (-v(p + 2.0 * h * e) + 8.0 * v(p + h * e) - 8.0 * v(p - h * e) + v(p - 2.0 * h * e))
                / (12.0 * h)
        };
        let (gx, gy, gz) = (grad(Vec3::x()), grad(Vec3::y()), grad(Vec3::z()));
        let div = gx.x + gy.y + gz.z;
        let curl = Vec3::new(gy.z - gz.y, gz.x - gx.z, gx.y - gy.x);
        let scale = gx.norm() + gy.norm() + gz.norm();
        println!(
            "div {div:.2e}, |curl| {:.2e}, |grad| {scale:.2e}",
            curl.norm()
        );
        assert!(div.abs() < 1e-8 && curl.norm() < 1e-8, "{div} {curl}");
        assert!(scale > 1e-2);
    }

    /// Rankine and Chorin-Bernard equal the singular law outside the core; inside, Rankine is
    /// d^2 / r_c^2 and Chorin-Bernard d / r_c times it; Scully is d^2 / (d^2 + r_c^2) times it
    /// everywhere (spec criterion 4).
    #[test]
    fn core_models_scale_the_singular_law() {
        let (a, b) = (Vec3::new(0.0, 0.0, 0.0), Vec3::new(1.0, 0.0, 0.0));
        let seg = one(a, b, 0.9);
        let rc = 0.1;
        let at = |d: f64| Vec3::new(0.3, d * 0.6, d * 0.8);
        let singular = |d: f64| seg.velocity(&SINGULAR, at(d), false);
        let with = |m, d: f64| seg.velocity(&kernel(m, rc), at(d), false);
        let mut worst: f64 = 0.0;
        for d in [0.1000001, 0.13, 0.5, 2.0] {
            worst = worst.max(rel(with(CoreModel::Rankine, d), singular(d)));
            worst = worst.max(rel(with(CoreModel::ChorinBernard, d), singular(d)));
        }
        for d in [0.01, 0.05, 0.099, 0.3, 1.0] {
            let s = singular(d);
            worst = worst.max(rel(
                with(CoreModel::Scully, d),
                s * d * d / (d * d + rc * rc),
            ));
            if d < rc {
                worst = worst.max(rel(with(CoreModel::Rankine, d), s * d * d / (rc * rc)));
                worst = worst.max(rel(with(CoreModel::ChorinBernard, d), s * d / rc));
            }
        }
        println!("core models against the scaled singular law: {worst:.2e}");
        assert!(worst < 1e-12, "{worst}");
        // On the segment's own line and at its end points: nothing, not NaN.
        for p in [a, b, Vec3::new(0.5, 0.0, 0.0), Vec3::new(2.0, 0.0, 0.0)] {
            for m in [
                CoreModel::Rankine,
                CoreModel::Scully,
                CoreModel::ChorinBernard,
            ] {
                assert_eq!(seg.velocity(&kernel(m, rc), p, true), Vec3::zeros());
            }
            assert_eq!(seg.velocity(&SINGULAR, p, false), Vec3::zeros());
        }
    }

    /// The AVX2 build of the loop gives the very numbers of the baseline build, with and
    /// without a normal, over whole chunks and the remainder (31 segments).
    #[cfg(target_arch = "x86_64")]
    #[test]
    fn avx2_loop_equals_the_baseline_loop() {
        if !std::arch::is_x86_feature_detected!("avx2") {
            println!("no AVX2 on this CPU: nothing to compare");
            return;
        }
        let l = warped();
        let gamma: Vec<f64> = (0..l.n_rings()).map(|k| 0.3 + 0.1 * k as f64).collect();
        let segs = l.segments(&gamma);
        let law = |c2: f64, r02: f64| {
            let d = c2.max(1e-4 * r02);
            if d > 0.0 { 1.0 / d } else { 0.0 }
        };
        let n = Vec3::new(0.1, -0.3, 1.0).normalize();
        for p in [
            Vec3::new(0.45, 0.35, 0.02),
            Vec3::new(1.1, -0.4, -0.3),
            l.node(1, 2),
        ] {
            let (mut a, mut b) = ([0.0; 3], [0.0; 3]);
            segs.sum_with::<true>(p, None, 0..segs.len(), &mut a, law);
            // SAFETY: AVX2 checked above.
            unsafe { segs.sum_avx2::<true>(p, None, 0..segs.len(), &mut b, law) };
            assert_eq!(a, b);
            assert!(a.iter().any(|v| v.abs() > 1e-3), "{a:?}");
            let (mut a, mut b) = (vec![0.0; segs.len()], vec![0.0; segs.len()]);
            segs.sum_with::<false>(p, Some(n), 0..segs.len(), &mut a, law);
            // SAFETY: AVX2 checked above.
            unsafe { segs.sum_avx2::<false>(p, Some(n), 0..segs.len(), &mut b, law) };
            assert_eq!(a, b);
        }
    }

    /// Images in the same pass equal the mirrored segments with -Gamma summed explicitly.
    #[test]
    fn images_equal_mirrored_segments() {
        let l = warped();
        let gamma: Vec<f64> = (0..l.n_rings()).map(|k| 1.0 - 0.07 * k as f64).collect();
        let segs = l.segments(&gamma);
        let mut both = segs.clone();
        let mirrored = Segments {
            ay: segs.ay.iter().map(|y| -y).collect(),
            by: segs.by.iter().map(|y| -y).collect(),
            gamma: segs.gamma.iter().map(|g| -g).collect(),
            ..segs.clone()
        };
        both.append(&mirrored);
        let k = kernel(CoreModel::Scully, 0.05);
        for p in [Vec3::new(0.3, 0.1, 0.2), Vec3::new(1.1, -0.4, -0.3)] {
            let e = rel(segs.velocity(&k, p, true), both.velocity(&k, p, false));
            assert!(e < 1e-13, "{e}");
        }
        // On the plane Y = 0 the mirrored system induces no Y velocity.
        let v = segs.velocity(&k, Vec3::new(0.4, 0.0, 0.1), true);
        assert_eq!(v.y, 0.0);
    }
}
