//! The time loop (Section 2.8, Fig. 2.6): geometry, solve, loads, recoil, wake roll-up; one
//! [`StepRecord`] per step handed to the sinks.

use crate::Vec2;
use crate::beam::{self, BeamLoads, PointLoad};
use crate::boundary_layer::body::{BodyLayer, Level, Sides};
use crate::boundary_layer::keller::NotConverged;
use crate::case::Case;
use crate::flow::kernel::Kernel;
use crate::flow::loads::{
    Forces, Friction, panel_forces, pressure_jump, side_velocities, suction_force, tangential_slip,
    wedge,
};
use crate::flow::panel2d::{BodyGeometry, FactoredInfluence, Panels, Strengths};
use crate::flow::wake::Wake;
use crate::kinematics::{BodySamples, Frame, Midline};
use crate::recoil::{self, RecoilError};
use crate::record::{Body, Loads, Recoil, Sink, StepRecord, messages};
use nalgebra::{DVector, Vector3};
use std::cell::RefCell;
use std::rc::Rc;
use std::sync::atomic::{AtomicBool, Ordering};

/// A run that stopped: a non-finite value, or a recoil that did not converge.
#[derive(Debug, thiserror::Error)]
pub enum Divergence {
    #[error("diverged at step {step} (t = {t}): {quantity} is not finite")]
    NotFinite {
        step: u64,
        t: f64,
        quantity: &'static str,
    },
    #[error("at step {step} (t = {t})")]
    BoundaryLayer {
        step: u64,
        t: f64,
        #[source]
        source: NotConverged,
    },
    #[error("at step {step} (t = {t})")]
    Recoil {
        step: u64,
        t: f64,
        #[source]
        source: RecoilError,
    },
}

/// Running sums of bound circulation at the previous steps, for d/dt in eq 2.47.
#[derive(Clone, Default)]
struct RunningSumHistory {
    previous: Vec<Vec<f64>>,
}

impl RunningSumHistory {
    /// d/dt of the running sums: from rest at the first step, first order at the second,
    /// second-order backward differences after (as eq 3.17).
    fn rate(&self, now: &[f64], dt: f64) -> Vec<f64> {
        let p = &self.previous;
        (0..now.len())
            .map(|j| match p.len() {
                0 => now[j] / dt,
                1 => (now[j] - p[0][j]) / dt,
                _ => (3.0 * now[j] - 4.0 * p[1][j] + p[0][j]) / (2.0 * dt),
            })
            .collect()
    }

    fn push(&mut self, now: Vec<f64>) {
        if self.previous.len() == 2 {
            self.previous.remove(0);
        }
        self.previous.push(now);
    }
}

/// Recoil parameters x = (R_X, R, Theta) at the last step and the last two increments. The
/// unknown of each step is the increment u = x_k - x_{k-1}: rates and accelerations (eqs
/// 3.17-3.18) are formed from increments, so they keep their precision when x itself is large.
#[derive(Clone, Default)]
struct RecoilHistory {
    last: Vector3<f64>,
    d1: Vector3<f64>,
    d2: Vector3<f64>,
    /// Magnitude of the hydrodynamic force at the last recoil step (residual scale).
    force_scale: Option<f64>,
}

impl RecoilHistory {
    /// The frame for the trial increment `u`: x = x_{k-1} + u, dx/dt = (3u - d1) / 2dt and
    /// d2x/dt2 = (u - d1) / dt^2, the second-order backward differences of eqs 3.17-3.18.
    fn frame(&self, speed: f64, u: Vector3<f64>, dt: f64) -> Frame {
        let x = self.last + u;
        let rate = (3.0 * u - self.d1) / (2.0 * dt);
        let accel = (u - self.d1) / (dt * dt);
        Frame {
            speed,
            r_x: x[0],
            r_x_dot: rate[0],
            r_x_ddot: accel[0],
            r: x[1],
            r_dot: rate[1],
            r_ddot: accel[1],
            theta: x[2],
            theta_dot: rate[2],
            theta_ddot: accel[2],
        }
    }

