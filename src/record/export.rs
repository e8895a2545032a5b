//! `undulate export`: topics of a recording as CSV or Parquet tables. Scalar fields give one
//! row per recorded step; a selection with array fields gives the long format, one row per
//! element (step, t, index, then the fields; scalars repeat along the elements).

use super::reader::Recording;
use crate::table::{Column, ParquetFile, Table};
use serde_json::{Map, Value};
use std::borrow::Cow;
use std::collections::{BTreeMap, BTreeSet};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::str::FromStr;

/// A topic and the fields to write from it (none: every scalar field).
#[derive(Clone, Debug, PartialEq)]
pub struct Selection {
    pub topic: String,
    pub fields: Vec<String>,
}

impl FromStr for Selection {
    type Err = String;

    /// `TOPIC` or `TOPIC:field,field,...`.
    fn from_str(s: &str) -> Result<Self, String> {
        let (topic, fields) = s.split_once(':').unwrap_or((s, ""));
        if !topic.starts_with('/') {
            return Err(format!(
                "topic '{topic}': a topic name starts with '/', e.g. /loads or /loads:t,cl"
            ));
        }
        Ok(Selection {
            topic: topic.to_string(),
            fields: fields
                .split(',')
                .filter(|f| !f.is_empty())
                .map(str::to_string)
                .collect(),
        })
    }
}

/// Why an export cannot be made as asked (exit code 2): the topic, field or layout named.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct ExportError(String);

/// The columns of one topic's table, fixed by the fields its messages hold.
struct Layout {
    topic: String,
    fields: Vec<String>,
    /// Whether the table is in long format (some selected field is an array).
    long: bool,
    /// The columns' types (empty), in [`Layout::header`]'s order, from each field's first value.
    columns: Vec<Column>,
}

impl Layout {
    /// The fields of `selection` checked against a message of its topic.
    fn new(selection: &Selection, first: &Map<String, Value>) -> anyhow::Result<Self> {
        let topic = &selection.topic;
        let mut fields = selection.fields.clone();
        if fields.is_empty() {
            fields = first
                .iter()
                .filter(|(_, v)| !v.is_array() && !v.is_object())
                .map(|(k, _)| k.clone())
                .collect();
            // step and t first, the rest by name.
            fields.sort_by_key(|c| (c != "step", c != "t", c.clone()));
        }
        for f in &fields {
            match get(first, topic, f).as_deref() {
                None => {
                    return Err(ExportError(format!(
                        "--fields: topic {topic} has no field '{f}' (fields: {})",
                        first.keys().cloned().collect::<Vec<_>>().join(", ")
                    ))
                    .into());
                }
                Some(Value::Object(_)) => {
                    return Err(ExportError(format!(
                        "--fields: field '{f}' of {topic} is an object; export writes numbers, \
                         booleans, strings and arrays of them"
                    ))
                    .into());
                }
                Some(_) => {}
            }
        }
        let long = fields
            .iter()
            .any(|f| get(first, topic, f).is_some_and(|v| v.is_array()));
        let mut layout = Layout {
            topic: topic.clone(),
            fields,
            long,
            columns: Vec::new(),
        };
        layout.elements(first)?;
        let mut columns = Vec::new();
        layout.each_row(first, |cells| {
            if columns.is_empty() {
                columns = cells.iter().map(|v| column_of(v)).collect();
            }
            Ok(())
        })?;
        // A first message without rows (empty arrays): numbers.
        layout.columns = match columns.is_empty() {
            true => vec![Column::Number(Vec::new()); layout.header().len()],
            false => columns,
        };
        Ok(layout)
    }

    /// The header row.
    fn header(&self) -> Vec<&str> {
        if !self.long {
            return self.fields.iter().map(String::as_str).collect();
        }
        let rest = self.fields.iter().filter(|f| *f != "step" && *f != "t");
        ["step", "t", "index"]
            .into_iter()
            .chain(rest.map(String::as_str))
            .collect()
    }

