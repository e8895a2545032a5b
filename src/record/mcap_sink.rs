//! The MCAP sink: the data topics in protobuf (or JSON with JSON Schemas), the Foxglove scene in
//! protobuf, zstd chunks, indexes and statistics on.

use super::scene::{self, Scene};
use super::topics::Encoding;
use super::{Due, Sink, StepRecord};
use crate::case::Case;
use anyhow::Context;
use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

/// The chunks' zstd level (see `McapFile::create`).
const ZSTD_LEVEL: u32 = 1;

/// Message bytes between two background writebacks of a recording's file ([`Writeback`]).
const WRITEBACK_EVERY: usize = 8 << 20;

/// Writes a recording's pages to disk while the run goes on: a thread of its own calls
/// `sync_data` each time another [`WRITEBACK_EVERY`] bytes have been written, so that the
/// fsync closing the file finds little left. (On `saithe-2d`, 56 MB, that closing fsync took
/// 0.16 s of a 4.8 s run when it was the only one.) Neither the solver nor the writer waits
/// for it: a writeback still going when the next is due is simply not doubled.
struct Writeback {
    wake: Option<std::sync::mpsc::SyncSender<()>>,
    thread: Option<std::thread::JoinHandle<()>>,
    since: usize,
}

impl Writeback {
    fn new(file: &File) -> anyhow::Result<Self> {
        let file = file.try_clone()?;
        let (wake, due) = std::sync::mpsc::sync_channel::<()>(1);
        let thread = std::thread::Builder::new()
            .name("mcap writeback".into())
            .spawn(move || {
                for () in due {
                    // A failure here shows again, and is reported, at the closing fsync.
                    let _ = file.sync_data();
                }
            })?;
        Ok(Writeback {
            wake: Some(wake),
            thread: Some(thread),
            since: 0,
        })
    }

    /// Counts `bytes` written; starts a writeback when enough have been.
    fn wrote(&mut self, bytes: usize) {
        self.since += bytes;
        if self.since >= WRITEBACK_EVERY {
            self.since = 0;
            if let Some(wake) = &self.wake {
                let _ = wake.try_send(());
            }
        }
    }
}

impl Drop for Writeback {
    /// Waits for a writeback in progress.
    fn drop(&mut self) {
        self.wake.take();
        if let Some(thread) = self.thread.take() {
            let _ = thread.join();
        }
    }
}

/// An MCAP file of JSON messages with JSON Schemas: written into a temporary file beside the
/// target and renamed over it when closed, so a run that fails to start, or runs beside another
/// on the same path, never damages a file already there.
///
/// A target that is not a regular file (a device such as /dev/null or /dev/full, a pipe) is
/// written directly; a symbolic link's target is written, the link kept. A write that fails
/// (a full disk) ends the file: [`McapFile::finish`] then recovers what was written into the
/// target, or says where it is and that it could not be closed ([`RecordingLost`]).
pub struct McapFile {
    writer: Option<mcap::Writer<BufWriter<File>>>,
    /// Channel id per topic, in the order given.
    channels: Vec<u16>,
    sequence: u32,
    path: PathBuf,
    /// The temporary file renamed over `path` when closed; none when `path` is written
    /// directly.
    partial: Option<PathBuf>,
    /// Why writing stopped, after a failed write.
    failed: Option<String>,
    /// Background writeback of the temporary file (none when `path` is written directly).
    writeback: Option<Writeback>,
}

/// A recording whose writing failed: what went wrong, and what was kept where.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct WriteFailed(pub String);

/// An MCAP error as the I/O error underneath when there is one ("No space left on device").
fn io_cause(e: mcap::McapError) -> anyhow::Error {
    match e {
        mcap::McapError::Io(io) => io.into(),
        e => e.into(),
    }
}

/// One channel of an [`McapFile`]: topic, schema (name, encoding, data) and message encoding.
pub struct Channel<'a> {
    pub topic: &'a str,
    pub schema_name: &'a str,
    /// "jsonschema" or "protobuf" (a serialised FileDescriptorSet).
    pub schema_encoding: &'a str,
    pub schema: &'a [u8],
    /// "json" or "protobuf".
    pub message_encoding: &'a str,
    /// The channel's metadata (a protobuf data topic: [`OMITTED_WHEN_ZERO`]).
    pub metadata: BTreeMap<String, String>,
}

/// A protobuf data channel's metadata key: the fields, comma-separated, that the JSON encoding
/// leaves out when zero or empty. Protobuf cannot tell a zero from a field not written, so a
/// reader that wants the JSON's fields drops these when they read as zero (the `undulate`
/// Python package does; the Rust reader knows them from the message types).
pub const OMITTED_WHEN_ZERO: &str = "omitted_when_zero";

