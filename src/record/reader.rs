//! Reading recordings back: streaming, every byte verified, damage reported and skipped.
//!
//! The reader walks the file record by record itself (MCAP's layout: magic, then records of
//! opcode u8, length u64 and body, then magic). Before anything is read into memory a
//! declared length is checked against what is left of the file (or of its chunk); a chunk
//! is decompressed into a buffer that grows only with the output the data really gives, and
//! its size and CRC are checked before any of its records is used; the data and summary
//! sections' CRCs are checked too. A damaged part is recorded (byte offset and what is wrong)
//! and skipped: the walk resumes at the next chunk it can find. Every step moves forward, so
//! no input makes the reader loop, and what is readable is read.
//!
//! [`Recording::open`] refuses a damaged file with [`ReadError::Damaged`], which says which
//! parts are damaged and how many messages per topic are readable; [`Recording::salvage`]
//! reads the readable part of a damaged file (for `undulate recover`).

use super::protobuf::{Decoder, PACKAGE};
use anyhow::Context;
use std::collections::{BTreeMap, BTreeSet};
use std::fs::File;
use std::io::{BufReader, Read, Seek, SeekFrom};
use std::path::{Path, PathBuf};

const OP_HEADER: u8 = 0x01;
pub(super) const OP_FOOTER: u8 = 0x02;
pub(super) const OP_SCHEMA: u8 = 0x03;
pub(super) const OP_CHANNEL: u8 = 0x04;
const OP_MESSAGE: u8 = 0x05;
const OP_CHUNK: u8 = 0x06;
const OP_METADATA: u8 = 0x0C;
const OP_DATA_END: u8 = 0x0F;
/// Opcode and length of a record.
pub(super) const RECORD_HEAD: u64 = 9;
/// A footer record: head, summary start, summary offset start, summary CRC.
pub(super) const FOOTER_LEN: u64 = RECORD_HEAD + 20;
/// The most a chunk may claim to decompress to, per compressed byte. zstd and lz4 on this
/// program's JSON give 3 to 10; a claim beyond 1024 is damage, not data (an upper bound on
/// the memory one chunk can take: 1024 times the file's length at the very most).
const MAX_RATIO: u64 = 1024;

/// An MCAP recording on disk, verified when opened.
pub struct Recording {
    path: PathBuf,
    /// Whether damaged parts are skipped silently (salvage) instead of failing the read.
    salvage: bool,
    scan: Scan,
}

/// What the reader hands out, in file order; only verified records.
pub enum Item<'a> {
    /// A metadata record: its name and key-value pairs.
    Metadata(&'a str, &'a BTreeMap<String, String>),
    /// A channel, just before its first message.
    Channel(&'a ChannelDecl),
    /// A message: its topic, log time (ns) and payload, with its channel's id, its sequence
    /// number and publish time as written.
    Message {
        topic: &'a str,
        /// Whether `data` is JSON: a data topic (in either encoding), not a Foxglove scene
        /// message.
        json: bool,
        log_time: u64,
        /// The payload: a data topic's JSON (a protobuf one's read back into the JSON its
        /// JSON encoding writes, the same bytes), a scene message's protobuf.
        data: &'a [u8],
        /// The payload as written in the file.
        raw: &'a [u8],
        channel: u16,
        sequence: u32,
        publish_time: u64,
    },
}

/// A channel as the file declares it, with its schema (if the file has it).
#[derive(Clone, Debug, PartialEq)]
pub struct ChannelDecl {
    pub id: u16,
    pub topic: String,
    pub message_encoding: String,
    pub metadata: BTreeMap<String, String>,
    pub schema: Option<SchemaDecl>,
}

/// A schema: name, encoding and text.
#[derive(Clone, Debug, PartialEq)]
pub struct SchemaDecl {
    pub name: String,
    pub encoding: String,
    pub data: Vec<u8>,
}

/// A damaged part of a file: where it starts and what is wrong.
#[derive(Clone, Debug, PartialEq)]
pub struct Damage {
    pub offset: u64,
    pub what: String,
}

/// What a walk through a file found.
#[derive(Clone, Debug, Default)]
pub struct Scan {
    /// File length in bytes.
    pub len: u64,
    /// Readable messages per topic.
    pub counts: BTreeMap<String, u64>,
    /// First and last log time of the readable messages (ns).
    pub times: Option<(u64, u64)>,
    pub damage: Vec<Damage>,
    /// Whether the file ends with its footer and closing magic (its writer finished).
    pub finished: bool,
    /// Channels whose messages are neither JSON nor the Foxglove scene: topic and encoding.
    pub foreign: Vec<(String, String)>,
    /// Where the last record read whole before any damage ends.
    pub clean_end: u64,
}

