//! The 2D lumped-vortex panel method as a [`FlowModel`] (Sections 2.2-2.8): bound vortices at
//! the quarter chords, Kelvin's condition, the vortex shed a fraction k of the step back
//! (Section 2.7; here along the shed sheet, below), pressure jump (2.47), leading-edge
//! suction (2.74) and the free wake.
//!
//! Three changes to the thesis' scheme make the pressure thrust converge (issue 16; the
//! measurements are in its note): the boundary condition takes the midline's normal at the
//! collocation point ([`BodyGeometry::colloc_normal`]); each panel's unsteady load is
//! d/dt of the potential jump at its midpoint, S_j - Gamma_j / 4, acting there, and its
//! convective load acts at the vortex point along the midline's normal there; and the shed
//! vortex, solved for a fraction k of the step back along the sheet the step shed, is kept at
//! half the step, the centroid of that sheet. The sheet runs from the trailing edge to the
//! vortex shed the step before, which has rolled up with the flow ([`SheetEnd`]); the first
//! step, with no sheet yet, takes the trailing edge's path. On cosine panels the shed vortex
//! also stands [`COSINE_EDGE_OFFSET`] trailing panels nearer the edge in the solve, where the
//! discrete body's edge effectively is.

use super::kernel::Kernel;
use super::loads::{pressure_jump, side_velocities, suction_force, tangential_slip};
use super::panel2d::{FactoredInfluence, Panelling, Strengths};
use super::wake::Wake;
use super::{FlowModel, Impulse, LayerStrip, RateHistory, Trial, Truncated, WakeState, all_finite};
use crate::Vec2;
use crate::beam::PointLoad;
use crate::body::{Body, BodyGeometry, HydroLoads, quarter_turn};
use crate::case::Case;
use crate::kinematics::{BodySamples, Frame, PointMotion};
use crate::recoil::TrialFrame;
use serde::{Deserialize, Serialize};

/// The potential jump at each panel's midpoint: the running sum of Gamma to the panel
/// (the jump at its collocation point) less a quarter of its own vortex (eq 2.47's S_j,
/// moved to the midpoint so that Delta l_j dS/dt is the midpoint rule on the panel).
fn midpoint_potential_jump(gamma: &[f64]) -> Vec<f64> {
    gamma
        .iter()
        .scan(0.0, |acc, g| {
            *acc += g;
            Some(*acc - 0.25 * g)
        })
        .collect()
}

/// Where the shed vortex is kept, as a fraction of the step back along the sheet it lumps:
/// that sheet's centroid.
const KEPT: f64 = 0.5;

/// Where the sheet shed last step ends now: the vortex that lumps it, after the roll-up, and
/// that step's length. The material the edge shed then has left it along the flow, not along
/// the edge's path: with the recoil the tail meets its path at 0.19 rad rms on `saithe-2d`,
/// and the path's length per step is the edge's speed, not the flow's past it. Placing the
/// step's vortex on the straight line to this end keeps it on the sheet: on `pitch-heave` that
/// line meets the trailing edge's tangent (the Kutta condition's departure) within 0.016 rad
/// at T/dt = 160 and 0.007 at 640, where the path is 0.074 off (issue 16's note).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
struct SheetEnd {
    #[serde(with = "crate::serde_points::point")]
    at: Vec2,
    dt: f64,
}

impl SheetEnd {
    /// The point a fraction `f` of a step `dt` back along the sheet from the trailing edge
    /// `te`: the end stands this step plus [`KEPT`] of its own along it.
    fn back(&self, te: Vec2, dt: f64, f: f64) -> Vec2 {
        te + (f * dt / (dt + KEPT * self.dt)) * (self.at - te)
    }
}

