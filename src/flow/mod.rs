//! Hydrodynamic models of the body's flow behind one interface, [`FlowModel`], that the time
//! loop drives: the 2D lumped-vortex panel method with its free wake (Chapter 2,
//! [`panels::PanelModel`]) and Lighthill's large-amplitude elongated-body theory
//! ([`elongated_body::ElongatedBody`]). Recoil, boundary layer, beam and recordings only see
//! the trial's [`Trial`] (geometry, loads, outer velocity) and never which model runs.

pub mod elongated_body;
pub mod kernel;
pub mod kernel3d;
pub mod lattice3d;
pub mod loads;
pub mod panel2d;
pub mod panels;
pub mod treecode;
pub mod treecode3d;
pub mod wake;

use crate::body::{Body, BodyGeometry, HydroLoads, quarter_turn};
use crate::boundary_layer::body::Sides;
use crate::kinematics::BodySamples;
use crate::recoil::TrialFrame;
use crate::{Vec2, Vec3};
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

/// What a flow model gives for the body in one trial frame.
#[derive(Clone, Debug)]
pub struct Trial<X> {
    pub geom: BodyGeometry,
    /// The loads on each segment and the nose load, before skin friction.
    pub hydro: HydroLoads,
    /// Arc lengths of the model's distribution along the body (the panels' collocation
    /// points), where the strips' side velocities, `dp` and `gamma` are given.
    pub sc: Vec<f64>,
    /// The boundary layer's quasi-2D sections: one for a 2D model, one per strip of the
    /// lattice's half span.
    pub layer_strips: Vec<LayerStrip>,
    /// The recorded distribution along the body: the pressure jump dp (or its equivalent,
    /// the normal load per unit length) and the bound circulation (zero where the model has
    /// none).
    pub dp: Vec<f64>,
    pub gamma: Vec<f64>,
    /// The model's own part of the trial (what `commit` needs).
    pub model: X,
}

/// A quasi-2D section of the body for the boundary layer: the outer velocity relative to the
/// body on the upper (+normal) and lower side at the trial's `sc` (the layer's edge velocity,
/// 2.71), and the span the section stands for, by which its skin friction per unit span is
/// multiplied: 1 for a 2D model (loads per unit span), a lattice strip's width over both
/// halves of the body.
#[derive(Clone, Debug)]
pub struct LayerStrip {
    pub width: f64,
    pub side_velocity: Sides<Vec<f64>>,
}

impl LayerStrip {
    /// The one section of a 2D model.
    pub fn unit(side_velocity: Sides<Vec<f64>>) -> Vec<Self> {
        vec![LayerStrip {
            width: 1.0,
            side_velocity,
        }]
    }
}

/// The fluid impulse of a flow (rho = 1): linear, I = sum Gamma_k (-Z_k, X_k) over all point
/// vortices (the vorticity Gamma along +Y, x ^ omega), whose rate gives the force on the body,
/// F = -dI/dt; and angular, A = -(1/2) sum Gamma_k |X_k|^2 about the lab origin (moment
/// -dA/dt, Y-component). Kelvin's theorem (zero total circulation) makes I independent of the
/// origin. The elongated-body model's impulse is its added-mass momentum, and its force adds
/// the momentum flux through the plane at the tail (eq 1.7): F = -dI/dt + flux.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Impulse {
    pub linear: Vec2,
    pub angular: f64,
    /// Force and moment (about the lab origin) that enter the body with momentum convected
    /// out of the fluid's control volume, or (a vortex model's held wake) minus the force that
    /// holds the free vortices in place; zero for a free vortex wake.
    pub flux: Vec2,
    pub flux_moment: f64,
}

impl Impulse {
    /// The impulse of point vortices of strengths `gamma` at `at`.
    pub fn of_vortices(at: &[Vec2], gamma: &[f64]) -> Self {
        at.iter()
            .zip(gamma)
            .fold(Impulse::default(), |acc, (p, &g)| Impulse {
                linear: acc.linear + g * quarter_turn(*p),
                angular: acc.angular - 0.5 * g * p.norm_squared(),
                ..acc
            })
    }
}

