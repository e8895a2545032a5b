//! Body motion: a midline described in the body frame, carried by a rigid frame that swims
//! in -X (and, with recoil, translates and rotates; eqs 3.13-3.15).
//!
//! The hydrodynamics only asks for the position, velocity and acceleration of material points
//! s at time t: [`BodySamples`] holds the midline's answer for one step, and
//! [`BodySamples::in_frame`] carries it into the lab by a trial recoil frame.

mod plate;
mod wave;

pub use plate::{Chopra, PitchHeave, Surge, Translation};
pub use wave::{Envelope, TravellingWave};

use crate::Vec2;

/// Position, velocity and acceleration of one material point.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PointMotion {
    pub pos: Vec2,
    pub vel: Vec2,
    pub acc: Vec2,
}

/// A prescribed midline in the body frame: h(s, t) = (h_x, h_z) and its time derivatives.
pub trait Midline: Send + Sync {
    /// Body-frame displacement of material point `s` at time `t`, with its first and second
    /// time derivatives (eqs 2.11-2.12, 3.3-3.6).
    fn h(&self, s: f64, t: f64) -> PointMotion;
    /// The same at several material points at once (midlines that integrate along s do it
    /// in one pass).
    fn sample(&self, s: &[f64], t: f64) -> Vec<PointMotion> {
        s.iter().map(|&s| self.h(s, t)).collect()
    }
    /// Body length l.
    fn length(&self) -> f64;
    /// Period of the motion, if it is periodic.
    fn period(&self) -> Option<f64>;
}

/// The rigid frame carrying the midline: forward swimming at speed U in -X plus the recoil
/// translation R_X(t) (streamwise, Section 5.6), R(t) (in Z) and rotation Theta(t) about the
/// frame origin (eqs 3.13-3.15).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Frame {
    pub speed: f64,
    pub r_x: f64,
    pub r_x_dot: f64,
    pub r_x_ddot: f64,
    pub r: f64,
    pub r_dot: f64,
    pub r_ddot: f64,
    pub theta: f64,
    pub theta_dot: f64,
    pub theta_ddot: f64,
}

impl Frame {
    /// A frame swimming at `speed` in -X with no recoil.
    pub fn swimming(speed: f64) -> Self {
        Frame {
            speed,
            ..Default::default()
        }
    }

    /// Origin of the body frame, X_0(t) + R_X i + R k = (-U t + R_X, R): the mean nose
    /// position carried by the recoil translation. Moments are taken about it (see [`Frame::apply`]
    /// and the note in `sim`): the thesis' fixed X_0 = (-U t, 0) (Section 3.3) makes the
    /// unbalanced streamwise force exert a moment R x (F_x - inertia) that grows with the
    /// recoil drift.
    pub fn origin(&self, t: f64) -> Vec2 {
        Vec2::new(-self.speed * t + self.r_x, self.r)
    }

    /// Lab-frame motion of a body-frame point (eqs 3.13a-3.15b in matrix form:
    /// X = X_0 + R k + Q(Theta) h, with X_0 + R k the frame's origin).
    pub fn apply(&self, t: f64, h: PointMotion) -> PointMotion {
        let (s, c) = self.theta.sin_cos();
        let q = |v: Vec2| Vec2::new(c * v.x - s * v.y, s * v.x + c * v.y);
        // d Q/d Theta = Q J with J the quarter-turn (x, z) -> (-z, x).
        let qj = |v: Vec2| q(Vec2::new(-v.y, v.x));
        let (w, wd) = (self.theta_dot, self.theta_ddot);
        PointMotion {
            pos: self.origin(t) + q(h.pos),
            vel: Vec2::new(-self.speed + self.r_x_dot, self.r_dot) + q(h.vel) + w * qj(h.pos),
            acc: Vec2::new(self.r_x_ddot, self.r_ddot)
                + q(h.acc)
                + 2.0 * w * qj(h.vel)
                + wd * qj(h.pos)
                - w * w * q(h.pos),
        }
    }
}

/// The midline sampled at a body's material points at one instant, in the body frame:
/// computed once per step, carried by any number of trial frames (the recoil iterations).
#[derive(Clone, Debug)]
pub struct BodySamples {
    pub t: f64,
    pub s: Vec<f64>,
    pub h: Vec<PointMotion>,
}

impl BodySamples {
    pub fn new(midline: &dyn Midline, s: Vec<f64>, t: f64) -> Self {
        let h = midline.sample(&s, t);
        BodySamples { t, s, h }
    }

    /// Lab-frame motion of every sample in `frame`.
    pub fn in_frame(&self, frame: &Frame) -> Vec<PointMotion> {
        self.h.iter().map(|&h| frame.apply(self.t, h)).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The frame transformation's velocity and acceleration agree with finite differences of
    /// its position when R and Theta vary in time.
    #[test]
    fn frame_derivatives_match_finite_differences() {
        let mid = PitchHeave {
            length: 1.0,
            heave: 0.1,
            pitch: 0.2,
            axis: 0.3,
            omega: 2.0,
        };
        let frame_at = |t: f64| Frame {
            speed: 1.0,
            r_x: 0.05 * (1.5 * t).cos(),
            r_x_dot: -0.075 * (1.5 * t).sin(),
            r_x_ddot: -0.1125 * (1.5 * t).cos(),
            r: 0.1 * (3.0 * t).sin(),
            r_dot: 0.3 * (3.0 * t).cos(),
            r_ddot: -0.9 * (3.0 * t).sin(),
            theta: 0.2 * (2.0 * t).cos(),
            theta_dot: -0.4 * (2.0 * t).sin(),
            theta_ddot: -0.8 * (2.0 * t).cos(),
        };
        let at = |t: f64| frame_at(t).apply(t, mid.h(0.8, t));
        let (t, e) = (0.7, 1e-4);
        let p = at(t);
        let vel_fd = (at(t + e).pos - at(t - e).pos) / (2.0 * e);
        let acc_fd = (at(t + e).vel - at(t - e).vel) / (2.0 * e);
        assert!((p.vel - vel_fd).norm() < 1e-7, "{} vs {}", p.vel, vel_fd);
        assert!((p.acc - acc_fd).norm() < 1e-7, "{} vs {}", p.acc, acc_fd);
    }
}
