//! The recoil solver (Section 3.3, eqs 3.19-3.23): finds the recoil parameters that make a
//! residual vanish. It knows nothing of panels, 2D or 3D: it is handed a residual function
//! of N unknowns (R_Z and Theta; with the full recoil also R_X).
//!
//! Newton's method with a finite-difference Jacobian, Broyden updates between Jacobians, a
//! backtracking line search on |F|^2, and a fresh finite-difference Jacobian (full Newton)
//! whenever Broyden's direction fails to descend.

use nalgebra::{DMatrix, DVector};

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

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::dvector;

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