/// Whether every number is finite (the models' divergence checks).
pub(crate) fn all_finite<'a>(v: impl IntoIterator<Item = &'a f64>) -> bool {
    v.into_iter().all(|x| x.is_finite())
}

/// The free vorticity of a model, as recorded in `/wake`: point vortices at `pos`; or a 3D
/// model's vortex-ring lattice, `pos` and `y` its nodes' X-Z and Y, `n_span` rings a row.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct WakeState {
    pub pos: Vec<Vec2>,
    pub gamma: Vec<f64>,
    pub y: Vec<f64>,
    pub n_span: usize,
    /// What the vortices truncated so far carried when they were dropped.
    pub truncated: Truncated,
    /// The angular impulse the amalgamation has removed so far: it keeps the circulation and
    /// the fluid impulse, not the angular impulse, which the moment check keeps counting.
    pub amalgamated_angular: f64,
}

/// The circulation and fluid impulse (I_X, I_Z, A as in [`Impulse`]) of the vortices a
/// truncated wake has dropped, as they were when dropped: the impulse check keeps counting
/// them, so that dropping them is no force on the body, and Kelvin's sum keeps their
/// circulation.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Truncated {
    pub circulation: f64,
    pub impulse: [f64; 3],
}

impl Truncated {
    /// Adds the vortices of `gamma` at `at`, dropped now.
    pub fn add(&mut self, at: &[Vec2], gamma: &[f64]) {
        let i = Impulse::of_vortices(at, gamma);
        self.circulation += gamma.iter().sum::<f64>();
        for (a, b) in self
            .impulse
            .iter_mut()
            .zip([i.linear.x, i.linear.y, i.angular])
        {
            *a += b;
        }
    }
}

impl WakeState {
    /// The free circulation: of every vortex; of a ring lattice, its centre strip's rings.
    pub fn circulation(&self) -> f64 {
        self.gamma.iter().step_by(self.n_span.max(1)).sum()
    }
}

/// A 3D model's body as recorded in `/body` and `/loads`: the half body's panel corners
/// ((N_X + 1) x (N_Y + 1)) and collocation points (N_X x N_Y) row-major with the chordwise
/// station outer, the rings' strengths and pressure jump at the collocation points.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Surface {
    pub n_span: usize,
    pub nodes: Vec<Vec3>,
    pub colloc: Vec<Vec3>,
    pub gamma: Vec<f64>,
    pub dp: Vec<f64>,
}

/// A hydrodynamic model of the flow about the body. Its whole state serialises (checkpoints);
/// a trial is pure (`&self`), so any number of recoil trials leave the model unchanged.
pub trait FlowModel: Serialize + DeserializeOwned {
    /// What every trial of a step shares (factored matrices, the sampled midline).
    type Step;
    /// The model's part of a trial.
    type Extra;

    /// Sets up the step at time `t` from the midline sampled at the body's points.
    fn prepare(&self, body: &Body, samples: BodySamples) -> Self::Step;

    /// The flow for the body carried by `frame`. Changes no state.
    fn trial(&self, body: &Body, step: &Self::Step, frame: &TrialFrame) -> Trial<Self::Extra>;

    /// The first non-finite quantity of a trial, by name, if any.
    fn not_finite(&self, trial: &Trial<Self::Extra>) -> Option<&'static str>;

    /// Sets the length of the steps to come (a run's step can change once, Table 4.3).
    fn set_step(&mut self, dt: f64);

    /// Accepts the step's trial: shed, roll up, amalgamate, truncate, keep histories; the
    /// name of a quantity that became non-finite, if one did.
    fn commit(&mut self, step: &Self::Step, trial: &Trial<Self::Extra>)
    -> Result<(), &'static str>;

    /// The free vorticity with the trial's shed vortex, as recorded in `/wake` (before the
    /// wake moves).
    fn wake(&self, trial: &Trial<Self::Extra>) -> WakeState;

