//! The panel method's loads: tangential slip, pressure jump (2.47), the outer velocity on
//! each side (2.71) and the leading-edge suction (2.74-2.75) (Sections 2.4 and 2.6).

use super::kernel::Kernel;
use crate::Vec2;
use crate::body::BodyGeometry;
use std::f64::consts::PI;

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
        .map(|j| (v_m[j] + wake_velocity[j] - geom.colloc_vel[j]).dot(&geom.colloc_tangent[j]))
        .collect()
}

/// Pressure jump dp = P(lower) - P(upper) of each panel (eq 2.47), from the tangential slip
/// and d/dt of the potential jump at the panel's midpoint.
pub fn pressure_jump(
    geom: &BodyGeometry,
    slip: &[f64],
    bound: &[f64],
    potential_jump_rate: &[f64],
) -> Vec<f64> {
    (0..geom.n())
        .map(|j| slip[j] * bound[j] / geom.dl[j] + potential_jump_rate[j])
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
    let c_s = leading_edge_singularity(bound[0], dl0, (v_m + v_w).dot(&tau), a);
    -PI * c_s * c_s * tau
}

/// The leading-edge singularity coefficient (eqs 2.75, 4.43),
/// C_s = sqrt(a Delta l_0) (Gamma_0 / (2 Delta l_0) + (V_m + V_w) . tau), from the leading
/// vortex's strength, the leading panel's length and the tangential velocity of everything
/// else at the point a Delta l_0 behind the edge.
pub fn leading_edge_singularity(gamma_0: f64, dl_0: f64, tangential: f64, a: f64) -> f64 {
    (gamma_0 / (2.0 * dl_0) + tangential) * (a * dl_0).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::body::BodyGeometry;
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
