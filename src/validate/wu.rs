//! Wu's (1961) two-dimensional waving plate in the small-amplitude limit: mean thrust and
//! mean input power of a plate of length l swimming at U whose midline carries a travelling
//! wave with a linear envelope, h(s, t) = Re(E(s) e^{-i omega t}) with
//! E(s) = (e_0 + e_1 s) e^{iks}: the `waving` motion (eq 3.2) with alpha = 0 and beta = 1,
//! E(s) = [A - iB(s - b)] e^{i(ks + xi)}.
//!
//! Derivation (Wu 1961, linear thin-airfoil theory; in the Glauert-series form of Johnson used
//! in Section 2.10.1, eqs 2.96-2.106). Write h = Re(H(s) e^{i omega t}), H = conj(E), and
//! s = (l/2)(1 + cos theta).
//! 1. The plate's normal velocity w = dh/dt + U dh/ds has amplitude i omega H + U H_s; expand
//!    -w/U = A_0 + 2 sum A_n cos(n theta). H and H_s are both (p_0 + p_1 x) e^{-iqx} in
//!    x = cos theta with q = k l / 2 (times a constant), whose Chebyshev coefficients follow
//!    from Jacobi-Anger, e^{-iqx} = J_0(q) + 2 sum (-i)^n J_n(q) T_n(x), and
//!    x T_n = (T_{n+1} + T_{|n-1|}) / 2.
//! 2. The pressure jump dp = rho U^2 Re(e^{i omega t} [a_0 tan(theta/2) + sum a_n sin(n theta)])
//!    with a_0 = 2 (A_0 + A_1) C(sigma) - 2 A_1 (Theodorsen's function on the circulatory
//!    part, sigma = omega l / 2U) and a_n = -(2 i sigma / n)(A_{n+1} - A_{n-1}) + 4 A_n
//!    (eqs 2.101-2.102, which hold for any A_n).
//! 3. Mean thrust = pressure thrust <int dp dh/ds ds> + leading-edge suction
//!    pi rho U^2 l <(Re a_0 e^{i omega t})^2> / 4 (eqs 2.60-2.62 with the Glauert a_0); mean
//!    input power = -<int dp dh/dt ds> (work done on the fluid in the frame swimming at U, as
//!    `/loads.power`). Both integrals of a sine series against a cosine series are closed
//!    forms in the coefficients ([`glauert_product`]).
//!
//! With a uniform envelope this reduces to Wu's closed form in J_0(q), J_1(q); with k = 0 to
//! Garrick's (1936) pitching and heaving plate (tests below).

use super::theory::theodorsen;
use nalgebra::Complex;
use std::f64::consts::PI;

/// Wu's (1961) waving plate: length l, speed U, frequency omega, wavenumber k and the linear
/// envelope E(s) = (e_0 + e_1 s) e^{iks} of h = Re(E e^{-i omega t}).
#[derive(Clone, Debug)]
pub struct WavingPlate {
    pub l: f64,
    pub speed: f64,
    pub omega: f64,
    pub k: f64,
    pub e0: Complex<f64>,
    pub e1: Complex<f64>,
}

/// Mean loads of the waving plate: coefficients on 0.5 rho U^2 l (thrust) and
/// 0.5 rho U^3 l (power).
#[derive(Clone, Copy, Debug)]
pub struct WuMeans {
    /// Pressure-jump thrust, <int dp dh/ds ds>.
    pub pressure_thrust: f64,
    /// Leading-edge suction.
    pub suction: f64,
    /// Input power, -<int dp dh/dt ds>.
    pub power: f64,
}

impl WuMeans {
    /// Total mean thrust coefficient (pressure jump plus suction).
    pub fn thrust(&self) -> f64 {
        self.pressure_thrust + self.suction
    }
}

