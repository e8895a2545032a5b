//! The boundary layer on both sides of the swimming body (Sections 5.3.3, 5.5): the panel
//! method's outer velocity splined onto the stations, one Keller-box layer per side, and the
//! skin friction they exert on the panels (eq 5.22).

use super::keller::{BoundaryLayer, Grid, NotConverged, Profile, Scheme};
use crate::body::Friction;
use crate::spline::Spline;
use serde::{Deserialize, Serialize};

/// The `[boundary_layer]` section of a case. Lengths in body lengths, velocities in U.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct BoundaryLayerSection {
    /// Reynolds number U l / nu (eq 5.46).
    #[serde(rename = "Re")]
    pub re: f64,
    /// First station s_0 / l; ahead of it the layer is quasi-steady Blasius (Section 5.3.2).
    #[serde(default = "default_s0")]
    pub s0: f64,
    /// Stations from s_0 to the tail, in geometric progression.
    #[serde(default = "default_stations")]
    pub stations: usize,
    /// Intervals J across the layer.
    #[serde(rename = "J", default = "default_j")]
    pub j: usize,
    /// Outer edge of the grid in zeta = n / sqrt(s) (eq 5.11).
    #[serde(default = "default_zeta_max")]
    pub zeta_max: f64,
    /// Ratio of the outermost to the innermost zeta interval.
    #[serde(default = "default_stretch")]
    pub stretch: f64,
    #[serde(default = "default_scheme")]
    pub scheme: Scheme,
    /// Start time in periods: the layer starts as quasi-steady Blasius on that step's outer
    /// velocity and exerts drag from the next step on.
    #[serde(rename = "t_start_over_T", default = "default_start")]
    pub t_start_periods: f64,
}

fn default_s0() -> f64 {
    0.1
}
fn default_stations() -> usize {
    100
}
fn default_j() -> usize {
    60
}
fn default_zeta_max() -> f64 {
    10.0
}
fn default_stretch() -> f64 {
    4.0
}
fn default_scheme() -> Scheme {
    Scheme::SecondOrder
}
fn default_start() -> f64 {
    1.0
}

impl BoundaryLayerSection {
    pub fn grid(&self) -> Grid {
        Grid::new(
            self.s0,
            1.0,
            self.stations,
            self.zeta_max,
            self.j,
            self.stretch,
        )
    }
}

/// Upper (+normal) and lower side.
pub type Sides<T> = [T; 2];

/// One time level of both sides: profiles, outer velocity and wall shear at the stations.
#[derive(Clone, Debug)]
pub struct Level {
    pub profiles: Sides<Vec<Profile>>,
    /// Outer velocity on U at each station.
    pub edge: Sides<Vec<f64>>,
    /// Wall shear E(zeta = 0) at each station (eq 5.22: drag per unit length E / sqrt(Re)).
    pub wall_shear: Sides<Vec<f64>>,
}

impl Level {
    fn new(profiles: Sides<Vec<Profile>>, edge: Sides<Vec<f64>>) -> Self {
        let wall_shear = [0, 1].map(|k| profiles[k].iter().map(|p| p.e[0]).collect());
        Level {
            profiles,
            edge,
            wall_shear,
        }
    }

    /// Stations with backflow on each side: reversed outer velocity, negative wall shear or
    /// reversed flow anywhere across the layer.
    pub fn backflow(&self) -> Sides<Vec<bool>> {
        [0, 1].map(|k| {
            self.profiles[k]
                .iter()
                .zip(&self.edge[k])
                .map(|(p, &u_e)| u_e < 0.0 || p.e[0] < 0.0 || p.u.iter().any(|&u| u < 0.0))
                .collect()
        })
    }
}

/// The two sides' layers along a body of length `length` swimming at `speed`.
#[derive(Serialize, Deserialize)]
pub struct BodyLayer {
    sides: Sides<BoundaryLayer>,
    re: f64,
    speed: f64,
    length: f64,
}

impl BodyLayer {
    /// Quasi-steady Blasius on both sides for outer velocities `edge` (on U) at the stations.
    pub fn start(
        cfg: &BoundaryLayerSection,
        speed: f64,
        length: f64,
        edge: &Sides<Vec<f64>>,
    ) -> Self {
        let grid = cfg.grid();
        BodyLayer {
            sides: [0, 1].map(|k| BoundaryLayer::blasius_start(grid.clone(), &edge[k], cfg.scheme)),
            re: cfg.re,
            speed,
            length,
        }
    }