impl<'a> Channel<'a> {
    /// A channel of JSON messages with the JSON Schema `schema`.
    pub fn json(topic: &'a str, schema_name: &'a str, schema: &'a str) -> Self {
        Channel {
            topic,
            schema_name,
            schema_encoding: "jsonschema",
            schema: schema.as_bytes(),
            message_encoding: "json",
            metadata: BTreeMap::new(),
        }
    }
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
        // A link's target is what gets replaced; a device or pipe is written as it is.
        let path = match std::fs::symlink_metadata(path) {
            Ok(m) if m.file_type().is_symlink() => path
                .canonicalize()
                .or_else(|_| {
                    // A link to a file not there yet.
                    let to = std::fs::read_link(path)?;
                    Ok::<_, std::io::Error>(match path.parent() {
                        Some(dir) if to.is_relative() => dir.join(to),
                        _ => to,
                    })
                })
                .unwrap_or(path.into()),
            _ => path.to_path_buf(),
        };
        let direct = std::fs::metadata(&path).is_ok_and(|m| !m.is_file());
        let (file, partial) = if direct {
            let file = std::fs::OpenOptions::new()
                .write(true)
                .open(&path)
                .with_context(|| format!("opening {}", path.display()))?;
            (file, None)
        } else {
            let partial = partial_path(&path);
            let file = File::create(&partial)
                .with_context(|| format!("creating {}", partial.display()))?;
            (file, Some(partial))
        };
        let writeback = match partial {
            Some(_) => Some(Writeback::new(&file)?),
            None => None,
        };
        let mut out = McapFile {
            writer: None,
            channels: Vec::new(),
            sequence: 0,
            path,
            partial,
            failed: None,
            writeback,
        };
        // zstd level 1 in the writer's own thread: on this program's messages it compresses
        // as well as the default level 3 (ratio 2.24 against 2.28 on saithe-2d) in less than
        // half the time (112 ms against 265 ms for 28 MB), and compression is most of the
        // writer's work. (With zstd's worker threads, mcap's default, the level was not the
        // one asked for: perf showed level 3's doubleFast strategy at level 1.)
        let writer = mcap::WriteOptions::new()
            .compression(Some(mcap::Compression::Zstd))
            .compression_level(ZSTD_LEVEL)
            .compression_threads(0)
            .profile("")
            .create(BufWriter::new(file))
            .map_err(|e| out.fail(e))?;
        out.writer = Some(writer);
        // The metadata record first: it closes the open chunk, so written after the schemas
        // and channels it left them alone in a chunk without messages, whose start time 0
        // made Foxglove's timeline start at 0 instead of at the first step.
        let w = out.writer.as_mut().context("MCAP writer failed")?;
        w.write_metadata(&mcap::records::Metadata {
            name: metadata.0.into(),
            metadata: metadata.1,
        })
        .map_err(|e| out.fail(e))?;
        for c in channels {
            let w = out.writer.as_mut().context("MCAP writer failed")?;
            let id = w
                .add_schema(c.schema_name, c.schema_encoding, c.schema)
                .and_then(|schema| w.add_channel(schema, c.topic, c.message_encoding, &c.metadata));
            let id = id.map_err(|e| out.fail(e))?;
            out.channels.push(id);
        }
        Ok(out)
    }

    /// Notes a failed write and drops the writer without closing it (the mcap writer cannot
    /// be used, nor dropped, after an I/O error: it would panic); returns the error.
    fn fail(&mut self, e: mcap::McapError) -> anyhow::Error {
        std::mem::forget(self.writer.take());
        let e = io_cause(e).context(format!("writing {}", self.path.display()));
        self.failed.get_or_insert_with(|| format!("{e:#}"));
        e
    }

    /// After a failed write, keeps what can be kept and says so in the error: the readable
    /// part of the temporary file recovered into the target, or (no room for a copy) the
    /// temporary file itself cut after its last whole chunk, closed without an index and
    /// renamed; or says where what was written is.
    fn salvage(&mut self) -> anyhow::Result<()> {
        let Some(cause) = self.failed.take() else {
            return Ok(());
        };
        let Some(partial) = self.partial.take() else {
            return Err(WriteFailed(format!("{cause}; no recording could be kept")).into());
        };
        let path = self.path.display();
        let kept = match super::recover::recover(&partial, &self.path) {
            Ok(scan) => {
                let _ = std::fs::remove_file(&partial);
                Ok(format!("the recording so far is kept in {path} ({})", scan.readable()))
            }
            Err(_) => super::recover::close_in_place(&partial).and_then(|scan| {
                std::fs::rename(&partial, &self.path)?;
                Ok(format!(
                    "the recording so far is kept in {path} ({}), without its index (`undulate recover` adds one)",
                    scan.readable()
                ))
            }),
        };
        Err(WriteFailed(match kept {
            Ok(kept) => format!("{cause}; {kept}"),
            Err(e) => format!(
                "{cause}; the recording could not be closed ({e:#}): what was written is in {} \
                 (`undulate recover {} --out {path}` once there is space)",
                partial.display(),
                partial.display(),
            ),
        })
        .into())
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
        if let Some(failed) = &self.failed {
            anyhow::bail!("{failed}");
        }
        let writer = self
            .writer
            .as_mut()
            .context("MCAP writer already finished")?;
        writer
            .write_to_known_channel(&header, data)
            .map_err(|e| self.fail(e))?;
        if let Some(w) = &mut self.writeback {
            w.wrote(data.len());
        }
        Ok(())
    }

    /// Closes the file and renames it over the target; after a failed write, keeps what can
    /// be kept (see [`McapFile::salvage`]).
    pub fn finish(&mut self) -> anyhow::Result<()> {
        // No writeback runs past this point.
        self.writeback.take();
        let Some(mut w) = self.writer.take() else {
            return self.salvage();
        };
        if let Err(e) = w.finish() {
            self.writer = Some(w);
            self.fail(e);
            return self.salvage();
        }
        let closed = w
            .into_inner()
            .into_inner()
            .map_err(|e| e.into_error())
            .and_then(|file| match &self.partial {
                // A device or pipe has nothing to sync (/dev/null refuses) nor to sort.
                None => Ok(()),
                Some(partial) => {
                    drop(file);
                    let mut file = std::fs::OpenOptions::new()
                        .read(true)
                        .write(true)
                        .open(partial)?;
                    super::canonical::sort_summary(&mut file)?;
                    file.sync_all()
                }
            });
        if let Err(e) = closed {
            self.failed = Some(format!("writing {}: {e}", self.path.display()));
            return self.salvage();
        }
        if let Some(partial) = self.partial.take() {
            std::fs::rename(&partial, &self.path).with_context(|| {
                format!("renaming {} to {}", partial.display(), self.path.display())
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

/// Writes every step record to an MCAP file, with the `case` metadata record: the data
/// topics, then the Foxglove scene drawn from them ([`Scene`]) on channels of their own.
pub struct McapSink {
    file: McapFile,
    scene: Scene,
    encoding: Encoding,
}

/// The `case` metadata record: the resolved case as TOML (`undulate run` of it reproduces
/// the run), its time step `dt` and number of `steps`, and the program's `version` and the
/// git `commit` it was built from ("unknown" when built outside git).
pub fn case_metadata(case: &Case) -> anyhow::Result<BTreeMap<String, String>> {
    let resolved = case.resolved()?;
    let (dt, steps) = resolved.timing()?;
    Ok(BTreeMap::from([
        ("toml".to_string(), resolved.to_toml()),
        ("dt".to_string(), dt.to_string()),
        ("steps".to_string(), steps.to_string()),
        ("program".to_string(), "undulate".to_string()),
        ("version".to_string(), env!("CARGO_PKG_VERSION").to_string()),
        ("commit".to_string(), env!("UNDULATE_COMMIT").to_string()),
    ]))
}

impl McapSink {
    /// Creates the file and writes the `case` metadata record, the schemas and the channels
    /// (the data topics in `encoding`).
    pub fn create(path: &Path, case: &Case, encoding: Encoding) -> anyhow::Result<Self> {
        let data = scene::data_schemas(encoding);
        let scene = Scene::new(case.speed());
        let channels = scene.channels(&data, encoding);
        let file = McapFile::create(path, &channels, ("case", case_metadata(case)?))?;
        Ok(McapSink {
            file,
            scene,
            encoding,
        })
    }

    pub fn path(&self) -> &Path {
        self.file.path()
    }
}

impl Sink for McapSink {
    fn record(&mut self, step: &StepRecord, due: &Due) -> anyhow::Result<()> {
        for (channel, data) in self.scene.messages(step, due, self.encoding, |_| true)? {
            self.file.write(channel, step.t(), &data)?;
        }
        Ok(())
    }

    fn finish(&mut self) -> anyhow::Result<()> {
        self.file.finish()
    }
}