/// Coefficients c_n of (p_0 + p_1 x) e^{-iqx} = c_0 + 2 sum c_n T_n(x) on [-1, 1], n < len
/// (Jacobi-Anger, Abramowitz and Stegun 9.1.44-45).
fn chebyshev(p0: Complex<f64>, p1: Complex<f64>, q: f64, len: usize) -> Vec<Complex<f64>> {
    let minus_i = Complex::new(0.0, -1.0);
    let b: Vec<Complex<f64>> = (0..=len)
        .map(|n| minus_i.powu(n as u32) * puruspe::Jn(n as u32, q))
        .collect();
    (0..len)
        .map(|n| p0 * b[n] + p1 * 0.5 * (b[n.abs_diff(1)] + b[n + 1]))
        .collect()
}

/// (l/2) times int_0^l [a_0 tan(theta/2) + sum a_n sin(n theta)] conj(f_0 + 2 sum f_m
/// cos(m theta)) ds over 0.5 l: the Glauert products int (1 - cos theta) cos(m theta) and
/// int sin(n theta) sin(theta) cos(m theta) over [0, pi] in closed form.
fn glauert_product(a: &[Complex<f64>], f: &[Complex<f64>]) -> Complex<f64> {
    let at = |n: usize| a.get(n).copied().unwrap_or_default();
    let sine = |n: usize| if n == 0 { Complex::default() } else { at(n) };
    let head = at(0) * (f[0] - f[1]).conj() + 0.5 * at(1) * f[0].conj();
    let tail: Complex<f64> = (1..f.len())
        .map(|m| 0.5 * (at(m + 1) - sine(m - 1)) * f[m].conj())
        .sum();
    PI * (head + tail)
}

