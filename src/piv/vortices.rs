//! Γ1/Γ2 vortex identification, vortex records, Lagrangian clusters, matching and wake spacings (spec piv.md 4.3, 4.4).

use crate::piv::derivatives::vorticity;
use crate::piv::grid::{Grid, ScalarField, VectorField};
use schemars::JsonSchema;
use serde::Serialize;
use std::f64::consts::FRAC_2_PI;

/// Neighbourhood S of Γ1/Γ2 about a node, P excluded (spec 4.3).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Neighbourhood {
    /// Nodes with dist ≤ (r + 0.5)·max(dx, dy) (pivpy's disc; default r = 2).
    Disc { r: usize },
    /// The full (2r+1)² square.
    Square { r: usize },
}

impl Neighbourhood {
    /// Node offsets (dix, diy) of S about (ix, iy), or None if S leaves the grid.
    fn offsets(&self, g: &Grid, ix: usize, iy: usize) -> Option<Vec<(usize, usize)>> {
        let r = match *self {
            Neighbourhood::Disc { r } | Neighbourhood::Square { r } => r,
        };
        if ix < r || iy < r || ix + r >= g.nx() || iy + r >= g.ny() {
            return None;
        }
        let reach = (r as f64 + 0.5) * g.max_spacing();
        let nodes = (iy - r..=iy + r)
            .flat_map(|jy| (ix - r..=ix + r).map(move |jx| (jx, jy)))
            .filter(|&(jx, jy)| (jx, jy) != (ix, iy))
            .filter(|&(jx, jy)| match self {
                Neighbourhood::Square { .. } => true,
                Neighbourhood::Disc { .. } => (g.x[jx] - g.x[ix]).hypot(g.y[jy] - g.y[iy]) <= reach,
            })
            .collect();
        Some(nodes)
    }
}

/// Γ1(P) = (1/N) Σ_M (PM × q_M)·ẑ / (|PM||q_M|) over the valid nodes of S (spec 4.3, Graftieaux et al. 2001).
pub fn gamma1(f: &VectorField, nb: Neighbourhood) -> ScalarField {
    graftieaux(f, nb, false)
}

/// Γ2: Γ1 with q_M − q̃_P, q̃_P the mean of q over P and the valid nodes of S (Galilean invariant) (spec 4.3, Graftieaux eq. 11).
pub fn gamma2(f: &VectorField, nb: Neighbourhood) -> ScalarField {
    graftieaux(f, nb, true)
}

fn graftieaux(f: &VectorField, nb: Neighbourhood, galilean: bool) -> ScalarField {
    let g = &f.grid;
    let mut values = vec![0.0; g.len()];
    let mut valid = vec![false; g.len()];
    for k in 0..g.len() {
        let (ix, iy) = g.node(k);
        let Some(nodes) = nb.offsets(g, ix, iy) else {
            continue;
        };
        let members: Vec<usize> = nodes
            .iter()
            .map(|&(jx, jy)| g.at(jx, jy))
            .filter(|&m| f.valid[m])
            .collect();
        if !f.valid[k] || members.is_empty() {
            continue;
        }
        let n = members.len() as f64;
        let mean = if galilean {
            let su: f64 = f.u[k] + members.iter().map(|&m| f.u[m]).sum::<f64>();
            let sv: f64 = f.v[k] + members.iter().map(|&m| f.v[m]).sum::<f64>();
            [su / (n + 1.0), sv / (n + 1.0)]
        } else {
            [0.0, 0.0]
        };
        let (px, py) = g.position(k);
        let sum: f64 = members
            .iter()
            .map(|&m| {
                let (mx, my) = g.position(m);
                let (dx, dy) = (mx - px, my - py);
                let (qu, qv) = (f.u[m] - mean[0], f.v[m] - mean[1]);
                let norm = dx.hypot(dy) * qu.hypot(qv);
                if norm > 0.0 {
                    (dx * qv - dy * qu) / norm
                } else {
                    0.0
                }
            })
            .sum();
        values[k] = sum / n;
        valid[k] = true;
    }
    ScalarField {
        grid: g.clone(),
        values,
        valid,
    }
}

