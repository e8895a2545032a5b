//! Pressure jump, leading-edge suction and the integrated forces on the body
//! (Sections 2.4 and 2.6; the moment and inertia terms of Section 3.3).

use super::kernel::Kernel;
use super::panel2d::BodyGeometry;
use crate::Vec2;
use std::f64::consts::PI;

/// Y-component of the 2D cross product r ^ F in the X-Z plane (eq 3.9).
pub fn wedge(r: Vec2, f: Vec2) -> f64 {
    r.y * f.x - r.x * f.y
}

/// Velocity at collocation point i induced by all bound vortices but its own (V_m of 2.43).
fn bound_velocity_except_own(geom: &BodyGeometry, kernel: &Kernel, bound: &[f64]) -> Vec<Vec2> {
    (0..geom.n())
        .map(|i| {
            let all = kernel.velocity(geom.colloc[i], &geom.vortices, bound);
            all - bound[i] * kernel.unit_velocity(geom.colloc[i], geom.vortices[i])
        })
        .collect()
}

/// Pressure jump dp = P(lower) - P(upper) at each collocation point (eq 2.47), given the
/// wake's velocity there (shed vortex included) and d/dt of the running sum of Gamma.
pub fn pressure_jump(
    geom: &BodyGeometry,
    kernel: &Kernel,
    bound: &[f64],
    wake_velocity: &[Vec2],
    running_sum_rate: &[f64],
) -> Vec<f64> {
    let v_m = bound_velocity_except_own(geom, kernel, bound);
    (0..geom.n())
        .map(|j| {
            let slip = (v_m[j] + wake_velocity[j] - geom.colloc_vel[j]).dot(&geom.tangent[j]);
            slip * bound[j] / geom.dl[j] + running_sum_rate[j]
        })
        .collect()
}

/// Leading-edge suction force T_s = -pi rho C_s^2 tau_0 (eqs 2.74-2.75), with C_s taken a
/// fraction `a` of the leading panel behind the nose; `wake_velocity` gives V_w at a point.
pub fn suction_force(
    geom: &BodyGeometry,
    kernel: &Kernel,
    bound: &[f64],
    wake_velocity: impl Fn(Vec2) -> Vec2,
    a: f64,
) -> Vec2 {
    let (tau, dl0) = (geom.tangent[0], geom.dl[0]);
    let x = a * dl0;
    let at = geom.nodes[0] + x * tau;
    let v_m = kernel.velocity(at, &geom.vortices[1..], &bound[1..]);
    let v_w = wake_velocity(at);
    let c_s = (bound[0] / (2.0 * dl0) + (v_m + v_w).dot(&tau)) * x.sqrt();
    -PI * c_s * c_s * tau
}

/// Forces and moment on the body in the lab frame.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Forces {
    /// Total hydrodynamic force (pressure jump plus suction).
    pub force: Vec2,
    /// Suction force vector.
    pub suction: Vec2,
    /// Moment about the frame origin, Y-component of sum r ^ F (eq 3.9).
    pub moment: f64,
}

impl Forces {
    /// Sums panel forces dp_j Delta l_j n_j, acting at each panel's vortex point (its centre
    /// of pressure, Section 2.2), and the suction at the nose (eqs 2.48-2.49, 3.9).
    pub fn integrate(geom: &BodyGeometry, dp: &[f64], suction: Vec2, origin: Vec2) -> Self {
        let mut f = Forces {
            force: suction,
            suction,
            moment: wedge(geom.nodes[0] - origin, suction),
        };
        for (j, &dp_j) in dp.iter().enumerate() {
            let fj = dp_j * geom.dl[j] * geom.normal[j];
            f.force += fj;
            f.moment += wedge(geom.vortices[j] - origin, fj);
        }
        f
    }

    /// Sideforce L in +Z (eq 2.48).
    pub fn lift(&self) -> f64 {
        self.force.y
    }

    /// Thrust T_X in -X (eq 2.49).
    pub fn thrust(&self) -> f64 {
        -self.force.x
    }
}