impl Scan {
    /// Readable messages per topic, e.g. "408 on /body, 408 on /loads (t = 0 .. 8.16)".
    pub fn readable(&self) -> String {
        if self.counts.is_empty() {
            return "no message is readable".into();
        }
        let list: Vec<String> = self
            .counts
            .iter()
            .map(|(t, n)| format!("{n} on {t}"))
            .collect();
        let times = self.times.map_or(String::new(), |(a, b)| {
            format!(" (t = {} .. {})", secs(a), secs(b))
        });
        format!("readable: messages {}{times}", list.join(", "))
    }

    fn damaged(&mut self, offset: u64, what: impl Into<String>) {
        self.damage.push(Damage {
            offset,
            what: what.into(),
        });
    }
}

/// A log time in ns as simulated seconds, to the microsecond.
fn secs(ns: u64) -> String {
    let s = format!("{:.6}", ns as f64 * 1e-9);
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

/// Why a file cannot be read as a recording. Each is one line naming the file; all of them
/// end `inspect`, `export`, `replay` and `field` alike with exit code 1.
#[derive(Debug, thiserror::Error)]
pub enum ReadError {
    #[error("{0}: the file is empty (not an MCAP recording)")]
    Empty(String),
    #[error("{0}: not an MCAP file (it does not start with the MCAP magic bytes)")]
    NotMcap(String),
    #[error(
        "{path}: an MCAP file, but not an undulate recording: {} (undulate reads its own data topics, JSON or protobuf)",
        list_foreign(foreign)
    )]
    Foreign {
        path: String,
        foreign: Vec<(String, String)>,
    },
    #[error("{}", damaged_message(path, scan))]
    Damaged { path: String, scan: Scan },
}

fn list_foreign(foreign: &[(String, String)]) -> String {
    let shown: Vec<String> = foreign
        .iter()
        .take(3)
        .map(|(t, e)| format!("{t} is {e}"))
        .collect();
    let more = foreign.len().saturating_sub(3);
    let more = if more > 0 {
        format!(" and {more} more")
    } else {
        String::new()
    };
    format!("{}{more}", shown.join(", "))
}

fn damaged_message(path: &str, scan: &Scan) -> String {
    let shown: Vec<String> = scan.damage.iter().take(3).map(|d| d.what.clone()).collect();
    let more = match scan.damage.len() {
        n if n > 3 => format!(" (and {} more damaged parts)", n - 3),
        _ => String::new(),
    };
    let fix = if scan.counts.is_empty() {
        String::new()
    } else {
        format!("; `undulate recover {path} --out FIXED.mcap` keeps them")
    };
    format!(
        "{path} is damaged: {}{more}; {}{fix}",
        shown.join("; "),
        scan.readable()
    )
}

impl Recording {
    /// Opens and verifies a recording: an empty, non-MCAP, foreign or damaged file is a
    /// [`ReadError`].
    pub fn open(path: &Path) -> anyhow::Result<Self> {
        Self::verified(path, Self::scan(path)?)
    }

    /// Opens and verifies a recording as [`Recording::open`] does, calling `f` with every
    /// verified item of that one walk of the file (on an error, what `f` saw is incomplete).
    pub fn open_with(
        path: &Path,
        mut f: impl FnMut(Item) -> anyhow::Result<()>,
    ) -> anyhow::Result<Self> {
        let scan = walk(path, &mut f)?;
        Self::verified(path, scan)
    }

    /// The recording whose walk gave `scan`, unless that found it foreign or damaged.
    fn verified(path: &Path, scan: Scan) -> anyhow::Result<Self> {
        let name = path.display().to_string();
        if !scan.foreign.is_empty() {
            return Err(ReadError::Foreign {
                path: name,
                foreign: scan.foreign,
            }
            .into());
        }
        if !scan.damage.is_empty() {
            return Err(ReadError::Damaged { path: name, scan }.into());
        }
        Ok(Recording {
            path: path.to_path_buf(),
            salvage: false,
            scan,
        })
    }

    /// Opens a possibly damaged recording to read what is readable (damage is skipped).
    pub fn salvage(path: &Path) -> anyhow::Result<Self> {
        let scan = Self::scan(path)?;
        if !scan.foreign.is_empty() {
            return Err(ReadError::Foreign {
                path: path.display().to_string(),
                foreign: scan.foreign,
            }
            .into());
        }
        Ok(Recording {
            path: path.to_path_buf(),
            salvage: true,
            scan,
        })
    }

