//! Lighthill's large-amplitude elongated-body theory (Lighthill 1971; thesis eq 1.7) as a
//! [`FlowModel`]: each section carries fluid momentum m w n per unit length, m = pi rho d^2 / 4
//! its virtual mass (d the section depth) and w the body's velocity along the normal n.
//!
//! With tangent tau (nose to tail), normal n and the body's tangential velocity u = V . tau,
//! eq 1.7 in this program's conventions (s = 0 at the nose) is the force on the body
//!
//!   F = [m u w n - (1/2) m w^2 tau]_{s=l} - d/dt int_0^l m w n ds,
//!
//! whose small-amplitude mean thrust is Lighthill's (1960) eq 1.6. Its distribution along the
//! body is the local force f(s) = -d/dt (m w n) + d/ds (m u w n - (1/2) m w^2 tau): the
//! divergence integrates to the tail term (m(0) = 0 at a pointed nose, and a blunt nose's flux
//! is kept), is (d/dt + U d/ds)(m w) in the small-amplitude limit (eq 1.4), and its moment
//! equals that of the angular momentum balance. Segment j carries -d/dt(m w n Delta s)_j plus
//! the flux difference between its nodes, at its midpoint: the recoil and the beam read these.
//! The wake's vorticity is not modelled (as in the theory), so there is no flow field away
//! from the body.

use super::{FlowModel, Impulse, LayerStrip, RateHistory, Trial, WakeState};
use crate::Vec2;
use crate::beam::PointLoad;
use crate::body::wedge;
use crate::body::{Body, BodyGeometry, HydroLoads, quarter_turn};
use crate::case::{Case, CaseError};
use crate::kinematics::BodySamples;
use crate::recoil::TrialFrame;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Step of the centred difference for the midline's tangent, on the body length.
const TANGENT_STEP: f64 = 1e-5;

/// The elongated-body model: virtual mass along the body and the momentum history.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ElongatedBody {
    dt: f64,
    /// Virtual mass per unit length at the nodes and at the segment midpoints.
    m_nodes: Vec<f64>,
    m_mid: Vec<f64>,
    /// Fluid momentum m w n Delta s of each segment at the last steps (x, z interleaved).
    history: RateHistory,
}

/// What the trials of a step share: the midline and its tangent at the nodes (body frame).
pub struct EbtStep {
    samples: BodySamples,
    tangent: Vec<Vec2>,
}

/// The momentum of each segment in a trial (x, z interleaved).
#[derive(Clone, Debug)]
pub struct EbtTrial {
    momentum: Vec<f64>,
    /// The momentum flux at the tail minus that at the nose, and its moment (lab origin).
    flux: Vec2,
    flux_moment: f64,
}

/// Virtual mass per unit length of a section of depth d (rho = 1): pi d^2 / 4.
pub fn virtual_mass(depth: f64) -> f64 {
    PI * depth * depth / 4.0
}

impl ElongatedBody {
    pub fn new(case: &Case, dt: f64) -> Result<Self, CaseError> {
        let panels =
            crate::flow::panel2d::Panels::new(case.body.n, case.body.panelling, case.body.l);
        let depth = |s: f64| case.flow.depth_at(s);
        let m_nodes = panels
            .s
            .iter()
            .map(|&s| depth(s).map(virtual_mass))
            .collect::<Result<_, _>>()?;
        let m_mid = (0..panels.n())
            .map(|j| depth(panels.s_at(j, 0.5)).map(virtual_mass))
            .collect::<Result<_, _>>()?;
        Ok(ElongatedBody {
            dt,
            m_nodes,
            m_mid,
            history: RateHistory::default(),
        })
    }
}

/// Body-frame unit tangent d h / d s at each node, by centred differences (one-sided,
/// second order, at the ends).
fn node_tangents(body: &Body, t: f64) -> Vec<Vec2> {
    let (l, e) = (body.length, TANGENT_STEP * body.length);
    let s = &body.panels.s;
    let mut at = Vec::with_capacity(3 * s.len());
    for &si in s {
        let base = si.clamp(e, l - e);
        at.extend([base - e, base, base + e]);
    }
    let h = body.midline.sample(&at, t);
    s.iter()
        .enumerate()
        .map(|(i, &si)| {
            let [a, b, c] = [h[3 * i].pos, h[3 * i + 1].pos, h[3 * i + 2].pos];
            let d = if si < e {
                (-3.0 * a + 4.0 * b - c) / (2.0 * e)
            } else if si > l - e {
                (a - 4.0 * b + 3.0 * c) / (2.0 * e)
            } else {
                (c - a) / (2.0 * e)
            };
            d.normalize()
        })
        .collect()
}

