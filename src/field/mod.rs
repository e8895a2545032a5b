//! The simulated flow field (spec piv.md 3): velocity and vorticity on any points at a
//! recorded step, in the lab, swimming or body frame, sampled at points or averaged over a
//! PIV interrogation window; as CSV, an MCAP `/field` or Rerun entities.

pub mod box_average;
pub mod output;
#[cfg(feature = "rerun")]
pub mod rerun_out;
pub mod snapshot;

pub use snapshot::{Snapshot, StepSelector};

use crate::Vec2;
use crate::flow::kernel::Kernel;
use serde::Serialize;

/// The frame the field is given in (spec 3.3).
#[derive(
    Clone,
    Copy,
    Debug,
    Default,
    PartialEq,
    Eq,
    Serialize,
    serde::Deserialize,
    schemars::JsonSchema,
    clap::ValueEnum,
)]
#[serde(rename_all = "kebab-case")]
pub enum FrameKind {
    /// As recorded: fluid at rest at infinity, the body swims in -X.
    #[default]
    Lab,
    /// Moving with the mean swimming speed: X' = X + U t, u' = u + U (a flume).
    Swimming,
    /// The recoil frame: origin (-U t + R_X, R), rotated by Theta.
    Body,
}

/// How the model is sampled (spec 3.4).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(rename_all = "kebab-case", tag = "kind")]
pub enum Sampling {
    /// At points with the solver's own kernel (what the solver sees).
    Solver,
    /// At points with a Lamb-Oseen display core of radius r: u_theta (1 - exp(-r^2/r_c^2)).
    LambOseen { radius: f64 },
    /// Averaged over a window of these full widths centred on each point, as a PIV does.
    Window { wx: f64, wz: f64 },
}

/// A rigid map from the chosen frame to the lab: P_lab = origin + Q(theta) p, and the lab
/// velocity of the frame's point p, velocity + omega k x (P - origin).
#[derive(Clone, Copy, Debug)]
struct FrameMap {
    origin: Vec2,
    theta: f64,
    velocity: Vec2,
    omega: f64,
}

impl FrameMap {
    fn rotate(&self, v: Vec2, by: f64) -> Vec2 {
        let (s, c) = (by * self.theta).sin_cos();
        Vec2::new(c * v.x - s * v.y, s * v.x + c * v.y)
    }
    /// A lab point in frame coordinates.
    fn frame_point(&self, p: Vec2) -> Vec2 {
        self.rotate(p - self.origin, -1.0)
    }
    /// The frame's own velocity at its point `p`, in frame axes: Q^T V_0 + omega k x p.
    fn own_velocity(&self, p: Vec2) -> Vec2 {
        self.rotate(self.velocity, -1.0) + self.omega * Vec2::new(-p.y, p.x)
    }
}

impl Snapshot {
    /// Whether the field can be given in `frame`: the body frame needs the step's `/recoil`
    /// when the case has recoil.
    pub fn check_frame(&self, frame: FrameKind) -> anyhow::Result<()> {
        if frame == FrameKind::Body && self.case.recoil.enabled && self.recoil.is_none() {
            anyhow::bail!(
                "--frame body: step {} has no /recoil message (see [output] recoil_every)",
                self.step
            );
        }
        Ok(())
    }

    fn frame_map(&self, frame: FrameKind) -> FrameMap {
        let u = self.case.speed();
        let r = self.recoil.clone().unwrap_or_default();
        match frame {
            FrameKind::Lab => FrameMap {
                origin: Vec2::zeros(),
                theta: 0.0,
                velocity: Vec2::zeros(),
                omega: 0.0,
            },
            FrameKind::Swimming => FrameMap {
                origin: Vec2::new(-u * self.t, 0.0),
                theta: 0.0,
                velocity: Vec2::new(-u, 0.0),
                omega: 0.0,
            },
            FrameKind::Body => FrameMap {
                origin: Vec2::new(-u * self.t + r.r_x, r.r_z),
                theta: r.theta,
                velocity: Vec2::new(-u + r.r_x_dot, r.r_z_dot),
                omega: r.theta_dot,
            },
        }
    }

