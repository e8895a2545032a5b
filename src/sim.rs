//! The runner (Section 2.8, Fig. 2.6): the time loop that drives a [`FlowModel`] with the
//! recoil problem, the viscous coupling and the beam, checks every recorded number, hands
//! one [`StepRecord`] per step to the sinks on their schedules, and keeps checkpoints.

use crate::Vec2;
use crate::beam;
use crate::body::{Body, BodyLoads, Forces, HydroLoads};
use crate::boundary_layer::coupling::{LayerLevel, StepGuess, ViscousCoupling};
use crate::boundary_layer::keller::NotConverged;
use crate::case::{Case, CaseError, FlowKind};
use crate::clock::Clock;
use crate::flow::elongated_body::ElongatedBody;
use crate::flow::lattice3d::model::LatticeModel;
use crate::flow::panels::PanelModel;
use crate::flow::{FlowModel, Impulse, RateHistory, Surface, Trial};
use crate::free_swimming::{SwimLog, forward_velocity};
use crate::kinematics::Frame;
use crate::recoil::{RecoilError, RecoilProblem, Solved, StepFailure, TrialFrame};
use crate::record::Due;
use crate::record::topics::Encoding;
use crate::record::{Body as BodyMsg, Loads, Recoil, Schedule, Sink, StepRecord, messages};
use serde::{Deserialize, Serialize};
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{Receiver, RecvTimeoutError, Sender, sync_channel};
use std::time::Duration;

/// A run that stopped: a non-finite value, or a recoil that did not converge.
#[derive(Debug, thiserror::Error)]
pub enum Divergence {
    #[error("diverged at step {step} (t = {t}): {quantity} is not finite")]
    NotFinite { step: u64, t: f64, quantity: String },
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

/// One trial of a step: the flow model's answer, the boundary layer's level, the body's
/// loads with their totals, and the body's inertia.
struct BodyTrial<X> {
    frame: Frame,
    flow: Trial<X>,
    /// The boundary layer's next level and its skin friction, once the layer has started.
    layer: Option<LayerLevel>,
    loads: BodyLoads,
    forces: Forces,
    /// Body inertia: d/dt of X momentum, Z momentum and angular momentum about the frame
    /// origin (the sections' rotational inertia included).
    inertia: [f64; 3],
}

impl<X> BodyTrial<X> {
    /// Hydrodynamic minus inertial: X-force, Z-force, moment (eqs 3.8, 3.10).
    fn residuals(&self) -> [f64; 3] {
        [
            self.forces.force.x - self.inertia[0],
            self.forces.force.y - self.inertia[1],
            self.forces.moment - self.inertia[2],
        ]
    }
}

/// The state of a run between steps, all of it: what a checkpoint holds.
#[derive(Serialize, Deserialize)]
struct State<M> {
    step: u64,
    model: M,
    /// The fluid impulse (I_X, I_Z, A) at the last steps, for the momentum-check forces.
    impulses: RateHistory,
    recoil: RecoilProblem,
    viscous: ViscousCoupling,
    /// A free run's swimming history (`motion.free`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    swim: Option<SwimLog>,
}

/// A run of one flow model.
struct Runner<M> {
    body: Body,
    clock: Clock,
    speed: f64,
    recoil_start: Option<f64>,
    beam: Option<beam::BeamModel>,
    state: State<M>,
}

/// The steps of a run, whatever its flow model.
trait Stepper {
    fn advance(&mut self) -> Result<StepRecord, Divergence>;
    fn step(&self) -> u64;
    /// The whole state as JSON (exact: floats round-trip).
    fn save(&self) -> serde_json::Result<serde_json::Value>;
    fn restore(&mut self, state: serde_json::Value) -> serde_json::Result<()>;
    /// The flow model's state as JSON, to show that trials leave it unchanged.
    fn model_state(&self) -> serde_json::Result<String>;
    /// Evaluates a trial of the next step without recoil and returns its recorded loads,
    /// leaving every state unchanged (the trial purity check).
    fn trial_loads(&self) -> Result<Loads, Divergence>;
}

impl<M: FlowModel> Runner<M> {
    fn new(case: &Case, clock: Clock, model: M) -> Self {
        let dt = clock.step(1);
        let speed = case.speed();
        // A free run's frame stands still: the recoil's R_X is the whole streamwise motion,
        // from U0 (see `free_swimming`).
        let (frame_speed, start_speed) = case.free_start().map_or((speed, 0.0), |u0| (0.0, u0));
        let swim = case.free_start().and_then(|_| {
            let period = case.midline().period()?;
            Some(SwimLog::new(period, dt, case.body_mass()))
        });
        Runner {
            body: Body::new(case),
            clock,
            speed,
            recoil_start: case.recoil_start(),
            beam: case.beam.as_ref().map(|b| b.model),
            state: State {
                step: 0,
                model,
                impulses: RateHistory::default(),
                recoil: RecoilProblem::new(
                    frame_speed,
                    dt,
                    case.body.l,
                    case.recoil.streamwise,
                    case.recoil.tolerance,
                )
                .moving_at(start_speed),
                viscous: ViscousCoupling::new(
                    case.boundary_layer.clone(),
                    case.boundary_layer_start(),
                    speed,
                    case.body.l,
                    case.span(),
                    dt,
                ),
                swim,
            },
        }
    }