    /// Walks the whole file: what is readable, what is damaged.
    pub fn scan(path: &Path) -> anyhow::Result<Scan> {
        walk(path, &mut |_| Ok(()))
    }

    /// The walk made when the file was opened.
    pub fn health(&self) -> &Scan {
        &self.scan
    }

    /// Calls `f` for every verified metadata record, channel and message, in file order.
    pub fn for_each(&self, mut f: impl FnMut(Item) -> anyhow::Result<()>) -> anyhow::Result<()> {
        let scan = walk(&self.path, &mut f)?;
        if !self.salvage && !scan.damage.is_empty() {
            // Damaged since it was opened.
            return Err(ReadError::Damaged {
                path: self.path.display().to_string(),
                scan,
            }
            .into());
        }
        Ok(())
    }

    /// Calls `f` with the topic, log time and JSON bytes of every message of the data topics
    /// (either encoding), in file order.
    fn for_each_json(
        &self,
        mut f: impl FnMut(&str, u64, &[u8]) -> anyhow::Result<()>,
    ) -> anyhow::Result<()> {
        self.for_each(|item| match item {
            Item::Message {
                topic,
                json: true,
                log_time,
                data,
                ..
            } => f(topic, log_time, data),
            _ => Ok(()),
        })
    }

    /// Calls `f` with the topic, step number, log time and JSON bytes of every message of the
    /// data topics (either encoding), in file order.
    pub fn for_each_data(
        &self,
        mut f: impl FnMut(&str, u64, u64, &[u8]) -> anyhow::Result<()>,
    ) -> anyhow::Result<()> {
        self.for_each_json(|topic, log_time, data| {
            let step = step_of(data).with_context(|| {
                format!(
                    "a message on {topic} has no step number: not a recording of `undulate run`"
                )
            })?;
            f(topic, step, log_time, data)
        })
    }

    /// Calls `f` with the topic, log time and JSON body of every message of the data topics.
    pub fn for_each_message(
        &self,
        mut f: impl FnMut(&str, u64, serde_json::Value) -> anyhow::Result<()>,
    ) -> anyhow::Result<()> {
        self.for_each_json(|topic, log_time, data| {
            let json = serde_json::from_slice(data).with_context(|| {
                format!("a message on {topic} at t = {} is not JSON", secs(log_time))
            })?;
            f(topic, log_time, json)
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

/// The file, read forward, with the CRC of every byte read so far (until a jump).
struct Source {
    r: BufReader<File>,
    pos: u64,
    hasher: Option<crc32fast::Hasher>,
}

impl Read for Source {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let n = self.r.read(buf)?;
        if let Some(h) = &mut self.hasher {
            h.update(&buf[..n]);
        }
        self.pos += n as u64;
        Ok(n)
    }
}

impl Source {
    fn open(path: &Path) -> std::io::Result<Self> {
        Ok(Source {
            r: BufReader::with_capacity(1 << 16, File::open(path)?),
            pos: 0,
            hasher: Some(crc32fast::Hasher::new()),
        })
    }

    /// Moves to `pos`; a jump ends the running CRC (the data CRC is then not checked).
    fn seek(&mut self, pos: u64) -> std::io::Result<()> {
        if pos != self.pos {
            self.r.seek(SeekFrom::Start(pos))?;
            self.pos = pos;
            self.hasher = None;
        }
        Ok(())
    }

    /// Reads `n` bytes (the caller has bounded `n` by the file).
    fn read_n(&mut self, n: u64) -> std::io::Result<Vec<u8>> {
        let mut out = Vec::new();
        let got = self.by_ref().take(n).read_to_end(&mut out)?;
        if got as u64 != n {
            return Err(std::io::ErrorKind::UnexpectedEof.into());
        }
        Ok(out)
    }

    /// Reads past `n` bytes without keeping them.
    fn skip(&mut self, n: u64) -> std::io::Result<()> {
        let got = std::io::copy(&mut self.by_ref().take(n), &mut std::io::sink())?;
        if got != n {
            return Err(std::io::ErrorKind::UnexpectedEof.into());
        }
        Ok(())
    }
}

/// Little-endian fields of a record body; `None` past its end.
struct Fields<'a>(&'a [u8]);

impl<'a> Fields<'a> {
    fn take(&mut self, n: u64) -> Option<&'a [u8]> {
        let n = usize::try_from(n).ok().filter(|&n| n <= self.0.len())?;
        let (head, rest) = self.0.split_at(n);
        self.0 = rest;
        Some(head)
    }
    fn u16(&mut self) -> Option<u16> {
        Some(u16::from_le_bytes(self.take(2)?.try_into().ok()?))
    }
    fn u32(&mut self) -> Option<u32> {
        Some(u32::from_le_bytes(self.take(4)?.try_into().ok()?))
    }
    fn u64(&mut self) -> Option<u64> {
        Some(u64::from_le_bytes(self.take(8)?.try_into().ok()?))
    }
    fn string(&mut self) -> Option<String> {
        let n = self.u32()?;
        String::from_utf8(self.take(n.into())?.to_vec()).ok()
    }
    fn map(&mut self) -> Option<BTreeMap<String, String>> {
        let n = self.u32()?;
        let mut inner = Fields(self.take(n.into())?);
        let mut out = BTreeMap::new();
        while !inner.0.is_empty() {
            let k = inner.string()?;
            let v = inner.string()?;
            out.insert(k, v);
        }
        Some(out)
    }
}

/// A chunk's header.
struct ChunkHeader {
    start: u64,
    end: u64,
    uncompressed_size: u64,
    crc: u32,
    compression: String,
    compressed_size: u64,
}

impl ChunkHeader {
    fn parse(f: &mut Fields) -> Option<Self> {
        Some(ChunkHeader {
            start: f.u64()?,
            end: f.u64()?,
            uncompressed_size: f.u64()?,
            crc: f.u32()?,
            compression: f.string()?,
            compressed_size: f.u64()?,
        })
    }

