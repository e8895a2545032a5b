//! Byte-reproducible recordings: the mcap writer (0.25, and 0.26 alike) repeats the schemas
//! and channels in the summary section in the order of a `HashMap`, which changes from one
//! process to the next, so two identical runs gave files that differ in their last kilobyte.
//! This puts each group of schema and channel records of a finished file's summary in id
//! order, in place (the group keeps its length, so no offset moves), and renews the summary
//! CRC in the footer.

use super::reader::{FOOTER_LEN, OP_CHANNEL, OP_FOOTER, OP_SCHEMA, RECORD_HEAD};
use std::fs::File;
use std::io::{Read, Seek, SeekFrom, Write};

/// Opcode and length of a record.
const HEAD: usize = RECORD_HEAD as usize;
/// The footer record (head, summary start, summary offset start, summary CRC).
const FOOTER: usize = FOOTER_LEN as usize;
/// The closing magic.
const MAGIC: usize = 8;

/// Sorts the summary's schema and channel records by id in the finished MCAP `file` (open
/// for reading and writing). A file without a summary, or not as this program writes it, is
/// left as it is.
pub fn sort_summary(file: &mut File) -> std::io::Result<()> {
    let len = file.seek(SeekFrom::End(0))? as usize;
    if len < FOOTER + MAGIC {
        return Ok(());
    }
    let footer_at = len - MAGIC - FOOTER;
    let mut footer = [0u8; FOOTER];
    file.seek(SeekFrom::Start(footer_at as u64))?;
    file.read_exact(&mut footer)?;
    let word = |at: usize| u64::from_le_bytes(footer[at..at + 8].try_into().unwrap()) as usize;
    let (start, crc) = (
        word(HEAD),
        u32::from_le_bytes(footer[HEAD + 16..].try_into().unwrap()),
    );
    if footer[0] != OP_FOOTER || start == 0 || start > footer_at {
        return Ok(());
    }
    let mut summary = vec![0u8; footer_at - start];
    file.seek(SeekFrom::Start(start as u64))?;
    file.read_exact(&mut summary)?;
    let Some(sorted) = sorted_groups(&summary) else {
        return Ok(());
    };
    if sorted == summary {
        return Ok(());
    }
    file.seek(SeekFrom::Start(start as u64))?;
    file.write_all(&sorted)?;
    if crc != 0 {
        // The CRC covers the summary and the footer up to the CRC field.
        let mut h = crc32fast::Hasher::new();
        h.update(&sorted);
        h.update(&footer[..HEAD + 16]);
        file.seek(SeekFrom::Start((footer_at + HEAD + 16) as u64))?;
        file.write_all(&h.finalize().to_le_bytes())?;
    }
    Ok(())
}

/// The summary with every run of consecutive schema (or channel) records sorted by id (the
/// u16 that opens both records' bodies); None when the records do not tile the summary.
fn sorted_groups(summary: &[u8]) -> Option<Vec<u8>> {
    let mut records: Vec<&[u8]> = Vec::new();
    let mut at = 0;
    while at < summary.len() {
        let body = u64::from_le_bytes(summary.get(at + 1..at + HEAD)?.try_into().ok()?) as usize;
        let end = at.checked_add(HEAD)?.checked_add(body)?;
        records.push(summary.get(at..end)?);
        at = end;
    }
    let id = |r: &&[u8]| {
        r.get(HEAD..HEAD + 2)
            .map(|b| u16::from_le_bytes([b[0], b[1]]))
    };
    let mut out = Vec::with_capacity(summary.len());
    for group in records.chunk_by(|a, b| a[0] == b[0]) {
        let mut group = group.to_vec();
        if matches!(group[0][0], OP_SCHEMA | OP_CHANNEL) {
            group.sort_by_key(id);
        }
        group.iter().for_each(|r| out.extend_from_slice(r));
    }
    Some(out)
}
