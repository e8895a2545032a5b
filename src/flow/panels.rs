//! The 2D lumped-vortex panel method as a [`FlowModel`] (Sections 2.2-2.8): bound vortices at
//! the quarter chords, Kelvin's condition, the vortex shed a fraction k back along the
//! trailing-edge path, pressure jump (2.47), leading-edge suction (2.74) and the free wake.

use super::kernel::Kernel;
use super::loads::{pressure_jump, side_velocities, suction_force, tangential_slip};
use super::panel2d::{FactoredInfluence, Strengths};
use super::wake::Wake;
use super::{FlowModel, Impulse, RateHistory, Trial, WakeState, all_finite};
use crate::Vec2;
use crate::beam::PointLoad;
use crate::body::{Body, BodyGeometry, HydroLoads};
use crate::case::Case;
use crate::kinematics::{BodySamples, Frame, PointMotion};
use crate::recoil::TrialFrame;
use serde::{Deserialize, Serialize};

fn running_sum(gamma: &[f64]) -> Vec<f64> {
    gamma
        .iter()
        .scan(0.0, |acc, g| {
            *acc += g;
            Some(*acc)
        })
        .collect()
}

/// Wake options of the case (Section 2.7).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
struct WakeOptions {
    /// Fraction of the step back along the trailing-edge path where the vortex is shed.
    k: f64,
    rollup: bool,
    d_a: Option<f64>,
    d_t: Option<f64>,
}

/// The panel method and its state between steps: the free wake, the running-sum history and
/// the last step's bound circulation (Kelvin).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct PanelModel {
    kernel: Kernel,
    dt: f64,
    speed: f64,
    steady: bool,
    suction_fraction: f64,
    wake_options: WakeOptions,
    wake: Wake,
    bound_total: f64,
    history: RateHistory,
    /// The committed bound vortices (for the velocity induced in the field).
    #[serde(with = "crate::serde_points::points")]
    bound_at: Vec<Vec2>,
    bound: Vec<f64>,
}

/// What every trial frame of a step shares: the midline, the factored influence matrix and
/// the trailing edge (body frame) at the shedding time t - k dt.
pub struct PanelStep {
    samples: BodySamples,
    influence: FactoredInfluence,
    t_shed: f64,
    shed_edge: PointMotion,
}

/// The panel method's part of a trial.
#[derive(Clone, Debug)]
pub struct PanelTrial {
    strengths: Strengths,
    shed_at: Vec2,
    running_sums: Vec<f64>,
}

impl PanelModel {
    pub fn new(case: &Case, dt: f64) -> Self {
        PanelModel {
            kernel: case.kernel(),
            dt,
            speed: case.speed(),
            steady: case.is_steady(),
            suction_fraction: case.suction_fraction(),
            wake_options: WakeOptions {
                k: case.wake.k,
                rollup: case.wake.rollup,
                d_a: case.wake.d_a,
                d_t: case.wake.d_t,
            },
            wake: Wake::default(),
            bound_total: 0.0,
            history: RateHistory::default(),
            bound_at: Vec::new(),
            bound: Vec::new(),
        }
    }
}

impl FlowModel for PanelModel {
    type Step = PanelStep;
    type Extra = PanelTrial;

    fn prepare(&self, body: &Body, samples: BodySamples) -> PanelStep {
        // Any frame gives the same influence matrix: factor it once for the step.
        let influence = FactoredInfluence::new(
            &BodyGeometry::in_frame(&samples, &Frame::swimming(self.speed)),
            &self.kernel,
        );
        let t_shed = samples.t - self.wake_options.k * self.dt;
        PanelStep {
            shed_edge: body.midline.h(body.length, t_shed),
            samples,
            influence,
            t_shed,
        }
    }