    /// Every vortex, bound then free, in the coordinates of `frame`.
    pub fn vortices(&self, frame: FrameKind) -> (Vec<Vec2>, Vec<f64>) {
        let map = self.frame_map(frame);
        let at = self
            .bound_at
            .iter()
            .chain(&self.wake_at)
            .map(|&p| map.frame_point(p))
            .collect();
        let gamma = self
            .loads
            .gamma
            .iter()
            .chain(&self.wake.gamma)
            .copied()
            .collect();
        (at, gamma)
    }

    /// Velocity at `points` (coordinates of `frame`) as seen in `frame`.
    pub fn velocity(&self, points: &[Vec2], frame: FrameKind, sampling: Sampling) -> Vec<Vec2> {
        let (at, gamma) = self.vortices(frame);
        let induced = match sampling {
            Sampling::Solver => self.kernel.velocities(points, &at, &gamma),
            Sampling::LambOseen { radius } => lamb_oseen(radius).velocities(points, &at, &gamma),
            Sampling::Window { wx, wz } => {
                box_average::window_velocities(points, Vec2::new(wx, wz) / 2.0, &at, &gamma)
            }
        };
        self.relative(points, induced, frame)
    }

    /// The same on the nodes of a rectilinear grid (row-major iz * nx + ix), faster with a
    /// window.
    pub fn velocity_on_grid(
        &self,
        x: &[f64],
        z: &[f64],
        frame: FrameKind,
        sampling: Sampling,
    ) -> Vec<Vec2> {
        let points = grid_points(x, z);
        let Sampling::Window { wx, wz } = sampling else {
            return self.velocity(&points, frame, sampling);
        };
        let (at, gamma) = self.vortices(frame);
        let induced =
            box_average::window_velocities_on_grid(x, z, Vec2::new(wx, wz) / 2.0, &at, &gamma);
        self.relative(&points, induced, frame)
    }

    /// Induced velocities (already in frame axes, the kernel being rotation-equivariant) less
    /// the frame's own velocity, which is linear in position, so that its window average is
    /// its value at the centre.
    fn relative(&self, points: &[Vec2], induced: Vec<Vec2>, frame: FrameKind) -> Vec<Vec2> {
        let map = self.frame_map(frame);
        points
            .iter()
            .zip(induced)
            .map(|(&p, q)| q - map.own_velocity(p))
            .collect()
    }

    /// Counter-clockwise vorticity averaged over the window of full widths (wx, wz) around
    /// each point: the circulation the window encloses over its area (spec 3.2 b; exact for
    /// point vortices). Frame-independent up to the frame's own rotation 2 omega.
    pub fn window_vorticity(
        &self,
        points: &[Vec2],
        frame: FrameKind,
        wx: f64,
        wz: f64,
    ) -> Vec<f64> {
        let (at, gamma) = self.vortices(frame);
        let spin = 2.0 * self.frame_map(frame).omega;
        box_average::window_vorticity(points, Vec2::new(wx, wz) / 2.0, &at, &gamma)
            .into_iter()
            .map(|w| w - spin)
            .collect()
    }

    /// Bound plus free circulation (zero from rest, Kelvin; pi l U sin alpha on the steady
    /// plate).
    pub fn total_circulation(&self) -> f64 {
        self.loads.gamma.iter().sum::<f64>() + self.wake.gamma.iter().sum::<f64>()
    }

    /// The body's nodes in `frame`.
    pub fn body_outline(&self, frame: FrameKind) -> Vec<Vec2> {
        let map = self.frame_map(frame);
        self.body
            .x
            .iter()
            .zip(&self.body.z)
            .map(|(&x, &z)| map.frame_point(Vec2::new(x, z)))
            .collect()
    }

    /// Distance from each point (in `frame`) to the body polyline.
    pub fn distance_to_body(&self, points: &[Vec2], frame: FrameKind) -> Vec<f64> {
        distance_to_polyline(points, &self.body_outline(frame))
    }
}

/// Distance from each point to a polyline.
pub fn distance_to_polyline(points: &[Vec2], line: &[Vec2]) -> Vec<f64> {
    points
        .iter()
        .map(|&p| {
            line.windows(2)
                .map(|s| {
                    let d = s[1] - s[0];
                    let f = ((p - s[0]).dot(&d) / d.norm_squared()).clamp(0.0, 1.0);
                    (p - (s[0] + f * d)).norm()
                })
                .fold(f64::INFINITY, f64::min)
        })
        .collect()
}

