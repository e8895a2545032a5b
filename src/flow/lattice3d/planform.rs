//! Tabulated planforms (spec section 1, "Fish-like / tapered planforms"): the half span
//! l_Y(s_X), piecewise linear in the body's arc length, maps the fixed strip fractions eta_j
//! to s_Y = eta_j l_Y(s_X), so the rings are trapezoids whose nodes take X and Z from the
//! midline at their own s_X. The leading edge (s_X = 0) and the trailing edge (s_X = l) stay
//! straight and spanwise: the side edges carry the taper and shed nothing.

use crate::flow::panel2d::Panels;
use serde::{Deserialize, Serialize};

/// The half span at the table's arc lengths, linear between them and held at the end values
/// outside (the trailing-edge rings' aft leg, k U dt behind the body, and the wake
/// take the trailing edge's span).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Outline {
    pub s: Vec<f64>,
    pub l_y: Vec<f64>,
}

impl Outline {
    /// The table's segment holding `s` (the first or last one outside the table).
    fn segment(&self, s: f64) -> usize {
        self.s
            .partition_point(|&x| x <= s)
            .clamp(1, self.s.len() - 1)
    }

    /// l_Y(s).
    pub fn at(&self, s: f64) -> f64 {
        let s = s.clamp(self.s[0], self.s[self.s.len() - 1]);
        let k = self.segment(s);
        let f = (s - self.s[k - 1]) / (self.s[k] - self.s[k - 1]);
        self.l_y[k - 1] + f * (self.l_y[k] - self.l_y[k - 1])
    }

    /// dl_Y/ds at `s` (zero outside the table, where the span is held).
    pub fn slope(&self, s: f64) -> f64 {
        if s < self.s[0] || s > self.s[self.s.len() - 1] {
            return 0.0;
        }
        let k = self.segment(s);
        (self.l_y[k] - self.l_y[k - 1]) / (self.s[k] - self.s[k - 1])
    }

    /// The integral of l_Y from a to b (a <= b), exact for the piecewise-linear table.
    pub fn integral(&self, a: f64, b: f64) -> f64 {
        let mut cuts = vec![a];
        cuts.extend(self.s.iter().copied().filter(|&x| x > a && x < b));
        cuts.push(b);
        cuts.windows(2)
            .map(|w| 0.5 * (w[1] - w[0]) * (self.at(w[0]) + self.at(w[1])))
            .sum()
    }
}

/// The outline resolved on the body's panels: the half span l_Y at each place the lattice
/// needs it, by material arc length (the panels do not move along s).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Taper {
    pub outline: Outline,
    /// The body's node arc lengths s_0 = 0 .. s_N = l.
    pub s: Vec<f64>,
}

impl Taper {
    pub fn new(outline: Outline, panels: &Panels) -> Self {
        Taper {
            outline,
            s: panels.s.clone(),
        }
    }

    fn n(&self) -> usize {
        self.s.len() - 1
    }

    fn s_at(&self, i: usize, f: f64) -> f64 {
        self.s[i] + f * (self.s[i + 1] - self.s[i])
    }

    /// l_Y at node row i of the rings: panel i's quarter chord, row N the trailing-edge
    /// rings' aft leg (held at the trailing edge's span).
    pub fn row(&self, i: usize) -> f64 {
        if i < self.n() {
            self.outline.at(self.s_at(i, 0.25))
        } else {
            self.outline.at(self.s[self.n()])
        }
    }

    /// l_Y and dl_Y/ds at panel i's collocation point (three-quarter chord).
    pub fn colloc(&self, i: usize) -> (f64, f64) {
        let s = self.s_at(i, 0.75);
        (self.outline.at(s), self.outline.slope(s))
    }

    /// l_Y averaged over panel i: its area per unit eta over its length.
    pub fn panel(&self, i: usize) -> f64 {
        let (a, b) = (self.s[i], self.s[i + 1]);
        self.outline.integral(a, b) / (b - a)
    }

    /// l_Y at the body's node i (the panel corners).
    pub fn node(&self, i: usize) -> f64 {
        self.outline.at(self.s[i])
    }

    /// l_Y a fraction `f` of panel 0 behind the leading edge (where the suction is taken).
    pub fn nose(&self, f: f64) -> f64 {
        self.outline.at(self.s_at(0, f))
    }

    /// l_Y averaged over the body: the planform's area over 2 l.
    pub fn mean(&self) -> f64 {
        let (a, b) = (self.s[0], self.s[self.n()]);
        self.outline.integral(a, b) / (b - a)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The table's value, slope and integral on a two-segment outline, against hand values.
    #[test]
    fn outline_interpolates_and_integrates_the_table() {
        let o = Outline {
            s: vec![0.0, 0.5, 1.0],
            l_y: vec![0.1, 0.3, 0.2],
        };
        assert!((o.at(0.25) - 0.2).abs() < 1e-15);
        assert!((o.at(0.75) - 0.25).abs() < 1e-15);
        assert_eq!(o.at(1.2), 0.2);
        assert!((o.slope(0.25) - 0.4).abs() < 1e-15);
        assert!((o.slope(0.75) + 0.2).abs() < 1e-15);
        assert_eq!(o.slope(1.2), 0.0);
        // 0.5 (0.1 + 0.3) / 2 + 0.5 (0.3 + 0.2) / 2 = 0.225.
        assert!((o.integral(0.0, 1.0) - 0.225).abs() < 1e-15);
        // From 0.25 to 0.75 across the corner: 0.25 (0.2 + 0.3) / 2 + 0.25 (0.3 + 0.25) / 2.
        assert!((o.integral(0.25, 0.75) - 0.13125).abs() < 1e-15);
    }
}
