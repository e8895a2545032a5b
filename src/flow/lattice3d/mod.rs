//! The 3D vortex-ring lattice (Chapter 4): rings on the half body Y >= 0 with their images in
//! Y = 0 (4.1-4.23), the body's chordwise panels extruded along the span. Nothing deforms
//! spanwise, so the 2D [`BodyGeometry`] of the chordwise stations (quarter chords, collocation
//! points, normals, lengths, velocities) is the whole body and the lattice adds the strips.
//!
//! [`loads`] holds the pressure jump, strip loads and suction (4.26-4.43); [`wake`] the
//! trailing-edge shedding and the free or frozen wake (4.25); [`model`] the lattice behind
//! the [`super::FlowModel`] interface; [`planform`] the tabulated half span l_Y(s_X) of a
//! tapered body, which scales every strip edge s_Y = eta l_Y(s_X) (spec section 1).

pub mod loads;
pub mod model;
pub mod planform;
pub mod wake;

use super::kernel::Kernel;
use super::kernel3d::{RingLattice, Segments};
use super::panel2d::DenseLu;
use crate::body::BodyGeometry;
use crate::{Vec2, Vec3};
use faer::Mat;
use planform::Taper;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// How the half span is divided into strips.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SpanPanelling {
    /// Strips of equal width l_Y / N_Y.
    Uniform,
    /// Half-cosine spacing on the half span, fine at the centre plane and at the tip:
    /// s_Y = (l_Y / 2) (1 - cos(j pi / N_Y)).
    Cosine,
    /// Sine spacing, fine at the tip, widest at the centre: s_Y = l_Y sin(j pi / (2 N_Y))
    /// (eq 4.13 as meant; printed with j pi / N_Y, which returns to 0 at the tip).
    Sine,
}

/// The strip edges s_Y of the lattice: the half span from the centre plane (images in Y = 0),
/// or the full span tip to tip (no images). A tapered planform's edges are fractions eta of
/// the local half span l_Y(s_X), s_Y = eta l_Y(s_X); a rectangular one's are s_Y themselves
/// (the local factor is 1).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Span {
    pub y: Vec<f64>,
    /// The half body Y >= 0 with its mirror image.
    pub mirrored: bool,
    /// The tabulated half span that scales `y` along the body; none for a rectangle.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub taper: Option<Taper>,
}

impl Span {
    /// The half span l_Y in `n` strips (eqs 4.13, 4.15).
    pub fn half(n: usize, panelling: SpanPanelling, l_y: f64) -> Self {
        let y = (0..=n)
            .map(|j| {
                let f = j as f64 / n as f64;
                match panelling {
                    SpanPanelling::Uniform => l_y * f,
                    SpanPanelling::Cosine => 0.5 * l_y * (1.0 - (PI * f).cos()),
                    SpanPanelling::Sine => l_y * (0.5 * PI * f).sin(),
                }
            })
            .collect();
        Span {
            y,
            mirrored: true,
            taper: None,
        }
    }

    /// Both halves of [`Span::half`] without images, tip to tip.
    pub fn full(n_half: usize, panelling: SpanPanelling, l_y: f64) -> Self {
        let half = Self::half(n_half, panelling, l_y).y;
        let mut y: Vec<f64> = half.iter().rev().map(|v| -v).collect();
        y.extend_from_slice(&half[1..]);
        Span {
            y,
            mirrored: false,
            taper: None,
        }
    }

    /// This span's edges as fractions eta of the local half span `taper` (build it with
    /// l_y = 1).
    pub fn with_taper(self, taper: Taper) -> Self {
        Span {
            taper: Some(taper),
            ..self
        }
    }

    /// The factor on `y` at node row i of the rings (1 for a rectangle).
    pub fn row_scale(&self, i: usize) -> f64 {
        self.taper.as_ref().map_or(1.0, |t| t.row(i))
    }

