//! Reading recordings back, streaming: records are read from the file a piece at a time, so
//! memory stays bounded by one chunk whatever the recording's length.

use anyhow::Context;
use mcap::records::Record;
use mcap::sans_io::linear_reader::{LinearReadEvent, LinearReader};
use std::collections::BTreeMap;
use std::io::Read;
use std::path::{Path, PathBuf};

/// An MCAP recording on disk.
pub struct Recording {
    path: PathBuf,
}

/// What the reader hands out, in file order.
pub enum Item<'a> {
    /// A metadata record: its name and key-value pairs.
    Metadata(&'a str, &'a BTreeMap<String, String>),
    /// A message: its topic, log time (ns) and payload.
    Message {
        topic: &'a str,
        log_time: u64,
        data: &'a [u8],
    },
}

impl Recording {
    pub fn open(path: &Path) -> anyhow::Result<Self> {
        let mut magic = [0u8; 8];
        std::fs::File::open(path)
            .and_then(|mut f| f.read_exact(&mut magic))
            .with_context(|| format!("reading {}", path.display()))?;
        if magic != mcap::MAGIC {
            anyhow::bail!("{} is not an MCAP file", path.display());
        }
        Ok(Recording {
            path: path.to_path_buf(),
        })
    }

    /// Calls `f` for every metadata record and message, in file order.
    pub fn for_each(&self, mut f: impl FnMut(Item) -> anyhow::Result<()>) -> anyhow::Result<()> {
        let mut file = std::fs::File::open(&self.path)?;
        let mut reader = LinearReader::new();
        let mut topics: BTreeMap<u16, String> = BTreeMap::new();
        while let Some(event) = reader.next_event() {
            match event? {
                LinearReadEvent::ReadRequest(need) => {
                    let read = file.read(reader.insert(need))?;
                    reader.notify_read(read);
                }
                LinearReadEvent::Record { opcode, data } => match mcap::parse_record(opcode, data)?
                {
                    Record::Channel(c) => {
                        topics.insert(c.id, c.topic);
                    }
                    Record::Metadata(m) => f(Item::Metadata(&m.name, &m.metadata))?,
                    Record::Message { header, data } => {
                        let topic = topics
                            .get(&header.channel_id)
                            .context("message on an undeclared channel")?;
                        f(Item::Message {
                            topic,
                            log_time: header.log_time,
                            data: &data,
                        })?;
                    }
                    _ => {}
                },
            }
        }
        Ok(())
    }

    /// Calls `f` with the topic, log time and JSON body of every message.
    pub fn for_each_message(
        &self,
        mut f: impl FnMut(&str, u64, serde_json::Value) -> anyhow::Result<()>,
    ) -> anyhow::Result<()> {
        self.for_each(|item| match item {
            Item::Message {
                topic,
                log_time,
                data,
            } => f(topic, log_time, serde_json::from_slice(data)?),
            Item::Metadata(..) => Ok(()),
        })
    }

    /// Metadata records by name.
    pub fn metadata(&self) -> anyhow::Result<BTreeMap<String, BTreeMap<String, String>>> {
        let mut out = BTreeMap::new();
        self.for_each(|item| {
            if let Item::Metadata(name, map) = item {
                out.insert(name.to_string(), map.clone());
            }
            Ok(())
        })?;
        Ok(out)
    }

    /// Per topic: message count, first and last log time, field names of its messages.
    pub fn topics(&self) -> anyhow::Result<BTreeMap<String, TopicSummary>> {
        let mut out: BTreeMap<String, TopicSummary> = BTreeMap::new();
        self.for_each_message(|topic, log_time, json| {
            let entry = out
                .entry(topic.to_string())
                .or_insert_with(|| TopicSummary {
                    count: 0,
                    first: log_time,
                    last: log_time,
                    fields: fields(&json),
                });
            entry.count += 1;
            entry.first = entry.first.min(log_time);
            entry.last = entry.last.max(log_time);
            Ok(())
        })?;
        Ok(out)
    }
}

/// What `inspect` says about one topic.
#[derive(Clone, Debug, PartialEq)]
pub struct TopicSummary {
    pub count: u64,
    pub first: u64,
    pub last: u64,
    /// Field names, arrays marked with `[]`.
    pub fields: Vec<String>,
}

fn fields(json: &serde_json::Value) -> Vec<String> {
    json.as_object()
        .map(|o| {
            o.iter()
                .map(|(k, v)| {
                    if v.is_array() {
                        format!("{k}[]")
                    } else {
                        k.clone()
                    }
                })
                .collect()
        })
        .unwrap_or_default()
}

/// Writes the chosen scalar `fields` (numbers, booleans as 0/1, strings) of every message on
/// `topic` as CSV (all numeric and boolean fields when `fields` is empty).
pub fn export_csv(
    rec: &Recording,
    topic: &str,
    fields: &[String],
    out: &mut impl std::io::Write,
) -> anyhow::Result<u64> {
    let mut columns: Vec<String> = fields.to_vec();
    let mut rows = 0;
    rec.for_each_message(|t, _, json| {
        if t != topic {
            return Ok(());
        }
        let obj = json.as_object().context("message is not a JSON object")?;
        if rows == 0 {
            if columns.is_empty() {
                columns = obj
                    .iter()
                    .filter(|(_, v)| v.is_number() || v.is_boolean())
                    .map(|(k, _)| k.clone())
                    .collect();
                // step and t first, the rest by name.
                columns.sort_by_key(|c| (c != "step", c != "t", c.clone()));
            }
            for c in &columns {
                match obj.get(c) {
                    None => anyhow::bail!(
                        "topic {topic} has no field '{c}' (fields: {})",
                        obj.keys().cloned().collect::<Vec<_>>().join(", ")
                    ),
                    Some(v) if v.is_array() || v.is_object() => anyhow::bail!(
                        "field '{c}' of {topic} is an array; export writes scalar fields"
                    ),
                    _ => {}
                }
            }
            writeln!(out, "{}", columns.join(","))?;
        }
        let cell = |v: &serde_json::Value| match v {
            serde_json::Value::Bool(b) => u8::from(*b).to_string(),
            serde_json::Value::String(s) => s.clone(),
            v => v.to_string(),
        };
        let row: Vec<String> = columns.iter().map(|c| cell(&obj[c])).collect();
        writeln!(out, "{}", row.join(","))?;
        rows += 1;
        Ok(())
    })?;
    if rows == 0 {
        anyhow::bail!("no messages on topic {topic}");
    }
    Ok(rows)
}
