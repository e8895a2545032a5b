//! Tables of typed columns, written as CSV or Parquet: a sweep's results table and
//! `undulate export --format parquet`.

use anyhow::Context;
use parquet::basic::{LogicalType, Repetition, Type as Physical};
use parquet::data_type::{BoolType, ByteArray, ByteArrayType, DoubleType, Int64Type};
use parquet::file::properties::WriterProperties;
use parquet::file::writer::SerializedFileWriter;
use parquet::schema::types::Type;
use std::fs::File;
use std::path::Path;
use std::sync::Arc;

/// One column of a table.
#[derive(Clone, Debug, PartialEq)]
pub enum Column {
    Text(Vec<String>),
    /// Numbers; empty where a row has no value (a sweep's run not done, or without the figure).
    Number(Vec<Option<f64>>),
    Integer(Vec<i64>),
    Boolean(Vec<bool>),
}

impl Column {
    /// Rows of the column.
    pub fn len(&self) -> usize {
        match self {
            Column::Text(v) => v.len(),
            Column::Number(v) => v.len(),
            Column::Integer(v) => v.len(),
            Column::Boolean(v) => v.len(),
        }
    }

    /// Whether it has no rows.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// An empty column of the same type.
    pub fn cleared(&self) -> Column {
        match self {
            Column::Text(_) => Column::Text(Vec::new()),
            Column::Number(_) => Column::Number(Vec::new()),
            Column::Integer(_) => Column::Integer(Vec::new()),
            Column::Boolean(_) => Column::Boolean(Vec::new()),
        }
    }

    /// The cell as CSV text (numbers shortest round-trip, booleans 0/1, empty when missing).
    fn cell(&self, row: usize) -> String {
        match self {
            Column::Text(v) => v[row].clone(),
            Column::Number(v) => v[row].map_or(String::new(), |x| x.to_string()),
            Column::Integer(v) => v[row].to_string(),
            Column::Boolean(v) => u8::from(v[row]).to_string(),
        }
    }

    /// The column's Parquet type: text as UTF-8 strings, numbers as optional doubles,
    /// integers as INT64, booleans as BOOLEAN.
    fn parquet_type(&self, name: &str) -> anyhow::Result<Type> {
        let (physical, logical, repetition) = match self {
            Column::Text(_) => (
                Physical::BYTE_ARRAY,
                Some(LogicalType::String),
                Repetition::REQUIRED,
            ),
            Column::Number(_) => (Physical::DOUBLE, None, Repetition::OPTIONAL),
            Column::Integer(_) => (Physical::INT64, None, Repetition::REQUIRED),
            Column::Boolean(_) => (Physical::BOOLEAN, None, Repetition::REQUIRED),
        };
        Ok(Type::primitive_type_builder(name, physical)
            .with_logical_type(logical)
            .with_repetition(repetition)
            .build()?)
    }
}

/// Named columns of one length.
#[derive(Clone, Debug, PartialEq)]
pub struct Table {
    pub names: Vec<String>,
    pub columns: Vec<Column>,
}

impl Table {
    /// Rows of the table.
    pub fn len(&self) -> usize {
        self.columns.first().map_or(0, Column::len)
    }

    /// Whether it has no rows.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Writes the table as CSV.
    pub fn write_csv(&self, path: &Path) -> anyhow::Result<()> {
        let mut w = csv::Writer::from_path(path).with_context(|| format!("{}", path.display()))?;
        w.write_record(&self.names)?;
        for row in 0..self.len() {
            w.write_record(self.columns.iter().map(|c| c.cell(row)))?;
        }
        w.flush()?;
        Ok(())
    }

    /// Writes the table as a Parquet file of one row group (schema `name`).
    pub fn write_parquet(&self, path: &Path, name: &str) -> anyhow::Result<()> {
        let file = File::create(path).with_context(|| format!("{}", path.display()))?;
        let mut file = ParquetFile::create(file, name, self)?;
        file.write(self)?;
        file.close()
    }
}

/// A Parquet file written a row group at a time, each a [`Table`] with the columns of the
/// first (so that a long table need not be held whole).
pub struct ParquetFile {
    writer: SerializedFileWriter<File>,
}

impl ParquetFile {
    /// Starts `file` with the schema `name` of `like`'s columns (names and types).
    pub fn create(file: File, name: &str, like: &Table) -> anyhow::Result<Self> {
        let fields = like
            .names
            .iter()
            .zip(&like.columns)
            .map(|(n, c)| Ok(Arc::new(c.parquet_type(n)?)))
            .collect::<anyhow::Result<Vec<_>>>()?;
        let schema = Arc::new(Type::group_type_builder(name).with_fields(fields).build()?);
        let properties = Arc::new(WriterProperties::builder().build());
        Ok(ParquetFile {
            writer: SerializedFileWriter::new(file, schema, properties)?,
        })
    }

    /// Writes `table` as one row group.
    pub fn write(&mut self, table: &Table) -> anyhow::Result<()> {
        let mut group = self.writer.next_row_group()?;
        let mut columns = table.columns.iter();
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
                Column::Integer(v) => {
                    w.typed::<Int64Type>().write_batch(v, None, None)?;
                }
                Column::Boolean(v) => {
                    w.typed::<BoolType>().write_batch(v, None, None)?;
                }
            }
            w.close()?;
        }
        group.close()?;
        Ok(())
    }

    /// Writes the footer.
    pub fn close(self) -> anyhow::Result<()> {
        self.writer.close()?;
        Ok(())
    }
}