    /// The frame's position a fraction `back` of the step earlier (for the shed vortex).
    fn frame_before(&self, speed: f64, u: Vector3<f64>, back: f64) -> Frame {
        let x = self.last + (1.0 - back) * u;
        Frame {
            speed,
            r_x: x[0],
            r: x[1],
            theta: x[2],
            ..Default::default()
        }
    }

    /// First guess by quadratic extrapolation, x_k = 3x_{k-1} - 3x_{k-2} + x_{k-3} (eq 3.23),
    /// as the increment 2 d1 - d2.
    fn extrapolate(&self) -> Vector3<f64> {
        2.0 * self.d1 - self.d2
    }

    fn push(&mut self, u: Vector3<f64>) {
        self.d2 = self.d1;
        self.d1 = u;
        self.last += u;
    }
}

/// Everything one trial frame gives: the flow solution and the loads (Section 2.4).
struct Trial {
    frame: Frame,
    geom: BodyGeometry,
    strengths: Strengths,
    shed_at: Vec2,
    running_sums: Vec<f64>,
    dp: Vec<f64>,
    /// Outer velocity relative to the body on each side at the collocation points (2.71).
    side_velocity: Sides<Vec<f64>>,
    /// The boundary layer's next level and its skin friction, once the layer has started
    /// (shared: Jacobian trials reuse their base iterate's, and the next trial starts
    /// Newton from it).
    layer: Option<Rc<(Level, Friction)>>,
    forces: Forces,
    /// Body inertia: d/dt of X momentum, Z momentum and angular momentum about the frame
    /// origin (the sections' rotational inertia included).
    inertia: [f64; 3],
}

impl Trial {
    /// Hydrodynamic minus inertial: X-force, Z-force, moment (eqs 3.8, 3.10).
    fn residuals(&self) -> [f64; 3] {
        [
            self.forces.force.x - self.inertia[0],
            self.forces.force.y - self.inertia[1],
            self.forces.moment - self.inertia[2],
        ]
    }
}

/// What every trial frame of a step shares: the midline, the factored influence matrix and
/// the trailing edge (body frame) at the shedding time t - k dt.
struct StepContext {
    samples: BodySamples,
    influence: FactoredInfluence,
    t_shed: f64,
    shed_edge: crate::kinematics::PointMotion,
    /// The last trial's boundary-layer level: Newton's start for the next trial's.
    last_level: RefCell<Option<Rc<(Level, Friction)>>>,
}

/// A simulation in progress: the case, its discretisation and the flow state.
pub struct Simulation {
    pub case: Case,
    midline: Box<dyn Midline>,
    panels: Panels,
    sample_s: Vec<f64>,
    kernel: Kernel,
    pub dt: f64,
    pub steps: u64,
    step: u64,
    wake: Wake,
    bound_total: f64,
    history: RunningSumHistory,
    recoil: RecoilHistory,
    recoil_start: Option<f64>,
    /// Mass of each panel, m_b at its midpoint times its length.
    panel_mass: Vec<f64>,
    /// Depth l_Z = m_b of each panel's cross-section (eq 6.6).
    depth: Vec<f64>,
    layer: Option<BodyLayer>,
    layer_start: Option<f64>,
    /// Arc lengths of the collocation points, and of the boundary-layer stations on l (empty
    /// without a boundary layer).
    colloc_s: Vec<f64>,
    stations: Vec<f64>,
}

fn running_sum(gamma: &[f64]) -> Vec<f64> {
    gamma
        .iter()
        .scan(0.0, |acc, g| {
            *acc += g;
            Some(*acc)
        })
        .collect()
}

fn all_finite<'a>(v: impl IntoIterator<Item = &'a f64>) -> bool {
    v.into_iter().all(|x| x.is_finite())
}