    /// Bytes of the header in the record.
    fn len(&self) -> u64 {
        8 + 8 + 8 + 4 + 4 + self.compression.len() as u64 + 8
    }

    fn times(&self) -> String {
        format!("messages t = {} .. {}", secs(self.start), secs(self.end))
    }
}

/// The footer and the summary section's declarations, read from the end of the file.
#[derive(Default)]
struct Tail {
    /// The footer and closing magic are there.
    footer: bool,
    /// Where the summary section (or, without one, the footer) starts.
    summary_start: Option<u64>,
    schemas: BTreeMap<u16, SchemaDecl>,
    channels: BTreeMap<u16, ChannelDecl>,
    damage: Option<Damage>,
}

/// The decoder of a channel holding this program's data topics in protobuf (an `undulate.*`
/// schema whose FileDescriptorSet describes a message this program writes).
fn data_decoder(c: &ChannelDecl) -> Option<Decoder> {
    let s = c.schema.as_ref()?;
    (c.message_encoding == "protobuf"
        && s.encoding == "protobuf"
        && s.name.starts_with(&format!("{PACKAGE}.")))
    .then(|| Decoder::new(&s.data))?
}

/// The step number of a data topic's message: read off the start of this program's own
/// messages, which begin `{"step":N` (the field order of every message type), else by
/// parsing the whole message.
pub fn step_of(data: &[u8]) -> anyhow::Result<u64> {
    #[derive(serde::Deserialize)]
    struct StepOnly {
        step: u64,
    }
    const HEAD: &[u8] = b"{\"step\":";
    if let Some(rest) = data.strip_prefix(HEAD) {
        let digits = rest.iter().take_while(|b| b.is_ascii_digit()).count();
        if digits > 0
            && rest.get(digits).is_some_and(|&b| b == b',' || b == b'}')
            && let Ok(n) = std::str::from_utf8(&rest[..digits])
                .expect("ASCII digits")
                .parse()
        {
            return Ok(n);
        }
    }
    Ok(serde_json::from_slice::<StepOnly>(data)?.step)
}

/// Whether a channel is the Foxglove scene this program writes beside the data topics
/// (protobuf messages of a `foxglove.*` well-known schema): read past, not foreign.
fn is_scene(c: &ChannelDecl) -> bool {
    c.message_encoding == "protobuf"
        && c.schema
            .as_ref()
            .is_some_and(|s| s.encoding == "protobuf" && s.name.starts_with("foxglove."))
}

/// Reads the footer and, when its CRC holds, the schemas and channels of the summary.
fn read_tail(path: &Path, len: u64) -> std::io::Result<Tail> {
    let mut tail = Tail::default();
    if len < 8 + FOOTER_LEN + 8 {
        return Ok(tail);
    }
    let mut src = Source::open(path)?;
    let footer_at = len - 8 - FOOTER_LEN;
    src.seek(footer_at)?;
    let bytes = src.read_n(FOOTER_LEN + 8)?;
    let mut f = Fields(&bytes);
    let (Some(op), Some(rec_len)) = (f.take(1), f.u64()) else {
        return Ok(tail);
    };
    if op != [OP_FOOTER] || rec_len != 20 || bytes[FOOTER_LEN as usize..] != mcap::MAGIC[..] {
        return Ok(tail);
    }
    tail.footer = true;
    let (Some(start), Some(_), Some(crc)) = (f.u64(), f.u64(), f.u32()) else {
        return Ok(tail);
    };
    if start == 0 {
        tail.summary_start = Some(footer_at);
        return Ok(tail);
    }
    if !(8..=footer_at).contains(&start) {
        tail.damage = Some(Damage {
            offset: footer_at,
            what: format!(
                "the footer at byte {footer_at} points to a summary at byte {start}, outside the file"
            ),
        });
        return Ok(tail);
    }
    tail.summary_start = Some(start);
    // The summary CRC covers the summary section and the footer up to its CRC field.
    src.seek(start)?;
    src.hasher = Some(crc32fast::Hasher::new());
    let summary = src.read_n(footer_at - start)?;
    let mut h = src.hasher.take().expect("set above");
    h.update(&bytes[..(RECORD_HEAD + 16) as usize]);
    if crc != 0 && h.finalize() != crc {
        tail.damage = Some(Damage {
            offset: start,
            what: format!("the summary (the index) at byte {start} fails its CRC check"),
        });
        return Ok(tail);
    }
    let mut f = Fields(&summary);
    while !f.0.is_empty() {
        let (Some(op), Some(n)) = (f.take(1), f.u64()) else {
            break;
        };
        let Some(body) = f.take(n) else {
            break;
        };
        declare(op[0], body, &mut tail.schemas, &mut tail.channels);
    }
    Ok(tail)
}

/// Notes a schema or channel record; false when it is malformed.
fn declare(
    op: u8,
    body: &[u8],
    schemas: &mut BTreeMap<u16, SchemaDecl>,
    channels: &mut BTreeMap<u16, ChannelDecl>,
) -> bool {
    let mut f = Fields(body);
    match op {
        OP_SCHEMA => {
            let parsed = (|| {
                let id = f.u16()?;
                let name = f.string()?;
                let encoding = f.string()?;
                let n = f.u32()?;
                let data = f.take(n.into())?.to_vec();
                Some((
                    id,
                    SchemaDecl {
                        name,
                        encoding,
                        data,
                    },
                ))
            })();
            parsed.map(|(id, s)| schemas.insert(id, s)).is_some()
        }
        OP_CHANNEL => {
            let parsed = (|| {
                let id = f.u16()?;
                let schema_id = f.u16()?;
                let topic = f.string()?;
                let message_encoding = f.string()?;
                let metadata = f.map()?;
                Some(ChannelDecl {
                    id,
                    topic,
                    message_encoding,
                    metadata,
                    schema: schemas.get(&schema_id).cloned(),
                })
            })();
            parsed.map(|c| channels.insert(c.id, c)).is_some()
        }
        _ => true,
    }
}

/// The name of a record type, for messages.
fn record_name(op: u8) -> &'static str {
    match op {
        OP_HEADER => "the header",
        OP_FOOTER => "the footer",
        OP_SCHEMA => "a schema record",
        OP_CHANNEL => "a channel record",
        OP_MESSAGE => "a message record",
        OP_CHUNK => "a chunk",
        0x07 => "a message index",
        0x08 => "a chunk index",
        0x09 => "an attachment",
        OP_METADATA => "a metadata record",
        OP_DATA_END => "the data end record",
        _ => "a record",
    }
}

