//! `undulate export`: topics of a recording as CSV tables. Scalar fields give one row per
//! recorded step; a selection with array fields gives the long format, one row per element
//! (step, t, index, then the fields; scalars repeat along the elements).

use super::reader::Recording;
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

/// The columns of one topic's table, fixed by its first message.
struct Layout {
    topic: String,
    fields: Vec<String>,
    /// Whether the table is in long format (some selected field is an array).
    long: bool,
}

impl Layout {
    /// The fields of `selection` checked against a message of its topic.
    fn new(selection: &Selection, first: &Map<String, Value>) -> Result<Self, ExportError> {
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
                    )));
                }
                Some(Value::Object(_)) => {
                    return Err(ExportError(format!(
                        "--fields: field '{f}' of {topic} is an object; export writes numbers, \
                         booleans, strings and arrays of them"
                    )));
                }
                Some(_) => {}
            }
        }
        let long = fields
            .iter()
            .any(|f| get(first, topic, f).is_some_and(|v| v.is_array()));
        let layout = Layout {
            topic: topic.clone(),
            fields,
            long,
        };
        layout.elements(first)?;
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

    /// Writes the rows of one message.
    fn write(
        &self,
        msg: &Map<String, Value>,
        out: &mut csv::Writer<impl Write>,
    ) -> anyhow::Result<()> {
        let field = |f: &str| {
            get(msg, &self.topic, f).ok_or_else(|| {
                ExportError(format!("a message of {} lacks field '{f}'", self.topic))
            })
        };
        if !self.long {
            let row = self
                .fields
                .iter()
                .map(|f| field(f).map(|v| cell(&v)))
                .collect::<Result<Vec<_>, _>>()?;
            out.write_record(row)?;
            return Ok(());
        }
        let (step, t) = (field("step")?, field("t")?);
        let (step, t) = (cell(&step), cell(&t));
        for i in 0..self.elements(msg)? {
            let mut row = vec![step.clone(), t.clone(), i.to_string()];
            for f in self.fields.iter().filter(|f| *f != "step" && *f != "t") {
                row.push(match &*field(f)? {
                    Value::Array(a) => cell(&a[i]),
                    v => cell(v),
                });
            }
            out.write_record(row)?;
        }
        Ok(())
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

/// The file name of a topic's table in an output directory: `/loads` -> `loads.csv`.
pub fn file_name(topic: &str) -> String {
    format!("{}.csv", topic.trim_start_matches('/').replace('/', "_"))
}

/// Checks every selection against the recording (its topics, the fields of each topic's
/// first message) before anything is written.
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
    let mut firsts: BTreeMap<String, Map<String, Value>> = BTreeMap::new();
    let walked = rec.for_each_message(|topic, _, json| {
        if unique.contains(topic) && !firsts.contains_key(topic) {
            let Value::Object(obj) = json else {
                anyhow::bail!("a message on {topic} is not a JSON object");
            };
            firsts.insert(topic.to_string(), obj);
            if firsts.len() == unique.len() {
                return Err(AllSeen.into());
            }
        }
        Ok(())
    });
    if let Err(e) = walked
        && e.downcast_ref::<AllSeen>().is_none()
    {
        return Err(e);
    }
    selections
        .iter()
        .map(|s| Ok(Layout::new(s, &firsts[&s.topic])?))
        .collect()
}

/// Ends the walk for the first messages early.
#[derive(Debug, thiserror::Error)]
#[error("every selected topic seen")]
struct AllSeen;

/// Writes each table into its writer of `outs` (in order) in one walk of the recording;
/// returns the number of messages written per table.
fn write_tables<W: Write>(
    rec: &Recording,
    layouts: &[Layout],
    outs: Vec<W>,
) -> anyhow::Result<Vec<u64>> {
    let mut writers: Vec<csv::Writer<W>> = outs.into_iter().map(csv::Writer::from_writer).collect();
    for (layout, w) in layouts.iter().zip(&mut writers) {
        w.write_record(layout.header())?;
    }
    let mut rows = vec![0; layouts.len()];
    rec.for_each_message(|topic, _, json| {
        for (i, layout) in layouts.iter().enumerate() {
            if layout.topic == topic {
                let obj = json
                    .as_object()
                    .ok_or_else(|| anyhow::anyhow!("a message on {topic} is not a JSON object"))?;
                layout.write(obj, &mut writers[i])?;
                rows[i] += 1;
            }
        }
        Ok(())
    })?;
    for w in &mut writers {
        w.flush()?;
    }
    Ok(rows)
}

/// Exports the selections, checked against the recording before anything is written: one
/// to `out` or standard output, several into the directory `out` (one [`file_name`] per
/// topic). Files are written beside their paths and renamed when all are whole. Returns the
/// number of messages written per selection.
pub fn export(
    rec: &Recording,
    selections: &[Selection],
    out: Option<&Path>,
) -> anyhow::Result<Vec<u64>> {
    let paths: Vec<PathBuf> = match (selections, out) {
        ([_], None) => {
            let layouts = layouts(rec, selections)?;
            return write_tables(rec, &layouts, vec![std::io::stdout().lock()]);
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
            .map(|s| dir.join(file_name(&s.topic)))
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
        .map(|p| p.with_extension("csv.partial"))
        .collect();
    let result = partial
        .iter()
        .map(|p| {
            std::fs::File::create(p)
                .map(std::io::BufWriter::new)
                .map_err(|e| ExportError(format!("--out: cannot write {}: {e}", p.display())))
        })
        .collect::<Result<Vec<_>, _>>()
        .map_err(anyhow::Error::from)
        .and_then(|files| write_tables(rec, &layouts, files));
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