impl Simulation {
    /// Sets up a validated case.
    pub fn new(case: &Case) -> Result<Self, crate::case::CaseError> {
        let (dt, steps) = case.timing()?;
        let panels = Panels::new(case.body.n, case.body.panelling, case.body.l);
        let depth: Vec<f64> = (0..panels.n())
            .map(|j| case.mass_per_length(panels.s_at(j, 0.5)))
            .collect();
        let panel_mass = (0..panels.n()).map(|j| depth[j] * panels.ds(j)).collect();
        Ok(Simulation {
            panel_mass,
            depth,
            layer: None,
            colloc_s: panels.s_colloc(),
            stations: case
                .boundary_layer
                .as_ref()
                .map_or_else(Vec::new, |cfg| cfg.grid().s),
            layer_start: case.boundary_layer_start(),
            midline: case.midline(),
            sample_s: panels.sample_points(),
            panels,
            kernel: case.kernel(),
            recoil_start: case.recoil_start(),
            case: case.clone(),
            dt,
            steps,
            step: 0,
            wake: Wake::default(),
            bound_total: 0.0,
            history: RunningSumHistory::default(),
            recoil: RecoilHistory::default(),
        })
    }

    /// Solves the flow for the body carried by `frame`: bound and shed strengths, pressure
    /// jump, suction, the boundary layer's next level and its friction (or `frozen`, another
    /// trial's), forces and the body's inertia. Changes no state.
    fn trial(
        &self,
        step: &StepContext,
        frame: Frame,
        shed_frame: Frame,
        frozen: Option<&Rc<(Level, Friction)>>,
    ) -> Result<Trial, NotConverged> {
        let (samples, influence) = (&step.samples, &step.influence);
        let t = samples.t;
        let geom = BodyGeometry::new(&samples.in_frame(&frame));
        let mut wake_vel = self.wake.velocities(&self.kernel, &geom.colloc);
        let (strengths, shed_at, running_sums, rate) = if self.case.is_steady() {
            let s = influence.solve_steady(&geom);
            (s, Vec2::zeros(), Vec::new(), vec![0.0; geom.n()])
        } else {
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
        let layer = match (&self.layer, &self.case.boundary_layer) {
            (Some(_), Some(_)) if frozen.is_some() => frozen.cloned(),
            (Some(layer), Some(_)) => {
                let edge = self.edge_at_stations(&side_velocity);
                let guess = step.last_level.borrow().clone();
                let level = layer.level(edge, self.dt, t, guess.as_deref().map(|g| &g.0))?;
                let friction = layer.friction(&level, &self.panels.s, &self.depth);
                let both = Rc::new((level, friction));
                step.last_level.replace(Some(both.clone()));
                Some(both)
            }
            _ => None,
        };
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
            self.case.suction_fraction(),
        );
        let origin = frame.origin(t);
        let friction = layer.as_deref().map(|(_, f)| f);
        let forces = Forces::integrate(&geom, &dp, suction, friction, origin);
        let inertia = self.inertia(&geom, origin);
        Ok(Trial {
            frame,
            geom,
            strengths,
            shed_at,
            running_sums,
            dp,
            side_velocity,
            layer,
            forces,
            inertia,
        })
    }

    fn edge_at_stations(&self, side_velocity: &Sides<Vec<f64>>) -> Sides<Vec<f64>> {
        BodyLayer::edge_at_stations(
            &self.stations,
            self.case.body.l,
            self.case.speed(),
            &self.colloc_s,
            side_velocity,
        )
    }

    /// Body inertia: integrals of m_b X'' and (X - X_0) ^ m_b X'' by the midpoint rule on the
    /// panels (eqs 3.8, 3.10), and the rate of change of the sections' own angular momentum,
    /// m_b (l_Z^2 / 12) times the panel's angular acceleration (6.33, 6.45; negative in the
    /// sense of [`wedge`]).
    fn inertia(&self, geom: &BodyGeometry, origin: Vec2) -> [f64; 3] {
        let mut out = [0.0; 3];
        for (j, (p, &dm)) in geom.midpoints.iter().zip(&self.panel_mass).enumerate() {
            out[0] += dm * p.acc.x;
            out[1] += dm * p.acc.y;
            out[2] += dm * wedge(p.pos - origin, p.acc) - self.section_spin(geom, j);
        }
        out
    }

