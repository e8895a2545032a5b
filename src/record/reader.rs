//! Reading recordings back: messages as JSON, the case metadata, per-topic summaries.

use anyhow::Context;
use std::collections::BTreeMap;
use std::path::Path;

/// An MCAP recording held in memory.
pub struct Recording {
    bytes: Vec<u8>,
}

/// One message: topic, log time (ns) and its JSON body.
pub struct Message {
    pub topic: String,
    pub log_time: u64,
    pub json: serde_json::Value,
}

impl Recording {
    pub fn open(path: &Path) -> anyhow::Result<Self> {
        let bytes = std::fs::read(path).with_context(|| format!("reading {}", path.display()))?;
        if !bytes.starts_with(mcap::MAGIC) {
            anyhow::bail!("{} is not an MCAP file", path.display());
        }
        Ok(Recording { bytes })
    }

    /// Every message in log-time order as written.
    pub fn messages(&self) -> impl Iterator<Item = anyhow::Result<Message>> + '_ {
        mcap::MessageStream::new(&self.bytes)
            .into_iter()
            .flatten()
            .map(|m| {
                let m = m?;
                Ok(Message {
                    topic: m.channel.topic.clone(),
                    log_time: m.log_time,
                    json: serde_json::from_slice(&m.data)?,
                })
            })
    }

    /// Metadata records by name.
    pub fn metadata(&self) -> anyhow::Result<BTreeMap<String, BTreeMap<String, String>>> {
        let summary = mcap::Summary::read(&self.bytes)?.context("recording has no summary")?;
        summary
            .metadata_indexes
            .iter()
            .map(|idx| {
                let m = mcap::read::metadata(&self.bytes, idx)?;
                Ok((m.name, m.metadata))
            })
            .collect()
    }

    /// Per topic: message count, first and last log time, field names of its messages.
    pub fn topics(&self) -> anyhow::Result<BTreeMap<String, TopicSummary>> {
        let mut out: BTreeMap<String, TopicSummary> = BTreeMap::new();
        for m in self.messages() {
            let m = m?;
            let entry = out.entry(m.topic).or_insert_with(|| TopicSummary {
                count: 0,
                first: m.log_time,
                last: m.log_time,
                fields: fields(&m.json),
            });
            entry.count += 1;
            entry.first = entry.first.min(m.log_time);
            entry.last = entry.last.max(m.log_time);
        }
        Ok(out)
    }
}

/// What `inspect` says about one topic.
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

/// Writes the chosen scalar `fields` of every message on `topic` as CSV (all scalar fields
/// when `fields` is empty).
pub fn export_csv(
    rec: &Recording,
    topic: &str,
    fields: &[String],
    out: &mut impl std::io::Write,
) -> anyhow::Result<u64> {
    let mut columns: Vec<String> = fields.to_vec();
    let mut rows = 0;
    for m in rec.messages() {
        let m = m?;
        if m.topic != topic {
            continue;
        }
        let obj = m.json.as_object().context("message is not a JSON object")?;
        if rows == 0 {
            if columns.is_empty() {
                columns = obj
                    .iter()
                    .filter(|(_, v)| v.is_number())
                    .map(|(k, _)| k.clone())
                    .collect();
            }
            for c in &columns {
                match obj.get(c) {
                    None => anyhow::bail!(
                        "topic {topic} has no field '{c}' (fields: {})",
                        fields_of(obj)
                    ),
                    Some(v) if !v.is_number() => anyhow::bail!(
                        "field '{c}' of {topic} is an array; export writes scalar fields"
                    ),
                    _ => {}
                }
            }
            writeln!(out, "{}", columns.join(","))?;
        }
        let row: Vec<String> = columns.iter().map(|c| obj[c].to_string()).collect();
        writeln!(out, "{}", row.join(","))?;
        rows += 1;
    }
    if rows == 0 {
        anyhow::bail!("no messages on topic {topic}");
    }
    Ok(rows)
}

fn fields_of(obj: &serde_json::Map<String, serde_json::Value>) -> String {
    obj.keys().cloned().collect::<Vec<_>>().join(", ")
}
