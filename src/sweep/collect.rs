//! The results table of a sweep: every run's swept parameters and summary figures (the
//! figures `undulate run` prints, from [`crate::summary`]), as CSV and Parquet.

use super::{RunState, Sweep};
use crate::summary::{Summary, from_recording};
use anyhow::Context;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// One column of the table.
#[derive(Clone, Debug, PartialEq)]
pub enum Column {
    Text(Vec<String>),
    /// Numbers; empty where a run has no value (not done, or no such figure).
    Number(Vec<Option<f64>>),
}

/// The results table: named columns of one length.
#[derive(Clone, Debug, PartialEq)]
pub struct Table {
    pub names: Vec<String>,
    pub columns: Vec<Column>,
}

/// A summary figure of a run, if it has it.
pub type Figure = fn(&Summary) -> Option<f64>;

/// The summary figures of the table, by column name.
pub const FIGURES: &[(&str, Figure)] = &[
    ("steps", |s| Some(s.steps as f64)),
    ("mean_thrust", |s| Some(s.mean_thrust)),
    ("mean_thrust_impulse", |s| Some(s.mean_thrust_impulse)),
    ("mean_ct", |s| Some(s.mean_ct)),
    ("mean_power", |s| Some(s.mean_power)),
    ("efficiency", |s| Some(s.efficiency)),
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

impl Table {
    /// Rows of the table.
    pub fn len(&self) -> usize {
        match self.columns.first() {
            Some(Column::Text(v)) => v.len(),
            Some(Column::Number(v)) => v.len(),
            None => 0,
        }
    }

    /// Whether it has no rows.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The cell as CSV text (numbers shortest round-trip, empty when missing).
    fn cell(&self, column: usize, row: usize) -> String {
        match &self.columns[column] {
            Column::Text(v) => v[row].clone(),
            Column::Number(v) => v[row].map_or(String::new(), |x| x.to_string()),
        }
    }

    /// Writes the table as CSV.
    pub fn write_csv(&self, path: &Path) -> anyhow::Result<()> {
        let mut w = csv::Writer::from_path(path).with_context(|| format!("{}", path.display()))?;
        w.write_record(&self.names)?;
        for row in 0..self.len() {
            w.write_record((0..self.columns.len()).map(|c| self.cell(c, row)))?;
        }
        w.flush()?;
        Ok(())
    }

    /// Writes the table as Parquet (text as UTF-8 strings, numbers as optional doubles).
    pub fn write_parquet(&self, path: &Path) -> anyhow::Result<()> {
        use parquet::data_type::{ByteArray, ByteArrayType, DoubleType};
        use parquet::file::properties::WriterProperties;
        use parquet::file::writer::SerializedFileWriter;
        use parquet::schema::types::Type;
        let fields = self
            .names
            .iter()
            .zip(&self.columns)
            .map(|(name, col)| {
                let (physical, logical, repetition) = match col {
                    Column::Text(_) => (
                        parquet::basic::Type::BYTE_ARRAY,
                        Some(parquet::basic::LogicalType::String),
                        parquet::basic::Repetition::REQUIRED,
                    ),
                    Column::Number(_) => (
                        parquet::basic::Type::DOUBLE,
                        None,
                        parquet::basic::Repetition::OPTIONAL,
                    ),
                };
                Ok(Arc::new(
                    Type::primitive_type_builder(name, physical)
                        .with_logical_type(logical)
                        .with_repetition(repetition)
                        .build()?,
                ))
            })
            .collect::<anyhow::Result<Vec<_>>>()?;
        let schema = Arc::new(
            Type::group_type_builder("sweep")
                .with_fields(fields)
                .build()?,
        );
        let file = std::fs::File::create(path).with_context(|| format!("{}", path.display()))?;
        let mut writer =
            SerializedFileWriter::new(file, schema, Arc::new(WriterProperties::builder().build()))?;
        let mut group = writer.next_row_group()?;
        let mut columns = self.columns.iter();
        while let Some(mut w) = group.next_column()? {
            match columns.next().context("one column per field")? {
                Column::Text(v) => {
                    let bytes: Vec<ByteArray> = v.iter().map(|s| s.as_str().into()).collect();
                    w.typed::<ByteArrayType>().write_batch(&bytes, None, None)?;
                }
                Column::Number(v) => {
                    let present: Vec<f64> = v.iter().flatten().copied().collect();
                    let levels: Vec<i16> = v.iter().map(|x| i16::from(x.is_some())).collect();
                    w.typed::<DoubleType>()
                        .write_batch(&present, Some(&levels), None)?;
                }
            }
            w.close()?;
        }
        group.close()?;
        writer.close()?;
        Ok(())
    }
}

/// `collect`: writes `<dir>/results.csv` and `<dir>/results.parquet`; the two paths and the
/// table.
pub fn collect(sweep: &Sweep) -> anyhow::Result<(PathBuf, PathBuf, Table)> {
    let table = table(sweep)?;
    let csv = sweep.dir.join("results.csv");
    let parquet = sweep.dir.join("results.parquet");
    std::fs::create_dir_all(&sweep.dir)?;
    table.write_csv(&csv)?;
    table.write_parquet(&parquet)?;
    Ok((csv, parquet, table))
}
