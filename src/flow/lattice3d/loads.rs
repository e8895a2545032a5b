//! The lattice's loads: pressure jump (4.37, with the spanwise term as the central difference
//! of the ring strengths), strip loads along s_X over the whole span (4.38-4.39 corrected to
//! both halves) and the leading-edge suction per strip (4.40-4.43).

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
            along * lat.tangent[i] + span_derivative(lat, row, j) / h * Vec3::y()
        })
        .collect()
}

/// Pressure jump dP = P(lower) - P(upper) at each collocation point (eq 4.37, errata fixed),
/// from the slip V_m + V_w - V_b there, the ring strengths and their rate following the
/// material panel.
pub fn pressure_jump(lat: &Lattice, gamma: &[f64], slip: &[Vec3], rate: &[f64]) -> Vec<f64> {
    velocity_jump(lat, gamma)
        .iter()
        .enumerate()
        .map(|(k, dv)| slip[k].dot(dv) + rate[k])
        .collect()
}

/// The force per unit length along s_X at each chordwise station, over the whole span (both
/// halves of the half body): f_i = 2 sum_j dP_ij Delta l_Yj n_i (4.38-4.39 corrected), the
/// strip widths of a tapered planform averaged over the station's panel (its area over its
/// length).
pub fn strip_loads(lat: &Lattice, dp: &[f64]) -> Vec<Vec2> {
    let n_y = lat.n_y();
    (0..lat.n_x)
        .map(|i| {
            let h = lat.span.panel_scale(i);
            let per_length: f64 = (0..n_y)
                .map(|j| dp[i * n_y + j] * (lat.span.dl(j) * h))
                .sum();
            let n = lat.station_normal[i];
            lat.span.halves() * per_length * Vec2::new(n.x, n.z)
        })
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
    let p = lat.leading_edge + a * lat.dl_x[0] * Vec2::new(t0.x, t0.z);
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
        force: -lat.span.halves() * total * Vec2::new(tau.x, tau.z),
        c,
    }
}
