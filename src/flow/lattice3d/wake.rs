//! The lattice's wake (Section 4.2.5, Fig. 4.4): rows of N_Y rings shed from the trailing
//! edge, each taking the previous step's trailing-edge ring strengths, free (rolled up,
//! eq 4.25) or frozen in the lab, truncated by whole rows.

use crate::Vec3;
use crate::flow::kernel3d::{RingLattice, Segments};
use serde::{Deserialize, Serialize};

/// The committed wake: node rows, oldest (farthest downstream) first, N_Y + 1 nodes each, the
/// last one the trailing-edge rings' aft leg where it was at the last committed step; the
/// strengths of the rings between consecutive rows; and the trailing-edge ring strengths of
/// the last committed step, which the row shed at the next step takes.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Wake3d {
    n_y: usize,
    #[serde(with = "crate::serde_points::points3")]
    nodes: Vec<Vec3>,
    gamma: Vec<f64>,
    te_gamma: Vec<f64>,
}

impl Wake3d {
    pub fn new(n_y: usize) -> Self {
        Wake3d {
            n_y,
            ..Default::default()
        }
    }

    /// Number of committed node rows.
    fn node_rows(&self) -> usize {
        self.nodes.len() / (self.n_y + 1)
    }

    /// The wake's rings, front first, and their strengths. With the trial's trailing-edge
    /// leg `te`, the trial's wake: row 0 is the ring row shed at the trial, whose front leg is
    /// `te` and whose aft leg the last committed trailing-edge leg (at the first step there is
    /// none). Without, the committed rings only.
    pub fn lattice(&self, te: Option<&[Vec3]>) -> (RingLattice, Vec<f64>) {
        let w = self.n_y + 1;
        let stored = self.node_rows();
        let rows = match te {
            Some(_) => stored,
            None => stored.saturating_sub(1),
        };
        if rows == 0 {
            return (RingLattice::default(), Vec::new());
        }
        let mut nodes = Vec::with_capacity((rows + 1) * w);
        let mut gamma = Vec::with_capacity(rows * self.n_y);
        if let Some(te) = te {
            nodes.extend_from_slice(te);
            gamma.extend_from_slice(&self.te_gamma);
        }
        for r in (0..stored).rev() {
            nodes.extend_from_slice(&self.nodes[r * w..(r + 1) * w]);
        }
        for r in (0..stored - 1).rev() {
            gamma.extend_from_slice(&self.gamma[r * self.n_y..(r + 1) * self.n_y]);
        }
        (
            RingLattice {
                rows,
                cols: self.n_y,
                nodes,
            },
            gamma,
        )
    }

    /// The trial's wake as unique segments with their net strengths.
    pub fn segments(&self, te: &[Vec3]) -> Segments {
        let (lattice, gamma) = self.lattice(Some(te));
        lattice.segments(&gamma)
    }

    /// Sheds the trial's row: its front leg `te` becomes a node row and the ring between it
    /// and the last row takes the previous trailing-edge strengths; `te_gamma` is kept for
    /// the next step's row.
    pub fn shed(&mut self, te: &[Vec3], te_gamma: &[f64]) {
        if self.node_rows() > 0 {
            self.gamma.extend_from_slice(&self.te_gamma);
        }
        self.nodes.extend_from_slice(te);
        self.te_gamma = te_gamma.to_vec();
    }

    /// Every committed node, oldest row first (the rows of [`Wake3d::lattice`] reversed).
    pub fn nodes(&self) -> &[Vec3] {
        &self.nodes
    }

    /// Moves every node by dt times its velocity (eq 4.25), the just-released trailing-edge
    /// row included.
    pub fn advect(&mut self, velocity: &[Vec3], dt: f64) {
        for (p, v) in self.nodes.iter_mut().zip(velocity) {
            *p += dt * v;
        }
    }

    /// Drops the oldest ring rows, whole (so Kelvin's theorem still holds), while every node
    /// of the row in front of them is farther than `d_t` from `from`; returns the dropped
    /// rings and their strengths.
    pub fn truncate(&mut self, from: Vec3, d_t: f64) -> (RingLattice, Vec<f64>) {
        let w = self.n_y + 1;
        let mut drop = 0;
        while self.node_rows() - drop >= 2
            && self.nodes[(drop + 1) * w..(drop + 2) * w]
                .iter()
                .all(|p| (p - from).norm() > d_t)
        {
            drop += 1;
        }
        // The dropped rings, front first as in [`Wake3d::lattice`], end on the row in front
        // of them, which stays as the wake's last row.
        let node_rows = if drop > 0 { drop + 1 } else { 0 };
        let dropped = RingLattice {
            rows: drop,
            cols: self.n_y,
            nodes: (0..node_rows)
                .rev()
                .flat_map(|r| self.nodes[r * w..(r + 1) * w].to_vec())
                .collect(),
        };
        let gamma = (0..drop)
            .rev()
            .flat_map(|r| self.gamma[r * self.n_y..(r + 1) * self.n_y].to_vec())
            .collect();
        self.nodes.drain(..drop * w);
        self.gamma.drain(..drop * self.n_y);
        (dropped, gamma)
    }
}
