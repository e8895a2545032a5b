//! Closed-form results: thin-airfoil theory, Wagner, Theodorsen, Johnson's pressure
//! distribution for the pitching and heaving plate, and Garrick's thrust.

use nalgebra::Complex;
use std::f64::consts::PI;

/// The exact Wagner function Phi(s) at s = 2Ut/c half-chords (Wagner 1925, von Karman and
/// Sears 1938; DESIGN.md values).
pub const WAGNER_EXACT: [(f64, f64); 4] =
    [(1.0, 0.6006), (2.0, 0.6693), (5.0, 0.7882), (10.0, 0.8750)];

/// Theodorsen's function C(k) = H1(k) / (H1(k) + i H0(k)), Hankel functions of the second
/// kind, H_n = J_n - i Y_n; k = omega b / U with b the half chord.
pub fn theodorsen(k: f64) -> Complex<f64> {
    use puruspe::{Jn, Yn};
    let h = |n: u32| Complex::new(Jn(n, k), -Yn(n, k));
    let (h0, h1) = (h(0), h(1));
    h1 / (h1 + Complex::<f64>::i() * h0)
}

/// Small-amplitude pitching and heaving plate of eq 2.94 (plate of length l moving at U,
/// h_z = Re([A - iB(s - b)] e^{i omega t})), solved by Johnson's Glauert-series method
/// (eqs 2.96-2.106). Johnson's heave h = -A, pitch alpha-bar = -B, axis a = 2b/l - 1 (2.97).
pub struct PitchHeaveTheory {
    pub l: f64,
    pub speed: f64,
    pub omega: f64,
    /// Glauert coefficients a_0, a_1, a_2 of the pressure jump (2.98, 2.101-2.102).
    pub a: [Complex<f64>; 3],
}

impl PitchHeaveTheory {
    pub fn new(l: f64, speed: f64, heave: f64, pitch: f64, axis: f64, omega: f64) -> Self {
        let (h, al, a) = (-heave, -pitch, 2.0 * axis / l - 1.0);
        let sigma = omega * l / (2.0 * speed);
        let i = Complex::<f64>::i();
        // Upwash coefficients (2.105): A_0, A_1; A_n = 0 beyond.
        let big_a0 = -i * al + i * (2.0 * sigma / l) * h - al * a * sigma;
        let big_a1 = Complex::new(al * sigma / 2.0, 0.0);
        let c = theodorsen(sigma);
        // a_0 (2.101) and the recurrence a_n = -(2 i sigma / n)(A_{n+1} - A_{n-1}) + 4 A_n
        // (2.102). (Eq 2.106b as printed does not follow from 2.102; the recurrence does, and
        // its lift matches Theodorsen's, see the test below.)
        let a0 = 2.0 * (big_a0 + big_a1) * c - 2.0 * big_a1;
        let a1 = 2.0 * i * sigma * big_a0 + 4.0 * big_a1;
        let a2 = i * sigma * big_a1;
        PitchHeaveTheory {
            l,
            speed,
            omega,
            a: [a0, a1, a2],
        }
    }

    /// Complex amplitude of the lift coefficient L / (0.5 rho U^2 l) (eq 2.103).
    pub fn cl_amplitude(&self) -> Complex<f64> {
        PI * (self.a[0] + 0.5 * self.a[1])
    }

    /// Lift coefficient at time t.
    pub fn cl(&self, t: f64) -> f64 {
        (self.cl_amplitude() * Complex::from_polar(1.0, self.omega * t)).re
    }

    /// Pressure jump dp (= P(lower) - P(upper), on rho) at arc length s and time t (2.98).
    pub fn dp(&self, s: f64, t: f64) -> f64 {
        // Johnson's x = (l/2) cos(theta) runs from the leading edge at x = -l/2.
        let theta = ((2.0 * s - self.l) / self.l).clamp(-1.0, 1.0).acos();
        let f = [(theta / 2.0).tan(), theta.sin(), (2.0 * theta).sin()];
        let sum: Complex<f64> = self.a.iter().zip(f).map(|(a, f)| a * f).sum();
        self.speed * self.speed * (sum * Complex::from_polar(1.0, self.omega * t)).re
    }
}

/// Garrick's mean thrust coefficient (on 0.5 rho U^2 c) for pure heave h = H cos(omega t)
/// with full leading-edge suction: C_T = 4 pi k^2 (H/c)^2 (F^2 + G^2), C(k) = F + iG.
pub fn garrick_heave_ct(k: f64, h_over_c: f64) -> f64 {
    4.0 * PI * k * k * h_over_c * h_over_c * theodorsen(k).norm_sqr()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn theodorsen_matches_tabulated_values() {
        for (k, re, im) in [
            (0.1, 0.8319, -0.1723),
            (0.5, 0.5979, -0.1507),
            (1.0, 0.5394, -0.1003),
        ] {
            let c = theodorsen(k);
            assert!(
                (c.re - re).abs() < 1e-4 && (c.im - im).abs() < 1e-4,
                "{k}: {c}"
            );
        }
    }

    /// Johnson's series lift equals Theodorsen's classical formula
    /// L = pi rho b^2 (h'' + U a' - b a a'') + 2 pi rho U b C(k) (h' + U a + b(1/2 - a) a')
    /// (h down, alpha nose up about x = a b), evaluated independently here.
    #[test]
    fn johnson_lift_equals_theodorsen_lift() {
        let (l, u, heave, pitch, axis, omega) = (1.0, 3.0, 0.05, 0.1, 0.3, 2.0 * PI);
        let th = PitchHeaveTheory::new(l, u, heave, pitch, axis, omega);
        let (b, a) = (l / 2.0, 2.0 * axis / l - 1.0);
        let k = omega * b / u;
        let i = Complex::<f64>::i();
        // Johnson's motion: h = h-bar e^{iwt}, alpha = -i alpha-bar e^{iwt}.
        let (hb, ab) = (Complex::new(-heave, 0.0), -pitch);
        let (h1, h2) = (i * omega * hb, -omega * omega * hb);
        let al = -i * ab;
        let (al1, al2) = (i * omega * al, -omega * omega * al);
        let lift = PI * b * b * (h2 + u * al1 - b * a * al2)
            + 2.0 * PI * u * b * theodorsen(k) * (h1 + u * al + b * (0.5 - a) * al1);
        let cl = lift / (0.5 * u * u * l);
        assert!(
            (cl - th.cl_amplitude()).norm() < 1e-12,
            "{cl} vs {}",
            th.cl_amplitude()
        );
        // The pressure jump integrates to the lift.
        // The pressure jump integrates to the lift (s = l(1 - cos phi)/2 removes the
        // leading-edge singularity).
        let (n, t) = (4000, 0.13);
        let dphi = PI / n as f64;
        let integral: f64 = (0..n)
            .map(|j| {
                let phi = (j as f64 + 0.5) * dphi;
                th.dp(0.5 * l * (1.0 - phi.cos()), t) * 0.5 * l * phi.sin() * dphi
            })
            .sum();
        let cl_t = th.cl(t);
        assert!(
            (integral / (0.5 * u * u * l) - cl_t).abs() < 1e-6,
            "{integral} {cl_t}"
        );
    }
}