/// On cosine panels the lumped-vortex body answers a vortex a distance d behind its trailing
/// edge as the continuous plate answers one at d + 0.117 Δl_TE (Δl_TE the trailing panel's
/// length; 0.113-0.121 for d from a quarter to 30 trailing panels, N 40 to 160): its edge
/// stands that far inside (issue 16's note). So the vortex shed each step stands that much
/// nearer the edge in the solve, and the body answers it as the continuous plate would: the
/// first step of an impulsive start then gives Gamma = pi U l alpha sqrt(d / (l + d)) to 1e-4
/// at N = 40 (1.8% without). Uniform panels have no fixed offset (0.09 to 0.003 Δl as d grows
/// from 0.1 to 12 Δl) and keep the vortex where k puts it.
const COSINE_EDGE_OFFSET: f64 = 0.117;

/// Wake options of the case (Section 2.7).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
struct WakeOptions {
    /// Fraction of the step back along the shed sheet where the shed vortex stands in the
    /// solve (it is kept at [`KEPT`]).
    k: f64,
    rollup: bool,
    d_a: Option<f64>,
    d_t: Option<f64>,
    /// How much nearer the trailing edge the shed vortex stands in the solve, in trailing
    /// panels ([`COSINE_EDGE_OFFSET`]; 0 for uniform panels and for checkpoints older than it).
    #[serde(default)]
    edge_offset: f64,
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
    /// What the truncation has dropped (issue 16).
    #[serde(default)]
    truncated: Truncated,
    /// The angular impulse the amalgamation has removed so far (issue 16).
    #[serde(default)]
    amalgamated: f64,
    history: RateHistory,
    /// The committed bound vortices (for the velocity induced in the field).
    #[serde(with = "crate::serde_points::points")]
    bound_at: Vec<Vec2>,
    bound: Vec<f64>,
    /// None before the first vortex is shed (and in checkpoints older than it).
    #[serde(default)]
    sheet_end: Option<SheetEnd>,
}

/// What every trial frame of a step shares: the midline, the factored influence matrix and
/// where the step's shed vortex goes.
pub struct PanelStep {
    samples: BodySamples,
    influence: FactoredInfluence,
    shedding: Shedding,
}

/// Where a step's shed vortex goes: on the sheet shed the step before, or, at the first step,
/// on the trailing edge's path, given by the edge (body frame) at the shedding time t - k dt
/// and where the vortex is kept, t - dt / 2.
enum Shedding {
    Sheet(SheetEnd),
    Path {
        t_shed: f64,
        shed_edge: PointMotion,
        t_kept: f64,
        kept_edge: PointMotion,
    },
}

/// The panel method's part of a trial.
#[derive(Clone, Debug)]
pub struct PanelTrial {
    strengths: Strengths,
    /// Where the shed vortex stood in the solve, and where it is kept.
    shed_at: Vec2,
    kept_at: Vec2,
    potential_jump: Vec<f64>,
}

impl PanelModel {
    /// The committed wake with the trial's shed vortex at `at` (where it stood in the solve,
    /// or where it is kept).
    fn wake_with_newest(&self, trial: &PanelTrial, at: Vec2) -> Wake {
        let mut w = self.wake.clone();
        if !self.steady {
            w.shed(at, trial.strengths.shed);
        }
        w
    }

