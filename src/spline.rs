//! Natural cubic splines through tabulated data (tabulated kinematics, mass distributions).

/// A natural cubic spline y(x) through (x_i, y_i), x increasing.
#[derive(Clone, Debug, PartialEq)]
pub struct Spline {
    x: Vec<f64>,
    y: Vec<f64>,
    /// Second derivatives at the knots (zero at both ends).
    m: Vec<f64>,
}

impl Spline {
    /// The spline through the points; `None` unless there are at least two points with
    /// strictly increasing finite x and finite y.
    pub fn new(x: &[f64], y: &[f64]) -> Option<Self> {
        let n = x.len();
        let ok = n >= 2
            && y.len() == n
            && x.iter().chain(y).all(|v| v.is_finite())
            && x.windows(2).all(|w| w[1] > w[0]);
        if !ok {
            return None;
        }
        // Tridiagonal system for the interior second derivatives (Thomas algorithm).
        let mut m = vec![0.0; n];
        if n > 2 {
            let h: Vec<f64> = x.windows(2).map(|w| w[1] - w[0]).collect();
            let (mut diag, mut rhs) = (vec![0.0; n], vec![0.0; n]);
            for i in 1..n - 1 {
                diag[i] = 2.0 * (h[i - 1] + h[i]);
                rhs[i] = 6.0 * ((y[i + 1] - y[i]) / h[i] - (y[i] - y[i - 1]) / h[i - 1]);
            }
            for i in 2..n - 1 {
                let f = h[i - 1] / diag[i - 1];
                diag[i] -= f * h[i - 1];
                rhs[i] -= f * rhs[i - 1];
            }
            for i in (1..n - 1).rev() {
                m[i] = (rhs[i] - h[i] * m[i + 1]) / diag[i];
            }
        }
        Some(Spline {
            x: x.to_vec(),
            y: y.to_vec(),
            m,
        })
    }

    /// Value and first derivative at `at` (extrapolated by the end cubics outside the table).
    pub fn eval(&self, at: f64) -> (f64, f64) {
        let i = self.interval(at);
        let (x0, x1) = (self.x[i], self.x[i + 1]);
        let h = x1 - x0;
        let (a, b) = ((x1 - at) / h, (at - x0) / h);
        let (m0, m1) = (self.m[i], self.m[i + 1]);
        let value = a * self.y[i]
            + b * self.y[i + 1]
            + ((a * a * a - a) * m0 + (b * b * b - b) * m1) * h * h / 6.0;
        let slope = (self.y[i + 1] - self.y[i]) / h
            + ((1.0 - 3.0 * a * a) * m0 + (3.0 * b * b - 1.0) * m1) * h / 6.0;
        (value, slope)
    }

    /// The table's interval whose cubic gives the spline at `at` (the end ones outside).
    fn interval(&self, at: f64) -> usize {
        self.x
            .partition_point(|&v| v <= at)
            .clamp(1, self.x.len() - 1)
            - 1
    }

    /// The exact integral of the spline from `from` to `to` (from <= to), the end cubics
    /// continued outside the table as [`Self::eval`] does.
    pub fn integral(&self, from: f64, to: f64) -> f64 {
        // The antiderivative of interval i's cubic at t, in its a = (x1 - t) / h, b = 1 - a.
        let primitive = |i: usize, t: f64| {
            let h = self.x[i + 1] - self.x[i];
            let (a, b) = ((self.x[i + 1] - t) / h, (t - self.x[i]) / h);
            let (a2, b2) = (a * a, b * b);
            h * (-0.5 * a2 * self.y[i]
                + 0.5 * b2 * self.y[i + 1]
                + (-(0.25 * a2 * a2 - 0.5 * a2) * self.m[i]
                    + (0.25 * b2 * b2 - 0.5 * b2) * self.m[i + 1])
                    * h
                    * h
                    / 6.0)
        };
        let mut cuts = vec![from];
        cuts.extend(self.x.iter().copied().filter(|&x| x > from && x < to));
        cuts.push(to);
        cuts.windows(2)
            .map(|w| {
                let i = self.interval(0.5 * (w[0] + w[1]));
                primitive(i, w[1]) - primitive(i, w[0])
            })
            .sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The integral against the midpoint rule on 20,000 pieces, across knots and beyond the
    /// table's ends (where the end cubics continue); a natural spline reproduces a straight
    /// line, and y = 2 - 3x integrates to 0.5 over [0, 1].
    #[test]
    fn integral_is_the_area_under_the_spline() {
        let x = [0.0, 0.3, 0.45, 0.8, 1.0];
        let y = [1.0, -0.5, 0.25, 2.0, 0.5];
        let s = Spline::new(&x, &y).unwrap();
        for (from, to) in [(0.1, 0.9), (0.3, 0.45), (-0.2, 1.3), (0.5, 0.5)] {
            let m = 20_000;
            let h = (to - from) / m as f64;
            let midpoint: f64 = (0..m)
                .map(|k| s.eval(from + (k as f64 + 0.5) * h).0 * h)
                .sum();
            let exact = s.integral(from, to);
            assert!(
                (exact - midpoint).abs() < 1e-8,
                "{from} {to}: {exact} vs {midpoint}"
            );
        }
        let line = Spline::new(&x, &x.map(|v| 2.0 - 3.0 * v)).unwrap();
        assert!((line.integral(0.0, 1.0) - 0.5).abs() < 1e-15);
    }

    #[test]
    fn interpolates_smooth_data_to_fourth_order() {
        let err = |n: usize| {
            let x: Vec<f64> = (0..=n).map(|i| i as f64 / n as f64).collect();
            let y: Vec<f64> = x.iter().map(|v| (3.0 * v).sin()).collect();
            let s = Spline::new(&x, &y).unwrap();
            (0..200)
                .map(|k| 0.2 + 0.6 * k as f64 / 199.0)
                .map(|v| {
                    let (f, d) = s.eval(v);
                    ((f - (3.0 * v).sin()).abs()).max((d - 3.0 * (3.0 * v).cos()).abs() / 10.0)
                })
                .fold(0.0, f64::max)
        };
        let (e1, e2) = (err(20), err(40));
        assert!(e1 < 1e-4 && e2 < e1 / 6.0, "{e1} {e2}");
        // Through the knots exactly, linear data exactly.
        let s = Spline::new(&[0.0, 1.0, 3.0], &[1.0, 2.0, 4.0]).unwrap();
        assert!((s.eval(2.0).0 - 3.0).abs() < 1e-14 && (s.eval(2.0).1 - 1.0).abs() < 1e-14);
        assert!(Spline::new(&[0.0, 0.0], &[1.0, 2.0]).is_none());
    }
}
