//! The normalized median test (Westerweel & Scarano 2005, Exp. Fluids 39:1096): spurious
//! vectors of a measured field marked invalid before the comparison (spec piv.md 6,
//! `--median-test`).
//!
//! For each valid vector U_0 and its valid neighbours U_i in the 3 x 3 neighbourhood, per
//! component: the neighbours' median U_m, the median r_m of their residuals |U_i - U_m|, and
//! the normalized residual r_0 = |U_0 - U_m| / (r_m + eps). The vector is an outlier when
//! sqrt(r_0,u^2 + r_0,v^2) exceeds the threshold (the two components combined as PIVlab
//! does). eps is the cross-correlation noise floor, 0.1 px of displacement in the paper;
//! vectors with fewer than three valid neighbours are not tested. On the grid's edges the
//! window is moved inward so that it stays whole (a one-sided test: there a clean vector next
//! to an outlier may be flagged with it).

use super::grid::VectorField;
use schemars::JsonSchema;
use serde::Serialize;

/// The test's parameters as the user gave them.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, JsonSchema)]
pub struct MedianTest {
    /// Noise floor, px of displacement.
    pub eps_px: f64,
    /// Largest normalized residual of a valid vector.
    pub threshold: f64,
}

impl Default for MedianTest {
    fn default() -> Self {
        MedianTest {
            eps_px: 0.1,
            threshold: 2.0,
        }
    }
}

impl std::str::FromStr for MedianTest {
    type Err = String;
    /// `EPS,THRESH` or `EPS`: EPS >= 0 (px), THRESH > 0.
    fn from_str(s: &str) -> Result<Self, String> {
        let bad = || {
            format!("--median-test '{s}': expected EPS[,THRESH] with EPS >= 0 (px) and THRESH > 0")
        };
        let v: Vec<f64> = s
            .split(',')
            .map(|t| t.trim().parse::<f64>().map_err(|_| bad()))
            .collect::<Result<_, _>>()?;
        let (eps_px, threshold) = match v[..] {
            [e] => (e, MedianTest::default().threshold),
            [e, t] => (e, t),
            _ => return Err(bad()),
        };
        if !(eps_px.is_finite() && eps_px >= 0.0 && threshold.is_finite() && threshold > 0.0) {
            return Err(bad());
        }
        Ok(MedianTest { eps_px, threshold })
    }
}

/// What the test did to the measured frames (metrics.json `median_test`).
#[derive(Clone, Debug, PartialEq, Serialize, JsonSchema)]
pub struct MedianReport {
    pub test: MedianTest,
    /// eps in the measured velocity unit (m/s) the test used.
    pub eps_velocity: f64,
    /// How eps was converted from px: "calibration" (--px-size over --frame-dt or the
    /// file's pulse separation) or "quarter-window" (1 px = the 95th-percentile speed / 8,
    /// the quarter-window displacement of 32-px windows, when the file says neither).
    pub eps_basis: String,
    /// Valid vectors tested, over all frames.
    pub tested: usize,
    /// Vectors marked invalid, over all frames and per frame.
    pub outliers: usize,
    pub outliers_per_frame: Vec<usize>,
}

/// The valid vectors of `f` the test rejects with noise floor `eps` (velocity units).
pub fn outliers(f: &VectorField, eps: f64, threshold: f64) -> Vec<bool> {
    let (nx, ny) = (f.grid.nx(), f.grid.ny());
    let mut out = vec![false; f.u.len()];
    let mut nb_u = Vec::with_capacity(8);
    let mut nb_v = Vec::with_capacity(8);
    for iy in 0..ny {
        for ix in 0..nx {
            let k = f.grid.at(ix, iy);
            if !f.valid[k] {
                continue;
            }
            nb_u.clear();
            nb_v.clear();
            // The 3 x 3 window, moved inward at the edges so that it stays whole.
            let (x0, y0) = (ix.clamp(1, nx - 2) - 1, iy.clamp(1, ny - 2) - 1);
            for jy in y0..y0 + 3 {
                for jx in x0..x0 + 3 {
                    let j = f.grid.at(jx, jy);
                    if j != k && f.valid[j] {
                        nb_u.push(f.u[j]);
                        nb_v.push(f.v[j]);
                    }
                }
            }
            if nb_u.len() < 3 {
                continue;
            }
            let r_u = normalized_residual(f.u[k], &mut nb_u, eps);
            let r_v = normalized_residual(f.v[k], &mut nb_v, eps);
            out[k] = r_u.hypot(r_v) > threshold;
        }
    }
    out
}

/// |x - median(nb)| / (median |nb_i - median(nb)| + eps).
fn normalized_residual(x: f64, nb: &mut [f64], eps: f64) -> f64 {
    let m = median(nb);
    let mut r: Vec<f64> = nb.iter().map(|v| (v - m).abs()).collect();
    let rm = median(&mut r);
    (x - m).abs() / (rm + eps)
}

/// Median of a non-empty slice (mean of the middle two for an even count); reorders it.
fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// The velocity of `eps_px` pixels for a field without a known calibration: 1 px is the
/// 95th-percentile valid speed over 8 (the quarter-window rule for 32-px windows).
pub fn quarter_window_px(f: &VectorField) -> f64 {
    let mut speeds: Vec<f64> = (0..f.u.len())
        .filter(|&k| f.valid[k])
        .map(|k| f.u[k].hypot(f.v[k]))
        .collect();
    if speeds.is_empty() {
        return 0.0;
    }
    speeds.sort_by(f64::total_cmp);
    let i = ((speeds.len() - 1) as f64 * 0.95).round() as usize;
    speeds[i] / 8.0
}
