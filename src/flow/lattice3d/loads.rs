//! The lattice's loads: pressure jump (4.37, with the spanwise term as the central difference
//! of the ring strengths, placed on each strip as a 2D panel's), strip loads along s_X over
//! the whole span (4.38-4.39 corrected to both halves), the leading-edge suction per strip
//! (4.40-4.43) and a tapered planform's side-edge suction.

use super::{Lattice, at_span};
use crate::flow::kernel::Kernel;
use crate::flow::kernel3d::Segments;
use crate::flow::loads::leading_edge_singularity;
use crate::{Vec2, Vec3};
use std::f64::consts::PI;

/// d Gamma / d s_Y at strip j's centre of chordwise row `row` (one strength per strip): the
/// central difference between the neighbouring strips' centres, with Gamma even in Y across
/// the centre plane of the half body and zero at a tip.
pub fn span_derivative(lat: &Lattice, row: &[f64], j: usize) -> f64 {
    let span = &lat.span;
    let n = span.n();
    let (gl, yl) = if j > 0 {
        (row[j - 1], span.centre(j - 1))
    } else if span.mirrored {
        (row[0], -span.centre(0))
    } else {
        (0.0, span.y[0])
    };
    let (gr, yr) = if j + 1 < n {
        (row[j + 1], span.centre(j + 1))
    } else {
        (0.0, span.y[n])
    };
    (gr - gl) / (yr - yl)
}

/// eta d Gamma / d eta over strip j of chordwise row `row`, in the conservative form
/// d(eta Gamma)/d eta - Gamma averaged over the strip: (E_j+1 - E_j) / Delta eta_j - Gamma_j with
/// E = eta Gamma at the strip edges (Gamma linear between the neighbouring centres, zero at a
/// tip). Its sum over the strips, weighted by their widths, is exactly -sum Gamma_j Delta eta_j,
/// the discrete counterpart of integrating by parts, so the pressure jump's taper term below
/// integrates over the span to what the slanted chordwise legs carry.
pub fn eta_span_derivative(lat: &Lattice, row: &[f64], j: usize) -> f64 {
    let span = &lat.span;
    let n = span.n();
    let edge = |k: usize| {
        if k == 0 || k == n {
            return 0.0;
        }
        let (cl, cr) = (span.centre(k - 1), span.centre(k));
        let g = row[k - 1] + (span.y[k] - cl) / (cr - cl) * (row[k] - row[k - 1]);
        span.y[k] * g
    };
    (edge(j + 1) - edge(j)) / span.dl(j) - row[j]
}

/// The velocity jump across the sheet at each collocation point, Delta V = grad_s Gamma
/// (eq 4.36 with the spanwise sign and factor fixed), from the derivatives along the lattice's
/// coordinate lines: D_1 = (Gamma_ij - Gamma_i-1,j) / Delta l_Xi at fixed eta and
/// D_2 = d Gamma / d eta. On the surface r = (X(s_X), eta l_Y(s_X), Z(s_X)) the covariant basis
/// is a_1 = tau_sx + eta l_Y' e_Y, a_2 = l_Y e_Y (spec section 1), and the in-surface
/// Delta V = alpha tau_sx + beta e_Y with Delta V . a_k = D_k gives beta = D_2 / l_Y and
/// alpha = D_1 - (eta D_2) l_Y' / l_Y, eta D_2 from [`eta_span_derivative`]. A rectangle
/// (l_Y' = 0, eta in lengths) keeps (4.35): D_1 tau_sx + d Gamma / d s_Y e_Y.
/// tau_sx is the midline's tangent at the collocation point, along which a 2D panel takes its
/// slip (issue 16).
pub fn velocity_jump(lat: &Lattice, gamma: &[f64]) -> Vec<Vec3> {
    let n_y = lat.n_y();
    (0..lat.n())
        .map(|k| {
            let (i, j) = (k / n_y, k % n_y);
            let ahead = if i > 0 { gamma[k - n_y] } else { 0.0 };
            let row = &gamma[i * n_y..(i + 1) * n_y];
            let (h, dh) = lat.span.colloc_scale(i);
            let mut along = (gamma[k] - ahead) / lat.dl_x[i];
            if dh != 0.0 {
                along -= eta_span_derivative(lat, row, j) * dh / h;
            }
            along * lat.colloc_tangent[i] + span_derivative(lat, row, j) / h * Vec3::y()
        })
        .collect()
}

