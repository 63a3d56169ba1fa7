//! The trajectory writer on a thread of its own behind a bounded channel: formatting, hashing
//! and writing rows never hold up the launcher's receive loop (a loop that waits for the
//! launcher to drain its telemetry would otherwise wait for the disk too).

use std::sync::mpsc::{sync_channel, Receiver, SyncSender};
use std::thread::JoinHandle;

use anyhow::{anyhow, bail, Context, Result};
use cpsloop_common::telemetry::TrajectoryRow;

use crate::output::TrajectoryWriter;

/// Batches queued for the writer before the launcher waits for it (bounds the memory held).
const QUEUED_BATCHES: usize = 2;

enum Msg {
    Rows(Vec<TrajectoryRow>),
    /// Everything was sent: finish the file (rename it into place).
    Finish,
}

/// The sending side of the writer thread.
pub struct RowSink {
    tx: Option<SyncSender<Msg>>,
    thread: Option<JoinHandle<Result<String>>>,
}

/// The writer thread: writes batches until told to finish. Ending any other way (an error,
/// the launcher gone) drops the writer, which removes its temporary.
fn write_rows(mut writer: TrajectoryWriter, rx: Receiver<Msg>) -> Result<String> {
    for msg in rx {
        match msg {
            Msg::Rows(rows) => {
                for row in &rows {
                    writer.write(row)?;
                }
            }
            Msg::Finish => return writer.finish(),
        }
    }
    bail!("the trajectory was abandoned before its last row")
}

impl RowSink {
    /// The writer thread, at nice value `nice` (see [`crate::priority`]).
    pub fn spawn(writer: TrajectoryWriter, nice: i32) -> Result<Self> {
        let (tx, rx) = sync_channel(QUEUED_BATCHES);
        let thread = std::thread::Builder::new()
            .name("trajectory-writer".into())
            .spawn(move || {
                crate::priority::lower_this_thread(nice, "trajectory-writer");
                write_rows(writer, rx)
            })
            .context("starting the trajectory writer thread")?;
        Ok(Self {
            tx: Some(tx),
            thread: Some(thread),
        })
    }

    /// Queues rows for writing (waits while [`QUEUED_BATCHES`] are queued). A writer that
    /// stopped reports its error here.
    pub fn send(&mut self, rows: Vec<TrajectoryRow>) -> Result<()> {
        let sent = self.tx.as_ref().map(|tx| tx.send(Msg::Rows(rows)));
        match sent {
            Some(Ok(())) => Ok(()),
            _ => Err(self
                .join()
                .err()
                .unwrap_or_else(|| anyhow!("the trajectory writer stopped before the last row"))),
        }
    }

    /// Finishes the file; returns its SHA-256.
    pub fn finish(mut self) -> Result<String> {
        if let Some(tx) = &self.tx {
            // A writer that already stopped reports why when joined.
            let _ = tx.send(Msg::Finish);
        }
        self.join()
    }

    fn join(&mut self) -> Result<String> {
        self.tx = None;
        let thread = self
            .thread
            .take()
            .ok_or_else(|| anyhow!("the trajectory writer was already joined"))?;
        thread
            .join()
            .map_err(|_| anyhow!("the trajectory writer thread panicked"))?
    }
}

impl Drop for RowSink {
    fn drop(&mut self) {
        // Not finished: the thread sees the channel close and removes the temporary.
        if self.thread.is_some() {
            let _ = self.join();
        }
    }
}

/// Rows kept unformatted while the loop runs, then handed to the writer thread in one batch.
/// Formatting and hashing CSV rows in bursts on a 2-core machine took CPU from the loop
/// (p99.9 ≈ 800 µs against ≈ 220 µs deferred), so the writer gets them after the run, or every
/// this many rows (≈ 40 MiB) on long runs.
const DEFER_ROWS: usize = 65_536;

/// The launcher's row sink: rows deferred in batches of [`DEFER_ROWS`] to the writer thread
/// (none: `--no-trajectory`, rows are dropped).
pub struct DeferredRows {
    writer: Option<RowSink>,
    rows: Vec<TrajectoryRow>,
    /// Why the writer stopped (a full disk): the run goes on, its rows are dropped, and
    /// [`DeferredRows::finish`] reports this.
    failed: Option<anyhow::Error>,
}

impl DeferredRows {
    /// Rows deferred to `writer` (None: dropped).
    pub fn new(writer: Option<RowSink>) -> Self {
        Self {
            writer,
            rows: Vec::new(),
            failed: None,
        }
    }

    /// Hands the deferred rows to the writer thread; a writer that failed is kept as the
    /// failure [`DeferredRows::finish`] reports (the loop is not stopped for its output).
    fn flush(&mut self) {
        if self.rows.is_empty() {
            return;
        }
        let rows = std::mem::replace(&mut self.rows, Vec::with_capacity(DEFER_ROWS));
        if let Some(w) = &mut self.writer {
            if let Err(e) = w.send(rows) {
                tracing::error!("trajectory.csv: {e:#}; its rows are dropped from now on");
                self.writer = None;
                self.rows = Vec::new();
                self.failed = Some(e);
            }
        }
    }

    /// Flushes and renames the trajectory; returns its SHA-256 (None without a trajectory),
    /// or why it could not be written.
    pub fn finish(mut self) -> Result<Option<String>> {
        self.flush();
        if let Some(e) = self.failed.take() {
            return Err(e);
        }
        self.writer.take().map(RowSink::finish).transpose()
    }
}

impl crate::recorder::Rows for DeferredRows {
    fn push(&mut self, row: &TrajectoryRow) -> Result<()> {
        if self.writer.is_none() {
            return Ok(());
        }
        self.rows.push(*row);
        if self.rows.len() >= DEFER_ROWS {
            self.flush();
        }
        Ok(())
    }
}
