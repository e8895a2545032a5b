//! The swimming wave (eq 3.2) and the inextensible midline it bends (eqs 3.3-3.6).

use super::{Midline, PointMotion};
use crate::Vec2;
use crate::spline::Spline;
use nalgebra::Complex;
use std::f64::consts::PI;

/// The spatial factor E(s) of a travelling wave h_z(s, t) = Re(E(s) e^{-i omega t}).
#[derive(Clone, Debug, PartialEq)]
pub enum Envelope {
    /// Eq 3.2: E(s) = [A e^{alpha s} - iB(s^beta - b)] e^{i(ks + xi)}.
    Analytic {
        a: f64,
        alpha: f64,
        b_amp: f64,
        beta: f64,
        b: f64,
        k: f64,
        xi: f64,
    },
    /// Measured kinematics: amplitude a(s) and phase phi(s) interpolated from tables,
    /// E(s) = a(s) e^{i phi(s)}, so h_z = a(s) cos(phi(s) - omega t).
    Table { amplitude: Spline, phase: Spline },
}

impl Envelope {
    /// E(s) and dE/ds.
    fn at(&self, s: f64) -> (Complex<f64>, Complex<f64>) {
        let i = Complex::<f64>::i();
        match self {
            Envelope::Analytic {
                a,
                alpha,
                b_amp,
                beta,
                b,
                k,
                xi,
            } => {
                let env = a * (alpha * s).exp() - i * b_amp * (s.powf(*beta) - b);
                let env_s = a * alpha * (alpha * s).exp() - i * b_amp * beta * s.powf(beta - 1.0);
                let phase = Complex::from_polar(1.0, k * s + xi);
                (env * phase, (env_s + i * k * env) * phase)
            }
            Envelope::Table { amplitude, phase } => {
                let ((a, a_s), (p, p_s)) = (amplitude.eval(s), phase.eval(s));
                let e = Complex::from_polar(1.0, p);
                (a * e, (a_s + i * a * p_s) * e)
            }
        }
    }
}

/// A travelling wave on an inextensible waving plate (eqs 3.2-3.6).
#[derive(Clone, Debug, PartialEq)]
pub struct TravellingWave {
    pub length: f64,
    pub omega: f64,
    pub envelope: Envelope,
}

/// Lateral displacement and the derivatives the midline needs, at one (s, t).
#[derive(Clone, Copy, Debug)]
struct Lateral {
    /// h_z, dh_z/dt, d2h_z/dt2
    h: [f64; 3],
    /// dh_z/ds, d2h_z/ds dt, d3h_z/ds dt2
    h_s: [f64; 3],
}

impl TravellingWave {
    /// The largest lateral slope |dh_z/ds| over the body and all times (|dE/ds|, the
    /// amplitude of h_s), and the arc length where it is. The inextensible midline needs it
    /// below 1: dx/ds = sqrt(1 - h_s^2) (eq 3.4).
    pub fn max_slope(&self) -> (f64, f64) {
        const SAMPLES: usize = 2000;
        (0..=SAMPLES)
            .map(|i| {
                let s = self.length * i as f64 / SAMPLES as f64;
                (self.envelope.at(s).1.norm(), s)
            })
            .fold((0.0, 0.0), |m, x| if x.0 > m.0 { x } else { m })
    }

    fn lateral(&self, s: f64, t: f64) -> Lateral {
        let (e, e_s) = self.envelope.at(s);
        let time = Complex::from_polar(1.0, -self.omega * t);
        let (z, z_s) = (e * time, e_s * time);
        let dt = -Complex::<f64>::i() * self.omega;
        Lateral {
            h: [z.re, (dt * z).re, (dt * dt * z).re],
            h_s: [z_s.re, (dt * z_s).re, (dt * dt * z_s).re],
        }
    }

    /// Integrands of h_x, its rate and its acceleration (eqs 3.4-3.6).
    fn inextensible_integrands(&self, s: f64, t: f64) -> [f64; 3] {
        let [hs, hst, hstt] = self.lateral(s, t).h_s;
        let q2 = 1.0 - hs * hs;
        let q = q2.sqrt();
        [
            q,
            -hs * hst / q,
            -(hs * hstt + hst * hst * (1.0 + hs * hs / q2)) / q,
        ]
    }
}

/// Gauss-Legendre nodes and weights on [-1, 1], 8 points.
const GL8: [(f64, f64); 8] = [
    (-0.960_289_856_497_536_3, 0.101_228_536_290_376_26),
    (-0.796_666_477_413_626_7, 0.222_381_034_453_374_47),
    (-0.525_532_409_916_329, 0.313_706_645_877_887_3),
    (-0.183_434_642_495_649_8, 0.362_683_783_378_362),
    (0.183_434_642_495_649_8, 0.362_683_783_378_362),
    (0.525_532_409_916_329, 0.313_706_645_877_887_3),
    (0.796_666_477_413_626_7, 0.222_381_034_453_374_47),
    (0.960_289_856_497_536_3, 0.101_228_536_290_376_26),
];

/// Longest sub-interval of one Gauss-Legendre integration.
const MAX_GL_INTERVAL: f64 = 0.02;

impl Midline for TravellingWave {
    fn h(&self, s: f64, t: f64) -> PointMotion {
        self.sample(&[s], t)[0]
    }

