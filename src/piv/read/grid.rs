//! The grid build rule: units, y flip, validity, unique x/y and scatter (spec piv.md 2.1).

use super::table::Rows;
use crate::piv::error::PivError;
use crate::piv::field::{LengthUnit, PivField, SourceInfo, VelocityUnit};
use std::collections::BTreeMap;

/// Everything a reader knows besides the rows (spec piv.md 2.1).
#[derive(Debug)]
pub struct Meta {
    pub length: LengthUnit,
    /// Factor from the file's length unit to `length` (mm → m: 1e-3).
    pub length_factor: f64,
    pub velocity: VelocityUnit,
    pub velocity_factor: f64,
    /// Source is y-down (image convention): flip y and v once.
    pub y_down: bool,
    /// Exact (0, 0) vectors are invalid (DaVis default, spec piv.md 2.4).
    pub zero_is_invalid: bool,
    /// |u| or |v| above this is an invalid sentinel (spec piv.md 2.9).
    pub invalid_above: f64,
    pub time_s: Option<f64>,
    pub pulse_dt_s: Option<f64>,
    pub source: SourceInfo,
}

fn unique_sorted(vals: &[f64]) -> Vec<f64> {
    let mut u = vals.to_vec();
    u.sort_by(f64::total_cmp);
    u.dedup();
    u
}

fn y_vs_row(y: &[f64]) -> &'static str {
    match (y.first(), y.last()) {
        (Some(a), Some(b)) if b > a => "increasing",
        (Some(a), Some(b)) if b < a => "decreasing",
        _ => "constant",
    }
}

/// Build the canonical field from rows in any order (x- or y-fastest) (spec piv.md 2.1).
pub fn build(mut rows: Rows, mut meta: Meta) -> Result<PivField, PivError> {
    let file = meta.source.path.clone();
    let aux = &mut meta.source.aux;
    aux.insert("y_vs_row".into(), y_vs_row(&rows.y).into());
    if meta.length_factor != 1.0 {
        aux.insert("length_factor_to_m".into(), meta.length_factor.to_string());
    }
    if meta.velocity_factor != 1.0 {
        aux.insert(
            "velocity_factor_to_si".into(),
            meta.velocity_factor.to_string(),
        );
    }
    for (i, (x, y)) in rows.x.iter_mut().zip(rows.y.iter_mut()).enumerate() {
        if !x.is_finite() || !y.is_finite() {
            return Err(PivError::line(
                &file,
                rows.line[i],
                "coordinate is not finite",
            ));
        }
        // `+ 0.0` turns -0 into 0 so that unique values are unique.
        *x = *x * meta.length_factor + 0.0;
        let y_up = if meta.y_down { 0.0 - *y } else { *y + 0.0 };
        *y = y_up * meta.length_factor;
    }
    let vsign = if meta.y_down { -1.0 } else { 1.0 };
    rows.u.iter_mut().for_each(|u| *u *= meta.velocity_factor);
    rows.v
        .iter_mut()
        .for_each(|v| *v *= vsign * meta.velocity_factor);
    meta.source.y_flipped = meta.y_down;

    let (xs, ys) = (unique_sorted(&rows.x), unique_sorted(&rows.y));
    let (nx, ny, n) = (xs.len(), ys.len(), rows.x.len());
    if nx * ny != n {
        return Err(PivError::file(
            &file,
            format!("not a full rectilinear grid: {n} rows, nx={nx}, ny={ny}"),
        ));
    }
    let mut index = vec![usize::MAX; n];
    let mut filled = vec![false; n];
    for (r, slot) in index.iter_mut().enumerate() {
        let ix = xs
            .binary_search_by(|a| a.total_cmp(&rows.x[r]))
            .unwrap_or(0);
        let iy = ys
            .binary_search_by(|a| a.total_cmp(&rows.y[r]))
            .unwrap_or(0);
        let k = iy * nx + ix;
        if filled[k] {
            return Err(PivError::line(
                &file,
                rows.line[r],
                format!("duplicate grid node ({}, {})", rows.x[r], rows.y[r]),
            ));
        }
        filled[k] = true;
        *slot = k;
    }
    let scatter = |col: &[f64]| {
        let mut out = vec![f64::NAN; n];
        index.iter().zip(col).for_each(|(&k, &c)| out[k] = c);
        out
    };
    let (u, v) = (scatter(&rows.u), scatter(&rows.v));
    let mut flag = vec![0; n];
    let mut valid = vec![false; n];
    for (r, &k) in index.iter().enumerate() {
        let (a, b) = (rows.u[r], rows.v[r]);
        flag[k] = rows.flag[r];
        valid[k] = rows.flag_ok[r]
            && a.is_finite()
            && b.is_finite()
            && !(meta.zero_is_invalid && a == 0.0 && b == 0.0)
            && a.abs() <= meta.invalid_above
            && b.abs() <= meta.invalid_above;
    }
    let extra: BTreeMap<String, Vec<f64>> = rows
        .extra
        .iter()
        .map(|(name, col)| (name.clone(), scatter(col)))
        .collect();
    Ok(PivField {
        x: xs,
        y: ys,
        u,
        v,
        valid,
        flag,
        length: meta.length,
        velocity: meta.velocity,
        time_s: meta.time_s,
        pulse_dt_s: meta.pulse_dt_s,
        extra,
        source: meta.source,
    })
}