/// The state of one walk through a file.
struct Walk<'f> {
    f: &'f mut dyn FnMut(Item) -> anyhow::Result<()>,
    scan: Scan,
    schemas: BTreeMap<u16, SchemaDecl>,
    channels: BTreeMap<u16, ChannelDecl>,
    /// Channels handed out already.
    announced: BTreeSet<u16>,
    /// Messages on channels the file does not declare: count per channel id.
    orphans: BTreeMap<u16, u64>,
    /// The protobuf data channels' decoders (None: not one), made at their first message.
    decoders: BTreeMap<u16, Option<Decoder>>,
    /// The JSON of the protobuf message being handed out.
    json: Vec<u8>,
}

impl Walk<'_> {
    /// Handles a schema, channel, message or metadata record; false if malformed.
    fn record(&mut self, op: u8, body: &[u8]) -> anyhow::Result<bool> {
        match op {
            OP_SCHEMA | OP_CHANNEL => Ok(declare(op, body, &mut self.schemas, &mut self.channels)),
            OP_METADATA => {
                let mut f = Fields(body);
                let Some((name, map)) = f.string().zip(f.map()) else {
                    return Ok(false);
                };
                (self.f)(Item::Metadata(&name, &map))?;
                Ok(true)
            }
            OP_MESSAGE => {
                let mut f = Fields(body);
                let (Some(channel), Some(sequence), Some(log_time), Some(publish_time)) =
                    (f.u16(), f.u32(), f.u64(), f.u64())
                else {
                    return Ok(false);
                };
                let Some(decl) = self.channels.get(&channel) else {
                    *self.orphans.entry(channel).or_default() += 1;
                    return Ok(true);
                };
                let (json, scene) = (decl.message_encoding == "json", is_scene(decl));
                let decoder = match (json, scene) {
                    (false, false) => self
                        .decoders
                        .entry(channel)
                        .or_insert_with(|| data_decoder(decl))
                        .as_ref(),
                    _ => None,
                };
                if !json && !scene && decoder.is_none() {
                    let entry = (decl.topic.clone(), decl.message_encoding.clone());
                    if !self.scan.foreign.contains(&entry) {
                        self.scan.foreign.push(entry);
                    }
                    return Ok(true);
                }
                if let Some(d) = decoder
                    && d.to_json(f.0, &mut self.json).is_err()
                {
                    return Ok(false);
                }
                if self.announced.insert(channel) {
                    (self.f)(Item::Channel(decl))?;
                }
                (self.f)(Item::Message {
                    topic: &decl.topic,
                    json: !scene,
                    log_time,
                    data: if decoder.is_some() { &self.json } else { f.0 },
                    raw: f.0,
                    channel,
                    sequence,
                    publish_time,
                })?;
                *self.scan.counts.entry(decl.topic.clone()).or_default() += 1;
                let (a, b) = self.scan.times.unwrap_or((log_time, log_time));
                self.scan.times = Some((a.min(log_time), b.max(log_time)));
                Ok(true)
            }
            _ => Ok(true),
        }
    }

    /// Verifies a chunk whose body (after the record head, declared `declared` bytes long,
    /// `avail` left in the file) starts at the source's position, then hands out its
    /// records. Returns the bytes of the body read, or `None` when the header itself is
    /// unusable (malformed, or its data runs past the file). A chunk whose data is intact
    /// is read whatever its record length says. Damage is noted, not returned.
    fn chunk(
        &mut self,
        src: &mut Source,
        at: u64,
        declared: u64,
        avail: u64,
    ) -> anyhow::Result<Option<u64>> {
        // The header, read exactly (times, size, CRC, the compression's name of at most 64
        // bytes, compressed size), each part bounded by what is left.
        const FIXED: u64 = 8 + 8 + 8 + 4 + 4;
        if avail < FIXED + 8 {
            return Ok(None);
        }
        let mut head = src.read_n(FIXED)?;
        let name_len = u64::from(u32::from_le_bytes(
            head[28..32].try_into().expect("32 bytes"),
        ));
        if name_len > 64 || FIXED + name_len + 8 > avail {
            return Ok(None);
        }
        head.extend(src.read_n(name_len + 8)?);
        let Some(h) = ChunkHeader::parse(&mut Fields(&head)) else {
            return Ok(None);
        };
        let used = match h.len().checked_add(h.compressed_size) {
            Some(n) if n <= avail => n,
            _ => return Ok(None),
        };
        let where_ = format!("the chunk at byte {at} ({})", h.times());
        let limit = h.compressed_size.saturating_mul(MAX_RATIO).max(1 << 20);
        let fallback = if declared <= avail { declared } else { used };
        if h.uncompressed_size > limit {
            src.skip(h.compressed_size)?;
            self.scan.damaged(
                at,
                format!(
                    "{where_} claims {} bytes uncompressed from {} (a damaged size)",
                    h.uncompressed_size, h.compressed_size
                ),
            );
            return Ok(Some(fallback.max(used)));
        }
        let body_at = src.pos;
        let mut data = src.by_ref().take(h.compressed_size);
        let mut out = Vec::new();
        // Output grows only as the data really decompresses, to one byte past the claim.
        let claim = h.uncompressed_size + 1;
        let decoded: std::io::Result<u64> = match h.compression.as_str() {
            "" => std::io::copy(&mut (&mut data).take(claim), &mut out),
            "zstd" => zstd::stream::read::Decoder::new(&mut data)
                .and_then(|d| std::io::copy(&mut d.take(claim), &mut out)),
            "lz4" => lz4::Decoder::new(&mut data)
                .and_then(|d| std::io::copy(&mut d.take(claim), &mut out)),
            other => Err(std::io::Error::other(format!(
                "compressed with '{other}', which undulate cannot read"
            ))),
        };
        // Past whatever the decoder left, to the end of the compressed data.
        let consumed = src.pos - body_at;
        src.skip(h.compressed_size - consumed)?;
        if let Err(e) = decoded {
            self.scan
                .damaged(at, format!("{where_} has corrupt compressed data ({e})"));
            return Ok(Some(fallback));
        }
        if out.len() as u64 != h.uncompressed_size {
            self.scan.damaged(
                at,
                format!(
                    "{where_} decompresses to {} bytes, not the {} it declares",
                    out.len(),
                    h.uncompressed_size
                ),
            );
            return Ok(Some(fallback));
        }
        if h.crc != 0 {
            let computed = crc32fast::hash(&out);
            if computed != h.crc {
                self.scan.damaged(
                    at,
                    format!(
                        "{where_} fails its CRC check (stored {:08x}, computed {computed:08x})",
                        h.crc
                    ),
                );
                return Ok(Some(fallback));
            }
        }
        if declared != used {
            self.scan.damaged(
                at,
                format!(
                    "the chunk at byte {at} declares {declared} bytes but holds {used} (a damaged size; its messages are intact)"
                ),
            );
        }
        let mut f = Fields(&out);
        while !f.0.is_empty() {
            let offset = out.len() - f.0.len();
            let body = f
                .take(1)
                .zip(f.u64())
                .and_then(|(op, n)| Some((op[0], f.take(n)?)));
            let ok = match body {
                Some((op, body)) => self.record(op, body)?,
                None => false,
            };
            if !ok {
                self.scan.damaged(
                    at,
                    format!("{where_}: a record {offset} bytes into it is malformed"),
                );
                break;
            }
        }
        Ok(Some(used))
    }
}