    /// Rate of change of panel j's sections' angular momentum about their centres,
    /// anticlockwise: m_j (l_Z^2 / 12) d^2 phi / dt^2.
    fn section_spin(&self, geom: &BodyGeometry, j: usize) -> f64 {
        self.panel_mass[j] * self.depth[j].powi(2) / 12.0 * geom.panel_angular_acceleration(j)
    }

    /// Advances one step: solve at t = (step + 1) dt (with the recoil once t >= t_r), record,
    /// then move the wake.
    pub fn advance(&mut self) -> Result<StepRecord, Divergence> {
        self.step += 1;
        let t = self.step as f64 * self.dt;
        let (step, dt, speed) = (self.step, self.dt, self.case.speed());
        let samples = BodySamples::new(self.midline.as_ref(), self.sample_s.clone(), t);
        // Any frame gives the same influence matrix: factor it once for the step.
        let influence = FactoredInfluence::new(
            &BodyGeometry::new(&samples.in_frame(&Frame::swimming(speed))),
            &self.kernel,
        );
        let t_shed = t - self.case.wake.k * dt;
        let ctx = StepContext {
            samples,
            influence,
            t_shed,
            shed_edge: self.midline.h(self.case.body.l, t_shed),
            last_level: Default::default(),
        };
        let active = self.recoil_start.is_some_and(|t_r| t >= t_r - 1e-9 * dt);
        let (trial, iterations, evaluations) = if active {
            self.solve_recoil(&ctx)?
        } else {
            let (f, s) = self.frames(Vector3::zeros());
            let trial = self.trial(&ctx, f, s, None);
            (trial.map_err(|e| self.layer_error(e))?, 0, 0)
        };
        let not_finite = |quantity| Divergence::NotFinite { step, t, quantity };
        if !all_finite(&trial.strengths.bound) {
            return Err(not_finite("bound circulation"));
        }
        if !all_finite(&trial.dp) || !all_finite(trial.forces.force.iter()) {
            return Err(not_finite("pressure jump"));
        }

        if !self.case.is_steady() {
            self.wake.shed(trial.shed_at, trial.strengths.shed);
            self.history.push(trial.running_sums.clone());
        }
        let record = self.record(&trial, t, active, iterations, evaluations);
        self.advance_layer(&trial, t);
        if self.case.wake.rollup {
            self.wake.roll_up(
                &self.kernel,
                &trial.geom.vortices,
                &trial.strengths.bound,
                self.dt,
            );
        }
        let te = trial.geom.trailing_edge();
        if let Some(d) = self.case.wake.d_a {
            self.wake.amalgamate(te, d);
        }
        if let Some(d) = self.case.wake.d_t {
            self.wake.truncate(te, d);
        }
        if !all_finite(self.wake.pos.iter().flat_map(|p| p.iter())) {
            return Err(not_finite("wake vortex position"));
        }
        self.bound_total = trial.strengths.bound.iter().sum();
        Ok(record)
    }

    /// The trial frame for recoil increment `u`, and its position at t - k dt (where the
    /// vortex shed this step left the trailing edge).
    fn frames(&self, u: Vector3<f64>) -> (Frame, Frame) {
        let speed = self.case.speed();
        (
            self.recoil.frame(speed, u, self.dt),
            self.recoil.frame_before(speed, u, self.case.wake.k),
        )
    }

    fn layer_error(&self, source: NotConverged) -> Divergence {
        Divergence::BoundaryLayer {
            step: self.step,
            t: self.step as f64 * self.dt,
            source,
        }
    }

