//! Alignment of a PIV measurement with the simulation (spec piv.md 3.6): length and speed
//! scales, swimming direction, mirror, reference point, flume or still water, time.
//!
//! The comparison is made in the *comparison frame*: the PIV's own axes, with lengths in body
//! lengths l measured from the reference point and velocities in units of U. The PIV grid and
//! its interrogation windows stay axis-aligned there, so the model is sampled exactly as the
//! PIV measured; the model's vortices are carried into it by the isometry
//! xi = A^T (P - X_ref), whose rows A = [e_X; e_Z] are the simulation's axes in PIV axes, and
//! change sign under a reflection (det A = -1).

use crate::Vec2;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// Which way the fish swims in the PIV image (tail to nose).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, JsonSchema)]
pub struct Direction {
    /// Angle of the tail-to-nose direction from the PIV +x axis, degrees counter-clockwise.
    pub degrees: f64,
}

impl std::str::FromStr for Direction {
    type Err = String;
    /// `-x`, `+x`, `-y`, `+y` or an angle in degrees.
    fn from_str(s: &str) -> Result<Self, String> {
        let degrees = match s {
            "+x" | "x" => 0.0,
            "+y" | "y" => 90.0,
            "-x" => 180.0,
            "-y" => 270.0,
            _ => s
                .parse::<f64>()
                .ok()
                .filter(|d| d.is_finite())
                .ok_or_else(|| format!("'{s}' is not -x, +x, -y, +y or an angle in degrees"))?,
        };
        Ok(Direction { degrees })
    }
}

/// Whether the PIV was taken in a flume (fish holding station in a stream U_p) or in still
/// water (free swimming at U_p).
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, JsonSchema, clap::ValueEnum,
)]
#[serde(rename_all = "kebab-case")]
pub enum Flow {
    Flume,
    Still,
}

/// The point of the body that the PIV point `at` is.
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, JsonSchema, clap::ValueEnum,
)]
#[serde(rename_all = "kebab-case")]
pub enum Origin {
    /// The first body node at the matched step.
    Nose,
    /// The last body node.
    Tail,
    /// The body frame's origin without lateral recoil, (-U t + R_X, 0).
    MeanNose,
}

/// Everything that places a PIV field in the simulation.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, JsonSchema)]
pub struct Mapping {
    /// Body length (or chord) of the experiment, m.
    pub length: f64,
    /// Swimming or flume speed of the experiment, m/s.
    pub speed: f64,
    pub direction: Direction,
    /// The PIV image is a mirror image of the simulation's X-Z plane.
    pub mirror: bool,
    pub origin: Origin,
    /// PIV coordinates (m) of the reference point at the matched frame.
    pub at: [f64; 2],
    pub flow: Flow,
}

impl Mapping {
    /// The simulation's X and Z axes as PIV unit vectors: e_X = -e (it swims in -X), e_Z =
    /// m rot90(e_X) with m = -1 when mirrored.
    pub fn axes(&self) -> (Vec2, Vec2) {
        // Exact for the four axis directions (sin 180 deg is not 0 in floating point).
        let (s, c) = match self.direction.degrees.rem_euclid(360.0) {
            0.0 => (0.0, 1.0),
            90.0 => (1.0, 0.0),
            180.0 => (0.0, -1.0),
            270.0 => (-1.0, 0.0),
            d => d.to_radians().sin_cos(),
        };
        let e_x = -Vec2::new(c, s);
        let m = if self.mirror { -1.0 } else { 1.0 };
        (e_x, m * Vec2::new(-e_x.y, e_x.x))
    }

    /// det A: +1, or -1 for a mirror image (circulation and vorticity change sign).
    pub fn handedness(&self) -> f64 {
        if self.mirror { -1.0 } else { 1.0 }
    }

    /// A PIV position (m) in the comparison frame (l units, PIV axes, from the reference
    /// point), for a simulation of body length `l`.
    pub fn piv_to_frame(&self, p: Vec2, l: f64) -> Vec2 {
        (l / self.length) * (p - Vec2::new(self.at[0], self.at[1]))
    }

