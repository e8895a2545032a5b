//! Rigid flat-plate motions of Chapter 2, as body-frame midlines.

use super::{Midline, PointMotion};
use crate::Vec2;
use std::f64::consts::PI;

/// A plate at fixed incidence `alpha` (nose up), translating at the frame's speed: the steady
/// plate (Section 2.5) and the impulsive start (Section 2.9).
#[derive(Clone, Debug)]
pub struct Translation {
    pub length: f64,
    pub alpha: f64,
}

impl Midline for Translation {
    fn h(&self, s: f64, _t: f64) -> PointMotion {
        PointMotion {
            pos: s * Vec2::new(self.alpha.cos(), -self.alpha.sin()),
            ..Default::default()
        }
    }
    fn length(&self) -> f64 {
        self.length
    }
    fn period(&self) -> Option<f64> {
        None
    }
}

/// A plate at zero incidence in an oscillating stream U (1 + B cos omega t) (Section 5.4): in
/// the frame swimming at U it surges, h_x = s - (U B / omega) sin omega t, so its velocity in
/// the lab is -U (1 + B cos omega t).
#[derive(Clone, Debug)]
pub struct Surge {
    pub length: f64,
    pub speed: f64,
    /// Relative amplitude B of the stream's oscillation.
    pub amplitude: f64,
    pub omega: f64,
}

impl Midline for Surge {
    fn h(&self, s: f64, t: f64) -> PointMotion {
        let (ub, w) = (self.speed * self.amplitude, self.omega);
        let (sn, cs) = (w * t).sin_cos();
        PointMotion {
            pos: Vec2::new(s - ub / w * sn, 0.0),
            vel: Vec2::new(-ub * cs, 0.0),
            acc: Vec2::new(ub * w * sn, 0.0),
        }
    }
    fn length(&self) -> f64 {
        self.length
    }
    fn period(&self) -> Option<f64> {
        Some(2.0 * PI / self.omega)
    }
}

/// Small-amplitude pitching and heaving about the axis s = b (eqs 2.94-2.95):
/// h_z = Re([A - iB(s - b)] e^{i omega t}), h_x = b + (s - b) sqrt(1 - B^2 sin^2 omega t).
#[derive(Clone, Debug)]
pub struct PitchHeave {
    pub length: f64,
    /// Heave amplitude A.
    pub heave: f64,
    /// Pitch amplitude B.
    pub pitch: f64,
    /// Pitch axis b, as arc length from the nose.
    pub axis: f64,
    pub omega: f64,
}

impl Midline for PitchHeave {
    fn h(&self, s: f64, t: f64) -> PointMotion {
        let (a, b, w, d) = (self.heave, self.pitch, self.omega, s - self.axis);
        let (sn, cs) = (w * t).sin_cos();
        // q = sqrt(1 - B^2 sin^2 wt) keeps the plate inextensible (2.95).
        let q = (1.0 - b * b * sn * sn).sqrt();
        let g = b * b * sn * cs * w;
        let q_dot = -g / q;
        let g_dot = b * b * w * w * (2.0 * w * t).cos();
        let q_ddot = -g_dot / q - g * g / (q * q * q);
        PointMotion {
            pos: Vec2::new(self.axis + d * q, a * cs + b * d * sn),
            vel: Vec2::new(d * q_dot, -a * w * sn + b * d * w * cs),
            acc: Vec2::new(d * q_ddot, -a * w * w * cs - b * d * w * w * sn),
        }
    }
    fn length(&self) -> f64 {
        self.length
    }
    fn period(&self) -> Option<f64> {
        Some(2.0 * PI / self.omega)
    }
}

/// Chopra's large-amplitude heave with a small angle of attack to the trailing-edge path
/// (eqs 2.111-2.115): trailing edge at Z_0 = h cos omega t, plate inclined at theta - alpha with
/// tan theta = Z_0'/X_0' and alpha = alpha_0 sin omega t. The body frame puts the mean nose at 0.
#[derive(Clone, Debug)]
pub struct Chopra {
    pub length: f64,
    pub speed: f64,
    /// Heave amplitude h of the trailing edge.
    pub heave: f64,
    pub alpha_0: f64,
    pub omega: f64,
}

impl Chopra {
    /// Inclination phi = theta - alpha and its first two time derivatives.
    fn inclination(&self, t: f64) -> (f64, f64, f64) {
        let w = self.omega;
        let r = self.heave * w / self.speed;
        let (sn, cs) = (w * t).sin_cos();
        // tan theta = (h w / U) sin wt, since X_0' = -U and Z_0' = -h w sin wt.
        let theta = (r * sn).atan();
        let (num, den) = (r * w * cs, 1.0 + r * r * sn * sn);
        let theta_dot = num / den;
        let theta_ddot = (-r * w * w * sn * den - num * 2.0 * r * r * w * sn * cs) / (den * den);
        let a = self.alpha_0;
        (
            theta - a * sn,
            theta_dot - a * w * cs,
            theta_ddot + a * w * w * sn,
        )
    }
}

impl Midline for Chopra {
    fn h(&self, s: f64, t: f64) -> PointMotion {
        let (phi, phi_dot, phi_ddot) = self.inclination(t);
        let (sp, cp) = phi.sin_cos();
        let d = s - self.length;
        let (w, h) = (self.omega, self.heave);
        PointMotion {
            pos: Vec2::new(self.length + d * cp, h * (w * t).cos() + d * sp),
            vel: Vec2::new(-d * sp * phi_dot, -h * w * (w * t).sin() + d * cp * phi_dot),
            acc: Vec2::new(
                -d * (cp * phi_dot * phi_dot + sp * phi_ddot),
                -h * w * w * (w * t).cos() + d * (-sp * phi_dot * phi_dot + cp * phi_ddot),
            ),
        }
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

    fn check_derivatives(m: &dyn Midline) {
        let e = 1e-5;
        for &t in &[0.1, 0.77, 1.9] {
            for &s in &[0.0, 0.4, m.length()] {
                let p = m.h(s, t);
                let vel_fd = (m.h(s, t + e).pos - m.h(s, t - e).pos) / (2.0 * e);
                let acc_fd = (m.h(s, t + e).vel - m.h(s, t - e).vel) / (2.0 * e);
                assert!(
                    (p.vel - vel_fd).norm() < 1e-8,
                    "vel {} vs {}",
                    p.vel,
                    vel_fd
                );
                assert!(
                    (p.acc - acc_fd).norm() < 1e-7,
                    "acc {} vs {}",
                    p.acc,
                    acc_fd
                );
            }
        }
    }

    fn check_inextensible(m: &dyn Midline) {
        let l = m.length();
        for &t in &[0.3, 1.1] {
            let len = (m.h(l, t).pos - m.h(0.0, t).pos).norm();
            assert!((len - l).abs() < 1e-12, "chord {len}");
        }
    }

    #[test]
    fn pitch_heave_derivatives_and_length() {
        let m = PitchHeave {
            length: 1.0,
            heave: 0.05,
            pitch: 0.1,
            axis: 0.5,
            omega: 2.0 * PI,
        };
        check_derivatives(&m);
        check_inextensible(&m);
    }

    #[test]
    fn chopra_derivatives_and_length() {
        let m = Chopra {
            length: 2.0,
            speed: 1.0,
            heave: 1.0,
            alpha_0: 0.24,
            omega: 0.2,
        };
        check_derivatives(&m);
        check_inextensible(&m);
        // The trailing edge follows Z_0 = h cos wt (2.114).
        let te = m.h(2.0, 3.0).pos.y;
        assert!((te - (0.2f64 * 3.0).cos()).abs() < 1e-14);
    }
}
