//! The MCAP sink: JSON messages with JSON Schemas, zstd chunks, indexes and statistics on.

use super::topics;
use super::{Due, Sink, StepRecord};
use anyhow::Context;
use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

/// An MCAP file of JSON messages with JSON Schemas: written into a temporary file beside the
/// target and renamed over it when closed, so a run that fails to start, or runs beside another
/// on the same path, never damages a file already there.
pub struct McapFile {
    writer: Option<mcap::Writer<BufWriter<File>>>,
    /// Channel id per topic, in the order given.
    channels: Vec<u16>,
    sequence: u32,
    path: PathBuf,
    partial: PathBuf,
}

/// One channel of an [`McapFile`]: topic, schema name and schema text.
pub struct Channel<'a> {
    pub topic: &'a str,
    pub schema_name: &'a str,
    pub schema: &'a str,
}

/// The temporary file a recording is written to: `.<name>.<pid>.partial` beside it.
pub(crate) fn partial_path(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map_or_else(|| "recording".into(), |n| n.to_string_lossy());
    path.with_file_name(format!(".{name}.{}.partial", std::process::id()))
}

/// log_time and publish_time: simulated time in nanoseconds.
pub fn log_time(t: f64) -> u64 {
    (t * 1e9).round() as u64
}

impl McapFile {
    /// Creates the file and writes the schemas, the channels and one metadata record.
    pub fn create(
        path: &Path,
        channels: &[Channel],
        metadata: (&str, BTreeMap<String, String>),
    ) -> anyhow::Result<Self> {
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        }
        let partial = partial_path(path);
        let file =
            File::create(&partial).with_context(|| format!("creating {}", partial.display()))?;
        let mut writer = mcap::WriteOptions::new()
            .compression(Some(mcap::Compression::Zstd))
            .profile("")
            .create(BufWriter::new(file))?;
        let mut ids = Vec::new();
        for c in channels {
            let schema = writer.add_schema(c.schema_name, "jsonschema", c.schema.as_bytes())?;
            ids.push(writer.add_channel(schema, c.topic, "json", &BTreeMap::new())?);
        }
        writer.write_metadata(&mcap::records::Metadata {
            name: metadata.0.into(),
            metadata: metadata.1,
        })?;
        Ok(McapFile {
            writer: Some(writer),
            channels: ids,
            sequence: 0,
            path: path.to_path_buf(),
            partial,
        })
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Writes one message on the `channel`-th channel at time `t`.
    pub fn write(&mut self, channel: usize, t: f64, data: &[u8]) -> anyhow::Result<()> {
        self.sequence += 1;
        let header = mcap::records::MessageHeader {
            channel_id: self.channels[channel],
            sequence: self.sequence,
            log_time: log_time(t),
            publish_time: log_time(t),
        };
        let writer = self
            .writer
            .as_mut()
            .context("MCAP writer already finished")?;
        writer.write_to_known_channel(&header, data)?;
        Ok(())
    }

    /// Closes the file and renames it over the target.
    pub fn finish(&mut self) -> anyhow::Result<()> {
        if let Some(mut w) = self.writer.take() {
            w.finish()?;
            let file = w.into_inner().into_inner().map_err(|e| e.into_error())?;
            file.sync_all()?;
            std::fs::rename(&self.partial, &self.path).with_context(|| {
                format!(
                    "renaming {} to {}",
                    self.partial.display(),
                    self.path.display()
                )
            })?;
        }
        Ok(())
    }
}

impl Drop for McapFile {
    /// A file dropped on an early return is still closed and readable.
    fn drop(&mut self) {
        let _ = self.finish();
    }
}

/// Writes every step record to an MCAP file, with the `case` metadata record.
pub struct McapSink(McapFile);

impl McapSink {
    /// Creates the file and writes the schemas, channels and the `case` metadata record.
    pub fn create(path: &Path, case_toml: &str) -> anyhow::Result<Self> {
        let all = topics::all();
        let channels: Vec<Channel> = all
            .iter()
            .map(|(t, text)| Channel {
                topic: t.topic,
                schema_name: t.schema_name,
                schema: text,
            })
            .collect();
        let metadata = BTreeMap::from([
            ("toml".to_string(), case_toml.to_string()),
            ("program".to_string(), "undulate".to_string()),
            ("version".to_string(), env!("CARGO_PKG_VERSION").to_string()),
        ]);
        Ok(McapSink(McapFile::create(
            path,
            &channels,
            ("case", metadata),
        )?))
    }

    pub fn path(&self) -> &Path {
        self.0.path()
    }
}

impl Sink for McapSink {
    fn record(&mut self, step: &StepRecord, due: &Due) -> anyhow::Result<()> {
        for topic in topics::TOPICS.iter().filter(|t| due.get(t.id)) {
            if let Some(data) = step.json(topic.id) {
                self.0.write(topic.id as usize, step.t(), &data?)?;
            }
        }
        Ok(())
    }

    fn finish(&mut self) -> anyhow::Result<()> {
        self.0.finish()
    }
}