    /// Station arc lengths on the body.
    pub fn stations(&self) -> Vec<f64> {
        self.sides[0]
            .grid
            .s
            .iter()
            .map(|s| s * self.length)
            .collect()
    }

    /// The panel method's outer velocities at arc lengths `sc` (collocation points), splined
    /// (Section 5.3.3) and averaged over each of the `stations`' (on l) own part of the
    /// body, put on U. A station's part runs from the midpoint with the station before to
    /// the midpoint with the next; the first's is symmetric about it, the last's ends at
    /// the tail. Sampled at the stations instead, the outer velocity carries detail finer
    /// than they are apart: on cosine panels (`eel-recoil` at N = 100, the last panel
    /// 2.5e-4 long) the Kutta condition's fall of the velocity jump to the trailing edge,
    /// from 0.33 to 0.16 U over the last 0.003 l, came in as a step between the last two
    /// stations (0.977 and 1), and the layer failed there within 37 steps, whatever the
    /// scheme, station count, J or time step. In smooth flow the mean differs from the
    /// value at the station at second order in the stations' spacing, and at first order at
    /// the last station, whose part is one-sided: that is the part that filters the edge.
    pub fn edge_at_stations(
        stations: &[f64],
        length: f64,
        speed: f64,
        sc: &[f64],
        side_velocity: &Sides<Vec<f64>>,
    ) -> Sides<Vec<f64>> {
        let n = stations.len();
        let part = |k: usize| {
            let before = if k > 0 {
                0.5 * (stations[k - 1] + stations[k])
            } else {
                1.5 * stations[0] - 0.5 * stations[1]
            };
            let after = if k + 1 < n {
                0.5 * (stations[k] + stations[k + 1])
            } else {
                stations[k]
            };
            (before * length, after * length)
        };
        [0, 1].map(|k| {
            let spline = Spline::new(sc, &side_velocity[k]).expect("collocation points increase");
            (0..n)
                .map(|i| {
                    let (a, b) = part(i);
                    spline.integral(a, b) / (b - a) / speed
                })
                .collect()
        })
    }

    /// The next time level, `dt` (body time) later, for outer velocities `edge`, Newton
    /// starting from `guess` if given (another trial's solution of the same level); the
    /// layers themselves are unchanged until [`BodyLayer::accept`].
    pub fn level(
        &self,
        edge: Sides<Vec<f64>>,
        dt: f64,
        t: f64,
        guess: Option<&Level>,
    ) -> Result<Level, NotConverged> {
        // The layer's units: time in l / U (`t` only labels errors and stays in body time).
        let dt = dt * self.speed / self.length;
        let side = |k: usize| {
            let start = guess.map(|g| g.profiles[k].as_slice());
            self.sides[k].solve(&edge[k], Some(dt), t, start)
        };
        // The sides are independent: one thread each.
        let (upper, lower) = rayon::join(|| side(0), || side(1));
        Ok(Level::new([upper?, lower?], edge))
    }

    pub fn accept(&mut self, level: Level) {
        let Level { profiles, edge, .. } = level;
        for (k, (p, e)) in profiles.into_iter().zip(edge).enumerate() {
            self.sides[k].accept(p, &e);
        }
    }

    /// Drag per unit length D+- = U^2 E / sqrt(Re) at the stations (eq 5.22).
    pub fn drag_per_length(&self, level: &Level) -> Sides<Vec<f64>> {
        let q = self.speed * self.speed / self.re.sqrt();
        [0, 1].map(|k| level.wall_shear[k].iter().map(|e| q * e).collect())
    }