/// Where the next chunk starts after `from` (a chunk head whose fields agree with each other
/// and with the file), or the end of the data section.
fn resync(path: &Path, from: u64, end: u64) -> std::io::Result<u64> {
    // A chunk head: opcode, length, start and end time, uncompressed size and CRC, then its
    // compression's name, e.g. 04 00 00 00 "zstd".
    const NAMES: [&[u8]; 2] = [b"\x04\x00\x00\x00zstd", b"\x03\x00\x00\x00lz4"];
    const NAME_AT: u64 = 1 + 8 + 8 + 8 + 8 + 4;
    let mut file = BufReader::new(File::open(path)?);
    let mut pos = from;
    let mut window: Vec<u8> = Vec::new();
    while pos < end {
        file.seek(SeekFrom::Start(pos))?;
        window.clear();
        let want = (end - pos).min(1 << 20) + NAME_AT + 16;
        file.by_ref().take(want).read_to_end(&mut window)?;
        for i in 0..window.len() {
            let Some(name) = NAMES.iter().find(|n| window[i..].starts_with(n)) else {
                continue;
            };
            let Some(start) = (pos + i as u64).checked_sub(NAME_AT) else {
                continue;
            };
            if start < from || start >= end {
                continue;
            }
            let at = (start - pos) as usize;
            let Some(head) = (start >= pos)
                .then(|| window.get(at..at + NAME_AT as usize + name.len() + 8))
                .flatten()
            else {
                continue;
            };
            let mut f = Fields(head);
            let op = f.take(1).map(|o| o[0]);
            let len = f.u64().unwrap_or(u64::MAX);
            let mut rest = Fields(&head[NAME_AT as usize + name.len()..]);
            let compressed = rest.u64().unwrap_or(u64::MAX);
            let header = NAME_AT - RECORD_HEAD + name.len() as u64 + 8;
            if op == Some(OP_CHUNK)
                && compressed.checked_add(header) == Some(len)
                && start + RECORD_HEAD + len <= end
            {
                return Ok(start);
            }
        }
        pos += 1 << 20;
    }
    Ok(end)
}