/// The Lamb-Oseen display core as a kernel: u_theta = Gamma / 2 pi r (1 - exp(-r^2 / r_c^2)).
fn lamb_oseen(radius: f64) -> LambOseen {
    LambOseen { radius }
}

struct LambOseen {
    radius: f64,
}

impl LambOseen {
    fn velocities(&self, targets: &[Vec2], sources: &[Vec2], gamma: &[f64]) -> Vec<Vec2> {
        let point = Kernel {
            model: crate::flow::kernel::CoreModel::Rankine,
            radius: 0.0,
        };
        let rc2 = self.radius * self.radius;
        targets
            .iter()
            .map(|&t| {
                sources
                    .iter()
                    .zip(gamma)
                    .fold(Vec2::zeros(), |acc, (&p, &g)| {
                        let r2 = (t - p).norm_squared();
                        acc + g * (1.0 - (-r2 / rc2).exp()) * point.unit_velocity(t, p)
                    })
            })
            .collect()
    }
}

/// The nodes of a rectilinear grid, row-major iz * nx + ix.
pub fn grid_points(x: &[f64], z: &[f64]) -> Vec<Vec2> {
    z.iter()
        .flat_map(|&b| x.iter().map(move |&a| Vec2::new(a, b)))
        .collect()
}

/// A rectilinear grid given as `x0:x1:dx,z0:z1:dz` (both ends included when they fall on a
/// node).
#[derive(Clone, Debug, PartialEq)]
pub struct GridSpec {
    pub x: Vec<f64>,
    pub z: Vec<f64>,
}

impl std::str::FromStr for GridSpec {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let axis = |part: &str, name: &str| -> Result<Vec<f64>, String> {
            let v: Vec<f64> = part
                .split(':')
                .map(|t| {
                    t.trim()
                        .parse::<f64>()
                        .map_err(|_| format!("'{t}' is not a number"))
                })
                .collect::<Result<_, _>>()?;
            let [a, b, d] = v[..] else {
                return Err(format!("{name} axis '{part}' is not start:end:step"));
            };
            if !(a.is_finite() && b.is_finite() && d.is_finite() && d > 0.0 && b > a) {
                return Err(format!(
                    "{name} axis '{part}': need start < end and step > 0"
                ));
            }
            let n = ((b - a) / d + 1e-9).floor() as usize + 1;
            if !(2..=4096).contains(&n) {
                return Err(format!(
                    "{name} axis '{part}' has {n} nodes (allowed 2..=4096)"
                ));
            }
            Ok((0..n).map(|i| a + i as f64 * d).collect())
        };
        let (x, z) = s
            .split_once(',')
            .ok_or_else(|| format!("'{s}' is not x0:x1:dx,z0:z1:dz"))?;
        Ok(GridSpec {
            x: axis(x, "X")?,
            z: axis(z, "Z")?,
        })
    }
}

impl std::str::FromStr for Sampling {
    type Err = String;
    /// `solver`, `lamb-oseen:R`, or `window:W` / `window:WX,WZ` (full widths).
    fn from_str(s: &str) -> Result<Self, String> {
        let num = |t: &str| -> Result<f64, String> {
            t.trim()
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite() && *v > 0.0)
                .ok_or_else(|| format!("'{t}' is not a positive number"))
        };
        match s.split_once(':') {
            None if s == "solver" => Ok(Sampling::Solver),
            Some(("lamb-oseen", r)) => Ok(Sampling::LambOseen { radius: num(r)? }),
            Some(("window", w)) => match w.split_once(',') {
                Some((a, b)) => Ok(Sampling::Window {
                    wx: num(a)?,
                    wz: num(b)?,
                }),
                None => Ok(Sampling::Window {
                    wx: num(w)?,
                    wz: num(w)?,
                }),
            },
            _ => Err(format!(
                "'{s}' is not solver, lamb-oseen:R or window:W[,WZ]"
            )),
        }
    }
}