    fn t(&self) -> f64 {
        self.clock.t(self.state.step)
    }

    /// The body in `frame`: the model's flow, the boundary layer's next level and friction
    /// (or `base`'s, a Jacobian column's iterate), the loads, their totals and the inertia.
    /// Changes no state.
    fn trial(
        &self,
        step: &M::Step,
        guess: &StepGuess,
        frame: &TrialFrame,
        base: Option<&BodyTrial<M::Extra>>,
    ) -> Result<BodyTrial<M::Extra>, NotConverged> {
        let t = self.t();
        let flow = self.state.model.trial(&self.body, step, frame);
        let layer = self.state.viscous.trial(
            &flow.sc,
            &flow.layer_strips,
            t,
            base.and_then(|b| b.layer.as_ref()),
            guess,
            &self.body.panels.s,
            &self.body.depth,
        )?;
        let friction = layer.as_deref().map(|(_, f)| f.clone());
        let origin = frame.now.origin(t);
        let loads = BodyLoads::new(&flow.hydro, friction, &flow.geom);
        let forces = loads.forces(&flow.geom, origin);
        let inertia = self.body.inertia(&flow.geom, origin);
        Ok(BodyTrial {
            frame: frame.now,
            flow,
            layer,
            loads,
            forces,
            inertia,
        })
    }

    fn layer_error(&self, source: NotConverged) -> Divergence {
        Divergence::BoundaryLayer {
            step: self.state.step,
            t: self.t(),
            source,
        }
    }

    /// The converged trial of this step (with the recoil when `active`), its iterations and
    /// residual evaluations.
    fn solve(
        &mut self,
        step: &M::Step,
        active: bool,
    ) -> Result<Solved<BodyTrial<M::Extra>>, Divergence> {
        let t = self.t();
        let guess = StepGuess::default();
        if !active {
            let frame = self.state.recoil.held();
            let trial = self.trial(step, &guess, &frame, None);
            return Ok(Solved {
                trial: trial.map_err(|e| self.layer_error(e))?,
                iterations: 0,
                evaluations: 0,
            });
        }
        // The Jacobian's columns hold the boundary layer at their base iterate's level: the
        // skin friction barely moves with the recoil (the inertia and added mass, on dt^2,
        // make the Jacobian), and this halves the layer's solves.
        let mut recoil = std::mem::take(&mut self.state.recoil);
        let solved = recoil.solve(
            |frame, base| self.trial(step, &guess, frame, base),
            BodyTrial::residuals,
            |trial| trial.forces.force.norm(),
        );
        self.state.recoil = recoil;
        match solved {
            Ok(s) => Ok(s),
            Err(StepFailure::Trial(e)) => Err(self.layer_error(e)),
            Err(StepFailure::Solver(source)) => Err(Divergence::Recoil {
                step: self.state.step,
                t,
                source,
            }),
        }
    }