/// The bound sheet's mean velocity V_m at the collocation points, for the slip of the pressure
/// jump (4.37): the field `v` of every bound segment there, with the chordwise legs of the
/// point's own ring row taken in the row's plane, where their field is along its normal. A
/// row's nodes lie on two quarter-chord lines extruded in Y, so the row is planar, and its
/// collocation points lie off that plane by their chord's sagitta on a curved body. There a
/// leg half a strip width w away gives a spanwise velocity of order Gamma sagitta / w^2, which
/// the spanwise term of dP multiplies by a tip's steep d Gamma / d s_Y: refining the strips
/// towards the tips made the pressure thrust diverge from the impulse's (issue 11).
pub fn sheet_velocity(lat: &Lattice, kernel: &Kernel, gamma: &[f64], v: &[Vec3]) -> Vec<Vec3> {
    let n_y = lat.n_y();
    let first = usize::from(lat.span.mirrored);
    let mut out = v.to_vec();
    for i in 0..lat.n_x {
        let mut legs = Segments::with_capacity(n_y + 1);
        for c in first..=n_y {
            let (a, b) = (lat.rings.node(i, c), lat.rings.node(i + 1, c));
            legs.push(a, b, lat.chordwise_strength(gamma, i, c));
        }
        let chord = lat.rings.node(i + 1, 0) - lat.rings.node(i, 0);
        let normal = chord.cross(&Vec3::y()).normalize();
        let row = i * n_y..(i + 1) * n_y;
        let own = legs.velocities(kernel, &lat.colloc[row.clone()], lat.span.mirrored);
        for (k, w) in row.zip(own) {
            out[k] -= w - w.dot(&normal) * normal;
        }
    }
    out
}

/// The pressure jump dP = P(lower) - P(upper) at each collocation point (eq 4.37, errata
/// fixed) in its two parts, as a 2D panel's (eq 2.47, issue 16): the convective slip . Delta V
/// (slip V_m + V_w - V_b) and the unsteady d/dt of the potential jump at the panel's midpoint,
/// Gamma_ij - (Gamma_ij - Gamma_i-1,j) / 4 following the material panel.
pub struct PressureJump {
    pub convective: Vec<f64>,
    pub unsteady: Vec<f64>,
}

impl PressureJump {
    /// From the ring strengths, the slip and the rate of the ring strengths.
    pub fn new(lat: &Lattice, gamma: &[f64], slip: &[Vec3], rate: &[f64]) -> Self {
        let n_y = lat.n_y();
        let convective = velocity_jump(lat, gamma)
            .iter()
            .zip(slip)
            .map(|(dv, v)| v.dot(dv))
            .collect();
        let unsteady = (0..rate.len())
            .map(|k| {
                let ahead = if k >= n_y { rate[k - n_y] } else { 0.0 };
                rate[k] - 0.25 * (rate[k] - ahead)
            })
            .collect();
        PressureJump {
            convective,
            unsteady,
        }
    }

    /// dP at each collocation point.
    pub fn total(&self) -> Vec<f64> {
        self.convective
            .iter()
            .zip(&self.unsteady)
            .map(|(c, u)| c + u)
            .collect()
    }
}

/// The force per unit length at a chordwise station over the whole span, in the pressure
/// jump's two parts: the convective along the midline's normal at the vortex point, where it
/// acts, and the unsteady along the chord's normal, at the panel's midpoint (as a 2D panel's);
/// and a tapered planform's side-edge suction ([`side_edge_suction`]), at the collocation
/// point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StripLoad {
    pub convective: Vec2,
    pub unsteady: Vec2,
    pub edge: Vec2,
}

impl StripLoad {
    pub fn total(&self) -> Vec2 {
        self.convective + self.unsteady + self.edge
    }
}

/// The X-Z part of a vector.
fn planar(v: Vec3) -> Vec2 {
    Vec2::new(v.x, v.z)
}

impl Lattice {
    /// Station i's pressure jump integrated over the span, each part on its own normal.
    pub fn normal_load(&self, strip: &StripLoad, i: usize) -> f64 {
        strip.convective.dot(&planar(self.vortex_normal[i]))
            + strip.unsteady.dot(&planar(self.station_normal[i]))
    }
}