    /// The factor on `y` and its rate along s_X at chordwise station i's collocation point.
    pub fn colloc_scale(&self, i: usize) -> (f64, f64) {
        self.taper.as_ref().map_or((1.0, 0.0), |t| t.colloc(i))
    }

    /// The factor on `y` averaged over chordwise station i (its strips' area per width).
    pub fn panel_scale(&self, i: usize) -> f64 {
        self.taper.as_ref().map_or(1.0, |t| t.panel(i))
    }

    /// The factor on `y` at the body's node i.
    pub fn node_scale(&self, i: usize) -> f64 {
        self.taper.as_ref().map_or(1.0, |t| t.node(i))
    }

    /// The factor on `y` a fraction `f` of the first panel behind the leading edge.
    pub fn nose_scale(&self, f: f64) -> f64 {
        self.taper.as_ref().map_or(1.0, |t| t.nose(f))
    }

    /// The factor on `y` averaged over the body (planform area over l times the width).
    pub fn mean_scale(&self) -> f64 {
        self.taper.as_ref().map_or(1.0, Taper::mean)
    }

    pub fn n(&self) -> usize {
        self.y.len() - 1
    }

    /// Width Delta l_Y of strip j (eq 4.15).
    pub fn dl(&self, j: usize) -> f64 {
        self.y[j + 1] - self.y[j]
    }

    /// The strip's centre, where its collocation points lie.
    pub fn centre(&self, j: usize) -> f64 {
        0.5 * (self.y[j] + self.y[j + 1])
    }

    /// How many copies of the lattice make the body: 2 for the half body.
    pub fn halves(&self) -> f64 {
        if self.mirrored { 2.0 } else { 1.0 }
    }

    /// The lattice's whole span (2 l_Y), averaged along the body if tapered (its area over
    /// the body length).
    pub fn width(&self) -> f64 {
        self.halves() * (self.y[self.n()] - self.y[0]) * self.mean_scale()
    }
}

/// A point of the X-Z plane at span position y.
pub fn at_span(p: Vec2, y: f64) -> Vec3 {
    Vec3::new(p.x, y, p.y)
}

/// The lattice at one instant: ring nodes, collocation points and normals of the N_X x N_Y
/// rings (ring (i, j) is number i N_Y + j, eq 4.11), from the chordwise stations of the body.
/// On a tapered planform each node row and collocation point takes the strips' edges scaled
/// by the half span at its own s_X: the rings are trapezoids.
#[derive(Clone, Debug)]
pub struct Lattice {
    pub n_x: usize,
    pub span: Span,
    /// Node row i (i < N_X) on panel i's quarter chord; row N_X, the trailing-edge rings' aft
    /// leg, a given distance behind the trailing edge along its tangent ([`Lattice::new`]).
    pub rings: RingLattice,
    pub colloc: Vec<Vec3>,
    /// The normal of each ring (its station's).
    pub normal: Vec<Vec3>,
    /// Per chordwise station: the chord's tangent tau_sx and normal, the midline's tangent at
    /// the collocation point and its normal at the vortex point (as a 2D panel's, issue 16),
    /// length Delta l_X and body velocity at the collocation point.
    pub tangent: Vec<Vec3>,
    pub station_normal: Vec<Vec3>,
    pub colloc_tangent: Vec<Vec3>,
    pub vortex_normal: Vec<Vec3>,
    pub dl_x: Vec<f64>,
    pub colloc_vel: Vec<Vec3>,
    pub leading_edge: Vec2,
}

