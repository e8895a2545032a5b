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

/// The velocity jump across the sheet at each collocation point, Delta V = grad_s Gamma
/// (eq 4.36 with the spanwise sign and factor fixed): (Gamma_ij - Gamma_i-1,j) / Delta l_Xi
/// along tau_sx plus d Gamma / d s_Y along tau_sy.
pub fn velocity_jump(lat: &Lattice, gamma: &[f64]) -> Vec<Vec3> {
    let n_y = lat.n_y();
    (0..lat.n())
        .map(|k| {
            let (i, j) = (k / n_y, k % n_y);
            let ahead = if i > 0 { gamma[k - n_y] } else { 0.0 };
            let row = &gamma[i * n_y..(i + 1) * n_y];
            (gamma[k] - ahead) / lat.dl_x[i] * lat.tangent[i]
                + span_derivative(lat, row, j) * Vec3::y()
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
/// halves of the half body): f_i = 2 sum_j dP_ij Delta l_Yj n_i (4.38-4.39 corrected).
pub fn strip_loads(lat: &Lattice, dp: &[f64]) -> Vec<Vec2> {
    let n_y = lat.n_y();
    (0..lat.n_x)
        .map(|i| {
            let per_length: f64 = (0..n_y).map(|j| dp[i * n_y + j] * lat.span.dl(j)).sum();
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
    (0..lat.n_y())
        .map(|j| at_span(p, lat.span.centre(j)))
        .collect()
}

/// Leading-edge suction per strip (eqs 4.40-4.43): the 2D result on each strip, C_j from the
/// tangential velocity at [`suction_points`] of every bound segment but strip j's own
/// leading-edge leg (images kept) plus the wake's `wake_velocity` there; the force
/// -pi C_j^2 tau_0 per unit span, summed over the span.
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
    let total: f64 = (0..lat.n_y())
        .map(|j| PI * c[j] * c[j] * lat.span.dl(j))
        .sum();
    Suction {
        force: -lat.span.halves() * total * Vec2::new(tau.x, tau.z),
        c,
    }
}
