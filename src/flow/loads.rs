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

/// Tangential velocity of the fluid relative to the body at each collocation point, the
/// local velocity jump left out: (V_m + V_w - V_b) . tau (eqs 2.43, 2.47), given the wake's
/// velocity there (shed vortex included).
pub fn tangential_slip(
    geom: &BodyGeometry,
    kernel: &Kernel,
    bound: &[f64],
    wake_velocity: &[Vec2],
) -> Vec<f64> {
    let v_m = bound_velocity_except_own(geom, kernel, bound);
    (0..geom.n())
        .map(|j| (v_m[j] + wake_velocity[j] - geom.colloc_vel[j]).dot(&geom.tangent[j]))
        .collect()
}

/// Pressure jump dp = P(lower) - P(upper) at each collocation point (eq 2.47), from the
/// tangential slip and d/dt of the running sum of Gamma.
pub fn pressure_jump(
    geom: &BodyGeometry,
    slip: &[f64],
    bound: &[f64],
    running_sum_rate: &[f64],
) -> Vec<f64> {
    (0..geom.n())
        .map(|j| slip[j] * bound[j] / geom.dl[j] + running_sum_rate[j])
        .collect()
}

/// Tangential outer velocity relative to the body on the upper (+normal) and lower side of
/// each collocation point, slip +- Gamma_j / (2 Delta l_j) (eq 2.71): the boundary layer's
/// edge velocity (Section 5.3.3).
pub fn side_velocities(geom: &BodyGeometry, slip: &[f64], bound: &[f64]) -> [Vec<f64>; 2] {
    let jump = |j: usize| bound[j] / (2.0 * geom.dl[j]);
    [
        (0..geom.n()).map(|j| slip[j] + jump(j)).collect(),
        (0..geom.n()).map(|j| slip[j] - jump(j)).collect(),
    ]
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

/// Skin friction on each panel (Section 5.3, eq 5.22): the drag force along the tangent,
/// (D+ + D-) integrated over the panel, and the couple of the two sides' drag about the
/// centreline, (D+ - D-) l_Z / 2 integrated over the panel (Y-component, as [`wedge`]).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Friction {
    pub drag: Vec<f64>,
    pub couple: Vec<f64>,
}

/// Forces and moment on the body in the lab frame.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Forces {
    /// Total hydrodynamic force (pressure jump, suction and skin friction).
    pub force: Vec2,
    /// Suction force vector.
    pub suction: Vec2,
    /// Skin-friction force vector (zero without a boundary layer).
    pub drag: Vec2,
    /// Moment about the frame origin, Y-component of sum r ^ F (eq 3.9), friction couples
    /// included.
    pub moment: f64,
}

/// The force each panel carries, acting at its vortex point (its centre of pressure, Section
/// 2.2): pressure jump dp_j Delta l_j n_j plus the drag along tau_j. The recoil conditions and
/// the beam integrate these same forces.
pub fn panel_forces(geom: &BodyGeometry, dp: &[f64], friction: Option<&Friction>) -> Vec<Vec2> {
    (0..geom.n())
        .map(|j| {
            let drag = friction.map_or(0.0, |f| f.drag[j]);
            dp[j] * geom.dl[j] * geom.normal[j] + drag * geom.tangent[j]
        })
        .collect()
}

impl Forces {
    /// Sums the panel forces at the vortex points, the suction at the nose (eqs 2.48-2.49,
    /// 3.9) and the friction couples.
    pub fn integrate(
        geom: &BodyGeometry,
        dp: &[f64],
        suction: Vec2,
        friction: Option<&Friction>,
        origin: Vec2,
    ) -> Self {
        let mut f = Forces {
            force: suction,
            suction,
            drag: Vec2::zeros(),
            moment: wedge(geom.nodes[0] - origin, suction),
        };
        for (j, fj) in panel_forces(geom, dp, friction).into_iter().enumerate() {
            f.force += fj;
            f.moment += wedge(geom.vortices[j] - origin, fj);
        }
        if let Some(fr) = friction {
            for j in 0..geom.n() {
                f.drag += fr.drag[j] * geom.tangent[j];
                f.moment += fr.couple[j];
            }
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::flow::kernel::CoreModel;
    use crate::flow::panel2d::{FactoredInfluence, Panelling, Panels};
    use crate::kinematics::{BodySamples, Frame, Translation};

    /// On the steady plate at incidence alpha (nose up, lift +Z) the upper, +normal side is
    /// the fast one: its outer velocity is U cos(alpha) + gamma / 2 with thin-aerofoil theory's
    /// gamma = 2 U alpha sqrt((1 - x) / x), the lower side's U cos(alpha) - gamma / 2.
    #[test]
    fn upper_side_is_the_fast_side_of_a_lifting_plate() {
        let alpha: f64 = 0.05;
        let mid = Translation { length: 1.0, alpha };
        let panels = Panels::new(80, Panelling::Uniform, 1.0);
        let samples = BodySamples::new(&mid, panels.sample_points(), 0.0);
        let geom = BodyGeometry::new(&samples.in_frame(&Frame::swimming(1.0)));
        let kernel = Kernel {
            model: CoreModel::Rankine,
            radius: 1e-9,
        };
        let bound = FactoredInfluence::new(&geom, &kernel)
            .solve_steady(&geom)
            .bound;
        let slip = tangential_slip(&geom, &kernel, &bound, &vec![Vec2::zeros(); geom.n()]);
        let [upper, lower] = side_velocities(&geom, &slip, &bound);
        let mut worst: f64 = 0.0;
        for (j, &s) in panels.s_colloc().iter().enumerate() {
            if (0.2..0.8).contains(&s) {
                let half_jump = alpha * ((1.0 - s) / s).sqrt();
                worst = worst
                    .max((upper[j] - (alpha.cos() + half_jump)).abs() / half_jump)
                    .max((lower[j] - (alpha.cos() - half_jump)).abs() / half_jump);
                assert!(upper[j] > lower[j]);
            }
        }
        println!("largest side-velocity error on the half jump: {worst:.4}");
        assert!(worst < 0.05, "{worst}");
    }
}
