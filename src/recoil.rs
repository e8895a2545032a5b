//! The recoil solver (Section 3.3, eqs 3.19-3.23): finds the recoil parameters that make a
//! residual vanish. It knows nothing of panels, 2D or 3D: it is handed a residual function
//! of N unknowns (R_Z and Theta; with the full recoil also R_X).
//!
//! Newton's method with a finite-difference Jacobian, Broyden updates between Jacobians, a
//! backtracking line search on |F|^2, and a fresh finite-difference Jacobian (full Newton)
//! whenever Broyden's direction fails to descend.

use crate::clock::{backward_accel, bdf2_rate};
use crate::kinematics::Frame;
use nalgebra::{DMatrix, DVector, Vector3};
use serde::{Deserialize, Serialize};

/// What a residual evaluation is for: an iterate, or a column of the finite-difference
/// Jacobian, where a model may hold its slow and weakly coupled parts fixed at the last
/// iterate's values (the Jacobian only steers; convergence is judged on iterates alone).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Purpose {
    Iterate,
    Jacobian,
}

/// Stopping rules.
#[derive(Clone, Copy, Debug)]
pub struct Options {
    /// Converged when every residual component is at most this.
    pub tolerance: f64,
    pub max_iterations: usize,
    /// Step of the forward-difference Jacobian.
    pub fd_step: f64,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            tolerance: 1e-12,
            max_iterations: 40,
            fd_step: 1e-7,
        }
    }
}

/// A converged solution.
#[derive(Clone, Debug)]
pub struct Solution {
    pub x: DVector<f64>,
    pub residual: DVector<f64>,
    pub iterations: usize,
    /// Residual evaluations, finite differences included.
    pub evaluations: usize,
    /// The last Jacobian (a good first guess for the next time step).
    pub jacobian: DMatrix<f64>,
}

#[derive(Debug, thiserror::Error)]
pub enum RecoilError {
    #[error("recoil did not converge in {iterations} iterations (residual {residual:.3e})")]
    NotConverged { iterations: usize, residual: f64 },
    #[error(
        "recoil stalled after {iterations} iterations at residual {residual:.3e}: no Newton step reduces it"
    )]
    NoDescent { iterations: usize, residual: f64 },
    #[error("recoil Jacobian is singular")]
    SingularJacobian,
}

struct Counted<F> {
    f: F,
    evaluations: usize,
}

impl<F> Counted<F> {
    fn call(&mut self, x: &DVector<f64>, purpose: Purpose) -> DVector<f64>
    where
        F: FnMut(&DVector<f64>, Purpose) -> DVector<f64>,
    {
        self.evaluations += 1;
        (self.f)(x, purpose)
    }
}

fn fd_jacobian<F>(f: &mut Counted<F>, x: &DVector<f64>, fx: &DVector<f64>, h: f64) -> DMatrix<f64>
where
    F: FnMut(&DVector<f64>, Purpose) -> DVector<f64>,
{
    let n = x.len();
    let mut j = DMatrix::<f64>::zeros(n, n);
    for c in 0..n {
        let mut xp = x.clone();
        xp[c] += h;
        j.set_column(c, &((f.call(&xp, Purpose::Jacobian) - fx) / h));
    }
    j
}

