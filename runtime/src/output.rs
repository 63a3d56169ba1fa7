//! Atomic outputs: every file is written to a temporary name beside its target and renamed
//! into place only when complete, so a failed run never leaves a half file that looks whole.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use crate::ipc::shutdown::role_is_ending;
use anyhow::{Context, Result};
use cpsloop_common::telemetry::{csv_header, write_csv_row, TrajectoryRow};
use sha2::{Digest, Sha256};

/// Temporaries made by this process so far (two writers of one process never share one).
static TEMPORARIES: AtomicU64 = AtomicU64::new(0);

/// `<name>.<pid>.<n>.tmp` beside `path`: the writer's pid tells `clean` whether it is stale,
/// n tells apart the temporaries of one process.
fn tmp_path(path: &Path) -> PathBuf {
    let mut name = path
        .file_name()
        .map(|n| n.to_os_string())
        .unwrap_or_default();
    let n = TEMPORARIES.fetch_add(1, Ordering::Relaxed);
    name.push(format!(".{}.{n}.tmp", std::process::id()));
    path.with_file_name(name)
}

/// Every fsync of the workspace: makes `file`'s data (or a folder's entries) durable, except
/// in a role process that is ending ([`role_is_ending`]): a role stopped by a signal or by
/// its launcher's death syncs nothing on its way out, so it exits without waiting on the disk.
pub fn sync_file(file: &File) -> std::io::Result<()> {
    if role_is_ending() {
        return Ok(());
    }
    file.sync_all()
}

/// Makes a rename in `path`'s folder durable (the folder's entry, not only the file's data).
fn sync_parent(path: &Path) -> Result<()> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    File::open(dir)
        .and_then(|d| sync_file(&d))
        .with_context(|| format!("syncing folder {}", dir.display()))
}

/// A temporary name beside `path` for a file another writer fills (a recording); see
/// [`rename_into_place`].
pub fn temporary_for(path: &Path) -> PathBuf {
    tmp_path(path)
}

/// Renames the complete temporary `tmp` to `path`, durably.
pub fn rename_into_place(tmp: &Path, path: &Path) -> Result<()> {
    std::fs::rename(tmp, path)
        .with_context(|| format!("renaming {} to {}", tmp.display(), path.display()))?;
    sync_parent(path)
}

/// Writes `bytes` to `path` atomically.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let tmp = tmp_path(path);
    let res = (|| -> Result<()> {
        let mut f = File::create(&tmp).with_context(|| format!("creating {}", tmp.display()))?;
        f.write_all(bytes)?;
        sync_file(&f)?;
        std::fs::rename(&tmp, path)
            .with_context(|| format!("renaming {} to {}", tmp.display(), path.display()))?;
        sync_parent(path)
    })();
    if res.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    res
}

/// Streams `trajectory.csv` rows into a temporary file, hashing them on the way. With
/// decimation `every` = N only the rows whose step is a multiple of N are written (and hashed:
/// the SHA-256 is over the file as written); N = 1 writes every row.
pub struct TrajectoryWriter {
    n: usize,
    every: u64,
    path: PathBuf,
    tmp: PathBuf,
    out: BufWriter<File>,
    hash: Sha256,
    line: String,
}

impl TrajectoryWriter {
    /// Every row of order `n` into `path`.
    pub fn create(path: &Path, n: usize) -> Result<Self> {
        Self::decimated(path, n, 1)
    }

