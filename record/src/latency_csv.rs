//! `latency.csv`: one line per step and hop with its latency (`step,hop,ns`; hops as in
//! [`super::messages::HOPS`]; a hop with a missing stamp has no line). Written to a temporary
//! and renamed into place when complete.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};

use super::messages::{LatencyMsg, HOPS};

/// The file's name in a run folder.
pub const FILE: &str = "latency.csv";

pub(crate) struct LatencyCsv {
    path: PathBuf,
    tmp: PathBuf,
    out: Option<BufWriter<File>>,
}

impl LatencyCsv {
    pub fn create(path: &Path) -> Result<Self> {
        let tmp = cpsloop_runtime::output::temporary_for(path);
        let file = File::create(&tmp).with_context(|| format!("creating {}", tmp.display()))?;
        let mut out = BufWriter::with_capacity(1 << 20, file);
        out.write_all(b"step,hop,ns\n")
            .with_context(|| format!("writing {}", tmp.display()))?;
        Ok(Self {
            path: path.to_path_buf(),
            tmp,
            out: Some(out),
        })
    }

    pub fn write(&mut self, m: &LatencyMsg) -> Result<()> {
        let Some(out) = self.out.as_mut() else {
            return Ok(());
        };
        for (hop, ns) in HOPS.iter().zip(m.values()) {
            if let Some(ns) = ns {
                writeln!(out, "{},{hop},{ns}", m.step)
                    .with_context(|| format!("writing {}", self.tmp.display()))?;
            }
        }
        Ok(())
    }

    pub fn finish(mut self) -> Result<()> {
        if let Some(out) = self.out.take() {
            let file = out
                .into_inner()
                .map_err(|e| e.into_error())
                .with_context(|| format!("flushing {}", self.tmp.display()))?;
            cpsloop_runtime::output::sync_file(&file)?;
            cpsloop_runtime::output::rename_into_place(&self.tmp, &self.path)?;
        }
        Ok(())
    }
}

impl Drop for LatencyCsv {
    fn drop(&mut self) {
        if self.out.take().is_some() {
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}