    fn record(
        &self,
        trial: &BodyTrial<M::Extra>,
        active: bool,
        iterations: u64,
        evaluations: u64,
    ) -> StepRecord {
        let (step, t) = (self.state.step, self.t());
        let geom = &trial.flow.geom;
        let forces = &trial.forces;
        let xs = |v: &[Vec2]| v.iter().map(|p| p.x).collect::<Vec<_>>();
        let zs = |v: &[Vec2]| v.iter().map(|p| p.y).collect::<Vec<_>>();
        let q = 0.5 * self.speed.powi(2) * self.body.length * self.state.model.reference_span();
        let [inertia_x, inertia_z, inertia_moment] = trial.inertia;
        let [residual_x, residual_z, residual_moment] = trial.residuals();
        let inviscid = forces.force - forces.drag;
        let wake = self.state.model.wake(&trial.flow);
        let impulse = self.state.model.impulse(&trial.flow);
        let dt = self.clock.step(step);
        let rate = self.state.impulses.rate(&impulse_vector(&impulse), dt);
        let force_impulse = impulse.flux - Vec2::new(rate[0], rate[1]);
        let origin = trial.frame.origin(t);
        let moment_impulse =
            impulse.flux_moment - rate[2] - crate::body::wedge(origin, force_impulse);
        let swimming = match self.state.swim {
            Some(_) => forward_velocity(&trial.frame),
            None => Vec2::new(-self.speed, 0.0),
        };
        let mut body = BodyMsg {
            step,
            t,
            s: self.body.panels.s.clone(),
            x: xs(&geom.nodes),
            z: zs(&geom.nodes),
            xc: xs(&geom.colloc),
            zc: zs(&geom.colloc),
            sc: self.body.colloc_s.clone(),
            nx: xs(&geom.colloc_normal),
            nz: zs(&geom.colloc_normal),
            u: xs(&geom.colloc_vel),
            w: zs(&geom.colloc_vel),
            ..Default::default()
        };
        let mut loads = Loads {
            step,
            t,
            sc: trial.flow.sc.clone(),
            dp: trial.flow.dp.clone(),
            gamma: trial.flow.gamma.clone(),
            lift: inviscid.y,
            thrust: -inviscid.x,
            drag_x: forces.drag.x,
            drag_z: forces.drag.y,
            suction: forces.suction.norm(),
            moment: forces.moment,
            drag_moment: forces.drag_moment,
            cl: inviscid.y / q,
            ct: -inviscid.x / q,
            inertia_x,
            inertia_z,
            inertia_moment,
            thrust_impulse: -force_impulse.x,
            lift_impulse: force_impulse.y,
            moment_impulse,
            power: trial.loads.power(&self.body, geom, swimming),
            ..Default::default()
        };
        if let Some(surface) = self.state.model.surface(&trial.flow) {
            record_surface(&surface, &trial.flow.hydro, &mut body, &mut loads);
        }
        StepRecord {
            body,
            wake: messages::Wake {
                step,
                t,
                x: xs(&wake.pos),
                z: zs(&wake.pos),
                circulation: wake.circulation(),
                y: wake.y,
                n_rows: wake.gamma.len().checked_div(wake.n_span).unwrap_or(0) as u64,
                n_span: wake.n_span as u64,
                truncated_circulation: wake.truncated.circulation,
                truncated_impulse_x: wake.truncated.impulse[0],
                truncated_impulse_z: wake.truncated.impulse[1],
                truncated_angular_impulse: wake.truncated.impulse[2],
                amalgamated_angular_impulse: wake.amalgamated_angular,
                gamma: wake.gamma,
            },
            loads,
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
            drag: self
                .state
                .viscous
                .drag_record(trial.layer.as_ref(), step, t),
            beam: self.beam.map(|m| self.beam_record(trial, m)),
            swim: None,
            impulse,
        }
    }