/// Solves residual(x) = 0 from `x0`, starting from the Jacobian `jacobian0` when given (e.g.
/// the previous step's) or a finite-difference one about `x0`.
pub fn solve(
    residual: impl FnMut(&DVector<f64>, Purpose) -> DVector<f64>,
    x0: DVector<f64>,
    jacobian0: Option<DMatrix<f64>>,
    opts: &Options,
) -> Result<Solution, RecoilError> {
    let mut f = Counted {
        f: residual,
        evaluations: 0,
    };
    let mut x = x0;
    let mut fx = f.call(&x, Purpose::Iterate);
    let mut fresh = jacobian0.is_none();
    let mut jac = match jacobian0 {
        Some(j) => j,
        None => fd_jacobian(&mut f, &x, &fx, opts.fd_step),
    };
    for iteration in 0..=opts.max_iterations {
        if fx.amax() <= opts.tolerance {
            return Ok(Solution {
                x,
                residual: fx,
                iterations: iteration,
                evaluations: f.evaluations,
                jacobian: jac,
            });
        }
        let step = match jac.clone().lu().solve(&(-&fx)) {
            Some(d) if d.iter().all(|v| v.is_finite()) => d,
            _ if !fresh => {
                jac = fd_jacobian(&mut f, &x, &fx, opts.fd_step);
                fresh = true;
                continue;
            }
            _ => return Err(RecoilError::SingularJacobian),
        };
        // Backtracking on |F|^2 with the Armijo condition of the Newton direction.
        let f2 = fx.norm_squared();
        let mut lambda = 1.0;
        let accepted = loop {
            let xn = &x + lambda * &step;
            let fxn = f.call(&xn, Purpose::Iterate);
            if fxn.norm_squared() <= (1.0 - 1e-4 * lambda) * f2 {
                break Some((xn, fxn));
            }
            lambda *= 0.5;
            if lambda < 1.0 / 64.0 {
                break None;
            }
        };
        match accepted {
            Some((xn, fxn)) => {
                // Broyden's rank-one update of the Jacobian.
                let s = &xn - &x;
                let y = &fxn - &fx;
                jac += (y - &jac * &s) * s.transpose() / s.norm_squared();
                fresh = false;
                x = xn;
                fx = fxn;
            }
            None if !fresh => {
                // Broyden stalled: fall back to a full Newton step from a fresh Jacobian.
                jac = fd_jacobian(&mut f, &x, &fx, opts.fd_step);
                fresh = true;
            }
            None => {
                return Err(RecoilError::NoDescent {
                    iterations: iteration,
                    residual: fx.amax(),
                });
            }
        }
    }
    Err(RecoilError::NotConverged {
        iterations: opts.max_iterations,
        residual: fx.amax(),
    })
}

/// The recoil problem of a run (Section 3.3; with `streamwise` the full recoil of Section
/// 5.6): the unknowns, the residual scale, and the parameters x = (R_X, R, Theta) at the last
/// step with the last two increments. The unknown of each step is the increment
/// u = x_k - x_{k-1}: rates and accelerations (eqs 3.17-3.18) are formed from increments, so
/// they keep their precision when x itself is large.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct RecoilProblem {
    speed: f64,
    dt: f64,
    length: f64,
    streamwise: bool,
    tolerance: f64,
    #[serde(with = "crate::serde_points::vector3")]
    last: Vector3<f64>,
    #[serde(with = "crate::serde_points::vector3")]
    d1: Vector3<f64>,
    #[serde(with = "crate::serde_points::vector3")]
    d2: Vector3<f64>,
    /// The steps the increments d1 and d2 were taken over (absent: `dt`, steps of one size).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    spacing: Option<[f64; 2]>,
    /// The largest magnitude of the hydrodynamic force at the recoil steps so far (the
    /// residual scale: a peak, since on a massless body the force the recoil leaves tends to 0).
    force_scale: Option<f64>,
}

/// The body frame of one trial: where the recoil increment `u` puts it now, and where it
/// was a fraction of the step earlier.
#[derive(Clone, Copy, Debug)]
pub struct TrialFrame {
    pub now: Frame,
    pub u: Vector3<f64>,
    last: Vector3<f64>,
}

impl TrialFrame {
    /// The frame's position a fraction `back` of the step before `now` (linear in the
    /// increment; for a vortex that left the body during the step).
    pub fn before(&self, back: f64) -> Frame {
        let x = self.last + (1.0 - back) * self.u;
        Frame {
            speed: self.now.speed,
            r_x: x[0],
            r: x[1],
            theta: x[2],
            ..Default::default()
        }
    }
}

/// Why a recoil step failed: a trial's own failure (e.g. its boundary layer), or the solver.
#[derive(Debug)]
pub enum StepFailure<E> {
    Trial(E),
    Solver(RecoilError),
}

/// A solved step: the converged trial, iterations and residual evaluations.
pub struct Solved<T> {
    pub trial: T,
    pub iterations: u64,
    pub evaluations: u64,
}

impl RecoilProblem {
    pub fn new(speed: f64, dt: f64, length: f64, streamwise: bool, tolerance: f64) -> Self {
        RecoilProblem {
            speed,
            dt,
            length,
            streamwise,
            tolerance,
            ..Default::default()
        }
    }

    /// The same problem with the body already moving at `speed` in -X relative to its frame
    /// (the last two increments those of that steady motion): a free run's start.
    pub fn moving_at(mut self, speed: f64) -> Self {
        self.d1 = Vector3::new(-speed * self.dt, 0.0, 0.0);
        self.d2 = self.d1;
        self
    }

    /// Sets the length of the steps to come (a run's step can change once, Table 4.3).
    pub fn set_step(&mut self, dt: f64) {
        if dt != self.dt {
            self.spacing = Some(self.spacings());
            self.dt = dt;
        }
    }

    /// The steps of the last two increments.
    fn spacings(&self) -> [f64; 2] {
        self.spacing.unwrap_or([self.dt; 2])
    }

