//! The loop files a killed launcher leaves behind (`cpsloop clean`): its lock file
//! (`cpsloop-<id>.lock`) and its token file (`cpsloop-<id>.token`) in the loop folder.
//!
//! A lock file is stale when nobody holds its `flock` (the kernel releases it when its
//! holder dies, however it dies): `clean` takes the lock itself, as a launcher would, and
//! removes the file while holding it, so a launcher starting meanwhile either holds the lock
//! (and the files are left alone) or waits for clean and takes a fresh one. A token file is
//! stale when the lock of its id is free and no node of the loop is alive (an attacker
//! started by hand writes a token without a launcher's lock).

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};

use super::lock::{lock_path, LoopLock, LOCK_DIR};
use crate::ipc::cleanup::alive_nodes;
use crate::ipc::token::token_path;

/// What [`remove_stale_loop_files`] did with the files of one loop id.
#[derive(Debug, Default, PartialEq, Eq)]
pub struct StaleFiles {
    /// The files removed (their launcher is gone).
    pub removed: Vec<PathBuf>,
    /// The files left alone, with why (a live launcher holds the lock, a node is alive).
    pub kept: Vec<(PathBuf, String)>,
}

/// The loop ids that have a lock or a token file in `dir` (only `only`, when given).
fn loop_ids(dir: &Path, only: Option<&str>) -> Result<Vec<String>> {
    let entries = match std::fs::read_dir(dir) {
        Ok(e) => e,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Vec::new()),
        Err(e) => return Err(e).with_context(|| format!("reading {}", dir.display())),
    };
    let mut ids = Vec::new();
    for entry in entries {
        let entry = entry.with_context(|| format!("reading {}", dir.display()))?;
        let name = entry.file_name();
        let Some(name) = name.to_str() else { continue };
        let Some(stem) = name.strip_prefix("cpsloop-") else {
            continue;
        };
        let Some(id) = stem
            .strip_suffix(".lock")
            .or_else(|| stem.strip_suffix(".token"))
        else {
            continue;
        };
        let valid = cpsloop_common::naming::validate_loop_id(id).is_ok();
        if valid && only.is_none_or(|o| o == id) && !ids.iter().any(|i| i == id) {
            ids.push(id.to_string());
        }
    }
    ids.sort();
    Ok(ids)
}

/// Removes the lock and token files of launchers that are gone, for loop `only` or every
/// loop; a lock held by a live process, and a token of a loop with a live node, stay.
pub fn remove_stale_loop_files(only: Option<&str>) -> Result<StaleFiles> {
    let mut out = StaleFiles::default();
    for id in loop_ids(Path::new(LOCK_DIR), only)? {
        clean_one(&id, &mut out)?;
    }
    Ok(out)
}

fn clean_one(id: &str, out: &mut StaleFiles) -> Result<()> {
    let (lock, token) = (lock_path(id), token_path(id));
    let lock_existed = lock.exists();
    let held = match LoopLock::try_acquire(id)? {
        Ok(held) => held,
        Err(owner) => {
            let owner = owner.map_or_else(|| "unknown".into(), |p| p.to_string());
            let why = format!("its launcher (pid {owner}) is running");
            out.kept.push((lock, why.clone()));
            if token.exists() {
                out.kept.push((token, why));
            }
            return Ok(());
        }
    };
    if token.exists() {
        let alive = alive_nodes(id)?;
        if alive.is_empty() {
            remove(&token, out)?;
        } else {
            let why = format!("nodes of the loop are alive: {}", alive.join(", "));
            out.kept.push((token, why));
        }
    }
    // Dropping the lock removes its file, while still locked (see `LoopLock`).
    drop(held);
    if lock_existed {
        out.removed.push(lock);
    }
    Ok(())
}

fn remove(path: &Path, out: &mut StaleFiles) -> Result<()> {
    match std::fs::remove_file(path) {
        Ok(()) => out.removed.push(path.to_path_buf()),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
        Err(e) => return Err(e).with_context(|| format!("removing {}", path.display())),
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_held_lock_stays_and_a_free_one_goes_with_its_token() {
        let id = format!("stale-{}", std::process::id());
        let live = LoopLock::acquire(&id).expect("lock");
        std::fs::write(token_path(&id), "x").expect("token");
        let r = remove_stale_loop_files(Some(&id)).expect("clean");
        assert!(r.removed.is_empty(), "{r:?}");
        assert_eq!(r.kept.len(), 2, "{r:?}");
        assert!(lock_path(&id).exists() && token_path(&id).exists());
        drop(live);
        // A token without a lock or a node of its loop: its launcher is gone.
        std::fs::write(token_path(&id), "x").expect("token");
        let r = remove_stale_loop_files(Some(&id)).expect("clean");
        assert_eq!(r.removed, vec![token_path(&id)]);
        assert!(!lock_path(&id).exists() && !token_path(&id).exists());
    }
}
