//! The time loop (Section 2.8, Fig. 2.6): geometry, solve, loads, wake roll-up; one
//! [`StepRecord`] per step handed to the sinks.

use crate::case::Case;
use crate::flow::kernel::Kernel;
use crate::flow::loads::{Forces, pressure_jump, suction_force, wedge};
use crate::flow::panel2d::{BodyGeometry, Panels, solve_steady, solve_unsteady};
use crate::flow::wake::Wake;
use crate::kinematics::{Frame, Midline, Pose};
use crate::record::{Body, Loads, Sink, StepRecord, messages};
use std::sync::atomic::{AtomicBool, Ordering};

/// A run that stopped on a non-finite value.
#[derive(Debug, thiserror::Error)]
#[error("diverged at step {step} (t = {t}): {quantity} is not finite")]
pub struct Divergence {
    pub step: u64,
    pub t: f64,
    pub quantity: &'static str,
}

/// Running sums of bound circulation at the previous steps, for d/dt in eq 2.47.
#[derive(Default)]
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

/// A simulation in progress: the case, its discretisation and the flow state.
pub struct Simulation {
    pub case: Case,
    midline: Box<dyn Midline>,
    panels: Panels,
    kernel: Kernel,
    pub dt: f64,
    pub steps: u64,
    step: u64,
    wake: Wake,
    bound_total: f64,
    history: RunningSumHistory,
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
        Ok(Simulation {
            midline: case.midline(),
            panels: Panels::new(case.body.n, case.body.panelling, case.body.l),
            kernel: case.kernel(),
            case: case.clone(),
            dt,
            steps,
            step: 0,
            wake: Wake::default(),
            bound_total: 0.0,
            history: RunningSumHistory::default(),
        })
    }

    fn frame(&self) -> Frame {
        Frame::swimming(self.case.speed())
    }

    /// Advances one step: solve at t = (step + 1) dt, record, then move the wake.
    pub fn advance(&mut self) -> Result<StepRecord, Divergence> {
        self.step += 1;
        let t = self.step as f64 * self.dt;
        let diverged = |quantity| Divergence {
            step: self.step,
            t,
            quantity,
        };
        let pose = Pose {
            midline: self.midline.as_ref(),
            frame: self.frame(),
        };
        let geom = BodyGeometry::at(&self.panels, &pose, t);
        let l = self.case.body.l;

        let mut wake_vel = self.wake.velocities(&self.kernel, &geom.colloc);
        let (bound, rate) = if self.case.is_steady() {
            let s = solve_steady(&geom, &self.kernel);
            (s.bound, vec![0.0; geom.n()])
        } else {
            let shed_at = pose.point(l, t - self.case.wake.k * self.dt).pos;
            let s = solve_unsteady(&geom, &self.kernel, &wake_vel, shed_at, self.bound_total);
            self.wake.shed(shed_at, s.shed);
            for (v, &c) in wake_vel.iter_mut().zip(&geom.colloc) {
                *v += s.shed * self.kernel.unit_velocity(c, shed_at);
            }
            let sums = running_sum(&s.bound);
            let rate = self.history.rate(&sums, self.dt);
            self.history.push(sums);
            (s.bound, rate)
        };
        if !all_finite(&bound) {
            return Err(diverged("bound circulation"));
        }
        let dp = pressure_jump(&geom, &self.kernel, &bound, &wake_vel, &rate);
        let suction = suction_force(
            &geom,
            &self.kernel,
            &bound,
            &self.wake,
            self.case.suction_fraction(),
        );
        let origin = pose.frame.origin(t);
        let forces = Forces::integrate(&geom, &dp, suction, origin);
        if !all_finite(&dp) || !all_finite(forces.force.iter()) || !forces.moment.is_finite() {
            return Err(diverged("pressure jump"));
        }
        let record = self.record(&pose, &geom, t, bound.clone(), dp, &forces);

        if self.case.wake.rollup {
            self.wake
                .roll_up(&self.kernel, &geom.vortices, &bound, self.dt);
        }
        let te = geom.trailing_edge();
        if let Some(d) = self.case.wake.d_a {
            self.wake.amalgamate(te, d);
        }
        if let Some(d) = self.case.wake.d_t {
            self.wake.truncate(te, d);
        }
        if !all_finite(self.wake.pos.iter().flat_map(|p| p.iter())) {
            return Err(diverged("wake vortex position"));
        }
        self.bound_total = bound.iter().sum();
        Ok(record)
    }

    /// Body inertia: integrals of m_b X'' and (X - X_0) ^ m_b X'' by the midpoint rule on the
    /// panels, uniform m_b = M_b / l (eqs 3.8, 3.10).
    fn inertia(&self, pose: &Pose, t: f64) -> (f64, f64, f64) {
        let m_b = self.case.body.mass / self.case.body.l;
        if m_b == 0.0 {
            return (0.0, 0.0, 0.0);
        }
        let origin = pose.frame.origin(t);
        (0..self.panels.n()).fold((0.0, 0.0, 0.0), |(fx, fz, m), j| {
            let p = pose.point(self.panels.s_at(j, 0.5), t);
            let dm = m_b * self.panels.ds(j);
            (
                fx + dm * p.acc.x,
                fz + dm * p.acc.y,
                m + dm * wedge(p.pos - origin, p.acc),
            )
        })
    }

    fn record(
        &self,
        pose: &Pose,
        geom: &BodyGeometry,
        t: f64,
        gamma: Vec<f64>,
        dp: Vec<f64>,
        forces: &Forces,
    ) -> StepRecord {
        let step = self.step;
        let sc = self.panels.s_colloc();
        let xs = |v: &[crate::Vec2]| v.iter().map(|p| p.x).collect::<Vec<_>>();
        let zs = |v: &[crate::Vec2]| v.iter().map(|p| p.y).collect::<Vec<_>>();
        let q = 0.5 * self.case.speed().powi(2) * self.case.body.l;
        let (inertia_x, inertia_z, inertia_moment) = self.inertia(pose, t);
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
                dp,
                gamma,
                lift: forces.lift(),
                thrust: forces.thrust(),
                suction: forces.suction.norm(),
                moment: forces.moment,
                cl: forces.lift() / q,
                ct: forces.thrust() / q,
                inertia_x,
                inertia_z,
                inertia_moment,
            },
        }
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
