//! The integrity of a recording, checked before anything in it is believed: every record lies
//! inside the file, every chunk's CRC matches its uncompressed records, and the data section's
//! and the summary section's CRCs match their bytes (the writer computes all of them). A flip
//! of one bit anywhere a CRC covers is found, with the byte offset of the record that holds it.
//!
//! The check also tells how far a damaged or cut file is whole: the end of the last whole
//! chunk before the damage, up to which `--partial` reads.

use mcap::records::{op, Record};

/// The first damage found in a recording.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{what} (the record at byte {offset})")]
pub struct Damage {
    /// Byte offset of the record that fails its check.
    pub offset: u64,
    /// What is wrong with it.
    pub what: String,
    /// Bytes from the start of the file up to the end of the last whole chunk before the damage
    /// (the part a partial read may trust).
    pub whole_until: u64,
}

/// The largest uncompressed chunk read. cpsloop's writer closes a chunk near the `mcap`
/// crate's default size (under 1 MiB); a larger claim is damage or a hostile file.
pub const MAX_CHUNK_BYTES: u64 = 64 << 20;

/// Bytes of an opcode and a record length.
const OP_LEN: usize = 1 + 8;

/// Checks the CRCs of `bytes`, an MCAP file that starts with the magic bytes. Ok when every
/// chunk, the data section and the summary section are whole and the file ends with its
/// footer and the magic bytes.
pub fn check(bytes: &[u8]) -> Result<(), Damage> {
    let mut walk = Walk {
        bytes,
        offset: mcap::MAGIC.len(),
        whole_until: mcap::MAGIC.len() as u64,
    };
    walk.data_section()?;
    walk.summary_section()
}

/// A walk over the top-level records of a file.
struct Walk<'a> {
    bytes: &'a [u8],
    offset: usize,
    whole_until: u64,
}

impl<'a> Walk<'a> {
    fn damage(&self, offset: usize, what: impl Into<String>) -> Damage {
        Damage {
            offset: offset as u64,
            what: what.into(),
            whole_until: self.whole_until,
        }
    }

    /// The record at the walk's offset: its opcode and body, the offset moved past it.
    fn next_record(&mut self) -> Result<(usize, u8, &'a [u8]), Damage> {
        let at = self.offset;
        let head = self
            .bytes
            .get(at..at + OP_LEN)
            .ok_or_else(|| self.damage(at, "the file ends inside a record header"))?;
        let mut len = [0u8; 8];
        len.copy_from_slice(&head[1..]);
        let len = u64::from_le_bytes(len);
        let end = usize::try_from(len)
            .ok()
            .and_then(|l| (at + OP_LEN).checked_add(l))
            .filter(|&end| end <= self.bytes.len())
            .ok_or_else(|| {
                self.damage(
                    at,
                    format!("a record of {len} bytes runs past the end of the file"),
                )
            })?;
        self.offset = end;
        Ok((at, head[0], &self.bytes[at + OP_LEN..end]))
    }

    /// The records up to and including the data end record, each chunk's CRC checked, then
    /// the data section's CRC.
    fn data_section(&mut self) -> Result<(), Damage> {
        loop {
            let (at, opcode, body) = self.next_record()?;
            match opcode {
                op::CHUNK => {
                    check_chunk(opcode, body).map_err(|e| self.damage(at, e))?;
                    self.whole_until = self.offset as u64;
                }
                op::DATA_END => {
                    let saved = u32_at(body, 0).ok_or_else(|| {
                        self.damage(at, "a data end record too short for its CRC")
                    })?;
                    let calculated = crc32fast::hash(&self.bytes[..at]);
                    if saved != 0 && saved != calculated {
                        return Err(self.damage(
                            at,
                            format!(
                                "the data section's CRC is {calculated:#010x}, the file says \
                                 {saved:#010x}"
                            ),
                        ));
                    }
                    return Ok(());
                }
                op::FOOTER => {
                    return Err(self.damage(at, "a footer before the data end record"));
                }
                _ => {}
            }
        }
    }

    /// The summary section's records, the footer and its CRC, and the closing magic bytes.
    fn summary_section(&mut self) -> Result<(), Damage> {
        let summary_from = self.offset;
        loop {
            let (at, opcode, body) = self.next_record()?;
            if opcode != op::FOOTER {
                continue;
            }
            let (Some(summary_start), Some(saved)) = (u64_at(body, 0), u32_at(body, 16)) else {
                return Err(self.damage(at, "a footer too short for its fields"));
            };
            if summary_start != 0 {
                let start = usize::try_from(summary_start)
                    .ok()
                    .filter(|&s| s >= summary_from && s <= at)
                    .ok_or_else(|| {
                        self.damage(
                            at,
                            format!("the footer's summary start {summary_start} is not a record"),
                        )
                    })?;
                let covered = &self.bytes[start..at + OP_LEN + 16];
                let calculated = crc32fast::hash(covered);
                if saved != 0 && saved != calculated {
                    return Err(self.damage(
                        start,
                        format!(
                            "the summary section's CRC is {calculated:#010x}, the footer says \
                             {saved:#010x}"
                        ),
                    ));
                }
            }
            if self.bytes.get(self.offset..) != Some(mcap::MAGIC) {
                return Err(self.damage(
                    self.offset,
                    "the file does not end with the MCAP magic bytes right after its footer",
                ));
            }
            return Ok(());
        }
    }
}

/// Decompresses the chunk record `body` into a buffer of the size its header claims (bounded)
/// and checks the CRC of what comes out.
fn check_chunk(opcode: u8, body: &[u8]) -> Result<(), String> {
    let record = mcap::parse_record(opcode, body).map_err(|e| format!("a chunk: {e}"))?;
    let Record::Chunk { header, data } = record else {
        return Err("a chunk that does not parse as one".into());
    };
    // The size is not covered by the chunk's CRC: bound it before anything is allocated.
    if header.uncompressed_size > MAX_CHUNK_BYTES {
        return Err(format!(
            "a chunk that claims {} uncompressed bytes (at most {MAX_CHUNK_BYTES} are read)",
            header.uncompressed_size
        ));
    }
    let size = header.uncompressed_size as usize;
    let records = match header.compression.as_str() {
        "" => data.into_owned(),
        "zstd" => zstd::bulk::decompress(&data, size)
            .map_err(|e| format!("a chunk that does not decompress: {e}"))?,
        other => {
            return Err(format!(
                "a chunk compressed with {other:?} (cpsloop reads zstd)"
            ))
        }
    };
    if records.len() != size {
        return Err(format!(
            "a chunk of {} uncompressed bytes, its header says {size}",
            records.len()
        ));
    }
    let crc = crc32fast::hash(&records);
    if header.uncompressed_crc != 0 && crc != header.uncompressed_crc {
        return Err(format!(
            "a damaged chunk: its CRC is {crc:#010x}, the file says {:#010x}",
            header.uncompressed_crc
        ));
    }
    Ok(())
}

fn u64_at(body: &[u8], at: usize) -> Option<u64> {
    let b = body.get(at..at + 8)?;
    let mut a = [0u8; 8];
    a.copy_from_slice(b);
    Some(u64::from_le_bytes(a))
}

fn u32_at(body: &[u8], at: usize) -> Option<u32> {
    let b = body.get(at..at + 4)?;
    let mut a = [0u8; 4];
    a.copy_from_slice(b);
    Some(u32::from_le_bytes(a))
}
