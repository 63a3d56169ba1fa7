//! The attacker's log of accepted hot swaps (one JSON object a line, in the run folder), so
//! that an attacker restarted by its launcher (`run --restart attacker`) puts back the profile
//! in force and the pending swaps, with the indices they were answered with.

use std::fs::{File, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use serde::{Deserialize, Serialize};

/// Longest swap log read back (a profile is at most 16 KiB; this is thousands of swaps).
const MAX_LOG_BYTES: u64 = 256 << 20;

/// One accepted swap.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LoggedSwap {
    /// Its index in the trajectory's `profile` column.
    pub index: u32,
    /// The step it takes effect at.
    pub step: u64,
    /// The node id of the client that sent it (0: none).
    pub sender: u128,
    /// The profile's TOML text, as the client sent it.
    pub text: String,
}

/// The log, open for appending.
pub struct SwapLog {
    path: PathBuf,
    file: File,
}

impl SwapLog {
    /// Opens the log at `path` (created if missing) and returns what it already holds.
    pub fn open(path: &Path) -> Result<(Self, Vec<LoggedSwap>)> {
        let earlier = read(path)?;
        let file = OpenOptions::new()
            .create(true)
            .append(true)
            .open(path)
            .with_context(|| format!("opening the swap log {}", path.display()))?;
        Ok((
            Self {
                path: path.to_path_buf(),
                file,
            },
            earlier,
        ))
    }

    /// Appends one accepted swap (one write; the kernel keeps it if this process dies).
    pub fn append(&mut self, swap: &LoggedSwap) -> Result<()> {
        let mut line = serde_json::to_string(swap).context("serialising a swap")?;
        line.push('\n');
        self.file
            .write_all(line.as_bytes())
            .with_context(|| format!("appending to the swap log {}", self.path.display()))
    }
}

/// The swaps logged at `path` (none if it does not exist).
pub fn read(path: &Path) -> Result<Vec<LoggedSwap>> {
    let meta = match std::fs::metadata(path) {
        Ok(m) => m,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Vec::new()),
        Err(e) => return Err(e).with_context(|| format!("reading {}", path.display())),
    };
    if !meta.is_file() || meta.len() > MAX_LOG_BYTES {
        bail!("{}: not a swap log", path.display());
    }
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("reading the swap log {}", path.display()))?;
    text.lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty())
        .map(|(i, l)| {
            serde_json::from_str(l)
                .with_context(|| format!("swap log {} line {}", path.display(), i + 1))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn swaps_round_trip_and_survive_a_reopen() {
        let dir = tempfile::tempdir().expect("tempdir");
        let path = dir.path().join("swaps.jsonl");
        let a = LoggedSwap {
            index: 1,
            step: 10,
            sender: u128::MAX,
            text: "name = \"a\"\n".into(),
        };
        let b = LoggedSwap {
            index: 2,
            step: 7,
            sender: 0,
            text: "name = \"b\"\n# \"quoted\"\n".into(),
        };
        let (mut log, earlier) = SwapLog::open(&path).expect("open");
        assert!(earlier.is_empty());
        log.append(&a).expect("append");
        drop(log);
        let (mut log, earlier) = SwapLog::open(&path).expect("reopen");
        assert_eq!(earlier, vec![a.clone()]);
        log.append(&b).expect("append");
        assert_eq!(read(&path).expect("read"), vec![a, b]);
    }
}
