//! Samples and analytic fields shared by the PIV tests.
#![allow(dead_code)]

use undulate::piv::grid::VectorField;

/// The real PIV samples (copied from ../shared/piv-samples, MIT, from pivpy 0.4.0).
pub const SAMPLES: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/piv-samples");

/// A shared sample read by the project's own reader, in its canonical orientation.
fn load(name: &str) -> VectorField {
    let path = std::path::Path::new(SAMPLES).join(name);
    let field = undulate::piv::read(&path, &undulate::piv::ReadOptions::default())
        .unwrap_or_else(|e| panic!("{e}"));
    VectorField::from(&field)
}

/// An OpenPIV text sample.
pub fn openpiv(name: &str) -> VectorField {
    load(name)
}

/// A TSI Insight .vec sample (velocities in m/s as written; positions converted to m).
pub fn insight(name: &str) -> VectorField {
    load(name)
}

/// Row-major index of the node at coordinates (x, y), exactly.
pub fn node_at(f: &VectorField, x: f64, y: f64) -> usize {
    let ix = f.grid.x.iter().position(|&a| a == x).expect("x node");
    let iy = f.grid.y.iter().position(|&a| a == y).expect("y node");
    f.grid.at(ix, iy)
}

/// A field u(x, y), v(x, y) on the square grid of 2m+1 nodes of spacing h centred on the origin.
pub fn analytic(h: f64, m: usize, q: impl Fn(f64, f64) -> [f64; 2]) -> VectorField {
    let c: Vec<f64> = (0..=2 * m).map(|i| (i as f64 - m as f64) * h).collect();
    let grid = undulate::piv::grid::Grid { x: c.clone(), y: c };
    let (mut u, mut v) = (Vec::new(), Vec::new());
    for &y in &grid.y {
        for &x in &grid.x {
            let [a, b] = q(x, y);
            u.push(a);
            v.push(b);
        }
    }
    let valid = vec![true; grid.len()];
    VectorField { grid, u, v, valid }
}

/// Lamb–Oseen vortex (ccw for Γ > 0) centred at the origin.
pub fn lamb_oseen(gamma: f64, rc: f64) -> impl Fn(f64, f64) -> [f64; 2] {
    move |x, y| {
        let r2 = x * x + y * y;
        if r2 == 0.0 {
            return [0.0, 0.0];
        }
        let k = gamma / (2.0 * std::f64::consts::PI * r2) * (1.0 - (-r2 / (rc * rc)).exp());
        [-k * y, k * x]
    }
}
