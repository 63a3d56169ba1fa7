//! Atomic outputs: every file is written to a temporary name beside its target and renamed
//! into place only when complete, so a failed run never leaves a half file that looks whole.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use cpsloop_common::telemetry::{csv_header, write_csv_row, TrajectoryRow};
use sha2::{Digest, Sha256};

fn tmp_path(path: &Path) -> PathBuf {
    let mut name = path
        .file_name()
        .map(|n| n.to_os_string())
        .unwrap_or_default();
    name.push(format!(".{}.tmp", std::process::id()));
    path.with_file_name(name)
}

/// Writes `bytes` to `path` atomically.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let tmp = tmp_path(path);
    let res = (|| -> Result<()> {
        let mut f = File::create(&tmp).with_context(|| format!("creating {}", tmp.display()))?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
            .with_context(|| format!("renaming {} to {}", tmp.display(), path.display()))
    })();
    if res.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    res
}

/// Streams `trajectory.csv` rows into a temporary file, hashing them on the way.
pub struct TrajectoryWriter {
    n: usize,
    path: PathBuf,
    tmp: PathBuf,
    out: BufWriter<File>,
    hash: Sha256,
    line: String,
}

impl TrajectoryWriter {
    pub fn create(path: &Path, n: usize) -> Result<Self> {
        let tmp = tmp_path(path);
        let file = File::create(&tmp).with_context(|| format!("creating {}", tmp.display()))?;
        let mut w = Self {
            n,
            path: path.to_path_buf(),
            tmp,
            out: BufWriter::with_capacity(1 << 20, file),
            hash: Sha256::new(),
            line: String::with_capacity(1024),
        };
        let header = format!("{}\n", csv_header(n));
        w.emit(header.as_bytes())?;
        Ok(w)
    }

    fn emit(&mut self, bytes: &[u8]) -> Result<()> {
        self.hash.update(bytes);
        self.out
            .write_all(bytes)
            .with_context(|| format!("writing {}", self.tmp.display()))
    }

    pub fn write(&mut self, row: &TrajectoryRow) -> Result<()> {
        let mut line = std::mem::take(&mut self.line);
        line.clear();
        write_csv_row(&mut line, self.n, row);
        let r = self.emit(line.as_bytes());
        self.line = line;
        r
    }

    /// Flushes, renames into place and returns the file's SHA-256 (hex).
    pub fn finish(mut self) -> Result<String> {
        self.out.flush()?;
        self.out.get_ref().sync_all()?;
        std::fs::rename(&self.tmp, &self.path).with_context(|| {
            format!("renaming {} to {}", self.tmp.display(), self.path.display())
        })?;
        Ok(hex(&std::mem::take(&mut self.hash).finalize()))
    }
}

impl Drop for TrajectoryWriter {
    fn drop(&mut self) {
        // Not finished: never leave the temporary behind.
        if self.tmp.exists() {
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// Creates the output folder.
pub fn ensure_dir(dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir)
        .with_context(|| format!("creating output folder {}", dir.display()))
}