    /// The trial frame for the increment `u`: x = x_{k-1} + u, dx/dt = (3u - d1) / 2dt, the
    /// second-order backward difference of eq 3.17, and d2x/dt2 = (2u - 3d1 + d2) / dt^2,
    /// second order too: eq 3.18's (u - d1) / dt^2 is the acceleration a step back, and its
    /// O(dt) error reached the thrust through the recoil (on steps of any size,
    /// [`crate::clock`]).
    pub fn frame(&self, u: Vector3<f64>) -> TrialFrame {
        let (dt, [h1, h2]) = (self.dt, self.spacings());
        let x = self.last + u;
        let rate = u.zip_map(&self.d1, |a, b| bdf2_rate(a, b, dt, h1));
        let accel =
            Vector3::from_fn(|i, _| backward_accel(u[i], self.d1[i], self.d2[i], dt, h1, h2));
        TrialFrame {
            now: Frame {
                speed: self.speed,
                r_x: x[0],
                r_x_dot: rate[0],
                r_x_ddot: accel[0],
                r: x[1],
                r_dot: rate[1],
                r_ddot: accel[1],
                theta: x[2],
                theta_dot: rate[2],
                theta_ddot: accel[2],
            },
            u,
            last: self.last,
        }
    }

    /// The frame of a step without recoil (the last parameters held).
    pub fn held(&self) -> TrialFrame {
        self.frame(Vector3::zeros())
    }

    /// First guess by quadratic extrapolation, x_k = 3x_{k-1} - 3x_{k-2} + x_{k-3} (eq 3.23),
    /// as the increment 2 d1 - d2; across a change of step, the last increment's rate.
    fn extrapolate(&self) -> Vector3<f64> {
        match self.spacings() {
            [h1, h2] if h1 == self.dt && h2 == self.dt => 2.0 * self.d1 - self.d2,
            [h1, _] => self.d1 * (self.dt / h1),
        }
    }

    fn push(&mut self, u: Vector3<f64>) {
        self.d2 = self.d1;
        self.d1 = u;
        self.last += u;
        if let Some([h1, _]) = self.spacing {
            self.spacing = Some([self.dt, h1]).filter(|&[a, b]| a != self.dt || b != self.dt);
        }
    }