    /// The skin friction on panels with node arc lengths `nodes` and depth l_Z (eq 6.6)
    /// `depth[j]`: each side's drag integrated exactly over each panel, ahead of s_0 the
    /// quasi-steady Blasius E sqrt(s) = E(s_0) sqrt(s_0), between stations E linear in s.
    pub fn friction(&self, level: &Level, nodes: &[f64], depth: &[f64]) -> Friction {
        let s = &self.sides[0].grid.s;
        let q = self.speed * self.speed * self.length / self.re.sqrt();
        let per_panel = |e: &[f64]| -> Vec<f64> {
            let c: Vec<f64> = nodes
                .iter()
                .map(|&x| wall_shear_integral(s, e, x / self.length))
                .collect();
            c.windows(2).map(|w| q * (w[1] - w[0])).collect()
        };
        let (upper, lower) = (
            per_panel(&level.wall_shear[0]),
            per_panel(&level.wall_shear[1]),
        );
        Friction {
            drag: upper.iter().zip(&lower).map(|(a, b)| a + b).collect(),
            couple: (0..depth.len())
                .map(|j| 0.5 * depth[j] * (upper[j] - lower[j]))
                .collect(),
        }
    }
}

/// int_0^x E ds for wall shear `e` at stations `s`: quasi-steady Blasius ahead of s_0
/// (E = E_0 sqrt(s_0 / s)), piecewise linear between stations, constant beyond the last.
pub fn wall_shear_integral(s: &[f64], e: &[f64], x: f64) -> f64 {
    let (s0, e0) = (s[0], e[0]);
    if x <= s0 {
        return 2.0 * e0 * (s0 * x.max(0.0)).sqrt();
    }
    let mut sum = 2.0 * e0 * s0;
    for i in 1..s.len() {
        if x <= s[i] {
            let f = (x - s[i - 1]) / (s[i] - s[i - 1]);
            let e_x = e[i - 1] + f * (e[i] - e[i - 1]);
            return sum + 0.5 * (e[i - 1] + e_x) * (x - s[i - 1]);
        }
        sum += 0.5 * (e[i - 1] + e[i]) * (s[i] - s[i - 1]);
    }
    sum + e[s.len() - 1] * (x - s[s.len() - 1])
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The stations' means of a smooth outer velocity against its values there, as the
    /// stations double (geometric, as the layer's grid): second order at the interior
    /// stations (the error falls 4 times), first order at the last (2 times).
    #[test]
    fn station_means_of_a_smooth_velocity_converge() {
        let sc: Vec<f64> = (0..=2000).map(|i| i as f64 / 2000.0).collect();
        let u = |s: f64| 1.0 + 0.3 * (3.0 * s).sin();
        let side = sc.iter().map(|&s| u(s)).collect::<Vec<_>>();
        let errors = |n: usize| {
            let stations = Grid::new(0.1, 1.0, n, 10.0, 8, 4.0).s;
            let edge = BodyLayer::edge_at_stations(
                &stations,
                1.0,
                1.0,
                &sc,
                &[side.clone(), side.clone()],
            );
            let err: Vec<f64> = stations
                .iter()
                .zip(&edge[0])
                .map(|(&s, e)| (e - u(s)).abs())
                .collect();
            let interior = err[..n - 1].iter().fold(0.0f64, |m, &e| m.max(e));
            (interior, err[n - 1])
        };
        let (coarse, fine) = (errors(50), errors(100));
        let (interior, last) = (coarse.0 / fine.0, coarse.1 / fine.1);
        println!("station means: interior error falls {interior:.2}x, last {last:.2}x");
        assert!(
            interior > 3.5 && (1.8..2.3).contains(&last),
            "{interior} {last}"
        );
    }

    /// The panel integrals of the wall shear add up to the layer's own integral, and ahead of
    /// s_0 follow the Blasius 1/sqrt(s).
    #[test]
    fn panel_integrals_are_exact_sums() {
        let s = [0.1, 0.2, 0.4, 1.0];
        let e = [3.0, 2.0, 1.5, 1.0];
        let total = wall_shear_integral(&s, &e, 1.0);
        let expected = 2.0 * 3.0 * 0.1 + 0.25 + 0.35 + 0.75;
        assert!((total - expected).abs() < 1e-14, "{total} vs {expected}");
        let nodes = [0.0, 0.025, 0.1, 0.3, 0.7, 1.0];
        let parts: Vec<f64> = nodes
            .windows(2)
            .map(|w| wall_shear_integral(&s, &e, w[1]) - wall_shear_integral(&s, &e, w[0]))
            .collect();
        assert!((parts.iter().sum::<f64>() - total).abs() < 1e-14);
        // int_0^0.025 3 sqrt(0.1 / s) ds = 6 sqrt(0.1 * 0.025) = 0.3.
        assert!((parts[0] - 0.3).abs() < 1e-14, "{}", parts[0]);
    }
}
