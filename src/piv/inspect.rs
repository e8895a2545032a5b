//! `piv inspect`: a summary of a read field, for humans and `--json` (spec piv.md 6, A1).

use crate::piv::field::{LengthUnit, PivField, VelocityUnit};
use serde::Serialize;
use std::collections::BTreeMap;
use std::fmt;

/// Mean spacing and uniformity of a coordinate array (spec piv.md 2.1).
#[derive(Clone, Debug, Serialize)]
pub struct Axis {
    pub n: usize,
    pub min: f64,
    pub max: f64,
    /// Mean spacing in the field's unit.
    pub step: f64,
    /// Mean spacing in the file's unit (mm files: mm).
    pub step_file: f64,
    /// `max|Δ − mean Δ| ≤ 1e-4·|Δ|`.
    pub uniform: bool,
}

impl Axis {
    fn of(c: &[f64], to_file: f64) -> Self {
        let n = c.len();
        let step = if n > 1 {
            (c[n - 1] - c[0]) / (n - 1) as f64
        } else {
            0.0
        };
        let uniform = c
            .windows(2)
            .all(|w| (w[1] - w[0] - step).abs() <= 1e-4 * step.abs());
        Self {
            n,
            min: c.first().copied().unwrap_or(f64::NAN),
            max: c.last().copied().unwrap_or(f64::NAN),
            step,
            step_file: step * to_file,
            uniform,
        }
    }
}

/// The `piv inspect` summary (spec piv.md 6, A1).
#[derive(Clone, Debug, Serialize)]
pub struct Inspection {
    pub format: String,
    pub path: String,
    pub x: Axis,
    pub y: Axis,
    pub length_unit: LengthUnit,
    pub velocity_unit: VelocityUnit,
    /// Length unit of the file before conversion (e.g. mm).
    pub file_length_unit: Option<String>,
    /// How y (as in the file, before any flip) runs with the row index.
    pub y_vs_row: String,
    pub y_flipped: bool,
    pub valid: usize,
    pub invalid: usize,
    pub nan: usize,
    /// Nodes with u = v = 0 exactly (DaVis masked area).
    pub zeros: usize,
    pub flags: BTreeMap<i32, usize>,
    /// Finite [min, max] of each extra column (s2n, …).
    pub extras: BTreeMap<String, [f64; 2]>,
    pub pulse_dt_s: Option<f64>,
    pub time_s: Option<f64>,
    pub frame: Option<u64>,
    /// Header keys (ΔT, µm/px, origin, calibration …).
    pub header: BTreeMap<String, String>,
}

fn range(col: &[f64]) -> [f64; 2] {
    col.iter()
        .filter(|v| v.is_finite())
        .fold([f64::INFINITY, f64::NEG_INFINITY], |[a, b], &v| {
            [a.min(v), b.max(v)]
        })
}

impl Inspection {
    /// Summarise a field (spec piv.md 6).
    pub fn of(f: &PivField) -> Self {
        let aux = &f.source.aux;
        let to_file = aux
            .get("length_factor_to_m")
            .and_then(|s| s.parse::<f64>().ok())
            .map_or(1.0, |k| 1.0 / k);
        let mut flags = BTreeMap::new();
        f.flag
            .iter()
            .for_each(|&c| *flags.entry(c).or_insert(0) += 1);
        let valid = f.valid.iter().filter(|&&v| v).count();
        let nodes = f.u.iter().zip(&f.v);
        Self {
            format: f.source.format.clone(),
            path: f.source.path.clone(),
            x: Axis::of(&f.x, to_file),
            y: Axis::of(&f.y, to_file),
            length_unit: f.length,
            velocity_unit: f.velocity,
            file_length_unit: aux.get("file_length_unit").cloned(),
            y_vs_row: aux.get("y_vs_row").cloned().unwrap_or_default(),
            y_flipped: f.source.y_flipped,
            valid,
            invalid: f.valid.len() - valid,
            nan: nodes
                .clone()
                .filter(|(u, v)| u.is_nan() || v.is_nan())
                .count(),
            zeros: nodes.filter(|&(&u, &v)| u == 0.0 && v == 0.0).count(),
            flags,
            extras: f.extra.iter().map(|(k, c)| (k.clone(), range(c))).collect(),
            pulse_dt_s: f.pulse_dt_s,
            time_s: f.time_s,
            frame: f.source.frame,
            header: aux.clone(),
        }
    }
}

fn unit_label(l: LengthUnit, v: VelocityUnit) -> String {
    let l = match l {
        LengthUnit::Metre => "m",
        LengthUnit::Pixel => "px",
    };
    let v = match v {
        VelocityUnit::MetrePerSecond => "m/s".to_string(),
        VelocityUnit::PixelPerFrame => "px/frame".to_string(),
        VelocityUnit::PixelPerDeltaT { dt_s } => format!("px/ΔT (ΔT = {dt_s} s)"),
    };
    format!("{l}, {v}")
}

impl fmt::Display for Inspection {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let fu = self.file_length_unit.as_deref().unwrap_or("");
        writeln!(f, "{} ({})", self.path, self.format)?;
        writeln!(f, "  grid      {}×{}", self.x.n, self.y.n)?;
        for (name, a) in [("x", &self.x), ("y", &self.y)] {
            let u = if a.uniform { "uniform" } else { "NOT uniform" };
            writeln!(
                f,
                "  {name}         [{}, {}], step {} {fu} ({u})",
                a.min, a.max, a.step_file
            )?;
        }
        writeln!(
            f,
            "  units     {}",
            unit_label(self.length_unit, self.velocity_unit)
        )?;
        let flip = if self.y_flipped {
            "flipped to y-up"
        } else {
            "kept"
        };
        writeln!(
            f,
            "  y         {} with the row index in the file; {flip}",
            self.y_vs_row
        )?;
        writeln!(
            f,
            "  vectors   {} valid, {} invalid ({} NaN, {} exact zeros)",
            self.valid, self.invalid, self.nan, self.zeros
        )?;
        let hist: Vec<String> = self
            .flags
            .iter()
            .map(|(k, n)| format!("{k}: {n}"))
            .collect();
        writeln!(f, "  flags     {{{}}}", hist.join(", "))?;
        for (k, [a, b]) in &self.extras {
            writeln!(f, "  {k:<9} [{a}, {b}]")?;
        }
        if let Some(dt) = self.pulse_dt_s {
            writeln!(f, "  ΔT        {} µs", dt * 1e6)?;
        }
        if let Some(t) = self.time_s {
            writeln!(f, "  time      {t} s")?;
        }
        if let Some(n) = self.frame {
            writeln!(f, "  frame     {n}")?;
        }
        for (k, v) in &self.header {
            writeln!(f, "  {k} = {v}")?;
        }
        Ok(())
    }
}