    /// Where the shed vortex stands in the solve: `at`, the sheet's point k back, moved
    /// [`COSINE_EDGE_OFFSET`] trailing panels nearer the edge (at most half way).
    fn solve_position(&self, at: Vec2, geom: &BodyGeometry) -> Vec2 {
        let offset = self.wake_options.edge_offset;
        if offset == 0.0 {
            return at;
        }
        let n = geom.n();
        let (edge, r) = (geom.nodes[n], at - geom.nodes[n]);
        let scale = 1.0 - offset * geom.dl[n - 1] / r.norm();
        edge + r * scale.max(0.5)
    }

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
                edge_offset: match case.body.panelling {
                    Panelling::Cosine => COSINE_EDGE_OFFSET,
                    Panelling::Uniform => 0.0,
                },
            },
            wake: Wake::default(),
            bound_total: 0.0,
            truncated: Truncated::default(),
            amalgamated: 0.0,
            history: RateHistory::default(),
            bound_at: Vec::new(),
            bound: Vec::new(),
            sheet_end: None,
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
        let shedding = match self.sheet_end {
            Some(end) => Shedding::Sheet(end),
            None => {
                let t_shed = samples.t - self.wake_options.k * self.dt;
                let t_kept = samples.t - KEPT * self.dt;
                Shedding::Path {
                    t_shed,
                    shed_edge: body.midline.h(body.length, t_shed),
                    t_kept,
                    kept_edge: body.midline.h(body.length, t_kept),
                }
            }
        };
        PanelStep {
            samples,
            influence,
            shedding,
        }
    }

    /// Solves the flow for the body carried by `frame`: bound and shed strengths, pressure
    /// jump, suction and the outer velocity on both sides.
    fn trial(&self, body: &Body, step: &PanelStep, frame: &TrialFrame) -> Trial<PanelTrial> {
        let (samples, influence) = (&step.samples, &step.influence);
        let geom = BodyGeometry::in_frame(samples, &frame.now);
        let mut wake_vel = self.wake.velocities(&self.kernel, &geom.colloc);
        let (strengths, shed_at, kept_at, potential_jump, rate) = if self.steady {
            let s = influence.solve_steady(&geom);
            (
                s,
                Vec2::zeros(),
                Vec2::zeros(),
                Vec::new(),
                vec![0.0; geom.n()],
            )
        } else {
            let (k, te) = (self.wake_options.k, geom.trailing_edge());
            let (shed_at, kept_at) = match step.shedding {
                Shedding::Sheet(end) => (end.back(te, self.dt, k), end.back(te, self.dt, KEPT)),
                Shedding::Path {
                    t_shed,
                    shed_edge,
                    t_kept,
                    kept_edge,
                } => (
                    frame.before(k).apply(t_shed, shed_edge).pos,
                    frame.before(KEPT).apply(t_kept, kept_edge).pos,
                ),
            };
            let shed_at = self.solve_position(shed_at, &geom);
            let s =
                influence.solve_unsteady(&geom, &self.kernel, &wake_vel, shed_at, self.bound_total);
            for (v, &c) in wake_vel.iter_mut().zip(&geom.colloc) {
                *v += s.shed * self.kernel.unit_velocity(c, shed_at);
            }
            let jump = midpoint_potential_jump(&s.bound);
            let rate = self.history.rate(&jump, self.dt);
            (s, shed_at, kept_at, jump, rate)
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
        // Each panel's pressure force in two parts (eq 2.47): the convective Gamma_j slip_j at
        // the vortex point along the midline's normal there, and the unsteady Delta l_j dS/dt
        // at the panel's midpoint along the chord's normal.
        let segments = (0..geom.n())
            .map(|j| {
                let (a, b) = (geom.nodes[j], geom.nodes[j + 1]);
                vec![
                    PointLoad {
                        point: geom.vortices[j],
                        s: body.panels.s_at(j, 0.25),
                        force: slip[j] * strengths.bound[j] * geom.vortex_normal[j],
                    },
                    PointLoad {
                        point: 0.5 * (a + b),
                        s: body.panels.s_at(j, 0.5),
                        force: rate[j] * geom.dl[j] * geom.normal[j],
                    },
                ]
            })
            .collect();
        Trial {
            hydro: HydroLoads {
                segments,
                nose: suction,
            },
            geom,
            sc: body.colloc_s.clone(),
            layer_strips: LayerStrip::unit(side_velocity),
            dp,
            gamma: strengths.bound.clone(),
            model: PanelTrial {
                strengths,
                shed_at,
                kept_at,
                potential_jump,
            },
        }
    }

    fn not_finite(&self, trial: &Trial<PanelTrial>) -> Option<&'static str> {
        if !all_finite(&trial.gamma) {
            return Some("bound circulation");
        }
        (!all_finite(&trial.dp)).then_some("pressure jump")
    }

    fn set_step(&mut self, dt: f64) {
        self.dt = dt;
    }

    fn commit(&mut self, _step: &PanelStep, trial: &Trial<PanelTrial>) -> Result<(), &'static str> {
        let p = &trial.model;
        if !self.steady {
            self.wake.shed(p.kept_at, p.strengths.shed);
            self.history.push(p.potential_jump.clone(), self.dt);
        }
        let geom = &trial.geom;
        if self.wake_options.rollup {
            self.wake
                .roll_up(&self.kernel, &geom.vortices, &p.strengths.bound, self.dt);
        }
        if !self.steady {
            let end = self.wake.pos.last().expect("a vortex was just shed");
            self.sheet_end = Some(SheetEnd {
                at: *end,
                dt: self.dt,
            });
        }
        // Cut before merging: a vortex merged since the roll-up still has its parts' field in
        // the others' last velocities (`Wake::truncate`).
        let te = geom.trailing_edge();
        if let Some(d) = self.wake_options.d_t {
            let dropped = self.wake.truncate(&self.kernel, te, d);
            self.truncated.add(&dropped.pos, &dropped.gamma);
        }
        if let Some(d) = self.wake_options.d_a {
            self.amalgamated += self.wake.amalgamate(te, d);
        }
        if !all_finite(self.wake.pos.iter().flat_map(|p| p.iter())) {
            return Err("wake vortex position");
        }
        self.bound_total = p.strengths.bound.iter().sum();
        self.bound_at = geom.vortices.clone();
        self.bound = p.strengths.bound.clone();
        Ok(())
    }

    /// The wake as the step's solve saw it: the shed vortex where it stood, a fraction k of
    /// the step behind the trailing edge (the recorded flow meets the boundary condition).
    fn wake(&self, trial: &Trial<PanelTrial>) -> WakeState {
        let w = self.wake_with_newest(&trial.model, trial.model.shed_at);
        WakeState {
            pos: w.pos,
            gamma: w.gamma,
            truncated: self.truncated,
            amalgamated_angular: self.amalgamated,
            ..Default::default()
        }
    }

    /// Bound and free vorticity, the shed vortex where it is kept (so that the move from
    /// where it stood in the solve adds no impulse of its own). A held (frozen) wake's
    /// vortices do not move with the flow, so the force that holds them, the sum of
    /// Gamma_k J(u_k) (u_k the local velocity at wake vortex k, J the quarter turn), is not
    /// the body's: the impulse carries minus it and its moment as its `flux` (issue 16).
    fn impulse(&self, trial: &Trial<PanelTrial>) -> Impulse {
        let wake = self.wake_with_newest(&trial.model, trial.model.kept_at);
        let (bound, free) = (
            Impulse::of_vortices(&trial.geom.vortices, &trial.gamma),
            Impulse::of_vortices(&wake.pos, &wake.gamma),
        );
        let [gone_x, gone_z, gone_angular] = self.truncated.impulse;
        let mut impulse = Impulse {
            linear: bound.linear + free.linear + Vec2::new(gone_x, gone_z),
            angular: bound.angular + free.angular + gone_angular + self.amalgamated,
            ..Impulse::default()
        };
        if !self.wake_options.rollup {
            // Point vortices act on each other equal and opposite, along no line joining
            // them: the wake's force on itself and its moment vanish, and the body's on the
            // wake are minus the wake's on the bound vortices. So the wake's velocity at
            // the N bound vortices gives the holding force, not a wake-wake sum.
            let bound_at = &trial.geom.vortices;
            let u = wake.velocities(&self.kernel, bound_at);
            for ((y, u), &g) in bound_at.iter().zip(u).zip(&trial.gamma) {
                impulse.flux += g * quarter_turn(u);
                impulse.flux_moment -= g * y.dot(&u);
            }
        }
        impulse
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
