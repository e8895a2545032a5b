//! Lighthill's (1954) oscillating boundary layer at small reduced frequency, carried past the
//! two terms of eq 5.42a: for U = U_0 (1 + B e^{i omega t}) and B << 1 the stream function is
//! sqrt(nu U_0 s) [f(eta) + B e^{i omega t} G(eta, xi)], xi = omega s / U_0, and the series
//! G = sum_n (i xi)^n g_n(eta) turns the linearised boundary-layer equation into
//!
//!   g_n''' + f g_n'' / 2 - n f' g_n' + (1/2 + n) f'' g_n = g_{n-1}' - [n = 1],
//!
//! g_n(0) = g_n'(0) = 0, g_0'(inf) = 1, g_n'(inf) = 0 (n >= 1). The reduced skin friction's
//! oscillating part (5.45) is Re(sum_n g_n''(0) (i xi)^n e^{i omega t}); g_0''(0) = 0.498 and
//! g_1''(0) = 0.849 are the coefficients of 5.42a. Each g_n is linear: a particular and a
//! homogeneous solution shot from the wall with fourth-order Runge-Kutta, combined to meet
//! the outer condition.

use crate::boundary_layer::blasius::Blasius;
use nalgebra::Complex;

const ETA_MAX: f64 = 14.0;
const STEPS: usize = 14_000;

/// The series coefficients g_n''(0), n = 0..terms.
#[derive(Clone, Debug)]
pub struct SmallFrequency {
    pub coefficients: Vec<f64>,
}

/// d/d eta of the state [f, f', f'', g_0 (3), ..., g_{n-1} (3), p (3), h (3)]: the known
/// terms g_k, the particular solution p of g_n's equation and the homogeneous solution h.
fn rhs(y: &[f64], n: usize) -> Vec<f64> {
    let (f, fp, fpp) = (y[0], y[1], y[2]);
    let mut out = vec![y[1], y[2], -0.5 * f * fpp];
    let operator = |g: &[f64], k: usize| {
        -0.5 * f * g[2] + k as f64 * fp * g[1] - (0.5 + k as f64) * fpp * g[0]
    };
    let forcing = |k: usize| -> f64 {
        if k == 0 {
            0.0
        } else {
            y[3 * k + 1] - if k == 1 { 1.0 } else { 0.0 }
        }
    };
    for k in 0..=n {
        let g = &y[3 + 3 * k..6 + 3 * k];
        out.extend([g[1], g[2], operator(g, k) + forcing(k)]);
    }
    let h = &y[6 + 3 * n..9 + 3 * n];
    out.extend([h[1], h[2], operator(h, n)]);
    out
}

/// g'(eta_max) of the particular and the homogeneous solution for g_n, given g_0..g_{n-1}'s
/// wall shears.
fn shoot(fpp0: f64, known: &[f64]) -> (f64, f64) {
    let n = known.len();
    let mut y = vec![0.0, 0.0, fpp0];
    for &c in known {
        y.extend([0.0, 0.0, c]);
    }
    y.extend([0.0, 0.0, 0.0, 0.0, 0.0, 1.0]);
    let h = ETA_MAX / STEPS as f64;
    let step = |y: &[f64], k: &[f64], c: f64| -> Vec<f64> {
        y.iter().zip(k).map(|(a, b)| a + c * b).collect()
    };
    for _ in 0..STEPS {
        let k1 = rhs(&y, n);
        let k2 = rhs(&step(&y, &k1, 0.5 * h), n);
        let k3 = rhs(&step(&y, &k2, 0.5 * h), n);
        let k4 = rhs(&step(&y, &k3, h), n);
        for i in 0..y.len() {
            y[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
    }
    (y[3 + 3 * n + 1], y[6 + 3 * n + 1])
}

impl SmallFrequency {
    /// The first `terms` coefficients.
    pub fn new(terms: usize) -> Self {
        let fpp0 = Blasius::solve().fpp0;
        let mut coefficients = Vec::with_capacity(terms);
        for n in 0..terms {
            let target = if n == 0 { 1.0 } else { 0.0 };
            let (p, h) = shoot(fpp0, &coefficients);
            coefficients.push((target - p) / h);
        }
        SmallFrequency { coefficients }
    }

    /// The complex amplitude sum_n g_n''(0) (i xi)^n of the oscillating reduced skin friction.
    pub fn amplitude(&self, xi: f64) -> Complex<f64> {
        let ix = Complex::new(0.0, xi);
        self.coefficients
            .iter()
            .rev()
            .fold(Complex::new(0.0, 0.0), |acc, &c| acc * ix + c)
    }

    /// (E sqrt(s) - 0.332) / B at reduced frequency `xi` and phase `wt`, and its amplitude.
    pub fn oscillation(&self, xi: f64, wt: f64) -> (f64, f64) {
        let a = self.amplitude(xi);
        ((a * Complex::from_polar(1.0, wt)).re, a.norm())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The first two coefficients are Lighthill's 0.498 and 0.849 (eq 5.42a).
    #[test]
    fn first_terms_are_lighthills() {
        let series = SmallFrequency::new(4);
        let c = &series.coefficients;
        println!("g_n''(0): {c:?}");
        assert!(
            (c[0] - 0.498).abs() < 5e-4 && (c[1] - 0.849).abs() < 5e-4,
            "{c:?}"
        );
        // The quasi-steady term is exact: g_0 = (f + eta f') / 2, g_0''(0) = 3 f''(0) / 2.
        assert!(
            (c[0] - 1.5 * Blasius::solve().fpp0).abs() < 1e-9,
            "{}",
            c[0]
        );
    }
}
