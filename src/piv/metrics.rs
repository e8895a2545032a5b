//! Velocity-field comparison metrics on nodes valid in both fields (spec piv.md 4.1).

use crate::piv::derivatives::vorticity;
use crate::piv::grid::{GridMismatch, VectorField};
use schemars::JsonSchema;
use serde::Serialize;

/// Global comparison of a reference (e, PIV) and a candidate (s, simulation) field; undefined metrics are 0 and absent from `defined` (spec 4.1).
#[derive(Clone, Debug, PartialEq, Serialize, JsonSchema)]
pub struct Metrics {
    /// Nodes compared (valid in both, selected).
    pub n: usize,
    /// E = √((1/N) Σ |q_s − q_e|²).
    pub rms: f64,
    pub rms_u: f64,
    pub rms_v: f64,
    /// E / √((1/N) Σ |q_e|²).
    pub nrmse: f64,
    /// E / U for the caller's reference speed.
    pub e_over_u: f64,
    /// E / max |q_e|.
    pub e_over_max: f64,
    /// Relevance index Σ q_e·q_s / (‖Q_e‖‖Q_s‖).
    pub ri: f64,
    /// Magnitude similarity 1 − |‖Q_e‖ − ‖Q_s‖| / max(‖Q_e‖, ‖Q_s‖).
    pub msi: f64,
    /// Σ w LSI / Σ w over nodes where LSI is defined.
    pub wri: f64,
    /// Σ w LMI / Σ w over nodes where LMI is defined.
    pub wmi: f64,
    /// The WRI/WMI weight, stated in the output.
    pub weight: &'static str,
    pub r_u: f64,
    pub r_v: f64,
    /// Nodes where both vorticities are valid (and selected).
    pub n_omega: usize,
    pub r_omega: f64,
    /// Names of the fields above that are defined.
    pub defined: Vec<&'static str>,
}

/// Local similarity LSI = q_e·q_s / (|q_e||q_s|), None if a speed is zero (spec 4.1).
pub fn lsi(qe: [f64; 2], qs: [f64; 2]) -> Option<f64> {
    let norm = qe[0].hypot(qe[1]) * qs[0].hypot(qs[1]);
    (norm > 0.0).then(|| (qe[0] * qs[0] + qe[1] * qs[1]) / norm)
}

/// Local magnitude index LMI = 1 − ||q_e| − |q_s|| / max(|q_e|, |q_s|), None if both are zero (spec 4.1).
pub fn lmi(qe: [f64; 2], qs: [f64; 2]) -> Option<f64> {
    magnitude_similarity(qe[0].hypot(qe[1]), qs[0].hypot(qs[1]))
}

fn magnitude_similarity(a: f64, b: f64) -> Option<f64> {
    let m = a.max(b);
    (m > 0.0).then(|| 1.0 - (a - b).abs() / m)
}

/// Per-node LSI and LMI with their validity (0 where undefined) (spec 4.1).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LocalIndices {
    pub lsi: Vec<f64>,
    pub lsi_valid: Vec<bool>,
    pub lmi: Vec<f64>,
    pub lmi_valid: Vec<bool>,
}

/// LSI/LMI at every compared node (spec 4.1).
pub fn local_indices(
    e: &VectorField,
    s: &VectorField,
    select: Option<&[bool]>,
) -> Result<LocalIndices, GridMismatch> {
    let nodes = compared(e, s, select)?;
    let n = e.grid.len();
    let mut out = LocalIndices {
        lsi: vec![0.0; n],
        lsi_valid: vec![false; n],
        lmi: vec![0.0; n],
        lmi_valid: vec![false; n],
    };
    for k in nodes {
        if let Some(v) = lsi(e.q(k), s.q(k)) {
            (out.lsi[k], out.lsi_valid[k]) = (v, true);
        }
        if let Some(v) = lmi(e.q(k), s.q(k)) {
            (out.lmi[k], out.lmi_valid[k]) = (v, true);
        }
    }
    Ok(out)
}

/// Nodes valid in both fields and selected by the caller's mask (true = compare).
fn compared(
    e: &VectorField,
    s: &VectorField,
    select: Option<&[bool]>,
) -> Result<Vec<usize>, GridMismatch> {
    let n = e.grid.len();
    if e.grid != s.grid || select.is_some_and(|m| m.len() != n) {
        return Err(GridMismatch);
    }
    Ok((0..n)
        .filter(|&k| e.valid[k] && s.valid[k] && select.is_none_or(|m| m[k]))
        .collect())
}