impl WavingPlate {
    /// The `waving` motion E(s) = [A - iB(s - b)] e^{i(ks + xi)} (eq 3.2, alpha = 0, beta = 1).
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        l: f64,
        speed: f64,
        a: f64,
        b_amp: f64,
        b: f64,
        k: f64,
        omega: f64,
        xi: f64,
    ) -> Self {
        let phase = Complex::from_polar(1.0, xi);
        WavingPlate {
            l,
            speed,
            omega,
            k,
            e0: Complex::new(a, b_amp * b) * phase,
            e1: Complex::new(0.0, -b_amp) * phase,
        }
    }

    /// Chebyshev coefficients (c_0 + 2 sum c_n cos n theta) of H = conj(E) and of dH/ds.
    fn lateral_series(&self) -> (Vec<Complex<f64>>, Vec<Complex<f64>>) {
        let (half, q) = (0.5 * self.l, 0.5 * self.k * self.l);
        let len = q.abs().ceil() as usize + 30;
        let (c0, c1) = (self.e0.conj(), self.e1.conj());
        let ik = Complex::new(0.0, self.k);
        // H = (c0 + c1 s) e^{-iks}, dH/ds = (c1 - ik c0 - ik c1 s) e^{-iks}, s = half (1 + x).
        let series = |p0: Complex<f64>, p1: Complex<f64>| {
            let shift = Complex::from_polar(1.0, -q);
            chebyshev(shift * (p0 + p1 * half), shift * p1 * half, q, len)
        };
        (series(c0, c1), series(c1 - ik * c0, -ik * c1))
    }

    /// Glauert coefficients a_n of the pressure jump (eqs 2.98, 2.101-2.102) from the upwash
    /// coefficients A_n of -w/U = A_0 + 2 sum A_n cos(n theta).
    pub fn pressure_coefficients(&self) -> Vec<Complex<f64>> {
        let (h, h_s) = self.lateral_series();
        let i_omega = Complex::new(0.0, self.omega / self.speed);
        let big_a: Vec<Complex<f64>> = h
            .iter()
            .zip(&h_s)
            .map(|(h, hs)| -i_omega * h - hs)
            .collect();
        let at = |n: usize| big_a.get(n).copied().unwrap_or_default();
        let sigma = 0.5 * self.omega * self.l / self.speed;
        let i_sigma = Complex::new(0.0, sigma);
        let a0 = 2.0 * (at(0) + at(1)) * theodorsen(sigma) - 2.0 * at(1);
        std::iter::once(a0)
            .chain(
                (1..big_a.len())
                    .map(|n| -2.0 * i_sigma / n as f64 * (at(n + 1) - at(n - 1)) + 4.0 * at(n)),
            )
            .collect()
    }

    /// Mean thrust (pressure jump and suction) and input power coefficients (Wu 1961).
    pub fn means(&self) -> WuMeans {
        let (h, h_s) = self.lateral_series();
        let a = self.pressure_coefficients();
        let i_omega = Complex::new(0.0, self.omega / self.speed);
        let h_t: Vec<Complex<f64>> = h.iter().map(|h| i_omega * h).collect();
        WuMeans {
            pressure_thrust: 0.5 * glauert_product(&a, &h_s).re,
            suction: 0.25 * PI * a[0].norm_sqr(),
            power: -0.5 * glauert_product(&a, &h_t).re,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::validate::theory::{garrick_for_case, garrick_heave_ct};

    fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs()
    }

    /// Wu's closed form for the uniform envelope h = A cos(ks - omega t): with
    /// q = k l / 2, eps = 2A / l, C(sigma) = F + iG, J_n = J_n(q), the pressure thrust
    /// pi q (sigma - q) eps^2 [F (J0^2 - J1^2) + 2 G J0 J1 + J1^2], the suction
    /// pi (sigma - q)^2 eps^2 [(F J0 + G J1)^2 + (G J0 - F J1 + J1)^2], the power sigma / q
    /// times the pressure thrust.
    fn uniform_closed_form(l: f64, speed: f64, amplitude: f64, k: f64, omega: f64) -> [f64; 3] {
        use puruspe::Jn;
        let (q, sigma, eps) = (0.5 * k * l, 0.5 * omega * l / speed, 2.0 * amplitude / l);
        let c = theodorsen(sigma);
        let (f, g) = (c.re, c.im);
        let (j0, j1) = (Jn(0, q), Jn(1, q));
        let pressure = PI
            * q
            * (sigma - q)
            * eps
            * eps
            * (f * (j0 * j0 - j1 * j1) + 2.0 * g * j0 * j1 + j1 * j1);
        let suction = PI
            * (sigma - q).powi(2)
            * eps
            * eps
            * ((f * j0 + g * j1).powi(2) + (g * j0 - f * j1 + j1).powi(2));
        [pressure, suction, sigma / q * pressure]
    }

    /// `waving-small` (l = 2, A = 0.05, k = pi, omega = 5): the series against Wu's closed
    /// form and against an independent numpy evaluation of it (pressure 0.0041761, suction
    /// 0.0012962, power 0.0066464).
    #[test]
    fn uniform_envelope_matches_wu_closed_form() {
        let m = WavingPlate::new(2.0, 1.0, 0.05, 0.0, 0.0, PI, 5.0, 0.0).means();
        let closed = uniform_closed_form(2.0, 1.0, 0.05, PI, 5.0);
        let numpy = [4.176065795656e-3, 1.296203777972e-3, 6.646415140557e-3];
        for (got, (c, n)) in [m.pressure_thrust, m.suction, m.power]
            .iter()
            .zip(closed.iter().zip(numpy))
        {
            assert!(
                rel(*got, *c) < 1e-10 && rel(*got, n) < 1e-6,
                "{got} {c} {n}"
            );
        }
        // A phase xi and a wave on a longer, faster plate change nothing in the agreement.
        let m = WavingPlate::new(1.0, 1.3, 0.02, 0.0, 0.0, 7.0, 9.0, 0.7).means();
        let c = uniform_closed_form(1.0, 1.3, 0.02, 7.0, 9.0);
        assert!(rel(m.pressure_thrust, c[0]) < 1e-10 && rel(m.suction, c[1]) < 1e-10);
        assert!(rel(m.power, c[2]) < 1e-10, "{} {}", m.power, c[2]);
    }

    /// k = 0: the waving plate is the pitching and heaving plate h = A cos(omega t) +
    /// B (s - b) sin(omega t) (the waving B is minus the pitch-heave B), so thrust and power
    /// are Garrick's (1936), from Theodorsen's lift and moment, an independent route.
    #[test]
    fn no_wave_is_garrick_pitch_and_heave() {
        for (l, u, a, b_amp, b, omega) in [
            (1.0, 3.0, 0.05, 0.1, 0.5, 2.0 * PI),
            (2.0, 1.0, 0.0, 0.025, 0.0, 5.0),
            (1.0, 1.0, 0.05, 0.04, 0.75, 2.0),
        ] {
            let m = WavingPlate::new(l, u, a, -b_amp, b, 0.0, omega, 0.0).means();
            let (ct, cp) = garrick_for_case(l, u, a, b_amp, b, omega);
            assert!(rel(m.thrust(), ct) < 1e-10, "{} {ct}", m.thrust());
            assert!(rel(m.power, cp) < 1e-10, "{} {cp}", m.power);
        }
        let m = WavingPlate::new(2.0, 1.0, 0.05, 0.0, 0.0, 0.0, 5.0, 0.0).means();
        assert!(rel(m.thrust(), garrick_heave_ct(5.0, 0.025)) < 1e-12);
    }

    /// The linear envelope with the wave (the `Wu linear envelope` anchor's motion and one with
    /// every term): the closed-form Glauert products against a brute-force midpoint
    /// quadrature in theta of dp (summed from the a_n) times dh/ds and dh/dt (from E(s)
    /// directly, not its Chebyshev series); and the series of H itself against E(s).
    #[test]
    fn linear_envelope_products_match_quadrature() {
        for plate in [
            WavingPlate::new(2.0, 1.0, 0.0, 0.025, 0.0, PI, 5.0, 0.0),
            WavingPlate::new(1.0, 1.2, 0.01, 0.03, -0.3, 5.0, 8.0, 0.4),
        ] {
            let a = plate.pressure_coefficients();
            let m = plate.means();
            let i = Complex::<f64>::i();
            let n = 20000;
            let (mut thrust, mut power) = (0.0, 0.0);
            let (h, _) = plate.lateral_series();
            let mut series_err = 0.0f64;
            for j in 0..n {
                let theta = (j as f64 + 0.5) * PI / n as f64;
                let s = 0.5 * plate.l * (1.0 + theta.cos());
                let wave = Complex::from_polar(1.0, plate.k * s);
                let e = (plate.e0 + plate.e1 * s) * wave;
                let e_s = (plate.e1 + i * plate.k * (plate.e0 + plate.e1 * s)) * wave;
                let (h_amp, h_s) = (e.conj(), e_s.conj());
                let h_t = i * plate.omega * h_amp;
                let dp = a[0] * (0.5 * theta).tan()
                    + (1..a.len())
                        .map(|m| a[m] * (m as f64 * theta).sin())
                        .sum::<Complex<f64>>();
                let ds = 0.5 * plate.l * theta.sin() * PI / n as f64;
                thrust += 0.5 * (dp * h_s.conj()).re * ds;
                power -= 0.5 * (dp * h_t.conj()).re * ds / plate.speed;
                let sum = h[0]
                    + 2.0
                        * (1..h.len())
                            .map(|m| h[m] * (m as f64 * theta).cos())
                            .sum::<Complex<f64>>();
                series_err = series_err.max((sum - h_amp).norm());
            }
            let q = 0.5 * plate.l;
            assert!(series_err < 1e-14, "{series_err}");
            assert!(
                rel(thrust / q, m.pressure_thrust) < 1e-7,
                "{} {}",
                thrust / q,
                m.pressure_thrust
            );
            assert!(rel(power / q, m.power) < 1e-7, "{} {}", power / q, m.power);
        }
    }
}
