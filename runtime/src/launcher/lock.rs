//! One launcher per loop id: an exclusive `flock` on `/tmp/iceoryx2/cpsloop-<id>.lock`, taken
//! before the launcher touches any iceoryx2 resource of the loop and held until it returns.
//!
//! The file holds the owner's pid (for the message a second launcher fails with). The owner
//! removes it when it is done; a launcher that locked a file which was removed (or replaced)
//! in the meantime retries on the new one, so two launchers never hold locks on two different
//! files of the same id.

use std::fs::{File, OpenOptions};
use std::io::{Read, Seek, SeekFrom, Write};
use std::os::unix::fs::{MetadataExt, OpenOptionsExt};
use std::path::{Path, PathBuf};
use std::time::Duration;

use anyhow::{bail, Context, Result};
use rustix::fs::{flock, FlockOperation};
use rustix::io::Errno;

/// The folder of the lock files (iceoryx2's own default folder).
pub use crate::ipc::RUN_DIR as LOCK_DIR;

/// How long a launcher that found the lock taken waits for its owner to write its pid.
const PID_WAIT: Duration = Duration::from_millis(200);

/// The lock of one loop id; released (and its file removed) when dropped.
#[derive(Debug)]
pub struct LoopLock {
    path: PathBuf,
    file: File,
}

/// The lock file of `loop_id`.
pub fn lock_path(loop_id: &str) -> PathBuf {
    Path::new(LOCK_DIR).join(format!("cpsloop-{loop_id}.lock"))
}

impl LoopLock {
    /// Takes the lock of `loop_id` or fails at once, naming the launcher that holds it.
    pub fn acquire(loop_id: &str) -> Result<Self> {
        match Self::try_acquire(loop_id)? {
            Ok(lock) => Ok(lock),
            Err(owner) => {
                let owner = owner.map_or_else(|| "unknown".to_string(), |p| p.to_string());
                bail!(
                    "loop id `{loop_id}` is in use by another launcher (pid {owner}); \
                     choose another --loop"
                );
            }
        }
    }

    /// Takes the lock of `loop_id` if no live process holds it; else `Err` with the pid its
    /// owner wrote (if it did). The lock is the kernel's `flock`: it is released when its
    /// holder dies, however it dies, so a free lock means no launcher of the id is alive.
    pub fn try_acquire(loop_id: &str) -> Result<std::result::Result<Self, Option<u32>>> {
        let dir = Path::new(LOCK_DIR);
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        let path = lock_path(loop_id);
        loop {
            let file = OpenOptions::new()
                .read(true)
                .write(true)
                .create(true)
                .truncate(false)
                .mode(0o600)
                .open(&path)
                .with_context(|| format!("opening the loop lock {}", path.display()))?;
            match flock(&file, FlockOperation::NonBlockingLockExclusive) {
                Ok(()) => {}
                Err(Errno::WOULDBLOCK) => return Ok(Err(owner_pid(&file))),
                Err(e) => {
                    return Err(e).with_context(|| format!("locking {}", path.display()));
                }
            }
            // The previous owner may have removed the file between our open and our lock:
            // then this lock guards nothing, take the one on the file now at the path.
            let ours = file.metadata().context("reading the loop lock")?;
            match std::fs::metadata(&path) {
                Ok(now) if now.dev() == ours.dev() && now.ino() == ours.ino() => {}
                _ => continue,
            }
            let mut lock = Self { path, file };
            lock.write_pid()?;
            return Ok(Ok(lock));
        }
    }

    fn write_pid(&mut self) -> Result<()> {
        let f = &mut self.file;
        f.set_len(0)
            .and_then(|()| f.seek(SeekFrom::Start(0)).map(drop))
            .and_then(|()| writeln!(f, "{}", std::process::id()))
            .and_then(|()| f.flush())
            .with_context(|| format!("writing the pid into {}", self.path.display()))
    }
}

/// The pid its owner wrote into a lock file (it may not have written it yet: polled for up to
/// [`PID_WAIT`]).
fn owner_pid(file: &File) -> Option<u32> {
    let read = || {
        let mut text = String::new();
        let mut f = file;
        let ok = f.seek(SeekFrom::Start(0)).is_ok() && f.read_to_string(&mut text).is_ok();
        Ok(ok.then(|| text.trim().parse().ok()).flatten())
    };
    crate::wait::poll_until(
        "the lock owner's pid",
        PID_WAIT,
        Duration::from_millis(5),
        None,
        read,
    )
    .ok()
}

impl Drop for LoopLock {
    fn drop(&mut self) {
        // Removed while still locked: a launcher waiting on this file sees it gone and retries.
        if let Err(e) = std::fs::remove_file(&self.path) {
            tracing::warn!(path = %self.path.display(), error = %e, "could not remove the loop lock");
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_second_lock_of_the_same_id_fails_naming_the_owner() {
        let id = format!("locktest-{}", std::process::id());
        let first = LoopLock::acquire(&id).unwrap();
        let e = LoopLock::acquire(&id).unwrap_err().to_string();
        assert!(
            e.contains(&format!(
                "loop id `{id}` is in use by another launcher (pid {})",
                std::process::id()
            )),
            "{e}"
        );
        drop(first);
        assert!(!lock_path(&id).exists());
        let again = LoopLock::acquire(&id).unwrap();
        drop(again);
    }
}