    /// Solves this step's recoil (Section 3.3; with `recoil.streamwise` the full recoil of
    /// Section 5.6) and returns the converged trial, the iterations and the residual
    /// evaluations.
    fn solve_recoil(&mut self, ctx: &StepContext) -> Result<(Trial, u64, u64), Divergence> {
        let (step, t) = (self.step, self.step as f64 * self.dt);
        // Unknowns: (R, Theta), with the full recoil also R_X (indices into x).
        let unknowns: &[usize] = if self.case.recoil.streamwise {
            &[0, 1, 2]
        } else {
            &[1, 2]
        };
        let opts = recoil::Options {
            tolerance: self.case.recoil.tolerance,
            ..Default::default()
        };
        let guess = self.recoil.extrapolate();
        // Residuals on the scale of the hydrodynamic force (the moment divided by the body
        // length): the last step's, or at the first recoil step the first guess's.
        let mut extra = 0;
        let force_scale = match self.recoil.force_scale {
            Some(f) => f,
            None => {
                let (f0, s0) = self.frames(guess);
                extra += 1;
                let first = self.trial(ctx, f0, s0, None);
                first
                    .map_err(|e| self.layer_error(e))?
                    .forces
                    .force
                    .norm()
                    .max(1e-12)
            }
        };
        let scale = Vector3::new(force_scale, force_scale, force_scale * self.case.body.l);
        let increment = |x: &DVector<f64>| {
            let mut u = Vector3::zeros();
            for (&i, &v) in unknowns.iter().zip(x.iter()) {
                u[i] = v;
            }
            u
        };
        // Every iterate is kept, so the converged one need not be solved again; a boundary
        // layer that fails in a trial ends the step with its own error. The Jacobian's
        // columns hold the boundary layer at their base iterate's level: the skin friction
        // barely moves with the recoil (the inertia and added mass, on dt^2, make the
        // Jacobian), and this halves the layer's solves.
        let mut trials: Vec<(Vector3<f64>, Trial)> = Vec::new();
        let mut failed: Option<NotConverged> = None;
        let mut residual = |x: &DVector<f64>, purpose: recoil::Purpose| {
            let u = increment(x);
            let (f, s) = self.frames(u);
            // A column's base point is the iterate nearest to it (a step h away).
            let frozen = match purpose {
                recoil::Purpose::Jacobian => trials
                    .iter()
                    .min_by(|a, b| (a.0 - u).norm().total_cmp(&(b.0 - u).norm()))
                    .and_then(|(_, t)| t.layer.as_ref()),
                recoil::Purpose::Iterate => None,
            };
            match self.trial(ctx, f, s, frozen) {
                Ok(trial) => {
                    let r = trial.residuals();
                    if purpose == recoil::Purpose::Iterate {
                        trials.push((u, trial));
                    }
                    DVector::from_iterator(
                        unknowns.len(),
                        unknowns.iter().map(|&i| r[i] / scale[i]),
                    )
                }
                Err(e) => {
                    failed.get_or_insert(e);
                    DVector::from_element(unknowns.len(), f64::NAN)
                }
            }
        };
        let x0 = DVector::from_iterator(unknowns.len(), unknowns.iter().map(|&i| guess[i]));
        // A fresh finite-difference Jacobian every step: carrying the last step's
        // Broyden-updated one cost more residuals (eel-recoil 8.4 against 6.1 a step,
        // saithe-2d 5.3 against 5.0).
        let solved = recoil::solve(&mut residual, x0, None, &opts);
        if let Some(e) = failed {
            return Err(self.layer_error(e));
        }
        let solved = solved.map_err(|source| Divergence::Recoil { step, t, source })?;
        let u = increment(&solved.x);
        let trial = trials
            .into_iter()
            .rev()
            .find(|(x, _)| *x == u)
            .map(|(_, trial)| trial)
            .expect("the solution was evaluated");
        self.recoil.force_scale = Some(trial.forces.force.norm().max(1e-12));
        self.recoil.push(u);
        Ok((
            trial,
            solved.iterations as u64,
            (solved.evaluations + extra) as u64,
        ))
    }