/// The strip loads along s_X over the whole span (both halves of the half body):
/// f_i = 2 sum_j dP_ij Delta l_Yj n_i (4.38-4.39 corrected), the strip widths of a tapered
/// planform averaged over the station's panel (its area over its length); with each
/// station's side-edge suction `edge`.
pub fn strip_loads(lat: &Lattice, dp: &PressureJump, edge: &[Vec2]) -> Vec<StripLoad> {
    let n_y = lat.n_y();
    (0..lat.n_x)
        .map(|i| {
            let h = lat.span.panel_scale(i);
            let over_span = |part: &[f64]| {
                lat.span.halves()
                    * (0..n_y)
                        .map(|j| part[i * n_y + j] * (lat.span.dl(j) * h))
                        .sum::<f64>()
            };
            StripLoad {
                convective: over_span(&dp.convective) * planar(lat.vortex_normal[i]),
                unsteady: over_span(&dp.unsteady) * planar(lat.station_normal[i]),
                edge: edge[i],
            }
        })
        .collect()
}

/// The chordwise legs off the centre plane (node columns 1..=N_Y of the half body, 0..=N_Y
/// of a full span), station by station: their node pairs, midpoints and lengths, and the
/// normal of the surface at each (the station's normal made perpendicular to the leg). No
/// legs on a rectangle, whose legs carry no in-plane force along the body.
pub struct ChordwiseLegs {
    pub nodes: Vec<(usize, usize)>,
    pub midpoints: Vec<Vec3>,
    pub normals: Vec<Vec3>,
    /// Each leg's vector, from its front node to its aft node.
    legs: Vec<Vec3>,
    /// Each leg's station and node column.
    place: Vec<(usize, usize)>,
}

impl ChordwiseLegs {
    pub fn new(lat: &Lattice) -> Self {
        let n_y = lat.n_y();
        let first = if lat.span.mirrored { 1 } else { 0 };
        let stations = if lat.span.taper.is_some() { lat.n_x } else { 0 };
        let place: Vec<(usize, usize)> = (0..stations)
            .flat_map(|i| (first..=n_y).map(move |c| (i, c)))
            .collect();
        let id = |r: usize, c: usize| r * (n_y + 1) + c;
        let ends = |&(i, c): &(usize, usize)| (lat.rings.node(i, c), lat.rings.node(i + 1, c));
        let legs: Vec<Vec3> = place.iter().map(|p| ends(p).1 - ends(p).0).collect();
        ChordwiseLegs {
            nodes: place
                .iter()
                .map(|&(i, c)| (id(i, c), id(i + 1, c)))
                .collect(),
            midpoints: place
                .iter()
                .map(|p| 0.5 * (ends(p).0 + ends(p).1))
                .collect(),
            normals: place
                .iter()
                .zip(&legs)
                .map(|(&(i, _), l)| {
                    let (n, t) = (lat.normal[i * n_y], l.normalize());
                    (n - n.dot(&t) * t).normalize()
                })
                .collect(),
            legs,
            place,
        }
    }

    fn is_tip(&self, lat: &Lattice, k: usize) -> bool {
        let c = self.place[k].1;
        c == lat.n_y() || c == 0
    }

    /// The midpoints of the tips' legs, where the wake's velocity is taken
    /// ([`Self::wake_velocities`]).
    pub fn tips(&self, lat: &Lattice) -> Vec<Vec3> {
        (0..self.place.len())
            .filter(|&k| self.is_tip(lat, k))
            .map(|k| self.midpoints[k])
            .collect()
    }

    /// The wake's velocity at every leg's midpoint: `at_tips` at the tips' (in the order of
    /// [`Self::tips`]), and at an interior leg's linear in s_Y between the neighbouring
    /// strips' collocation points `at_colloc`, at the same s_X (the wake is smooth across
    /// the body; at the tips its trailing legs start).
    pub fn wake_velocities(
        &self,
        lat: &Lattice,
        at_colloc: &[Vec3],
        at_tips: &[Vec3],
    ) -> Vec<Vec3> {
        let (n_y, span) = (lat.n_y(), &lat.span);
        let mut tips = at_tips.iter();
        (0..self.place.len())
            .map(|k| {
                let (i, c) = self.place[k];
                if self.is_tip(lat, k) {
                    return *tips.next().expect("a velocity per tip leg");
                }
                let (yl, yr) = (span.centre(c - 1), span.centre(c));
                let f = (span.y[c] - yl) / (yr - yl);
                let (vl, vr) = (at_colloc[i * n_y + c - 1], at_colloc[i * n_y + c]);
                vl + f * (vr - vl)
            })
            .collect()
    }