    /// The number of elements of the selected arrays in `msg` (all the same length).
    fn elements(&self, msg: &Map<String, Value>) -> Result<usize, ExportError> {
        let lengths: BTreeMap<&str, usize> = self
            .fields
            .iter()
            .filter_map(|f| Some((f.as_str(), get(msg, &self.topic, f)?.as_array()?.len())))
            .collect();
        let distinct: BTreeSet<usize> = lengths.values().copied().collect();
        if distinct.len() > 1 {
            let list: Vec<String> = lengths.iter().map(|(f, n)| format!("{f}: {n}")).collect();
            return Err(ExportError(format!(
                "--fields: the arrays of {} selected together differ in length ({}); export \
                 them in separate selections",
                self.topic,
                list.join(", ")
            )));
        }
        Ok(distinct.first().copied().unwrap_or(1))
    }

    /// Calls `row` with each row of one message, its cells in [`Layout::header`]'s order.
    fn each_row(
        &self,
        msg: &Map<String, Value>,
        mut row: impl FnMut(&[&Value]) -> anyhow::Result<()>,
    ) -> anyhow::Result<()> {
        let field = |f: &str| {
            get(msg, &self.topic, f).ok_or_else(|| {
                ExportError(format!("a message of {} lacks field '{f}'", self.topic))
            })
        };
        if !self.long {
            let values = self
                .fields
                .iter()
                .map(|f| field(f))
                .collect::<Result<Vec<_>, _>>()?;
            return row(&values.iter().map(|v| &**v).collect::<Vec<_>>());
        }
        let (step, t) = (field("step")?, field("t")?);
        let rest = self
            .fields
            .iter()
            .filter(|f| *f != "step" && *f != "t")
            .map(|f| field(f))
            .collect::<Result<Vec<_>, _>>()?;
        for i in 0..self.elements(msg)? {
            let index = Value::from(i);
            let mut cells = vec![&*step, &*t, &index];
            cells.extend(rest.iter().map(|v| match &**v {
                Value::Array(a) => &a[i],
                v => v,
            }));
            row(&cells)?;
        }
        Ok(())
    }
}

/// The format `export` writes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    /// CSV: numbers as JSON writes them (they read back to the same f64), booleans as 0/1.
    #[default]
    Csv,
    /// Parquet: floats as DOUBLE, integers (step, index, counts) as INT64, booleans as
    /// BOOLEAN, strings as UTF-8; a row group every [`ROW_GROUP`] rows.
    Parquet,
}

impl Format {
    fn extension(self) -> &'static str {
        match self {
            Format::Csv => "csv",
            Format::Parquet => "parquet",
        }
    }
}

/// Rows of a Parquet row group: a long table is written in pieces, never held whole.
pub const ROW_GROUP: usize = 1 << 20;

/// Where one table's rows go.
enum TableOut {
    Csv(csv::Writer<Box<dyn Write>>),
    Parquet(ParquetTable),
}

/// A Parquet table being written: the rows of the current row group.
struct ParquetTable {
    topic: String,
    file: ParquetFile,
    rows: Table,
}

impl ParquetTable {
    fn new(file: std::fs::File, layout: &Layout) -> anyhow::Result<Self> {
        let rows = Table {
            names: layout.header().into_iter().map(String::from).collect(),
            columns: layout.columns.clone(),
        };
        Ok(ParquetTable {
            topic: layout.topic.clone(),
            file: ParquetFile::create(file, &table_name(&layout.topic), &rows)?,
            rows,
        })
    }

    /// Appends a row, a row group written every [`ROW_GROUP`] rows.
    fn push(&mut self, cells: &[&Value]) -> anyhow::Result<()> {
        for ((column, v), name) in self
            .rows
            .columns
            .iter_mut()
            .zip(cells)
            .zip(&self.rows.names)
        {
            let fits = match (column, v) {
                (Column::Number(c), Value::Number(n)) => n.as_f64().map(|x| c.push(Some(x))),
                (Column::Integer(c), Value::Number(n)) => n.as_i64().map(|x| c.push(x)),
                (Column::Boolean(c), Value::Bool(b)) => {
                    c.push(*b);
                    Some(())
                }
                (Column::Text(c), Value::String(s)) => {
                    c.push(s.clone());
                    Some(())
                }
                _ => None,
            };
            if fits.is_none() {
                return Err(ExportError(format!(
                    "field '{name}' of {} changes type between messages ({v}); export it as CSV",
                    self.topic
                ))
                .into());
            }
        }
        if self.rows.len() >= ROW_GROUP {
            self.flush()?;
        }
        Ok(())
    }