/// A vortex as position and circulation (spec 4.3).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Centre {
    pub x: f64,
    pub y: f64,
    pub gamma: f64,
}

impl Centre {
    fn same_sign(&self, other: &Centre) -> bool {
        (self.gamma > 0.0) == (other.gamma > 0.0)
    }

    fn distance(&self, other: &Centre) -> f64 {
        (self.x - other.x).hypot(self.y - other.y)
    }
}

/// A vortex found on a grid: ω-weighted centre, Γ = Σ ω ΔA, core radius √(A/π), peak ω (spec 4.3).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct VortexRecord {
    pub centre: Centre,
    pub area: f64,
    pub core_radius: f64,
    pub peak_omega: f64,
    /// Γ1 at the local maximum that seeded the region.
    pub gamma1_peak: f64,
    /// Row-major index of that maximum.
    pub peak_node: usize,
    /// Nodes in the Γ2 region (4-connected).
    pub nodes: usize,
}

/// Default `--gamma1-min` (spec 4.3).
pub const GAMMA1_MIN: f64 = 0.6;

/// Vortices: |Γ1| local maxima ≥ gamma1_min, each grown into its 4-connected |Γ2| > 2/π region of the same sign (spec 4.3).
pub fn identify(f: &VectorField, nb: Neighbourhood, gamma1_min: f64) -> Vec<VortexRecord> {
    let (g1, g2, w) = (gamma1(f, nb), gamma2(f, nb), vorticity(f));
    let mut owner = vec![false; f.grid.len()];
    let mut out = Vec::new();
    for k in local_maxima(&g1, gamma1_min) {
        let sign = g1.values[k].signum();
        let core = |m: usize| g2.valid[m] && sign * g2.values[m] > FRAC_2_PI;
        if owner[k] || !core(k) {
            continue;
        }
        let region = flood(&f.grid, k, core);
        region.iter().for_each(|&m| owner[m] = true);
        if let Some(centre) = record(&w, &region, g1.values[k], k) {
            out.push(centre);
        }
    }
    out
}

/// Valid nodes with |Γ1| ≥ min and not below any valid 8-neighbour.
fn local_maxima(g1: &ScalarField, min: f64) -> Vec<usize> {
    let g = &g1.grid;
    (0..g.len())
        .filter(|&k| g1.valid[k] && g1.values[k].abs() >= min)
        .filter(|&k| {
            let (ix, iy) = g.node(k);
            let (ix, iy) = (ix as isize, iy as isize);
            (-1..=1).all(|dy| {
                (-1..=1).all(|dx| match neighbour(g, ix + dx, iy + dy) {
                    Some(m) if g1.valid[m] => g1.values[m].abs() <= g1.values[k].abs(),
                    _ => true,
                })
            })
        })
        .collect()
}

fn neighbour(g: &Grid, ix: isize, iy: isize) -> Option<usize> {
    let inside = ix >= 0 && iy >= 0 && (ix as usize) < g.nx() && (iy as usize) < g.ny();
    inside.then(|| g.at(ix as usize, iy as usize))
}

/// 4-connected region of nodes satisfying `inside`, grown from `seed`.
fn flood(g: &Grid, seed: usize, inside: impl Fn(usize) -> bool) -> Vec<usize> {
    let mut seen = vec![false; g.len()];
    let mut stack = vec![seed];
    let mut region = Vec::new();
    seen[seed] = true;
    while let Some(k) = stack.pop() {
        region.push(k);
        let (ix, iy) = g.node(k);
        let (ix, iy) = (ix as isize, iy as isize);
        for (dx, dy) in [(-1, 0), (1, 0), (0, -1), (0, 1)] {
            if let Some(m) = neighbour(g, ix + dx, iy + dy)
                && !seen[m]
                && inside(m)
            {
                seen[m] = true;
                stack.push(m);
            }
        }
    }
    region.sort_unstable();
    region
}