    /// Keeps the converged trial's boundary-layer level, or starts the layer (quasi-steady
    /// Blasius on this step's outer velocity) once t reaches its start time.
    fn advance_layer(&mut self, trial: &Trial, t: f64) {
        let Some(cfg) = &self.case.boundary_layer else {
            return;
        };
        match (&mut self.layer, &trial.layer) {
            (Some(layer), Some(both)) => layer.accept(both.0.clone()),
            (None, _) if self.layer_start.is_some_and(|t0| t >= t0 - 1e-9 * self.dt) => {
                let edge = self.edge_at_stations(&trial.side_velocity);
                self.layer = Some(BodyLayer::start(
                    cfg,
                    self.case.speed(),
                    self.case.body.l,
                    &edge,
                ));
            }
            _ => {}
        }
    }

    fn record(
        &self,
        trial: &Trial,
        t: f64,
        active: bool,
        iterations: u64,
        evaluations: u64,
    ) -> StepRecord {
        let step = self.step;
        let geom = &trial.geom;
        let forces = &trial.forces;
        let sc = self.colloc_s.clone();
        let xs = |v: &[Vec2]| v.iter().map(|p| p.x).collect::<Vec<_>>();
        let zs = |v: &[Vec2]| v.iter().map(|p| p.y).collect::<Vec<_>>();
        let q = 0.5 * self.case.speed().powi(2) * self.case.body.l;
        let [inertia_x, inertia_z, inertia_moment] = trial.inertia;
        let [residual_x, residual_z, residual_moment] = trial.residuals();
        let inviscid = forces.force - forces.drag;
        StepRecord {
            body: Body {
                step,
                t,
                s: self.panels.s.clone(),
                x: xs(&geom.nodes),
                z: zs(&geom.nodes),
                xc: xs(&geom.colloc),
                zc: zs(&geom.colloc),
                sc: sc.clone(),
                nx: xs(&geom.normal),
                nz: zs(&geom.normal),
                u: xs(&geom.colloc_vel),
                w: zs(&geom.colloc_vel),
            },
            wake: messages::Wake {
                step,
                t,
                x: xs(&self.wake.pos),
                z: zs(&self.wake.pos),
                gamma: self.wake.gamma.clone(),
                circulation: self.wake.circulation(),
            },
            loads: Loads {
                step,
                t,
                sc,
                dp: trial.dp.clone(),
                gamma: trial.strengths.bound.clone(),
                lift: inviscid.y,
                thrust: -inviscid.x,
                drag_x: forces.drag.x,
                drag_z: forces.drag.y,
                suction: forces.suction.norm(),
                moment: forces.moment,
                cl: inviscid.y / q,
                ct: -inviscid.x / q,
                inertia_x,
                inertia_z,
                inertia_moment,
            },
            recoil: Recoil {
                step,
                t,
                r_x: trial.frame.r_x,
                r_x_dot: trial.frame.r_x_dot,
                r_z: trial.frame.r,
                theta: trial.frame.theta,
                r_z_dot: trial.frame.r_dot,
                theta_dot: trial.frame.theta_dot,
                residual_x,
                residual_z,
                residual_moment,
                iterations,
                evaluations,
                active,
            },
            drag: self.drag_record(trial, t),
            beam: self
                .case
                .beam
                .as_ref()
                .map(|b| self.beam_record(trial, t, b.model)),
        }
    }

    /// The loads on the beam: exactly the panel forces, inertia, suction and couples the
    /// recoil conditions sum (so the tail values are minus the recoil residuals).
    fn beam_loads(&self, trial: &Trial) -> BeamLoads {
        let geom = &trial.geom;
        let friction = trial.layer.as_deref().map(|(_, f)| f);
        let forces = panel_forces(geom, &trial.dp, friction);
        let mut out = BeamLoads {
            nodes: geom.nodes.clone(),
            s: self.panels.s.clone(),
            nose: trial.forces.suction,
            ..Default::default()
        };
        for (j, &force) in forces.iter().enumerate() {
            let mid = geom.midpoints[j];
            out.loads.push(vec![
                PointLoad {
                    point: geom.vortices[j],
                    s: self.panels.s_at(j, 0.25),
                    force,
                },
                PointLoad {
                    point: mid.pos,
                    s: self.panels.s_at(j, 0.5),
                    force: -self.panel_mass[j] * mid.acc,
                },
            ]);
            // m_b dH_2/dt in the sense of `wedge` is minus the anticlockwise spin.
            let spin = -self.section_spin(geom, j);
            out.spin.push(spin);
            out.couples
                .push(friction.map_or(0.0, |f| f.couple[j]) - spin);
        }
        out
    }

