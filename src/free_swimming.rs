//! Free swimming (thesis Chapter 7's proposal; Section 5.6's full recoil as Newton's law):
//! the prescribed undulation h(s, t) stays in the body frame and the forward speed becomes an
//! output.
//!
//! The full recoil already solves, every step, for the rigid increment (R_X, R, Theta) that
//! makes hydrodynamic minus inertial force and moment vanish (eqs 3.8, 3.10, 5.47a):
//!
//!   F_X(pressure jump, suction, skin friction) = d/dt integral m_b X' ds,
//!
//! with X(s, t) = X_0(t) + Q(Theta) h(s, t). Its X row *is* the streamwise equation of motion
//! of the body: M_b X_0'' plus the deforming body's own momentum change equals the net
//! streamwise force; the added mass the panel method implies comes in through the pressure
//! jump of each trial frame (the dPhi/dt term of eq 2.47 sees the trial acceleration), so it
//! needs no model of its own. Imposed-speed runs carry the body in a frame moving at the
//! imposed U, X_0 = -U t + R_X. A free run sets that frame's speed to zero: X_0 = R_X, so the
//! body's position and velocity are the time integrals of its own acceleration from the
//! starting speed U0 (the last two increments of the recoil history are those of a steady
//! motion at -U0), and R_X is not a small correction about an imposed motion but the whole
//! streamwise position. The increments formulation of [`crate::recoil::RecoilProblem`]
//! keeps the rates exact however large R_X grows.
//!
//! The case's U stays the reference speed: the default time step l / (N U), the periods'
//! start times, the coefficients (on 0.5 rho U^2 l) and the boundary layer's units and
//! Reynolds number Re = U l / nu (nu is the fluid's: Re is a property of the reference, and
//! the layer is driven by the panel method's outer velocity relative to the body, which
//! carries the actual speed). Nothing of the flow depends on the reference otherwise: the
//! shed vortex sits on the trailing edge's actual path (the trial frame's), the wake moves in
//! the lab frame.
//!
//! What a free run records per step ([`SwimLog`], topic `/swim`): the speed U(t) = -X_0',
//! the distance X_0(0) - X_0(t), the power into the fluid relative to the body's current
//! forward velocity, and over the last full period T the mean speed
//! U_bar = (X_0(t - T) - X_0(t)) / T, the cost of transport
//! integral P dt / (M_b (X_0(t - T) - X_0(t))), and the Strouhal number f A / U_bar with A
//! the tail's peak-to-peak excursion relative to the origin's path, Z_tail - R.

use crate::Vec2;
use crate::kinematics::Frame;
use crate::record::{StepRecord, Swim};
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;

/// The X velocity of the frame a free run's power is measured against: the body frame
/// origin's own, (-U(t), 0).
pub fn forward_velocity(frame: &Frame) -> Vec2 {
    Vec2::new(-frame.speed + frame.r_x_dot, 0.0)
}

/// One step's values the per-period figures need.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
struct Sample {
    /// X_0, the body frame origin's X.
    x: f64,
    /// Z_tail - R.
    tail: f64,
    /// Power into the fluid.
    power: f64,
}

/// The run's swimming history over the last period, from which each step's `/swim` message
/// is formed (part of a checkpoint's state).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SwimLog {
    dt: f64,
    /// Steps in a period, n = round(T / dt).
    period_steps: usize,
    /// The body's mass per span M_b.
    mass: f64,
    /// The last n + 1 samples, the oldest first (at most).
    samples: VecDeque<Sample>,
}

impl SwimLog {
    /// A log for a body of mass `mass` beating with period `period`, stepped by `dt`.
    pub fn new(period: f64, dt: f64, mass: f64) -> Self {
        SwimLog {
            dt,
            period_steps: ((period / dt).round() as usize).max(1),
            mass,
            samples: VecDeque::new(),
        }
    }

    /// Takes a free run's step record (frame speed 0: X_0 = R_X, U = -R_X') and returns its
    /// `/swim` message.
    pub fn observe(&mut self, rec: &StepRecord) -> Swim {
        let (r, n) = (&rec.recoil, self.period_steps);
        let tail = rec.body.z.last().copied().unwrap_or_default() - r.r_z;
        let now = Sample {
            x: r.r_x,
            tail,
            power: rec.loads.power,
        };
        self.samples.push_back(now);
        if self.samples.len() > n + 1 {
            self.samples.pop_front();
        }
        let mut swim = Swim {
            step: rec.step(),
            t: rec.t(),
            speed: -r.r_x_dot,
            distance: -r.r_x,
            power: now.power,
            ..Default::default()
        };
        if self.samples.len() == n + 1 {
            // The period's n steps: samples 1..=n; its distance from sample 0 to sample n.
            let period = n as f64 * self.dt;
            let travelled = self.samples[0].x - now.x;
            let work: f64 = self.samples.iter().skip(1).map(|s| s.power * self.dt).sum();
            let (lo, hi) = self
                .samples
                .iter()
                .skip(1)
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), s| {
                    (lo.min(s.tail), hi.max(s.tail))
                });
            swim.mean_speed = travelled / period;
            swim.tail_amplitude = hi - lo;
            if travelled > 0.0 {
                swim.cost_of_transport = work / (self.mass * travelled);
                swim.strouhal = swim.tail_amplitude / (period * swim.mean_speed);
            }
        }
        swim
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A body moving at constant speed with a sinusoidal tail gives the speed, the distance,
    /// St = f A / U with A twice the amplitude, and the cost of transport P T / (M U T).
    #[test]
    fn per_period_figures_of_a_steady_swimmer() {
        let (dt, period, u, amp, power, mass) = (0.01, 0.48, 0.8, 0.07, 0.3, 0.02);
        let mut log = SwimLog::new(period, dt, mass);
        let mut last = Swim::default();
        for step in 1..=120u64 {
            let t = step as f64 * dt;
            let mut rec = StepRecord::default();
            rec.loads.step = step;
            rec.loads.t = t;
            rec.recoil.r_x = -u * t;
            rec.recoil.r_x_dot = -u;
            rec.recoil.r_z = 0.01;
            // The grid holds the crests: t = 0.12 + 0.24 j (phase pi/2 + pi j).
            rec.body.z = vec![
                0.0,
                0.01 + amp * (2.0 * std::f64::consts::PI * t / period).sin(),
            ];
            rec.loads.power = power;
            last = log.observe(&rec);
            // The first full period (48 steps) ends at step 49, from the first sample.
            assert_eq!(last.strouhal == 0.0, step <= 48, "step {step}");
        }
        assert!((last.speed - u).abs() < 1e-12);
        assert!((last.distance - u * 1.2).abs() < 1e-12);
        assert!((last.mean_speed - u).abs() < 1e-12);
        assert!((last.tail_amplitude - 2.0 * amp).abs() < 1e-12);
        assert!((last.strouhal - 2.0 * amp / (period * u)).abs() < 1e-12);
        assert!((last.cost_of_transport - power / (mass * u)).abs() < 1e-9);
    }
}
