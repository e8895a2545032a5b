//! `undulate recover`: a new, valid and indexed recording of everything readable in a
//! damaged one (metadata, channels with their schemas, every verified message, as written).

use super::mcap_sink::partial_path;
use super::reader::{Item, Recording, Scan};
use anyhow::Context;
use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::Path;

/// Writes what is readable in `from` to `to` (through a temporary file renamed when whole)
/// and returns the scan of `from`: what was readable and what was damaged. Nothing is
/// written when no message is readable.
pub fn recover(from: &Path, to: &Path) -> anyhow::Result<Scan> {
    let rec = Recording::salvage(from)?;
    let scan = rec.health().clone();
    if scan.counts.is_empty() {
        anyhow::bail!(
            "{}: no message is readable ({}); nothing written",
            from.display(),
            scan.damage
                .first()
                .map_or("no messages".to_string(), |d| d.what.clone())
        );
    }
    // Not the name a writer of `to` in this process uses (a run recovering its own file).
    let partial = partial_path(to).with_extension("recovering");
    let written = write(&rec, &partial).and_then(|()| {
        std::fs::rename(&partial, to)
            .with_context(|| format!("renaming {} to {}", partial.display(), to.display()))
    });
    if let Err(e) = written {
        let _ = std::fs::remove_file(&partial);
        return Err(e);
    }
    // The copy must read back whole, with every readable message.
    let copy = Recording::open(to)?;
    anyhow::ensure!(
        copy.health().counts == scan.counts,
        "{} does not read back with the messages recovered",
        to.display()
    );
    Ok(scan)
}

fn write(rec: &Recording, path: &Path) -> anyhow::Result<()> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    }
    let file = File::create(path).with_context(|| format!("creating {}", path.display()))?;
    let mut w = mcap::WriteOptions::new()
        .compression(Some(mcap::Compression::Zstd))
        .profile("")
        .create(BufWriter::new(file))?;
    let mut ids: BTreeMap<u16, u16> = BTreeMap::new();
    rec.for_each(|item| {
        match item {
            Item::Metadata(name, map) => w.write_metadata(&mcap::records::Metadata {
                name: name.to_string(),
                metadata: map.clone(),
            })?,
            Item::Channel(c) => {
                let schema = match &c.schema {
                    Some(s) => w.add_schema(&s.name, &s.encoding, &s.data)?,
                    None => 0,
                };
                let id = w.add_channel(schema, &c.topic, &c.message_encoding, &c.metadata)?;
                ids.insert(c.id, id);
            }
            Item::Message {
                raw,
                channel,
                sequence,
                log_time,
                publish_time,
                ..
            } => {
                let header = mcap::records::MessageHeader {
                    channel_id: ids[&channel],
                    sequence,
                    log_time,
                    publish_time,
                };
                w.write_to_known_channel(&header, raw)?;
            }
        }
        Ok(())
    })?;
    w.finish()?;
    let file = w.into_inner().into_inner().map_err(|e| e.into_error())?;
    file.sync_all()?;
    Ok(())
}

/// Closes a recording whose writer stopped (a full disk) where it lies, needing no room for a
/// copy: cut after the last record read whole before any damage, then a data end, a footer
/// without a summary and the closing magic (50 bytes; the cut frees at least the unfinished
/// chunk's head). The file is then a valid MCAP without an index. Returns what it holds.
pub fn close_in_place(path: &Path) -> anyhow::Result<Scan> {
    use std::io::Write;
    let scan = Recording::scan(path)?;
    let mut end = Vec::new();
    end.push(0x0F);
    end.extend(4u64.to_le_bytes());
    end.extend(0u32.to_le_bytes());
    end.push(0x02);
    end.extend(20u64.to_le_bytes());
    end.extend([0u8; 20]);
    end.extend(mcap::MAGIC);
    let mut file = std::fs::OpenOptions::new().write(true).open(path)?;
    file.set_len(scan.clean_end)?;
    std::io::Seek::seek(&mut file, std::io::SeekFrom::Start(scan.clean_end))?;
    file.write_all(&end)?;
    file.sync_all()?;
    Ok(Recording::open(path)?.health().clone())
}