impl Lattice {
    /// The body's chordwise stations `geom` extruded over `span`, the trailing-edge rings' aft
    /// leg `te_offset` behind the trailing edge (fixed in the body frame, so that the matrix
    /// stays invariant under the recoil's rigid motion).
    pub fn new(geom: &BodyGeometry, span: &Span, te_offset: f64) -> Self {
        let (n_x, n_y) = (geom.n(), span.n());
        let te_leg = geom.trailing_edge() + te_offset * geom.tangent[n_x - 1];
        let row = |i: usize| if i < n_x { geom.vortices[i] } else { te_leg };
        let nodes = (0..=n_x)
            .flat_map(|i| {
                let h = span.row_scale(i);
                span.y.iter().map(move |&y| at_span(row(i), y * h))
            })
            .collect();
        let mut colloc = Vec::with_capacity(n_x * n_y);
        let mut normal = Vec::with_capacity(n_x * n_y);
        for i in 0..n_x {
            let h = span.colloc_scale(i).0;
            for j in 0..n_y {
                colloc.push(at_span(geom.colloc[i], span.centre(j) * h));
                normal.push(at_span(geom.colloc_normal[i], 0.0));
            }
        }
        Lattice {
            n_x,
            span: span.clone(),
            rings: RingLattice {
                rows: n_x,
                cols: n_y,
                nodes,
            },
            colloc,
            normal,
            tangent: geom.tangent.iter().map(|&t| at_span(t, 0.0)).collect(),
            station_normal: geom.normal.iter().map(|&n| at_span(n, 0.0)).collect(),
            colloc_tangent: geom
                .colloc_tangent
                .iter()
                .map(|&t| at_span(t, 0.0))
                .collect(),
            vortex_normal: geom
                .vortex_normal
                .iter()
                .map(|&n| at_span(n, 0.0))
                .collect(),
            dl_x: geom.dl.clone(),
            colloc_vel: geom.colloc_vel.iter().map(|&v| at_span(v, 0.0)).collect(),
            leading_edge: geom.nodes[0],
        }
    }

    pub fn n_y(&self) -> usize {
        self.span.n()
    }

    /// Number of rings N = N_X N_Y.
    pub fn n(&self) -> usize {
        self.n_x * self.n_y()
    }

    /// The trailing-edge rings' aft leg, the front of the wake row shed this step.
    pub fn te_nodes(&self) -> &[Vec3] {
        let w = self.n_y() + 1;
        &self.rings.nodes[self.n_x * w..]
    }

    /// The net strength of the chordwise leg of station i on node column c at ring strengths
    /// `gamma`: the inboard ring's less the outboard one's (a tip leg carries its ring's alone).
    pub fn chordwise_strength(&self, gamma: &[f64], i: usize, c: usize) -> f64 {
        let n_y = self.n_y();
        let inboard = if c > 0 { gamma[i * n_y + c - 1] } else { 0.0 };
        let outboard = if c < n_y { gamma[i * n_y + c] } else { 0.0 };
        inboard - outboard
    }

    /// Strengths of the trailing-edge rings.
    pub fn te_gamma<'a>(&self, gamma: &'a [f64]) -> &'a [f64] {
        &gamma[(self.n_x - 1) * self.n_y()..]
    }

    /// The bound lattice's unique segments at ring strengths `gamma`.
    pub fn segments(&self, gamma: &[f64]) -> Segments {
        self.rings.segments(gamma)
    }

    /// The influence matrix of the bound rings (eq 4.23), images included on the half body.
    pub fn influence(&self, kernel: &Kernel) -> Mat<f64> {
        let columns: Vec<usize> = (0..self.n()).collect();
        self.matrix(kernel, &self.rings, &columns)
    }

    /// The steady problem's influence matrix: each trailing-edge ring continued by a wake
    /// ring of its own strength to `STEADY_WAKE` lengths downstream along the trailing-edge
    /// tangent (the planar wake of a steady plate: horseshoes, Section 4.2.5).
    pub fn steady_influence(&self, kernel: &Kernel) -> Mat<f64> {
        let (n, n_y) = (self.n(), self.n_y());
        let mut nodes = self.rings.nodes.clone();
        nodes.extend_from_slice(&self.steady_wake().nodes[n_y + 1..]);
        let lattice = RingLattice {
            rows: self.n_x + 1,
            cols: n_y,
            nodes,
        };
        let columns: Vec<usize> = (0..n + n_y)
            .map(|k| if k < n { k } else { k - n_y })
            .collect();
        self.matrix(kernel, &lattice, &columns)
    }

    /// The normal velocities at the collocation points of `lattice`'s rings, ring r adding
    /// into column `columns[r]` (eq 4.23), as an N x N matrix.
    fn matrix(&self, kernel: &Kernel, lattice: &RingLattice, columns: &[usize]) -> Mat<f64> {
        let n = self.n();
        let a = lattice.influence(
            kernel,
            &self.colloc,
            &self.normal,
            columns,
            n,
            self.span.mirrored,
            None,
        );
        Mat::from_fn(n, n, |i, j| a[i * n + j])
    }

    /// The steady wake behind this lattice (see [`steady_wake`]).
    pub fn steady_wake(&self) -> RingLattice {
        steady_wake(self.te_nodes(), self.tangent[self.n_x - 1])
    }

    /// Right-hand side (V_b - V_w) . n at the collocation points (eq 4.24), given the wake's
    /// velocity there.
    pub fn normal_flow(&self, wake_velocity: &[Vec3]) -> Vec<f64> {
        let n_y = self.n_y();
        (0..self.n())
            .map(|k| (self.colloc_vel[k / n_y] - wake_velocity[k]).dot(&self.normal[k]))
            .collect()
    }
}