/// Accumulates a metric value and records its name when defined.
struct Defined(Vec<&'static str>);

impl Defined {
    fn take(&mut self, name: &'static str, value: Option<f64>) -> f64 {
        match value {
            Some(v) if v.is_finite() => {
                self.0.push(name);
                v
            }
            _ => 0.0,
        }
    }
}

/// All metrics of 4.1 on the both-valid, selected nodes; `u_ref` gives E/U (spec 4.1).
pub fn compare(
    e: &VectorField,
    s: &VectorField,
    select: Option<&[bool]>,
    u_ref: Option<f64>,
) -> Result<Metrics, GridMismatch> {
    let nodes = compared(e, s, select)?;
    let n = nodes.len();
    let mean =
        |f: &dyn Fn(usize) -> f64| (n > 0).then(|| fsum(nodes.iter().map(|&k| f(k))) / n as f64);
    let sq = |a: f64| a * a;
    let du = |k: usize| s.u[k] - e.u[k];
    let dv = |k: usize| s.v[k] - e.v[k];
    let ms_u = mean(&|k| sq(du(k)));
    let ms_v = mean(&|k| sq(dv(k)));
    let rms = ms_u.zip(ms_v).map(|(a, b)| (a + b).sqrt());
    let speed_e = |k: usize| e.u[k].hypot(e.v[k]);
    let norm_e = fsum(nodes.iter().map(|&k| sq(e.u[k]) + sq(e.v[k]))).sqrt();
    let norm_s = fsum(nodes.iter().map(|&k| sq(s.u[k]) + sq(s.v[k]))).sqrt();
    let dot = fsum(nodes.iter().map(|&k| e.u[k] * s.u[k] + e.v[k] * s.v[k]));
    let max_e = nodes.iter().map(|&k| speed_e(k)).fold(0.0, f64::max);
    let weighted = |local: fn([f64; 2], [f64; 2]) -> Option<f64>| {
        let terms = || {
            nodes
                .iter()
                .filter_map(|&k| local(e.q(k), s.q(k)).map(|v| (speed_e(k), v)))
        };
        ratio(
            fsum(terms().map(|(w, v)| w * v)),
            fsum(terms().map(|(w, _)| w)),
        )
    };
    let (we, ws) = (vorticity(e), vorticity(s));
    let omega_nodes: Vec<usize> = nodes
        .iter()
        .copied()
        .filter(|&k| we.valid[k] && ws.valid[k])
        .collect();

    let mut d = Defined(Vec::new());
    Ok(Metrics {
        n,
        rms: d.take("rms", rms),
        rms_u: d.take("rms_u", ms_u.map(f64::sqrt)),
        rms_v: d.take("rms_v", ms_v.map(f64::sqrt)),
        nrmse: d.take(
            "nrmse",
            rms.and_then(|r| ratio(r, norm_e / (n as f64).sqrt())),
        ),
        e_over_u: d.take(
            "e_over_u",
            rms.zip(u_ref).and_then(|(r, u)| ratio(r, u.abs())),
        ),
        e_over_max: d.take("e_over_max", rms.and_then(|r| ratio(r, max_e))),
        ri: d.take("ri", ratio(dot, norm_e * norm_s)),
        msi: d.take("msi", magnitude_similarity(norm_e, norm_s)),
        wri: d.take("wri", weighted(lsi)),
        wmi: d.take("wmi", weighted(lmi)),
        weight: "|q_e|",
        r_u: d.take("r_u", pearson(nodes.iter().map(|&k| (e.u[k], s.u[k])))),
        r_v: d.take("r_v", pearson(nodes.iter().map(|&k| (e.v[k], s.v[k])))),
        n_omega: omega_nodes.len(),
        r_omega: d.take(
            "r_omega",
            pearson(omega_nodes.iter().map(|&k| (we.values[k], ws.values[k]))),
        ),
        defined: d.0,
    })
}

fn ratio(num: f64, den: f64) -> Option<f64> {
    (den > 0.0).then(|| num / den)
}

/// Pearson correlation of paired samples, None for n < 2 or zero variance (spec 4.1).
pub fn pearson(pairs: impl Iterator<Item = (f64, f64)> + Clone) -> Option<f64> {
    let n = pairs.clone().count() as f64;
    if n < 2.0 {
        return None;
    }
    let ma = fsum(pairs.clone().map(|p| p.0)) / n;
    let mb = fsum(pairs.clone().map(|p| p.1)) / n;
    let centred = || pairs.clone().map(|(a, b)| (a - ma, b - mb));
    let cab = fsum(centred().map(|(a, b)| a * b));
    let caa = fsum(centred().map(|(a, _)| a * a));
    let cbb = fsum(centred().map(|(_, b)| b * b));
    ratio(cab, (caa * cbb).sqrt())
}

/// Neumaier-compensated sum, so global indices hold to a few ulps on large grids.
fn fsum(xs: impl Iterator<Item = f64>) -> f64 {
    let (sum, c) = xs.fold((0.0f64, 0.0f64), |(sum, c), x| {
        let t = sum + x;
        let c = if sum.abs() >= x.abs() {
            c + ((sum - t) + x)
        } else {
            c + ((x - t) + sum)
        };
        (t, c)
    });
    sum + c
}