    /// Writes the rows held as a row group.
    fn flush(&mut self) -> anyhow::Result<()> {
        if !self.rows.is_empty() {
            self.file.write(&self.rows)?;
            for c in &mut self.rows.columns {
                *c = c.cleared();
            }
        }
        Ok(())
    }

    fn close(mut self) -> anyhow::Result<()> {
        self.flush()?;
        self.file.close()
    }
}

impl TableOut {
    fn header(&mut self, layout: &Layout) -> anyhow::Result<()> {
        if let TableOut::Csv(w) = self {
            w.write_record(layout.header())?;
        }
        Ok(())
    }

    fn row(&mut self, cells: &[&Value]) -> anyhow::Result<()> {
        match self {
            TableOut::Csv(w) => Ok(w.write_record(cells.iter().map(|v| cell(v)))?),
            TableOut::Parquet(p) => p.push(cells),
        }
    }

    fn finish(self) -> anyhow::Result<()> {
        match self {
            TableOut::Csv(mut w) => Ok(w.flush()?),
            TableOut::Parquet(p) => p.close(),
        }
    }
}

/// An empty column of the type of value `v`: floats as numbers, integers (step, index,
/// counts), booleans and strings as their own.
fn column_of(v: &Value) -> Column {
    match v {
        Value::Number(n) if !n.is_f64() => Column::Integer(Vec::new()),
        Value::Bool(_) => Column::Boolean(Vec::new()),
        Value::String(_) => Column::Text(Vec::new()),
        _ => Column::Number(Vec::new()),
    }
}

/// Field `f` of a message of `topic`, or the empty value of one it leaves out when empty.
fn get<'a>(msg: &'a Map<String, Value>, topic: &str, f: &str) -> Option<Cow<'a, Value>> {
    match msg.get(f) {
        Some(v) => Some(Cow::Borrowed(v)),
        None => super::topics::omitted_value(topic, f).map(Cow::Owned),
    }
}

/// A scalar as CSV text: numbers as JSON writes them (they read back to the same f64),
/// booleans as 0/1, strings as they are (the csv writer quotes them where needed).
fn cell(v: &Value) -> String {
    match v {
        Value::Bool(b) => u8::from(*b).to_string(),
        Value::String(s) => s.clone(),
        v => v.to_string(),
    }
}

/// A topic's table name: `/scene/wake` -> `scene_wake`.
fn table_name(topic: &str) -> String {
    topic.trim_start_matches('/').replace('/', "_")
}

/// The file name of a topic's table in an output directory: `/loads` -> `loads.csv` (or
/// `loads.parquet`).
pub fn file_name(topic: &str, format: Format) -> String {
    format!("{}.{}", table_name(topic), format.extension())
}

/// Checks every selection against the recording (its topics, the fields of each topic's
/// messages) before anything is written.
fn layouts(rec: &Recording, selections: &[Selection]) -> anyhow::Result<Vec<Layout>> {
    let counts = &rec.health().counts;
    for s in selections {
        if !counts.contains_key(&s.topic) {
            let topics: Vec<&str> = counts.keys().map(String::as_str).collect();
            return Err(ExportError(format!(
                "--topic: no messages on topic {} (topics: {})",
                s.topic,
                topics.join(", ")
            ))
            .into());
        }
    }
    let unique: BTreeSet<&str> = selections.iter().map(|s| s.topic.as_str()).collect();
    // Each topic's first message, and every scalar field of a later one it lacks: a field the
    // encoding leaves out while it is zero (`/loads.drag_moment` before the boundary layer
    // starts) is in some messages only. Arrays stay the first message's, one length.
    let mut firsts: BTreeMap<String, Map<String, Value>> = BTreeMap::new();
    rec.for_each_message(|topic, _, json| {
        if unique.contains(topic) {
            let Value::Object(obj) = json else {
                anyhow::bail!("a message on {topic} is not a JSON object");
            };
            match firsts.get_mut(topic) {
                None => {
                    firsts.insert(topic.to_string(), obj);
                }
                Some(seen) => {
                    for (k, v) in obj
                        .into_iter()
                        .filter(|(_, v)| !v.is_array() && !v.is_object())
                    {
                        seen.entry(k).or_insert(v);
                    }
                }
            }
        }
        Ok(())
    })?;
    selections
        .iter()
        .map(|s| Layout::new(s, &firsts[&s.topic]))
        .collect()
}

