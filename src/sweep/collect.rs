//! The results table of a sweep: every run's swept parameters and summary figures (the
//! figures `undulate run` prints, from [`crate::summary`]), as CSV and Parquet.

use super::{RunState, Sweep};
use crate::summary::{Summary, from_recording};
pub use crate::table::{Column, Table};
use std::path::PathBuf;

/// A summary figure of a run, if it has it.
pub type Figure = fn(&Summary) -> Option<f64>;

/// The summary figures of the table, by column name.
pub const FIGURES: &[(&str, Figure)] = &[
    ("steps", |s| Some(s.steps as f64)),
    ("mean_thrust", |s| Some(s.mean_thrust)),
    ("mean_thrust_impulse", |s| Some(s.mean_thrust_impulse)),
    ("previous_thrust", |s| s.previous_thrust),
    ("mean_ct", |s| Some(s.mean_ct)),
    ("mean_power", |s| Some(s.mean_power)),
    ("efficiency", |s| s.efficiency),
    ("recoil_amplitude", |s| Some(s.recoil_amplitude)),
    ("theta_amplitude", |s| Some(s.theta_amplitude)),
    ("self_propelled_speed", |s| s.swim_speed),
    ("max_bending_moment", |s| s.max_moment),
    ("mean_drag", |s| s.mean_drag),
    ("mean_cd", |s| s.mean_cd),
];

/// The table of a sweep from its recordings (runs not done have a status and no figures).
pub fn table(sweep: &Sweep) -> anyhow::Result<Table> {
    let mut names = vec!["run".to_string(), "status".to_string()];
    let mut columns = vec![
        Column::Text(sweep.runs.iter().map(|r| r.name.clone()).collect()),
        Column::Text(Vec::new()),
    ];
    for (i, key) in sweep.keys.iter().enumerate() {
        let values: Vec<&toml::Value> = sweep.runs.iter().map(|r| &r.params[i].1).collect();
        let numeric: Option<Vec<Option<f64>>> = values
            .iter()
            .map(|v| match v {
                toml::Value::Float(x) => Some(Some(*x)),
                toml::Value::Integer(n) => Some(Some(*n as f64)),
                _ => None,
            })
            .collect();
        names.push(key.clone());
        columns.push(match numeric {
            Some(v) => Column::Number(v),
            None => Column::Text(values.iter().map(|v| super::name_text(v)).collect()),
        });
    }
    let mut figures = vec![Vec::new(); FIGURES.len()];
    let mut status = Vec::new();
    for run in &sweep.runs {
        let state = sweep.state(run);
        let summary = match state {
            RunState::Done => Some(from_recording(&sweep.recording(run))?.1),
            _ => None,
        };
        status.push(match state {
            RunState::Done => "done",
            RunState::Failed(_) => "failed",
            RunState::Started => "started",
            RunState::Missing => "missing",
        });
        for (col, (_, f)) in figures.iter_mut().zip(FIGURES) {
            col.push(summary.as_ref().and_then(f));
        }
    }
    columns[1] = Column::Text(status.into_iter().map(String::from).collect());
    names.extend(FIGURES.iter().map(|(n, _)| n.to_string()));
    columns.extend(figures.into_iter().map(Column::Number));
    Ok(Table { names, columns })
}

/// `collect`: writes `<dir>/results.csv` and `<dir>/results.parquet`; the two paths and the
/// table.
pub fn collect(sweep: &Sweep) -> anyhow::Result<(PathBuf, PathBuf, Table)> {
    let table = table(sweep)?;
    let csv = sweep.dir.join("results.csv");
    let parquet = sweep.dir.join("results.parquet");
    std::fs::create_dir_all(&sweep.dir)?;
    table.write_csv(&csv)?;
    table.write_parquet(&parquet, "sweep")?;
    Ok((csv, parquet, table))
}
