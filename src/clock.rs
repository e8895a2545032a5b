//! The time grid of a run: steps of one size, or (Table 4.3) a coarser first stretch and then
//! the run's step. Every quantity differenced in time takes the sizes of its own steps from
//! here, so a change of step is no jolt (variable-step backward differences, eq 3.17).

/// Steps of `dt`, after `start` = (size, count) steps of a first stretch when there is one.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Clock {
    pub dt: f64,
    pub start: Option<(f64, u64)>,
}

impl Clock {
    pub fn uniform(dt: f64) -> Self {
        Clock { dt, start: None }
    }

    /// The time at the end of step `n` (t = 0 before the first).
    pub fn t(&self, n: u64) -> f64 {
        match self.start {
            Some((dt0, n0)) if n > n0 => n0 as f64 * dt0 + (n - n0) as f64 * self.dt,
            Some((dt0, _)) => n as f64 * dt0,
            None => n as f64 * self.dt,
        }
    }

    /// The length of step `n` (from t(n - 1) to t(n)), n >= 1.
    pub fn step(&self, n: u64) -> f64 {
        match self.start {
            Some((dt0, n0)) if n <= n0 => dt0,
            _ => self.dt,
        }
    }
}

/// d/dt at t_n of a quantity known at t_n, t_n - h and t_n - h - h1 (the second-order
/// backward difference of eq 3.17 on steps of any size): `a` = f_n - f_{n-1}, `b` = f_{n-1}
/// - f_{n-2}. On equal steps it is (3a - b) / 2h as written there, to the last bit.
pub fn bdf2_rate(a: f64, b: f64, h: f64, h1: f64) -> f64 {
    if h == h1 {
        (3.0 * a - b) / (2.0 * h)
    } else {
        a / h + h / (h + h1) * (a / h - b / h1)
    }
}

/// d2/dt2 at t_n of the cubic through f_n, f_{n-1}, f_{n-2}, f_{n-3} on steps h, h1, h2 of
/// any size, from the increments `a` = f_n - f_{n-1}, `b`, `c`: (2a - 3b + c) / h^2 on equal
/// steps. Second order, where the three-point (a - b) / h^2 of eq 3.18 is first (it is the
/// acceleration at t_{n-1}).
pub fn backward_accel(a: f64, b: f64, c: f64, h: f64, h1: f64, h2: f64) -> f64 {
    if h == h1 && h1 == h2 {
        return (2.0 * a - 3.0 * b + c) / (h * h);
    }
    // Lagrange weights of the second derivative at 0 on the nodes 0, -h, -h-h1, -h-h1-h2;
    // they sum to zero, so the values may be taken relative to f_n.
    let tau = [0.0, -h, -h - h1, -h - h1 - h2];
    let weight = |i: usize| {
        let (mut sum, mut prod) = (0.0, 1.0);
        for (j, &t) in tau.iter().enumerate().filter(|&(j, _)| j != i) {
            sum += t;
            prod *= tau[i] - tau[j];
        }
        -2.0 * sum / prod
    };
    let values = [0.0, -a, -a - b, -a - b - c];
    (1..4).map(|i| weight(i) * values[i]).sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A quadratic's rate and a cubic's acceleration are exact across a change of step
    /// (ratio 1/10 and 4), and equal steps give the uniform formulas.
    #[test]
    fn variable_steps_differentiate_polynomials_exactly() {
        let f = |t: f64| 0.3 - 1.7 * t + 2.9 * t * t;
        let g = |t: f64| f(t) - 0.8 * t * t * t;
        for (h, h1, h2) in [(0.01, 0.1, 0.1), (0.4, 0.1, 0.1), (0.05, 0.05, 0.05)] {
            let t = 1.3;
            let (a, b) = (f(t) - f(t - h), f(t - h) - f(t - h - h1));
            let rate = bdf2_rate(a, b, h, h1);
            assert!((rate - (-1.7 + 5.8 * t)).abs() < 1e-11, "{h} {h1}: {rate}");
            let [t1, t2, t3] = [t - h, t - h - h1, t - h - h1 - h2];
            let accel = backward_accel(g(t) - g(t1), g(t1) - g(t2), g(t2) - g(t3), h, h1, h2);
            assert!((accel - (5.8 - 4.8 * t)).abs() < 1e-8, "{h} {h1}: {accel}");
        }
    }

    #[test]
    fn the_grid_switches_after_the_first_stretch() {
        let c = Clock {
            dt: 0.01,
            start: Some((0.1, 80)),
        };
        assert_eq!((c.step(80), c.step(81)), (0.1, 0.01));
        assert!((c.t(80) - 8.0).abs() < 1e-12 && (c.t(180) - 9.0).abs() < 1e-12);
        assert_eq!(Clock::uniform(0.02).t(7), 7.0 * 0.02);
    }
}