/// Writes each table into its output of `outs` (in order) in one walk of the recording;
/// returns the number of messages written per table.
fn write_tables(
    rec: &Recording,
    layouts: &[Layout],
    mut outs: Vec<TableOut>,
) -> anyhow::Result<Vec<u64>> {
    for (layout, out) in layouts.iter().zip(&mut outs) {
        out.header(layout)?;
    }
    let mut rows = vec![0; layouts.len()];
    rec.for_each_message(|topic, _, json| {
        for (i, layout) in layouts.iter().enumerate() {
            if layout.topic == topic {
                let obj = json
                    .as_object()
                    .ok_or_else(|| anyhow::anyhow!("a message on {topic} is not a JSON object"))?;
                layout.each_row(obj, |cells| outs[i].row(cells))?;
                rows[i] += 1;
            }
        }
        Ok(())
    })?;
    for out in outs {
        out.finish()?;
    }
    Ok(rows)
}

/// Exports the selections in `format`, checked against the recording before anything is
/// written: one to `out` or (CSV only) standard output, several into the directory `out`
/// (one [`file_name`] per topic). Files are written beside their paths and renamed when all
/// are whole. Returns the number of messages written per selection.
pub fn export(
    rec: &Recording,
    selections: &[Selection],
    out: Option<&Path>,
    format: Format,
) -> anyhow::Result<Vec<u64>> {
    let paths: Vec<PathBuf> = match (selections, out) {
        ([_], None) if format == Format::Csv => {
            let layouts = layouts(rec, selections)?;
            let stdout: Box<dyn Write> = Box::new(std::io::stdout().lock());
            return write_tables(
                rec,
                &layouts,
                vec![TableOut::Csv(csv::Writer::from_writer(stdout))],
            );
        }
        (_, None) if format == Format::Parquet => {
            return Err(ExportError(
                "--out: Parquet is written to a file (--out FILE.parquet) or, for several \
                 topics, a directory (--out DIR)"
                    .into(),
            )
            .into());
        }
        ([_], Some(file)) => vec![file.to_path_buf()],
        (_, None) => {
            return Err(ExportError(
                "--out: several topics are exported into a directory, --out DIR".into(),
            )
            .into());
        }
        (_, Some(dir)) => selections
            .iter()
            .map(|s| dir.join(file_name(&s.topic, format)))
            .collect(),
    };
    let distinct: BTreeSet<&PathBuf> = paths.iter().collect();
    if distinct.len() < paths.len() {
        return Err(ExportError("--topic: one selection per topic".into()).into());
    }
    let layouts = layouts(rec, selections)?;
    if selections.len() > 1 {
        let dir = out.expect("several selections have an --out directory");
        std::fs::create_dir_all(dir)
            .map_err(|e| ExportError(format!("--out: cannot create {}: {e}", dir.display())))?;
    }
    let partial: Vec<PathBuf> = paths
        .iter()
        .map(|p| p.with_extension(format!("{}.partial", format.extension())))
        .collect();
    let result = partial
        .iter()
        .zip(&layouts)
        .map(|(p, layout)| {
            let file = std::fs::File::create(p)
                .map_err(|e| ExportError(format!("--out: cannot write {}: {e}", p.display())))?;
            Ok(match format {
                Format::Csv => {
                    let w: Box<dyn Write> = Box::new(std::io::BufWriter::new(file));
                    TableOut::Csv(csv::Writer::from_writer(w))
                }
                Format::Parquet => TableOut::Parquet(ParquetTable::new(file, layout)?),
            })
        })
        .collect::<anyhow::Result<Vec<_>>>()
        .and_then(|outs| write_tables(rec, &layouts, outs));
    for (from, to) in partial.iter().zip(&paths) {
        match result {
            Ok(_) => std::fs::rename(from, to)?,
            Err(_) => {
                let _ = std::fs::remove_file(from);
            }
        }
    }
    result
}