    /// h_x by Gauss-Legendre quadrature between consecutive sample points (sorted or not),
    /// so a whole body is sampled in one pass (eqs 3.4-3.6).
    fn sample(&self, s: &[f64], t: f64) -> Vec<PointMotion> {
        let mut order: Vec<usize> = (0..s.len()).collect();
        order.sort_by(|&a, &b| s[a].total_cmp(&s[b]));
        let mut out = vec![PointMotion::default(); s.len()];
        let (mut s0, mut acc) = (0.0, [0.0; 3]);
        for &j in &order {
            let s1 = s[j];
            let pieces = ((s1 - s0) / MAX_GL_INTERVAL).ceil().max(1.0) as usize;
            let h = (s1 - s0) / pieces as f64;
            for p in 0..pieces {
                let mid = s0 + (p as f64 + 0.5) * h;
                for (x, w) in GL8 {
                    let f = self.inextensible_integrands(mid + 0.5 * h * x, t);
                    for c in 0..3 {
                        acc[c] += 0.5 * h * w * f[c];
                    }
                }
            }
            let lat = self.lateral(s1, t);
            out[j] = PointMotion {
                pos: Vec2::new(acc[0], lat.h[0]),
                vel: Vec2::new(acc[1], lat.h[1]),
                acc: Vec2::new(acc[2], lat.h[2]),
            };
            s0 = s1;
        }
        out
    }

    fn length(&self) -> f64 {
        self.length
    }

    fn period(&self) -> Option<f64> {
        Some(2.0 * PI / self.omega)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The saithe wave of Table 3.2.
    pub fn saithe() -> TravellingWave {
        TravellingWave {
            length: 1.0,
            omega: 2.5 * PI,
            envelope: Envelope::Analytic {
                a: 0.05,
                alpha: 0.0,
                b_amp: 0.12,
                beta: 1.0,
                b: 0.0,
                k: 2.0 * PI,
                xi: 0.0,
            },
        }
    }

    /// A table of the saithe wave's amplitude and phase gives back the analytic midline.
    #[test]
    fn tabulated_wave_reproduces_the_analytic_one() {
        let m = saithe();
        let s: Vec<f64> = (0..=40).map(|i| i as f64 / 40.0).collect();
        let e: Vec<Complex<f64>> = s.iter().map(|&s| m.envelope.at(s).0).collect();
        let mut phase: Vec<f64> = e.iter().map(|e| e.arg()).collect();
        for j in 1..phase.len() {
            while phase[j] < phase[j - 1] - PI {
                phase[j] += 2.0 * PI;
            }
            while phase[j] > phase[j - 1] + PI {
                phase[j] -= 2.0 * PI;
            }
        }
        let amplitude: Vec<f64> = e.iter().map(|e| e.norm()).collect();
        let table = TravellingWave {
            length: 1.0,
            omega: m.omega,
            envelope: Envelope::Table {
                amplitude: Spline::new(&s, &amplitude).unwrap(),
                phase: Spline::new(&s, &phase).unwrap(),
            },
        };
        let probe: Vec<f64> = (0..=100).map(|i| i as f64 / 100.0).collect();
        let (a, b) = (m.sample(&probe, 0.3), table.sample(&probe, 0.3));
        let worst = a
            .iter()
            .zip(&b)
            .map(|(a, b)| (a.pos - b.pos).norm().max((a.vel - b.vel).norm() / m.omega))
            .fold(0.0, f64::max);
        assert!(worst < 1e-5, "{worst}");
    }

    /// Polyline length with Richardson extrapolation (error O(h^4)).
    fn arc_length(m: &dyn Midline, t: f64, n: usize) -> f64 {
        let length = |n: usize| {
            let s: Vec<f64> = (0..=n).map(|i| i as f64 / n as f64 * m.length()).collect();
            let p = m.sample(&s, t);
            p.windows(2)
                .map(|w| (w[1].pos - w[0].pos).norm())
                .sum::<f64>()
        };
        (4.0 * length(2 * n) - length(n)) / 3.0
    }

    #[test]
    fn saithe_midline_keeps_unit_length() {
        let m = saithe();
        for t in [0.0, 0.13, 0.41, 0.77] {
            let l = arc_length(&m, t, 4000);
            assert!((l - 1.0).abs() < 1e-10, "t = {t}: length {l}");
        }
    }

    #[test]
    fn midline_rates_match_finite_differences() {
        let m = saithe();
        let e = 1e-5;
        let s: Vec<f64> = (0..=10).map(|i| i as f64 / 10.0).collect();
        for t in [0.2, 0.65] {
            let (p, a, b) = (m.sample(&s, t), m.sample(&s, t - e), m.sample(&s, t + e));
            for j in 0..s.len() {
                let vel_fd = (b[j].pos - a[j].pos) / (2.0 * e);
                let acc_fd = (b[j].vel - a[j].vel) / (2.0 * e);
                assert!((p[j].vel - vel_fd).norm() < 1e-8, "vel at s = {}", s[j]);
                assert!((p[j].acc - acc_fd).norm() < 1e-7, "acc at s = {}", s[j]);
            }
        }
        // Sampling a point alone or with others gives the same answer.
        let one = m.h(0.37, 0.2);
        let many = m.sample(&[0.9, 0.37, 0.1], 0.2)[1];
        assert!((one.pos - many.pos).norm() < 1e-14);
    }
}