    fn beam_record(&self, trial: &BodyTrial<M::Extra>, model: beam::BeamModel) -> messages::Beam {
        let geom = &trial.flow.geom;
        let sol = trial
            .loads
            .beam_loads(&self.body, geom)
            .solve(model, &geom.normal);
        let (angle, rate): (Vec<f64>, Vec<f64>) =
            (0..geom.n()).map(|j| geom.panel_angle(j)).unzip();
        let (kappa, kappa_dot) = beam::curvature(&angle, &rate, &geom.dl);
        let power: Vec<f64> = sol.m.iter().zip(&kappa_dot).map(|(m, k)| m * k).collect();
        let s = &self.body.panels.s;
        let power_total = (1..s.len())
            .map(|k| 0.5 * (power[k] + power[k - 1]) * (s[k] - s[k - 1]))
            .sum();
        let last = s.len() - 1;
        messages::Beam {
            step: self.state.step,
            t: self.t(),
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
}

/// A 3D body's fields of `/body` and `/loads` (see [`BodyMsg`]): the lattice's nodes and
/// collocation points, each chordwise station's values at every span station, the force of
/// each chordwise strip (the model's, before skin friction) and the rings' strengths and
/// pressure jump.
fn record_surface(surface: &Surface, hydro: &HydroLoads, body: &mut BodyMsg, loads: &mut Loads) {
    let spread = |v: &[f64], k: usize| -> Vec<f64> {
        v.iter().flat_map(|&x| std::iter::repeat_n(x, k)).collect()
    };
    let n = surface.n_span;
    body.n_chord = body.xc.len() as u64;
    body.n_span = n as u64;
    body.s = spread(&body.s, n + 1);
    for v in [
        &mut body.sc,
        &mut body.nx,
        &mut body.nz,
        &mut body.u,
        &mut body.w,
    ] {
        *v = spread(v, n);
    }
    let (nodes, colloc) = (&surface.nodes, &surface.colloc);
    body.x = nodes.iter().map(|p| p.x).collect();
    body.y = nodes.iter().map(|p| p.y).collect();
    body.z = nodes.iter().map(|p| p.z).collect();
    body.xc = colloc.iter().map(|p| p.x).collect();
    body.yc = colloc.iter().map(|p| p.y).collect();
    body.zc = colloc.iter().map(|p| p.z).collect();
    let strip = |f: fn(&beam::PointLoad) -> f64| -> Vec<f64> {
        hydro
            .segments
            .iter()
            .map(|s| s.iter().map(f).sum())
            .collect()
    };
    loads.fx = strip(|p| p.force.x);
    loads.fz = strip(|p| p.force.y);
    loads.ring_gamma = surface.gamma.clone();
    loads.ring_dp = surface.dp.clone();
}

/// (I_X, I_Z, A): what the impulse history differentiates.
fn impulse_vector(i: &Impulse) -> Vec<f64> {
    vec![i.linear.x, i.linear.y, i.angular]
}

impl<M: FlowModel> Stepper for Runner<M> {
    /// Advances one step: solve at t = (step + 1) dt (with the recoil once t >= t_r), record,
    /// then commit the flow (the wake moves) and the boundary layer.
    fn advance(&mut self) -> Result<StepRecord, Divergence> {
        self.state.step += 1;
        let (step, t) = (self.state.step, self.t());
        let ctx = self.state.model.prepare(&self.body, self.body.samples(t));
        let active = self
            .recoil_start
            .is_some_and(|t_r| t >= t_r - 1e-9 * self.clock.dt);
        let Solved {
            trial,
            iterations,
            evaluations,
        } = self.solve(&ctx, active)?;
        let not_finite = |quantity: &str| Divergence::NotFinite {
            step,
            t,
            quantity: quantity.to_string(),
        };
        if let Some(q) = self.state.model.not_finite(&trial.flow) {
            return Err(not_finite(q));
        }
        if !trial.forces.force.iter().all(|f| f.is_finite()) {
            return Err(not_finite("pressure jump"));
        }
        let mut record = self.record(&trial, active, iterations, evaluations);
        record.swim = self.state.swim.as_mut().map(|log| log.observe(&record));
        self.state
            .impulses
            .push(impulse_vector(&record.impulse), self.clock.step(step));
        let flow = &trial.flow;
        self.state
            .viscous
            .advance(trial.layer.as_ref(), &flow.sc, &flow.layer_strips, t);
        self.state.model.commit(&ctx, flow).map_err(not_finite)?;
        let next = self.clock.step(step + 1);
        self.state.model.set_step(next);
        self.state.recoil.set_step(next);
        self.state.viscous.set_step(next);
        Ok(record)
    }

    fn step(&self) -> u64 {
        self.state.step
    }

    fn save(&self) -> serde_json::Result<serde_json::Value> {
        serde_json::to_value(&self.state)
    }

    fn restore(&mut self, state: serde_json::Value) -> serde_json::Result<()> {
        self.state = serde_json::from_value(state)?;
        Ok(())
    }

    fn model_state(&self) -> serde_json::Result<String> {
        serde_json::to_string(&self.state.model)
    }

    fn trial_loads(&self) -> Result<Loads, Divergence> {
        let t = self.clock.t(self.state.step + 1);
        let ctx = self.state.model.prepare(&self.body, self.body.samples(t));
        let guess = StepGuess::default();
        let trial = self
            .trial(&ctx, &guess, &self.state.recoil.held(), None)
            .map_err(|e| self.layer_error(e))?;
        Ok(self.record(&trial, false, 0, 0).loads)
    }
}

/// A simulation in progress: the case, its flow model and the run's state.
pub struct Simulation {
    pub case: Case,
    /// The run's time step (after the first stretch, if `clock` has one).
    pub dt: f64,
    pub clock: Clock,
    pub steps: u64,
    pub schedule: Schedule,
    runner: Box<dyn Stepper + Send>,
}

/// A checkpoint: the resolved case, the whole state after `step`, and the encoding of the
/// recording the run was writing (a resumed run writes the same unless told otherwise).
#[derive(Serialize, Deserialize)]
pub struct Checkpoint {
    pub program: String,
    pub version: String,
    pub case: String,
    pub step: u64,
    pub state: serde_json::Value,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub encoding: Option<Encoding>,
}

impl Simulation {
    /// Sets up a case, validating it first.
    pub fn new(case: &Case) -> Result<Self, CaseError> {
        case.validate()?;
        let (dt, steps) = case.timing()?;
        let clock = case.clock()?;
        let first = clock.step(1);
        let runner: Box<dyn Stepper + Send> = match case.flow.model {
            FlowKind::Panels => Box::new(Runner::new(case, clock, PanelModel::new(case, first))),
            FlowKind::ElongatedBody => {
                Box::new(Runner::new(case, clock, ElongatedBody::new(case, first)?))
            }
            FlowKind::Lattice => Box::new(Runner::new(
                case,
                clock,
                LatticeModel::from_case(case, first),
            )),
        };
        Ok(Simulation {
            case: case.clone(),
            dt,
            clock,
            steps,
            schedule: case.output.schedule(),
            runner,
        })
    }

    /// Steps taken so far.
    pub fn step(&self) -> u64 {
        self.runner.step()
    }

    /// Advances one step and returns its record; a record with a non-finite number in any
    /// field stops the run (exit 1) before anything is written.
    pub fn advance(&mut self) -> Result<StepRecord, Divergence> {
        stall_for_test(self.step() + 1);
        let mut rec = self.runner.advance()?;
        inject_test_fault(&mut rec);
        if let Some(field) = rec.first_non_finite() {
            return Err(Divergence::NotFinite {
                step: rec.step(),
                t: rec.t(),
                quantity: field,
            });
        }
        Ok(rec)
    }

    /// The whole state after the last step, of a run recording in `encoding`.
    pub fn checkpoint(&self, encoding: Option<Encoding>) -> anyhow::Result<Checkpoint> {
        Ok(Checkpoint {
            program: "undulate".into(),
            version: env!("CARGO_PKG_VERSION").into(),
            case: self.case.to_toml(),
            step: self.step(),
            state: self.runner.save()?,
            encoding,
        })
    }

    /// Writes a checkpoint atomically: a temporary file beside `path`, then a rename.
    pub fn write_checkpoint(
        &self,
        path: &std::path::Path,
        encoding: Option<Encoding>,
    ) -> anyhow::Result<()> {
        use anyhow::Context;
        let tmp = path.with_extension("checkpoint.tmp");
        let data = serde_json::to_vec(&self.checkpoint(encoding)?)?;
        std::fs::write(&tmp, data).with_context(|| format!("writing {}", tmp.display()))?;
        std::fs::rename(&tmp, path).with_context(|| format!("renaming to {}", path.display()))?;
        Ok(())
    }

    /// A simulation resumed from a checkpoint: the same case, the state after its step.
    pub fn resume(cp: &Checkpoint) -> anyhow::Result<Self> {
        let case =
            Case::parse(&cp.case, &[]).map_err(|e| anyhow::anyhow!("checkpoint case: {e}"))?;
        let mut sim = Simulation::new(&case).map_err(|e| anyhow::anyhow!("{e}"))?;
        sim.runner.restore(cp.state.clone())?;
        anyhow::ensure!(
            sim.step() == cp.step,
            "checkpoint step {} does not match its state ({})",
            cp.step,
            sim.step()
        );
        Ok(sim)
    }

    /// The flow model's whole state, serialised (equal strings: equal states).
    pub fn model_state(&self) -> String {
        self.runner.model_state().unwrap_or_default()
    }

    /// The loads of a trial of the next step (no recoil), changing no state.
    pub fn trial_loads(&self) -> Result<Loads, Divergence> {
        self.runner.trial_loads()
    }

    /// Runs the remaining steps into the sinks, each topic on its schedule. The solver runs
    /// on a thread of its own, one step ahead of the sinks; `on_step` sees every record as
    /// the sinks take it (progress, summaries). A checkpoint is written once the sinks hold
    /// its step. `stop` (Ctrl-C, SIGTERM, SIGHUP) ends the run within [`STOP_POLL`] even in
    /// the middle of a long step: every finished step is recorded, the step in progress is
    /// abandoned. Sinks are finished whatever happens.
    pub fn run(
        self,
        sinks: &mut [Box<dyn Sink>],
        mut on_step: impl FnMut(&StepRecord),
        checkpoints: Option<Checkpoints>,
        stop: &Arc<AtomicBool>,
    ) -> anyhow::Result<RunOutcome> {
        let (records, solver) = self.spawn_solver(checkpoints, stop.clone())?;
        let mut reached = None;
        let mut take = |m: FromSolver| -> anyhow::Result<()> {
            let (rec, due, wants_ack) = match m {
                FromSolver::Step(rec, due, ack) => (rec, due, ack),
                FromSolver::Failed(e) => return Err(e),
            };
            for s in sinks.iter_mut() {
                s.record(&rec, &due)?;
            }
            on_step(&rec);
            reached = Some(rec.step());
            if let Some(ack) = wants_ack {
                let _ = ack.send(());
            }
            Ok(())
        };
        let result = loop {
            if stop.load(Ordering::Relaxed) {
                // Nothing finished is lost: take what the solver has already sent.
                break records
                    .try_iter()
                    .try_for_each(&mut take)
                    .map(|_| Stopped::Interrupted);
            }
            match records.recv_timeout(STOP_POLL) {
                Ok(m) => {
                    if let Err(e) = take(m) {
                        break Err(e);
                    }
                }
                Err(RecvTimeoutError::Timeout) => {}
                Err(RecvTimeoutError::Disconnected) => break Ok(Stopped::SolverDone),
            }
        };
        // Every sink is closed, whatever another's failure: the first error is the run's.
        let closed: Vec<_> = sinks.iter_mut().map(|s| s.finish()).collect();
        closed.into_iter().collect::<anyhow::Result<()>>()?;
        let steps = reached.unwrap_or(solver.first_step);
        match result? {
            Stopped::Interrupted => Ok(RunOutcome::Interrupted { steps }),
            Stopped::SolverDone => {
                if let Err(panic) = solver.thread.join() {
                    std::panic::resume_unwind(panic);
                }
                Ok(if stop.load(Ordering::Relaxed) {
                    RunOutcome::Interrupted { steps }
                } else {
                    RunOutcome::Completed { steps }
                })
            }
        }
    }

    /// The solver's thread: steps until the end, a failure or `stop`, sending each record.
    fn spawn_solver(
        mut self,
        checkpoints: Option<Checkpoints>,
        stop: Arc<AtomicBool>,
    ) -> anyhow::Result<(Receiver<FromSolver>, Solver)> {
        // One step in flight and one waiting: memory stays flat, the sinks overlap the solver.
        let (send, records) = sync_channel(1);
        let first_step = self.step();
        let thread = std::thread::Builder::new()
            .name("solver".into())
            .spawn(move || {
                while self.step() < self.steps && !stop.load(Ordering::Relaxed) {
                    let rec = match self.advance() {
                        Ok(rec) => rec,
                        Err(e) => {
                            let _ = send.send(FromSolver::Failed(e.into()));
                            return;
                        }
                    };
                    let due = self.schedule.due(rec.step());
                    let checkpoint = checkpoints.as_ref().filter(|c| rec.step() % c.every == 0);
                    let (ack, held) = std::sync::mpsc::channel();
                    let wants_ack = checkpoint.is_some().then_some(ack);
                    if send
                        .send(FromSolver::Step(Box::new(rec), due, wants_ack))
                        .is_err()
                    {
                        return;
                    }
                    if let Some(c) = checkpoint {
                        // The checkpoint follows the recording: wait until the sinks hold it.
                        if held.recv().is_err() {
                            return;
                        }
                        if let Err(e) = self.write_checkpoint(&c.path, c.encoding) {
                            let _ = send.send(FromSolver::Failed(e));
                            return;
                        }
                    }
                }
            })?;
        Ok((records, Solver { thread, first_step }))
    }
}

/// How often a run looks at its stop flag while a step is being computed.
pub const STOP_POLL: Duration = Duration::from_millis(50);

/// Checkpoints of a run: every `every` steps, to `path` (replaced atomically), of a run
/// recording in `encoding`.
#[derive(Clone, Debug)]
pub struct Checkpoints {
    pub every: u64,
    pub path: PathBuf,
    pub encoding: Option<Encoding>,
}

/// What the solver's thread sends: a step (with a channel to say when the sinks hold it, if
/// a checkpoint waits for that), or why it stopped.
enum FromSolver {
    Step(Box<StepRecord>, Due, Option<Sender<()>>),
    Failed(anyhow::Error),
}

struct Solver {
    thread: std::thread::JoinHandle<()>,
    first_step: u64,
}

enum Stopped {
    Interrupted,
    SolverDone,
}

/// Test hook: `UNDULATE_TEST_NAN_AT_STEP=N` puts a NaN into `/loads.ct` at step N, to show
/// that a non-finite value stops the run and never reaches a recording.
fn inject_test_fault(rec: &mut StepRecord) {
    if let Ok(v) = std::env::var("UNDULATE_TEST_NAN_AT_STEP")
        && v.parse() == Ok(rec.step())
    {
        rec.loads.ct = f64::NAN;
    }
}

/// Test hook: `UNDULATE_TEST_STALL_AT_STEP=N` makes step N take ten minutes, a stand-in for
/// a huge step (`body.N = 20000` takes minutes a step), to show that a stop request does not
/// wait for it.
fn stall_for_test(step: u64) {
    if let Ok(v) = std::env::var("UNDULATE_TEST_STALL_AT_STEP")
        && v.parse() == Ok(step)
    {
        std::thread::sleep(Duration::from_secs(600));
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
    let mut out = Vec::new();
    for _ in 0..sim.steps {
        out.push(sim.advance()?);
    }
    Ok(out)
}
