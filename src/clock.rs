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

/// d2/dt2 of the same quadratic (eq 3.18): (a - b) / h^2 on equal steps.
pub fn bdf2_accel(a: f64, b: f64, h: f64, h1: f64) -> f64 {
    if h == h1 {
        (a - b) / (h * h)
    } else {
        2.0 * (a / h - b / h1) / (h + h1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A quadratic's rate and acceleration are exact across a change of step (ratio 1/10
    /// and 4), and equal steps give the uniform formulas.
    #[test]
    fn variable_steps_differentiate_a_quadratic_exactly() {
        let f = |t: f64| 0.3 - 1.7 * t + 2.9 * t * t;
        for (h, h1) in [(0.01, 0.1), (0.4, 0.1), (0.05, 0.05)] {
            let t = 1.3;
            let (a, b) = (f(t) - f(t - h), f(t - h) - f(t - h - h1));
            let rate = bdf2_rate(a, b, h, h1);
            let accel = bdf2_accel(a, b, h, h1);
            assert!((rate - (-1.7 + 5.8 * t)).abs() < 1e-11, "{h} {h1}: {rate}");
            assert!((accel - 5.8).abs() < 1e-9, "{h} {h1}: {accel}");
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