/// Record of a region from the nodes where ω is valid; None if Σ ω = 0.
fn record(
    w: &ScalarField,
    region: &[usize],
    gamma1_peak: f64,
    peak_node: usize,
) -> Option<VortexRecord> {
    let g = &w.grid;
    let nodes: Vec<usize> = region.iter().copied().filter(|&m| w.valid[m]).collect();
    let sum_w: f64 = nodes.iter().map(|&m| w.values[m]).sum();
    if nodes.is_empty() || sum_w == 0.0 {
        return None;
    }
    let (sx, sy) = nodes.iter().fold((0.0, 0.0), |(sx, sy), &m| {
        let (x, y) = g.position(m);
        (sx + w.values[m] * x, sy + w.values[m] * y)
    });
    let gamma = nodes.iter().map(|&m| w.values[m] * g.cell_area(m)).sum();
    let area: f64 = nodes.iter().map(|&m| g.cell_area(m)).sum();
    let peak_omega = nodes
        .iter()
        .map(|&m| w.values[m])
        .fold(0.0, |p: f64, v| if v.abs() > p.abs() { v } else { p });
    Some(VortexRecord {
        centre: Centre {
            x: sx / sum_w,
            y: sy / sum_w,
            gamma,
        },
        area,
        core_radius: (area / std::f64::consts::PI).sqrt(),
        peak_omega,
        gamma1_peak,
        peak_node,
        nodes: region.len(),
    })
}

/// A cluster of same-sign point vortices: Γ = ΣΓ_k, centroid ΣΓ_k r_k/ΣΓ_k, radius of gyration (spec 4.3).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Cluster {
    pub centre: Centre,
    pub radius_gyration: f64,
    /// Indices of the member point vortices, ascending.
    pub members: Vec<usize>,
}

/// Single-linkage clusters of same-sign point vortices within distance d (`--cluster-d`); Γ = 0 points are skipped (spec 4.3).
pub fn cluster(points: &[Centre], d: f64) -> Vec<Cluster> {
    let mut parent: Vec<usize> = (0..points.len()).collect();
    for i in 0..points.len() {
        for j in i + 1..points.len() {
            let linked = points[i].gamma != 0.0
                && points[i].same_sign(&points[j])
                && points[i].distance(&points[j]) <= d;
            if linked {
                let (ri, rj) = (root(&mut parent, i), root(&mut parent, j));
                parent[ri.max(rj)] = ri.min(rj);
            }
        }
    }
    let mut groups: Vec<Vec<usize>> = vec![Vec::new(); points.len()];
    for (i, p) in points.iter().enumerate() {
        if p.gamma != 0.0 {
            let r = root(&mut parent, i);
            groups[r].push(i);
        }
    }
    groups
        .into_iter()
        .filter(|m| !m.is_empty())
        .map(|members| summarise(points, members))
        .collect()
}

fn root(parent: &mut [usize], mut i: usize) -> usize {
    while parent[i] != i {
        parent[i] = parent[parent[i]];
        i = parent[i];
    }
    i
}

fn summarise(points: &[Centre], members: Vec<usize>) -> Cluster {
    let gamma: f64 = members.iter().map(|&i| points[i].gamma).sum();
    let x = members
        .iter()
        .map(|&i| points[i].gamma * points[i].x)
        .sum::<f64>()
        / gamma;
    let y = members
        .iter()
        .map(|&i| points[i].gamma * points[i].y)
        .sum::<f64>()
        / gamma;
    let centre = Centre { x, y, gamma };
    let inertia: f64 = members
        .iter()
        .map(|&i| points[i].gamma * points[i].distance(&centre).powi(2))
        .sum();
    Cluster {
        centre,
        radius_gyration: (inertia / gamma).sqrt(),
        members,
    }
}

/// One matched pair: indices, distance Δr and Γ_s/Γ_e (spec 4.3; in `piv compare` the
/// contour circulations, or the cores' where either vortex has no contour).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, JsonSchema)]
pub struct Match {
    pub measured: usize,
    pub simulated: usize,
    pub dr: f64,
    pub gamma_ratio: f64,
}