    /// Solves the flow for the body carried by `frame`: bound and shed strengths, pressure
    /// jump, suction and the outer velocity on both sides.
    fn trial(&self, body: &Body, step: &PanelStep, frame: &TrialFrame) -> Trial<PanelTrial> {
        let (samples, influence) = (&step.samples, &step.influence);
        let geom = BodyGeometry::in_frame(samples, &frame.now);
        let mut wake_vel = self.wake.velocities(&self.kernel, &geom.colloc);
        let (strengths, shed_at, running_sums, rate) = if self.steady {
            let s = influence.solve_steady(&geom);
            (s, Vec2::zeros(), Vec::new(), vec![0.0; geom.n()])
        } else {
            let shed_frame = frame.before(self.wake_options.k);
            let shed_at = shed_frame.apply(step.t_shed, step.shed_edge).pos;
            let s =
                influence.solve_unsteady(&geom, &self.kernel, &wake_vel, shed_at, self.bound_total);
            for (v, &c) in wake_vel.iter_mut().zip(&geom.colloc) {
                *v += s.shed * self.kernel.unit_velocity(c, shed_at);
            }
            let sums = running_sum(&s.bound);
            let rate = self.history.rate(&sums, self.dt);
            (s, shed_at, sums, rate)
        };
        let slip = tangential_slip(&geom, &self.kernel, &strengths.bound, &wake_vel);
        let dp = pressure_jump(&geom, &slip, &strengths.bound, &rate);
        let side_velocity = side_velocities(&geom, &slip, &strengths.bound);
        // The wake's velocity at the suction point, the vortex shed this step included.
        let wake_at = |p: Vec2| {
            self.wake.velocities(&self.kernel, &[p])[0]
                + strengths.shed * self.kernel.unit_velocity(p, shed_at)
        };
        let suction = suction_force(
            &geom,
            &self.kernel,
            &strengths.bound,
            wake_at,
            self.suction_fraction,
        );
        // Each panel's pressure force dp_j Delta l_j n_j acts at its vortex point, its centre
        // of pressure (Section 2.2).
        let segments = (0..geom.n())
            .map(|j| PointLoad {
                point: geom.vortices[j],
                s: body.panels.s_at(j, 0.25),
                force: dp[j] * geom.dl[j] * geom.normal[j],
            })
            .collect();
        Trial {
            hydro: HydroLoads {
                segments,
                nose: suction,
            },
            geom,
            sc: body.colloc_s.clone(),
            side_velocity,
            dp,
            gamma: strengths.bound.clone(),
            model: PanelTrial {
                strengths,
                shed_at,
                running_sums,
            },
        }
    }

    fn not_finite(&self, trial: &Trial<PanelTrial>) -> Option<&'static str> {
        if !all_finite(&trial.gamma) {
            return Some("bound circulation");
        }
        (!all_finite(&trial.dp)).then_some("pressure jump")
    }

    fn commit(&mut self, _step: &PanelStep, trial: &Trial<PanelTrial>) -> Result<(), &'static str> {
        let p = &trial.model;
        if !self.steady {
            self.wake.shed(p.shed_at, p.strengths.shed);
            self.history.push(p.running_sums.clone());
        }
        let geom = &trial.geom;
        if self.wake_options.rollup {
            self.wake
                .roll_up(&self.kernel, &geom.vortices, &p.strengths.bound, self.dt);
        }
        let te = geom.trailing_edge();
        if let Some(d) = self.wake_options.d_a {
            self.wake.amalgamate(te, d);
        }
        if let Some(d) = self.wake_options.d_t {
            self.wake.truncate(te, d);
        }
        if !all_finite(self.wake.pos.iter().flat_map(|p| p.iter())) {
            return Err("wake vortex position");
        }
        self.bound_total = p.strengths.bound.iter().sum();
        self.bound_at = geom.vortices.clone();
        self.bound = p.strengths.bound.clone();
        Ok(())
    }

    fn wake(&self, trial: &Trial<PanelTrial>) -> WakeState {
        let mut w = WakeState {
            pos: self.wake.pos.clone(),
            gamma: self.wake.gamma.clone(),
            ..Default::default()
        };
        if !self.steady {
            w.pos.push(trial.model.shed_at);
            w.gamma.push(trial.model.strengths.shed);
        }
        w
    }

    fn impulse(&self, trial: &Trial<PanelTrial>) -> Impulse {
        let p = &trial.model;
        let parts = [
            Impulse::of_vortices(&trial.geom.vortices, &trial.gamma),
            Impulse::of_vortices(&self.wake.pos, &self.wake.gamma),
            Impulse::of_vortices(&[p.shed_at], &[p.strengths.shed]),
        ];
        parts.iter().fold(Impulse::default(), |acc, i| Impulse {
            linear: acc.linear + i.linear,
            angular: acc.angular + i.angular,
            ..acc
        })
    }

    fn induced_velocity(&self, points: &[Vec2]) -> Option<Vec<Vec2>> {
        let from_body = self.kernel.velocities(points, &self.bound_at, &self.bound);
        let from_wake = self.wake.velocities(&self.kernel, points);
        Some(
            from_body
                .iter()
                .zip(from_wake)
                .map(|(a, b)| a + b)
                .collect(),
        )
    }
}