    /// Solves this step's recoil. `trial` evaluates the body in a trial frame; for a column
    /// of the finite-difference Jacobian it is also handed the iterate nearest to it (a step
    /// h away), whose slow parts it may hold. `residuals` gives hydrodynamic minus inertial
    /// X-force, Z-force and moment of a trial, `force` the magnitude of its hydrodynamic
    /// force. Every iterate is kept, so the converged one need not be solved again.
    pub fn solve<T, E>(
        &mut self,
        mut trial: impl FnMut(&TrialFrame, Option<&T>) -> Result<T, E>,
        residuals: impl Fn(&T) -> [f64; 3],
        force: impl Fn(&T) -> f64,
    ) -> Result<Solved<T>, StepFailure<E>> {
        // Unknowns: (R, Theta), with the full recoil also R_X (indices into x).
        let unknowns: &[usize] = if self.streamwise { &[0, 1, 2] } else { &[1, 2] };
        let opts = Options {
            tolerance: self.tolerance,
            ..Default::default()
        };
        let guess = self.extrapolate();
        // Residuals on the scale of the hydrodynamic force (the moment divided by the body
        // length): its peak over the recoil steps so far, the first guess's included.
        let mut extra = 0;
        let force_scale = match self.force_scale {
            Some(f) => f,
            None => {
                extra += 1;
                let first = trial(&self.frame(guess), None).map_err(StepFailure::Trial)?;
                force(&first).max(1e-12)
            }
        };
        let scale = Vector3::new(force_scale, force_scale, force_scale * self.length);
        let increment = |x: &DVector<f64>| {
            let mut u = Vector3::zeros();
            for (&i, &v) in unknowns.iter().zip(x.iter()) {
                u[i] = v;
            }
            u
        };
        let mut trials: Vec<(Vector3<f64>, T)> = Vec::new();
        let mut failed: Option<E> = None;
        let this = &*self;
        let mut residual = |x: &DVector<f64>, purpose: Purpose| {
            let u = increment(x);
            let base = match purpose {
                Purpose::Jacobian => trials
                    .iter()
                    .min_by(|a, b| (a.0 - u).norm().total_cmp(&(b.0 - u).norm()))
                    .map(|(_, t)| t),
                Purpose::Iterate => None,
            };
            match trial(&this.frame(u), base) {
                Ok(t) => {
                    let r = residuals(&t);
                    if purpose == Purpose::Iterate {
                        trials.push((u, t));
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
        let solved = solve(&mut residual, x0, None, &opts);
        if let Some(e) = failed {
            return Err(StepFailure::Trial(e));
        }
        let solved = solved.map_err(StepFailure::Solver)?;
        let u = increment(&solved.x);
        let Some(trial) = trials
            .into_iter()
            .rev()
            .find(|(x, _)| *x == u)
            .map(|(_, trial)| trial)
        else {
            unreachable!("the solver returns an evaluated iterate");
        };
        self.force_scale = Some(force(&trial).max(force_scale));
        self.push(u);
        Ok(Solved {
            trial,
            iterations: solved.iterations as u64,
            evaluations: (solved.evaluations + extra) as u64,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::dvector;

    /// The recoil's time stepping against an exact solution: a forced, damped oscillator
    /// m x'' + c x' + k x = sin(w t) from rest, solved as a recoil residual step by step.
    /// The error at t = 8 falls at second order in dt: 0.033, 0.0083, 0.0021 for 100, 200
    /// and 400 steps (eq 3.18's acceleration, a step late: 0.034, 0.028, 0.017).
    #[test]
    fn recoil_steps_a_forced_oscillator_at_second_order() {
        let (m, c, k, w): (f64, f64, f64, f64) = (1.0, 0.3, 4.0, 1.5);
        let (zeta, det) = (c / (2.0 * m), (k - m * w * w).powi(2) + (c * w).powi(2));
        let (a, b) = ((k - m * w * w) / det, -c * w / det);
        let wd = (k / m - zeta * zeta).sqrt();
        let (cc, dd) = (-b, (-zeta * b - a * w) / wd);
        let exact = |t: f64| {
            a * (w * t).sin()
                + b * (w * t).cos()
                + (-zeta * t).exp() * (cc * (wd * t).cos() + dd * (wd * t).sin())
        };
        let error = |steps: u32| {
            let dt = 8.0 / steps as f64;
            let mut p = RecoilProblem::new(1.0, dt, 1.0, false, 1e-13);
            for n in 1..=steps {
                let t = n as f64 * dt;
                let f = |fr: &TrialFrame, _: Option<&Frame>| Ok::<_, ()>(fr.now);
                let r = |fr: &Frame| {
                    let x = (t * w).sin() - k * fr.r - c * fr.r_dot - m * fr.r_ddot;
                    [0.0, x, -fr.theta]
                };
                p.solve(f, r, |_| 1.0).unwrap();
            }
            (p.last[1] - exact(8.0)).abs()
        };
        let e: Vec<f64> = [100, 200, 400].map(error).to_vec();
        let ratios = [e[0] / e[1], e[1] / e[2]];
        assert!(
            ratios.iter().all(|&r| r > 3.5),
            "errors {e:?}, ratios {ratios:?}"
        );
        assert!(e[2] < 5e-3 * a.hypot(b), "errors {e:?}");
    }

    #[test]
    fn solves_a_nonlinear_pair() {
        // x^2 + y^2 = 4, x - y = 1 (root near 1.82, 0.82).
        let f = |v: &DVector<f64>, _: Purpose| {
            dvector![v[0] * v[0] + v[1] * v[1] - 4.0, v[0] - v[1] - 1.0]
        };
        let s = solve(f, dvector![1.0, 0.0], None, &Options::default()).unwrap();
        assert!(f(&s.x, Purpose::Iterate).amax() < 1e-12);
        assert!((s.x[0] - (1.0 + 7f64.sqrt()) / 2.0).abs() < 1e-10);
    }

    #[test]
    fn a_bad_first_jacobian_falls_back_to_newton() {
        let f = |v: &DVector<f64>, _: Purpose| {
            dvector![
                v[0].sin() + v[1] - 0.5,
                v[1].powi(3) + v[2],
                v[0] + v[2].exp() - 2.0
            ]
        };
        let wrong = -DMatrix::<f64>::identity(3, 3);
        let s = solve(f, DVector::zeros(3), Some(wrong), &Options::default()).unwrap();
        assert!(f(&s.x, Purpose::Iterate).amax() < 1e-12);
    }

    #[test]
    fn reports_no_root() {
        let f = |v: &DVector<f64>, _: Purpose| dvector![v[0] * v[0] + 1.0, v[1]];
        let e = solve(
            f,
            dvector![0.3, 0.0],
            Some(DMatrix::identity(2, 2)),
            &Options::default(),
        );
        assert!(e.is_err());
    }
}