fn rotate(theta: f64, v: Vec2) -> Vec2 {
    let (s, c) = theta.sin_cos();
    Vec2::new(c * v.x - s * v.y, s * v.x + c * v.y)
}

impl FlowModel for ElongatedBody {
    type Step = EbtStep;
    type Extra = EbtTrial;

    fn prepare(&self, body: &Body, samples: BodySamples) -> EbtStep {
        EbtStep {
            tangent: node_tangents(body, samples.t),
            samples,
        }
    }

    fn trial(&self, body: &Body, step: &EbtStep, frame: &TrialFrame) -> Trial<EbtTrial> {
        let geom = BodyGeometry::in_frame(&step.samples, &frame.now);
        let n = geom.n();
        // The momentum flux m u w n - (1/2) m w^2 tau at each node (eq 1.7's tail term).
        let flux: Vec<Vec2> = (0..=n)
            .map(|i| {
                let tau = rotate(frame.now.theta, step.tangent[i]);
                let normal = quarter_turn(tau);
                let v = geom.node_motion[i].vel;
                let (u, w) = (v.dot(&tau), v.dot(&normal));
                let m = self.m_nodes[i];
                m * u * w * normal - 0.5 * m * w * w * tau
            })
            .collect();
        let momentum: Vec<f64> = (0..n)
            .flat_map(|j| {
                let w = geom.midpoints[j].vel.dot(&geom.normal[j]);
                let p = self.m_mid[j] * w * body.panels.ds(j) * geom.normal[j];
                [p.x, p.y]
            })
            .collect();
        let rate = self.history.rate(&momentum, self.dt);
        let segments: Vec<PointLoad> = (0..n)
            .map(|j| PointLoad {
                point: geom.midpoints[j].pos,
                s: body.panels.s_at(j, 0.5),
                force: -Vec2::new(rate[2 * j], rate[2 * j + 1]) + (flux[j + 1] - flux[j]),
            })
            .collect();
        let sc: Vec<f64> = (0..n).map(|j| body.panels.s_at(j, 0.5)).collect();
        // The outer flow slides along the body at minus its tangential velocity, alike on
        // both sides (no circulation).
        let slide: Vec<f64> = (0..n)
            .map(|j| -geom.midpoints[j].vel.dot(&geom.tangent[j]))
            .collect();
        let dp = (0..n)
            .map(|j| segments[j].force.dot(&geom.normal[j]) / geom.dl[j])
            .collect();
        let flux_moment = wedge(geom.nodes[n], flux[n]) - wedge(geom.nodes[0], flux[0]);
        Trial {
            hydro: HydroLoads {
                segments: segments.into_iter().map(|p| vec![p]).collect(),
                nose: Vec2::zeros(),
            },
            sc,
            layer_strips: LayerStrip::unit([slide.clone(), slide]),
            dp,
            gamma: vec![0.0; n],
            geom,
            model: EbtTrial {
                momentum,
                flux: flux[n] - flux[0],
                flux_moment,
            },
        }
    }

    fn not_finite(&self, trial: &Trial<EbtTrial>) -> Option<&'static str> {
        let finite = trial.model.momentum.iter().all(|p| p.is_finite())
            && trial.dp.iter().all(|p| p.is_finite());
        (!finite).then_some("added-mass momentum")
    }

    fn set_step(&mut self, dt: f64) {
        self.dt = dt;
    }

    fn commit(&mut self, _step: &EbtStep, trial: &Trial<EbtTrial>) -> Result<(), &'static str> {
        self.history.push(trial.model.momentum.clone(), self.dt);
        Ok(())
    }

    fn wake(&self, _trial: &Trial<EbtTrial>) -> WakeState {
        WakeState::default()
    }

    /// The added-mass momentum sum m w n Delta s and its moment about the lab origin, with
    /// the momentum flux at the ends (eq 1.7).
    fn impulse(&self, trial: &Trial<EbtTrial>) -> Impulse {
        let p = &trial.model.momentum;
        let start = Impulse {
            flux: trial.model.flux,
            flux_moment: trial.model.flux_moment,
            ..Impulse::default()
        };
        (0..trial.geom.n()).fold(start, |acc, j| {
            let pj = Vec2::new(p[2 * j], p[2 * j + 1]);
            Impulse {
                linear: acc.linear + pj,
                angular: acc.angular + wedge(trial.geom.midpoints[j].pos, pj),
                ..acc
            }
        })
    }

    fn induced_velocity(&self, _points: &[Vec2]) -> Option<Vec<Vec2>> {
        None
    }
}