/// Result of greedy matching with unmatched counts (spec 4.3).
#[derive(Clone, Debug, PartialEq, Serialize, JsonSchema)]
pub struct Matching {
    pub pairs: Vec<Match>,
    pub unmatched_measured: usize,
    pub unmatched_simulated: usize,
}

/// Greedy nearest same-sign pairs within match_d (`--match-d`), closest first (spec 4.3).
pub fn match_vortices(measured: &[Centre], simulated: &[Centre], match_d: f64) -> Matching {
    let mut candidates: Vec<(f64, usize, usize)> = measured
        .iter()
        .enumerate()
        .flat_map(|(i, e)| simulated.iter().enumerate().map(move |(j, s)| (i, e, j, s)))
        .filter(|(_, e, _, s)| e.same_sign(s))
        .map(|(i, e, j, s)| (e.distance(s), i, j))
        .filter(|(dr, _, _)| *dr <= match_d)
        .collect();
    candidates.sort_by(|a, b| a.0.total_cmp(&b.0));
    let (mut used_e, mut used_s) = (vec![false; measured.len()], vec![false; simulated.len()]);
    let mut pairs = Vec::new();
    for (dr, i, j) in candidates {
        if !used_e[i] && !used_s[j] {
            used_e[i] = true;
            used_s[j] = true;
            pairs.push(Match {
                measured: i,
                simulated: j,
                dr,
                gamma_ratio: simulated[j].gamma / measured[i].gamma,
            });
        }
    }
    Matching {
        unmatched_measured: measured.len() - pairs.len(),
        unmatched_simulated: simulated.len() - pairs.len(),
        pairs,
    }
}

/// Coordinates (along, across) the unit swimming axis of the centres of one sign (Γ = 0 skipped).
fn row(centres: &[Centre], positive: bool, axis: [f64; 2]) -> Vec<(f64, f64)> {
    centres
        .iter()
        .filter(|c| c.gamma != 0.0 && (c.gamma > 0.0) == positive)
        .map(|c| (c.x * axis[0] + c.y * axis[1], c.y * axis[0] - c.x * axis[1]))
        .collect()
}

fn mean(xs: &[f64]) -> Option<f64> {
    (!xs.is_empty()).then(|| xs.iter().sum::<f64>() / xs.len() as f64)
}

/// Longitudinal same-sign spacing a: mean gap along the axis between consecutive same-sign centres (spec 4.4).
pub fn longitudinal_spacing(centres: &[Centre], axis: [f64; 2]) -> Option<f64> {
    let gaps: Vec<f64> = [true, false]
        .iter()
        .flat_map(|&positive| {
            let mut s: Vec<f64> = row(centres, positive, axis).iter().map(|p| p.0).collect();
            s.sort_by(f64::total_cmp);
            s.windows(2).map(|w| w[1] - w[0]).collect::<Vec<_>>()
        })
        .collect();
    mean(&gaps)
}

/// Lateral spacing b: distance across the axis between the mean positive and the mean negative row (spec 4.4).
pub fn lateral_spacing(centres: &[Centre], axis: [f64; 2]) -> Option<f64> {
    let across = |positive| {
        mean(
            &row(centres, positive, axis)
                .iter()
                .map(|p| p.1)
                .collect::<Vec<_>>(),
        )
    };
    Some((across(true)? - across(false)?).abs())
}

/// Jet angle θ_j (rad, ccw from the axis) of the velocity sampled at the midpoint of a counter-rotating pair (spec 4.4).
pub fn jet_angle(
    a: &Centre,
    b: &Centre,
    axis: [f64; 2],
    sample: impl Fn(f64, f64) -> Option<[f64; 2]>,
) -> Option<f64> {
    if a.same_sign(b) || a.gamma == 0.0 || b.gamma == 0.0 {
        return None;
    }
    let q = sample(0.5 * (a.x + b.x), 0.5 * (a.y + b.y))?;
    let along = q[0] * axis[0] + q[1] * axis[1];
    let across = axis[0] * q[1] - axis[1] * q[0];
    Some(across.atan2(along))
}