    fn beam_record(&self, trial: &Trial, t: f64, model: beam::BeamModel) -> messages::Beam {
        let geom = &trial.geom;
        let sol = self.beam_loads(trial).solve(model, &geom.normal);
        let (angle, rate): (Vec<f64>, Vec<f64>) =
            (0..geom.n()).map(|j| geom.panel_angle(j)).unzip();
        let (kappa, kappa_dot) = beam::curvature(&angle, &rate, &geom.dl);
        let power: Vec<f64> = sol.m.iter().zip(&kappa_dot).map(|(m, k)| m * k).collect();
        let s = &self.panels.s;
        let power_total = (1..s.len())
            .map(|k| 0.5 * (power[k] + power[k - 1]) * (s[k] - s[k - 1]))
            .sum();
        let last = s.len() - 1;
        messages::Beam {
            step: self.step,
            t,
            model: serde_json::to_value(model)
                .ok()
                .and_then(|v| v.as_str().map(str::to_string))
                .unwrap_or_default(),
            s: s.clone(),
            tail_m: sol.m[last],
            tail_f: sol.f[last],
            tail_g: sol.g[last],
            m: sol.m,
            f: sol.f,
            g: sol.g,
            kappa,
            power,
            power_total,
        }
    }

    /// The /drag message of a trial whose forces included the boundary layer.
    fn drag_record(&self, trial: &Trial, t: f64) -> Option<messages::Drag> {
        let ((level, friction), layer) = (trial.layer.as_deref()?, self.layer.as_ref()?);
        let [upper, lower] = layer.drag_per_length(level);
        let [backflow_upper, backflow_lower] = level.backflow();
        Some(messages::Drag {
            step: self.step,
            t,
            s: layer.stations(),
            upper,
            lower,
            e_upper: level.wall_shear[0].clone(),
            e_lower: level.wall_shear[1].clone(),
            edge_upper: level.edge[0].clone(),
            edge_lower: level.edge[1].clone(),
            total: friction.drag.iter().sum(),
            cd: friction.drag.iter().sum::<f64>()
                / (0.5 * self.case.speed().powi(2) * self.case.body.l),
            backflow: backflow_upper.iter().chain(&backflow_lower).any(|&b| b),
            backflow_upper,
            backflow_lower,
        })
    }

    /// Runs all steps into the sinks. `on_step` sees every record (progress, summaries);
    /// `stop` ends the run early (Ctrl-C). Sinks are finished whatever happens.
    pub fn run(
        &mut self,
        sinks: &mut [Box<dyn Sink>],
        mut on_step: impl FnMut(&StepRecord),
        stop: &AtomicBool,
    ) -> anyhow::Result<RunOutcome> {
        let result = (|| {
            while self.step < self.steps {
                if stop.load(Ordering::Relaxed) {
                    return Ok(RunOutcome::Interrupted { steps: self.step });
                }
                let rec = self.advance()?;
                for s in sinks.iter_mut() {
                    s.record(&rec)?;
                }
                on_step(&rec);
            }
            Ok(RunOutcome::Completed { steps: self.step })
        })();
        for s in sinks.iter_mut() {
            s.finish()?;
        }
        result
    }
}

/// How a run ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RunOutcome {
    Completed { steps: u64 },
    Interrupted { steps: u64 },
}

/// Runs a case to the end and returns every step record (for tests and `validate`).
pub fn run_collect(case: &Case) -> anyhow::Result<Vec<StepRecord>> {
    let mut sim = Simulation::new(case)?;
    let mut out = Vec::with_capacity(sim.steps as usize);
    for _ in 0..sim.steps {
        out.push(sim.advance()?);
    }
    Ok(out)
}