    /// Leg k's net strength ([`Lattice::chordwise_strength`]).
    fn strength(&self, lat: &Lattice, gamma: &[f64], k: usize) -> f64 {
        let (i, c) = self.place[k];
        lat.chordwise_strength(gamma, i, c)
    }
}

/// A tapered planform's side-edge suction per unit length at each station, over the whole
/// body: the in-surface component, normal to the leg, of the Kutta-Joukowski force
/// Gamma (V - V_b) ^ l on every chordwise leg, which is Gamma |l| (V - V_b) . n_leg along
/// n_leg ^ l / |l|. `bound` is V . n_leg from every bound segment but the leg's own, images
/// kept ([`super::FactoredLattice::leg_velocities`]), `wake_velocity` the wake's velocity at
/// the legs' midpoints. The pressure jump (4.37) is normal to the surface, so it has no part
/// of the force that the flow round a slanted side edge puts in the plane, as the leading
/// edge's is the suction (4.40-4.43). The lattice spreads that force over the legs near the
/// edge: on a steady slender delta (AR 0.18) the tip legs alone give 1.4 times the suction
/// that slender-wing theory asks (e = 1), the interior legs the rest with the opposite sign.
/// A rectangle's legs are streamwise and the force is spanwise (it cancels with the image):
/// zero, and no legs are taken ([`ChordwiseLegs::new`]).
pub fn side_edge_suction(
    lat: &Lattice,
    legs: &ChordwiseLegs,
    gamma: &[f64],
    bound: &[f64],
    wake_velocity: &[Vec3],
) -> Vec<Vec2> {
    let mut f = vec![Vec3::zeros(); lat.n_x];
    for (k, &(i, _)) in legs.place.iter().enumerate() {
        let (l, n) = (legs.legs[k], legs.normals[k]);
        let w = bound[k] + (wake_velocity[k] - lat.colloc_vel[i]).dot(&n);
        f[i] += legs.strength(lat, gamma, k) * w * n.cross(&l);
    }
    (0..lat.n_x)
        .map(|i| lat.span.halves() * planar(f[i]) / lat.dl_x[i])
        .collect()
}

/// The leading-edge suction of a trial.
#[derive(Clone, Debug, PartialEq)]
pub struct Suction {
    /// The total over the span, along -tau_0 at the nose (eq 4.42 as a vector).
    pub force: Vec2,
    /// The singularity coefficient C_j of each strip (eq 4.43).
    pub c: Vec<f64>,
}

/// The points a Delta l_0 behind the leading edge at the strips' centres, where C_j is taken.
pub fn suction_points(lat: &Lattice, a: f64) -> Vec<Vec3> {
    let t0 = lat.tangent[0];
    let p = lat.leading_edge + a * lat.dl_x[0] * planar(t0);
    let h = lat.span.nose_scale(a);
    (0..lat.n_y())
        .map(|j| at_span(p, lat.span.centre(j) * h))
        .collect()
}

/// Leading-edge suction per strip (eqs 4.40-4.43): the 2D result on each strip, C_j from the
/// tangential velocity at [`suction_points`] of every bound segment but strip j's own
/// leading-edge leg (images kept) plus the wake's `wake_velocity` there; the force
/// -pi C_j^2 tau_0 per unit span, summed over the span of the (unswept, spanwise) leading
/// edge, each strip as wide there as the planform's nose.
pub fn suction(
    lat: &Lattice,
    kernel: &Kernel,
    gamma: &[f64],
    bound: &Segments,
    wake_velocity: &[Vec3],
    a: f64,
) -> Suction {
    let points = suction_points(lat, a);
    let tau = lat.tangent[0];
    let dl0 = lat.dl_x[0];
    let from_bound = bound.velocities(kernel, &points, lat.span.mirrored);
    let c: Vec<f64> = (0..lat.n_y())
        .map(|j| {
            let mut own = Segments::default();
            own.push(lat.rings.node(0, j), lat.rings.node(0, j + 1), gamma[j]);
            let v_m = from_bound[j] - own.velocity(kernel, points[j], false);
            leading_edge_singularity(gamma[j], dl0, (v_m + wake_velocity[j]).dot(&tau), a)
        })
        .collect();
    let h = lat.span.node_scale(0);
    let total: f64 = (0..lat.n_y())
        .map(|j| PI * c[j] * c[j] * (lat.span.dl(j) * h))
        .sum();
    Suction {
        force: -lat.span.halves() * total * planar(tau),
        c,
    }
}