    /// Every `every`-th step's row (`every` ≥ 1) into `path`.
    pub fn decimated(path: &Path, n: usize, every: u64) -> Result<Self> {
        anyhow::ensure!(every >= 1, "decimation {every}: at least 1 (every row)");
        let tmp = tmp_path(path);
        let file = File::create(&tmp).with_context(|| format!("creating {}", tmp.display()))?;
        let mut w = Self {
            n,
            every,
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

    /// Writes one row (every `every`-th step's only), hashing what it writes.
    pub fn write(&mut self, row: &TrajectoryRow) -> Result<()> {
        if row.plant.step % self.every != 0 {
            return Ok(());
        }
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
        sync_file(self.out.get_ref())?;
        std::fs::rename(&self.tmp, &self.path).with_context(|| {
            format!("renaming {} to {}", self.tmp.display(), self.path.display())
        })?;
        sync_parent(&self.path)?;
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

/// The pid in a temporary's name (`<name>.<pid>.<n>.tmp`, or `<name>.<pid>.tmp` as earlier
/// versions wrote), if it is one of ours.
fn tmp_owner(file_name: &str) -> Option<i32> {
    let digits = |s: &str| !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit());
    let stem = file_name.strip_suffix(".tmp")?;
    let (rest, last) = stem.rsplit_once('.')?;
    if !digits(last) || rest.is_empty() {
        return None;
    }
    let pid = match rest.rsplit_once('.') {
        Some((name, pid)) if !name.is_empty() && digits(pid) => pid,
        _ => last,
    };
    pid.parse().ok()
}

/// Whether process `pid` exists (a pid we may not signal exists too).
fn process_exists(pid: i32) -> bool {
    let Some(pid) = rustix::process::Pid::from_raw(pid) else {
        return false;
    };
    !matches!(
        rustix::process::test_kill_process(pid),
        Err(rustix::io::Errno::SRCH)
    )
}

/// Removes the temporaries in `dir` whose writer process is gone (a killed run's
/// `trajectory.csv.<pid>.tmp`); returns their paths. A missing folder has none.
pub fn remove_stale_temporaries(dir: &Path) -> Result<Vec<PathBuf>> {
    let entries = match std::fs::read_dir(dir) {
        Ok(e) => e,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Vec::new()),
        Err(e) => return Err(e).with_context(|| format!("reading {}", dir.display())),
    };
    let mut removed = Vec::new();
    for entry in entries {
        let entry = entry.with_context(|| format!("reading {}", dir.display()))?;
        let name = entry.file_name();
        let Some(pid) = name.to_str().and_then(tmp_owner) else {
            continue;
        };
        if process_exists(pid) || !entry.file_type().is_ok_and(|t| t.is_file()) {
            continue;
        }
        let path = entry.path();
        std::fs::remove_file(&path).with_context(|| format!("removing {}", path.display()))?;
        removed.push(path);
    }
    Ok(removed)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(step: u64) -> TrajectoryRow {
        let mut r = TrajectoryRow::default();
        r.plant.step = step;
        r
    }

    #[test]
    fn decimation_writes_every_nth_step_and_hashes_what_it_wrote() {
        let dir = tempfile::tempdir().expect("temp dir");
        let (all, some) = (dir.path().join("all.csv"), dir.path().join("some.csv"));
        let mut a = TrajectoryWriter::create(&all, 2).expect("create");
        let mut s = TrajectoryWriter::decimated(&some, 2, 3).expect("create");
        for k in 0..7 {
            a.write(&row(k)).expect("write");
            s.write(&row(k)).expect("write");
        }
        let (sha_all, sha_some) = (a.finish().expect("finish"), s.finish().expect("finish"));
        let text = std::fs::read_to_string(&some).expect("read");
        let steps: Vec<&str> = text.lines().skip(1).map(|l| &l[..1]).collect();
        assert_eq!(steps, ["0", "3", "6"]);
        assert_eq!(sha_some, hex(&Sha256::digest(text.as_bytes())));
        assert_eq!(
            sha_all,
            hex(&Sha256::digest(std::fs::read(&all).expect("read")))
        );
        assert!(TrajectoryWriter::decimated(&some, 2, 0).is_err());
    }

    #[test]
    fn temporaries_name_their_writer() {
        assert_eq!(tmp_owner("trajectory.csv.1234.tmp"), Some(1234));
        assert_eq!(tmp_owner("summary.json.7.tmp"), Some(7));
        assert_eq!(tmp_owner("trajectory.csv.1234.0.tmp"), Some(1234));
        assert_eq!(tmp_owner("summary.json.7.12.tmp"), Some(7));
        for other in [
            "trajectory.csv",
            "x.tmp",
            ".1.tmp",
            "a.b.tmp",
            "a.-1.tmp",
            "a.1.tmp.bak",
        ] {
            assert_eq!(tmp_owner(other), None, "{other}");
        }
    }

    #[test]
    fn only_temporaries_of_dead_writers_are_removed() {
        let dir = tempfile::tempdir().expect("temp dir");
        let mine = tmp_path(&dir.path().join("trajectory.csv"));
        // Pids are below 2^22 on Linux: this one never exists.
        let stale = dir.path().join("trajectory.csv.2147483647.tmp");
        let kept = dir.path().join("trajectory.csv");
        for p in [&mine, &stale, &kept] {
            std::fs::write(p, b"x").expect("write");
        }
        let removed = remove_stale_temporaries(dir.path()).expect("clean");
        assert_eq!(removed, vec![stale.clone()]);
        assert!(mine.exists() && kept.exists() && !stale.exists());
        assert!(remove_stale_temporaries(&dir.path().join("absent"))
            .expect("absent folder")
            .is_empty());
    }
}