/// Length of the steady wake behind the trailing edge, in body lengths: its far spanwise
/// legs and missing tail change the collocation points' velocity by about (span / length)^2.
pub const STEADY_WAKE: f64 = 1e5;

/// The steady wake: one row of rings from the trailing-edge leg `te` to [`STEADY_WAKE`]
/// lengths downstream along the trailing-edge `tangent`, each taking its trailing-edge
/// ring's strength (the horseshoes' trailing legs, Section 4.2.5).
pub fn steady_wake(te: &[Vec3], tangent: Vec3) -> RingLattice {
    let mut nodes = te.to_vec();
    nodes.extend(te.iter().map(|&p| p + STEADY_WAKE * tangent));
    RingLattice {
        rows: 1,
        cols: te.len() - 1,
        nodes,
    }
}

/// The influence matrix LU-factored once (per step for a deforming body, per run for a rigid
/// one): a rigid motion of the body that keeps the image plane (the recoil's rotation about
/// an axis along Y and translation in X-Z) leaves it unchanged.
pub struct FactoredLattice {
    lu: DenseLu,
    /// A tapered planform's chordwise legs: the bound rings' velocity along each leg's
    /// normal at its midpoint per unit ring strength, the leg's own segment left out
    /// ([`loads::ChordwiseLegs`]); row-major, legs x rings, empty on a rectangle. Invariant
    /// under the same motion.
    legs: Vec<f64>,
}

impl FactoredLattice {
    /// The factored influence matrix `a` of `lattice`, with its chordwise legs' matrix.
    pub fn new(a: Mat<f64>, lattice: &Lattice, kernel: &Kernel) -> Self {
        let legs = loads::ChordwiseLegs::new(lattice);
        let n = lattice.n();
        let columns: Vec<usize> = (0..n).collect();
        let legs = lattice.rings.influence(
            kernel,
            &legs.midpoints,
            &legs.normals,
            &columns,
            n,
            lattice.span.mirrored,
            Some(&legs.nodes),
        );
        FactoredLattice {
            lu: DenseLu::new(a),
            legs,
        }
    }

    /// The bound rings' velocity along each chordwise leg's normal at its midpoint at ring
    /// strengths `gamma`; none on a rectangle.
    pub fn leg_velocities(&self, gamma: &[f64]) -> Vec<f64> {
        self.legs
            .chunks(gamma.len())
            .map(|row| row.iter().zip(gamma).map(|(a, g)| a * g).sum())
            .collect()
    }

    /// Ring strengths with no flow through the body (eq 4.24).
    pub fn solve(&self, lattice: &Lattice, wake_velocity: &[Vec3]) -> Vec<f64> {
        self.lu.solve(&lattice.normal_flow(wake_velocity))
    }
}

#[cfg(test)]
mod tests;
