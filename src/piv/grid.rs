//! Plain rectilinear grids and fields shared by the measured and the sampled model field (spec piv.md 2.1).

use crate::piv::field::PivField;
use serde::Serialize;
use std::fmt;

/// Rectilinear node coordinates, both ascending (spec 2.1).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Grid {
    pub x: Vec<f64>,
    pub y: Vec<f64>,
}

impl Grid {
    /// Number of nodes along x (spec 2.1).
    pub fn nx(&self) -> usize {
        self.x.len()
    }

    /// Number of nodes along y (spec 2.1).
    pub fn ny(&self) -> usize {
        self.y.len()
    }

    /// Number of nodes, nx·ny (spec 2.1).
    pub fn len(&self) -> usize {
        self.x.len() * self.y.len()
    }

    /// True when the grid has no node (spec 2.1).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Row-major index iy·nx + ix of node (ix, iy) (spec 2.1).
    #[inline]
    pub fn at(&self, ix: usize, iy: usize) -> usize {
        iy * self.x.len() + ix
    }

    /// Node (ix, iy) of a row-major index (spec 2.1).
    #[inline]
    pub fn node(&self, k: usize) -> (usize, usize) {
        (k % self.x.len(), k / self.x.len())
    }

    /// Position (x, y) of node k (spec 2.1).
    #[inline]
    pub fn position(&self, k: usize) -> (f64, f64) {
        let (ix, iy) = self.node(k);
        (self.x[ix], self.y[iy])
    }

    /// Area of the dual (half-way) cell of node k, used as ΔA in Σ ω ΔA (spec 4.3).
    pub fn cell_area(&self, k: usize) -> f64 {
        let (ix, iy) = self.node(k);
        dual_width(&self.x, ix) * dual_width(&self.y, iy)
    }

    /// Largest mean spacing max(dx, dy) (spec 4.3, Γ1/Γ2 disc radius).
    pub fn max_spacing(&self) -> f64 {
        mean_spacing(&self.x).max(mean_spacing(&self.y))
    }
}

/// Half the distance between the neighbours of node i (one side at the edges).
fn dual_width(c: &[f64], i: usize) -> f64 {
    let lo = c[i.saturating_sub(1)];
    let hi = c[(i + 1).min(c.len() - 1)];
    0.5 * (hi - lo)
}

/// Mean spacing of ascending coordinates, 0 for fewer than two.
fn mean_spacing(c: &[f64]) -> f64 {
    match c {
        [first, .., last] => (last - first) / (c.len() - 1) as f64,
        _ => 0.0,
    }
}

/// A scalar per node with its validity (row-major, spec 2.1, 4.2).
#[derive(Clone, Debug, Serialize)]
pub struct ScalarField {
    pub grid: Grid,
    pub values: Vec<f64>,
    pub valid: Vec<bool>,
}

impl ScalarField {
    /// The valid node of largest value, as (index, value) (spec 4.3 goldens).
    pub fn argmax(&self) -> Option<(usize, f64)> {
        self.values
            .iter()
            .zip(&self.valid)
            .enumerate()
            .filter(|(_, (_, ok))| **ok)
            .map(|(k, (v, _))| (k, *v))
            .fold(None, |best, (k, v)| match best {
                Some((_, b)) if b >= v => best,
                _ => Some((k, v)),
            })
    }
}

/// A velocity field on a grid: u, v and validity, row-major iy·nx + ix (spec 2.1).
#[derive(Clone, Debug, Serialize)]
pub struct VectorField {
    pub grid: Grid,
    pub u: Vec<f64>,
    pub v: Vec<f64>,
    pub valid: Vec<bool>,
}

impl VectorField {
    /// Velocity (u, v) at node k (spec 2.1).
    #[inline]
    pub fn q(&self, k: usize) -> [f64; 2] {
        [self.u[k], self.v[k]]
    }
}

impl From<&PivField> for VectorField {
    /// Drops units and metadata; a node is valid only if the reader said so and u, v are finite (spec 2.1).
    fn from(f: &PivField) -> Self {
        let valid = f
            .valid
            .iter()
            .zip(f.u.iter().zip(&f.v))
            .map(|(ok, (u, v))| *ok && u.is_finite() && v.is_finite())
            .collect();
        VectorField {
            grid: Grid {
                x: f.x.clone(),
                y: f.y.clone(),
            },
            u: f.u.clone(),
            v: f.v.clone(),
            valid,
        }
    }
}

/// Two fields that should share a grid do not (spec 4.1, 3.5).
#[derive(Clone, Debug, PartialEq)]
pub struct GridMismatch;

impl fmt::Display for GridMismatch {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("fields are not on the same grid")
    }
}

impl std::error::Error for GridMismatch {}