/// Walks the file, handing verified records to `f`; damage goes into the returned scan.
fn walk(path: &Path, f: &mut dyn FnMut(Item) -> anyhow::Result<()>) -> anyhow::Result<Scan> {
    let name = path.display().to_string();
    let len = std::fs::metadata(path)
        .with_context(|| format!("reading {name}"))?
        .len();
    if len == 0 {
        return Err(ReadError::Empty(name).into());
    }
    let mut src = Source::open(path).with_context(|| format!("reading {name}"))?;
    let mut magic = Vec::new();
    src.by_ref().take(8).read_to_end(&mut magic)?;
    if magic != mcap::MAGIC {
        return Err(ReadError::NotMcap(name).into());
    }
    let tail = read_tail(path, len)?;
    let mut walk = Walk {
        f,
        scan: Scan {
            len,
            ..Default::default()
        },
        schemas: tail.schemas,
        channels: tail.channels,
        announced: BTreeSet::new(),
        orphans: BTreeMap::new(),
        decoders: BTreeMap::new(),
        json: Vec::new(),
    };
    if let Some(d) = tail.damage {
        walk.scan.damage.push(d);
    }
    // Where the data section ends for certain: the summary (with a good footer) or the file.
    let end = tail.summary_start.unwrap_or(len);
    let mut pos = 8;
    walk.scan.clean_end = pos;
    let mut data_end = false;
    let mut truncated = false;
    while pos < len {
        src.seek(pos)?;
        let left = len - pos;
        if left < RECORD_HEAD {
            truncated = true;
            walk.scan.damaged(
                pos,
                format!("the file ends {left} bytes into a record head at byte {pos}"),
            );
            break;
        }
        // The data section's CRC runs to the start of the data end record.
        let crc_here = src.hasher.clone();
        let head = src.read_n(RECORD_HEAD)?;
        let op = head[0];
        let n = u64::from_le_bytes(head[1..].try_into().expect("9 bytes"));
        let avail = left - RECORD_HEAD;
        // Opcodes 0x01 to 0x0F are MCAP's; anything else here is damage.
        let valid_op = (0x01..=0x0F).contains(&op);
        if op == OP_CHUNK {
            match walk.chunk(&mut src, pos, n, avail)? {
                Some(used) => {
                    pos += RECORD_HEAD + used;
                    if walk.scan.damage.is_empty() {
                        walk.scan.clean_end = pos;
                    }
                    continue;
                }
                None if n <= avail => {
                    walk.scan.damaged(
                        pos,
                        format!("the chunk at byte {pos} has a malformed header"),
                    );
                    pos += RECORD_HEAD + n;
                    continue;
                }
                // The data runs past the file: a damaged or cut-off record, below.
                None => {}
            }
        }
        if n > avail || !valid_op {
            let what = record_name(op);
            if !valid_op {
                walk.scan.damaged(
                    pos,
                    format!("byte {pos} does not start a record (opcode {op:#04x})"),
                );
            } else if tail.footer {
                walk.scan.damaged(
                    pos,
                    format!(
                        "{what} at byte {pos} declares {n} bytes, more than the {avail} left in the file (a damaged size)"
                    ),
                );
            } else {
                truncated = true;
                walk.scan.damaged(
                    pos,
                    format!(
                        "the file ends inside {what} at byte {pos} ({avail} bytes of it are there): its writer did not finish (killed, or out of disk space)"
                    ),
                );
            }
            let next = resync(path, pos + 1, end)?;
            if next >= end {
                // Nothing more to read before the summary (or the end of the file).
                data_end = tail.footer;
                break;
            }
            pos = next;
            continue;
        }
        match op {
            OP_SCHEMA | OP_CHANNEL | OP_MESSAGE | OP_METADATA => {
                let body = src.read_n(n)?;
                if !walk.record(op, &body)? {
                    walk.scan.damaged(
                        pos,
                        format!("{} at byte {pos} is malformed", record_name(op)),
                    );
                }
            }
            OP_DATA_END => {
                let computed = crc_here.map(|h| h.finalize());
                let body = src.read_n(n)?;
                let stored = Fields(&body).u32();
                // Reported when nothing else explains it.
                if let (Some(c), Some(s)) = (computed, stored)
                    && s != 0
                    && s != c
                    && walk.scan.damage.is_empty()
                {
                    walk.scan.damaged(
                        pos,
                        format!(
                            "the data section fails its CRC check (stored {s:08x}, computed {c:08x}): a record outside the chunks is damaged"
                        ),
                    );
                }
                data_end = true;
                break;
            }
            OP_FOOTER => {
                data_end = true;
                break;
            }
            _ => src.skip(n)?,
        }
        pos += RECORD_HEAD + n;
        if walk.scan.damage.is_empty() {
            walk.scan.clean_end = pos;
        }
    }
    if !data_end && !truncated {
        walk.scan.damaged(
            pos,
            format!(
                "the file ends at byte {pos} without its summary and footer: its writer did not finish (killed, or out of disk space)"
            ),
        );
    } else if data_end && !tail.footer {
        walk.scan.damaged(
            len,
            "the end of the file (its footer and closing magic) is missing or damaged",
        );
    }
    walk.scan.finished = tail.footer;
    for (id, n) in &walk.orphans {
        walk.scan.damaged(
            0,
            format!("{n} messages are on channel {id}, which the file never declares"),
        );
    }
    Ok(walk.scan)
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