    /// A simulation position in the comparison frame, with the reference point `x_ref`.
    pub fn sim_to_frame(&self, p: Vec2, x_ref: Vec2) -> Vec2 {
        let (e_x, e_z) = self.axes();
        let d = p - x_ref;
        d.x * e_x + d.y * e_z
    }

    /// A comparison-frame position as simulation coordinates.
    pub fn frame_to_sim(&self, xi: Vec2, x_ref: Vec2) -> Vec2 {
        let (e_x, e_z) = self.axes();
        x_ref + Vec2::new(xi.dot(&e_x), xi.dot(&e_z))
    }

    /// A measured velocity (m/s, PIV axes) in the comparison frame's units of U, as the lab
    /// (`to_lab`) or the swimming frame would see it: a flume's stream, U along e_X, is taken
    /// off for the lab; still water gains it for the swimming frame.
    pub fn piv_velocity(&self, q: Vec2, speed: f64, to_lab: bool) -> Vec2 {
        let (e_x, _) = self.axes();
        let stream = match (self.flow, to_lab) {
            (Flow::Flume, true) => -1.0,
            (Flow::Still, false) => 1.0,
            _ => 0.0,
        };
        (speed / self.speed) * q + stream * speed * e_x
    }

    /// The inverse of [`Mapping::piv_velocity`]: a comparison-frame velocity (units of U,
    /// lab or swimming frame as `from_lab` says) as the PIV measures it, m/s in PIV axes.
    pub fn velocity_to_piv(&self, q: Vec2, speed: f64, from_lab: bool) -> Vec2 {
        let (e_x, _) = self.axes();
        let stream = match (self.flow, from_lab) {
            (Flow::Flume, true) => -1.0,
            (Flow::Still, false) => 1.0,
            _ => 0.0,
        };
        (self.speed / speed) * (q - stream * speed * e_x)
    }

    /// Simulated time of a PIV time tau, given that tau0 is simulated time t0 (spec 3.6).
    pub fn sim_time(&self, tau: f64, tau0: f64, t0: f64, l: f64, speed: f64) -> f64 {
        t0 + (self.speed / self.length) * (l / speed) * (tau - tau0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mapping(deg: f64, mirror: bool) -> Mapping {
        Mapping {
            length: 0.1,
            speed: 0.2,
            direction: Direction { degrees: deg },
            mirror,
            origin: Origin::Nose,
            at: [0.03, -0.01],
            flow: Flow::Flume,
        }
    }

    /// The frame maps are inverse isometries; a fish facing -x unmirrored is the simulation's
    /// own orientation.
    #[test]
    fn maps_invert_and_keep_lengths() {
        let x_ref = Vec2::new(-2.0, 0.1);
        for (deg, mirror) in [(180.0, false), (0.0, true), (37.0, false), (250.0, true)] {
            let m = mapping(deg, mirror);
            let p = Vec2::new(-1.2, 0.4);
            let back = m.frame_to_sim(m.sim_to_frame(p, x_ref), x_ref);
            assert!((back - p).norm() < 1e-14);
            assert!(((m.sim_to_frame(p, x_ref)).norm() - (p - x_ref).norm()).abs() < 1e-14);
            let (a, b) = m.axes();
            assert!((a.x * b.y - a.y * b.x - m.handedness()).abs() < 1e-15);
        }
        let same = mapping(180.0, false);
        assert_eq!(same.axes(), (Vec2::new(1.0, 0.0), Vec2::new(0.0, 1.0)));
        // A flume's stream U_p along +e_X (tail-ward) is nothing in the lab.
        let q = same.piv_velocity(Vec2::new(0.2, 0.0), 1.0, true);
        assert!(q.norm() < 1e-15);
        // velocity_to_piv inverts piv_velocity, flume or still, lab or swimming frame.
        for (flow, to_lab) in [
            (Flow::Flume, true),
            (Flow::Still, true),
            (Flow::Flume, false),
        ] {
            let m = Mapping {
                flow,
                ..mapping(37.0, true)
            };
            let q = Vec2::new(0.13, -0.04);
            let back = m.velocity_to_piv(m.piv_velocity(q, 3.0, to_lab), 3.0, to_lab);
            assert!((back - q).norm() < 1e-15);
        }
    }
}
