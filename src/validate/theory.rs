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

/// Garrick's (1936) pitching and heaving plate with full leading-edge suction: mean thrust
/// and input-power coefficients (on 0.5 rho U^2 c and 0.5 rho U^3 c). `k` = omega c / 2U,
/// `h` the heave amplitude of the pitch axis on the half chord (up), `alpha0` the nose-up
/// pitch amplitude, `phi` the lead of nose-up pitch over upward heave, `a` the pitch axis in
/// half chords aft of mid-chord. Closed form of Garrick's route (thrust = suction - L alpha,
/// power = L h' - M alpha') on Theodorsen's L and M with C(k) = F + iG, re-derived for this
/// program and checked against the Glauert-series pressure integral and an independent
/// frequency-domain lumped-vortex solution (to 4e-5); pure heave gives [`garrick_heave_ct`].
pub fn garrick_pitch_heave(k: f64, h: f64, alpha0: f64, phi: f64, a: f64) -> (f64, f64) {
    let c = theodorsen(k);
    let (f, g, c2) = (c.re, c.im, c.norm_sqr());
    let (cp, sp) = (phi.cos(), phi.sin());
    let ct = PI * k * k * h * h * c2
        + PI * k * h * alpha0 * cp * (c2 * (2.0 * a - 1.0) * k + f * k - g - k / 2.0)
        + PI * k * h * alpha0 * sp * (-2.0 * c2 + f + g * k)
        + PI * alpha0
            * alpha0
            * (c2 * (1.0 + k * k * (0.5 - a).powi(2))
                - f * (1.0 + k * k * (0.5 - a))
                - g * k * (0.5 + a)
                + 0.5 * k * k * (0.5 - a));
    let power = PI * k * k * h * h * f
        + PI * k * h * alpha0 * cp * (2.0 * f * a * k - g - k / 2.0)
        + PI * k * h * alpha0 * sp * (g * k - f)
        + PI * k * alpha0 * alpha0 * (f * k * (a * a - 0.25) - g * (a + 0.5) + 0.5 * k * (0.5 - a));
    (ct, power)
}

/// Garrick's mean thrust and power coefficients for the code's pitch-heave motion (eq 2.94),
/// h_z = A cos(omega t) + B (s - b) sin(omega t) on a plate of length l at speed U: the axis
/// heaves up with amplitude A, the nose-up pitch -B sin(omega t) leads it by 90 degrees.
pub fn garrick_for_case(
    l: f64,
    speed: f64,
    heave: f64,
    pitch: f64,
    axis: f64,
    omega: f64,
) -> (f64, f64) {
    let half = 0.5 * l;
    garrick_pitch_heave(
        omega * half / speed,
        heave / half,
        pitch,
        std::f64::consts::FRAC_PI_2,
        axis / half - 1.0,
    )
}

/// Garrick's mean thrust coefficient (on 0.5 rho U^2 c) for pure heave h = H cos(omega t)
/// with full leading-edge suction: C_T = 4 pi k^2 (H/c)^2 (F^2 + G^2), C(k) = F + iG.
pub fn garrick_heave_ct(k: f64, h_over_c: f64) -> f64 {
    4.0 * PI * k * k * h_over_c * h_over_c * theodorsen(k).norm_sqr()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Garrick's closed form at the values of an independent evaluation (Glauert series and a
    /// frequency-domain lumped-vortex solver), and its pure-heave limit.
    #[test]
    fn garrick_pitch_heave_values() {
        let rel = |a: f64, b: f64| (a - b).abs() / b.abs();
        let (ct, cp) = garrick_for_case(1.0, 3.0, 0.05, 0.1, 0.5, 2.0 * PI);
        assert!(
            rel(ct, 9.989476e-4) < 1e-6 && rel(cp, 3.076142e-3) < 1e-6,
            "{ct} {cp}"
        );
        let (ct, cp) = garrick_for_case(1.0, 1.0, 0.05, 0.0, 0.5, 2.0);
        assert!(rel(ct, garrick_heave_ct(1.0, 0.05)) < 1e-14, "{ct}");
        assert!(rel(cp, 1.694685e-2) < 1e-6, "{cp}");
    }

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