    /// The fluid impulse of the trial's flow: bound and free vorticity (the vortex shed this
    /// step included), before the wake moves.
    fn impulse(&self, trial: &Trial<Self::Extra>) -> Impulse;

    /// Velocity induced at `points` by everything the model holds after `commit` (the body as
    /// in the committed trial, and the wake); None for a model that has no flow field away
    /// from the body.
    fn induced_velocity(&self, points: &[Vec2]) -> Option<Vec<Vec2>>;

    /// The body's lattice of a 3D model; None for a 2D one.
    fn surface(&self, _trial: &Trial<Self::Extra>) -> Option<Surface> {
        None
    }

    /// The span the force coefficients are taken on: 1 for the 2D models' loads per unit
    /// span, the whole span 2 l_Y for a 3D body.
    fn reference_span(&self) -> f64 {
        1.0
    }
}

/// A quantity along the body at the previous two steps, for its time derivative (the
/// running sums of bound circulation in eq 2.47; the added-mass momentum of 1.7).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct RateHistory {
    previous: Vec<Vec<f64>>,
    /// The step between the two previous values (absent: the step of the rate asked for).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    spacing: Option<f64>,
}

impl RateHistory {
    /// d/dt of the running sums `dt` after the last value: from rest at the first step, first
    /// order at the second, second-order backward differences after (as eq 3.17), on steps
    /// of any size ([`crate::clock::bdf2_rate`]).
    pub fn rate(&self, now: &[f64], dt: f64) -> Vec<f64> {
        let p = &self.previous;
        let h1 = self.spacing.unwrap_or(dt);
        (0..now.len())
            .map(|j| match p.len() {
                0 => now[j] / dt,
                1 => (now[j] - p[0][j]) / dt,
                _ if h1 == dt => (3.0 * now[j] - 4.0 * p[1][j] + p[0][j]) / (2.0 * dt),
                _ => crate::clock::bdf2_rate(now[j] - p[1][j], p[1][j] - p[0][j], dt, h1),
            })
            .collect()
    }

    /// Keeps `now`, `dt` after the last value.
    pub fn push(&mut self, now: Vec<f64>, dt: f64) {
        if self.previous.len() == 2 {
            self.previous.remove(0);
        }
        if !self.previous.is_empty() {
            self.spacing = Some(dt);
        }
        self.previous.push(now);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::flow::kernel::{CoreModel, Kernel};
    use crate::flow::wake::Wake;

    /// A counter-rotating pair (Gamma, -Gamma) a distance d apart carries the impulse Gamma d
    /// along its direction of travel, and keeps it while it moves itself (no force).
    #[test]
    fn vortex_pair_impulse_is_constant_and_points_along_its_travel() {
        let kernel = Kernel {
            model: CoreModel::Rankine,
            radius: 1e-9,
        };
        let (g, d) = (0.7, 0.3);
        let mut w = Wake::default();
        w.shed(Vec2::new(0.0, d / 2.0), g);
        w.shed(Vec2::new(0.0, -d / 2.0), -g);
        let v = w.velocities(&kernel, &w.pos);
        let i0 = Impulse::of_vortices(&w.pos, &w.gamma);
        // Travel speed Gamma / (2 pi d), and the impulse Gamma d in the same direction.
        assert!((v[0].norm() - g / (2.0 * std::f64::consts::PI * d)).abs() < 1e-12);
        assert!((i0.linear.norm() - g * d).abs() < 1e-15);
        assert!((i0.linear.normalize() - v[0].normalize()).norm() < 1e-12);
        for _ in 0..100 {
            w.roll_up(&kernel, &[], &[], 1e-2);
        }
        let i1 = Impulse::of_vortices(&w.pos, &w.gamma);
        assert!((i1.linear - i0.linear).norm() < 1e-13 * g * d);
        assert!((i1.angular - i0.angular).abs() < 1e-12);
    }
}
