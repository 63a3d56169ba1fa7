//! A telemetry channel that sends its frames in batches ([`TelemetryBatch`]): one send of
//! the underlying transport per `len` frames, and the rest on [`FrameTx::flush`].
//!
//! With a backlog ([`BatchTx::with_backlog`], realtime) a batch the receiver's full queue
//! cannot take is kept, in order, and offered again with the next one: the step path never
//! waits on a starved launcher and no row is lost. Only the end of the run
//! ([`FrameTx::flush`]) waits, at most the patience given, for the backlog to go out.

use std::cell::{Cell, RefCell};
use std::collections::VecDeque;
use std::time::{Duration, Instant};

use anyhow::{bail, Result};
use cpsloop_common::frames::{TelemetryBatch, TELEMETRY_BATCH};

use super::{FrameTx, Offer};
use crate::ipc::shutdown::Shutdown;

/// Memory a role may hold in its telemetry backlog: 64 MiB (at 1 kHz ≈ 3 minutes of a starved
/// launcher for the largest frame); beyond it the newest batches are dropped and counted.
pub const BACKLOG_BYTES: usize = 64 << 20;

/// How a backlog ends the run.
struct Backlog<B> {
    queue: VecDeque<B>,
    /// Most batches held ([`BACKLOG_BYTES`] of them).
    cap: usize,
    /// Longest wait at the end of the run for the receiver to take the backlog.
    patience: Duration,
    shutdown: Shutdown,
    /// Batches dropped because the backlog was full.
    dropped: Cell<u64>,
    /// Most batches held at once (for the role's log).
    peak: Cell<usize>,
}

/// Frames of `B::Item` gathered into batches `B` sent on `tx`.
pub struct BatchTx<B, X> {
    tx: X,
    len: usize,
    batch: RefCell<B>,
    backlog: Option<RefCell<Backlog<B>>>,
}

impl<B: TelemetryBatch, X: FrameTx<B>> BatchTx<B, X> {
    /// Batches of `len` frames (clamped to 1..=[`TELEMETRY_BATCH`]; 1 sends every frame).
    pub fn new(tx: X, len: usize) -> Self {
        Self {
            tx,
            len: len.clamp(1, TELEMETRY_BATCH),
            batch: RefCell::new(B::default()),
            backlog: None,
        }
    }

    /// As [`BatchTx::new`], keeping what a full queue refuses (see the module documentation);
    /// the end of the run waits at most `patience`, or until `shutdown`, for it to go out.
    pub fn with_backlog(tx: X, len: usize, patience: Duration, shutdown: Shutdown) -> Self {
        let cap = (BACKLOG_BYTES / std::mem::size_of::<B>().max(1)).max(1);
        Self {
            backlog: Some(RefCell::new(Backlog {
                queue: VecDeque::new(),
                cap,
                patience,
                shutdown,
                dropped: Cell::new(0),
                peak: Cell::new(0),
            })),
            ..Self::new(tx, len)
        }
    }

    /// The underlying channel (for its connection counts).
    pub fn inner(&self) -> &X {
        &self.tx
    }

    /// Batches held back now (0 without a backlog).
    pub fn held(&self) -> usize {
        self.backlog.as_ref().map_or(0, |b| b.borrow().queue.len())
    }

    /// Offers the backlog, oldest first, until the receiver is full again; true when it is
    /// empty.
    fn offer_backlog(&self, b: &mut Backlog<B>) -> Result<bool> {
        while let Some(front) = b.queue.front() {
            match self.tx.offer(front)? {
                Offer::Sent => {
                    b.queue.pop_front();
                }
                Offer::Full => return Ok(false),
            }
        }
        Ok(true)
    }

    /// Sends the batch being gathered (behind the backlog, if one is held).
    fn deliver(&self) -> Result<()> {
        let mut batch = self.batch.borrow_mut();
        if batch.is_empty() {
            return Ok(());
        }
        let Some(backlog) = &self.backlog else {
            let sent = self.tx.send(&batch);
            batch.clear();
            return sent;
        };
        let mut b = backlog.borrow_mut();
        let offered = if self.offer_backlog(&mut b)? {
            self.tx.offer(&batch)?
        } else {
            Offer::Full
        };
        if offered == Offer::Full {
            if b.queue.len() < b.cap {
                b.queue.push_back(*batch);
                b.peak.set(b.peak.get().max(b.queue.len()));
            } else {
                if b.dropped.get() == 0 {
                    tracing::warn!(
                        held = b.queue.len(),
                        "telemetry backlog full ({} MiB): newer rows are dropped until the \
                         launcher takes some",
                        BACKLOG_BYTES >> 20
                    );
                }
                b.dropped.set(b.dropped.get() + 1);
            }
        }
        batch.clear();
        Ok(())
    }
}

impl<B: TelemetryBatch, X: FrameTx<B>> FrameTx<B::Item> for BatchTx<B, X> {
    fn send(&self, frame: &B::Item) -> Result<()> {
        let full = {
            let mut b = self.batch.borrow_mut();
            b.push(*frame) || b.items().len() >= self.len
        };
        if full {
            self.deliver()?;
        }
        Ok(())
    }

    /// Sends the batch being gathered and, with a backlog, waits (at most its patience, until
    /// shutdown) for the receiver to take everything held.
    fn flush(&self) -> Result<()> {
        self.deliver()?;
        let Some(backlog) = &self.backlog else {
            return Ok(());
        };
        let mut b = backlog.borrow_mut();
        let started = Instant::now();
        while !self.offer_backlog(&mut b)? {
            if b.shutdown.requested() || started.elapsed() > b.patience {
                bail!(
                    "{} telemetry batches held for the launcher could not be delivered in \
                     {:?}",
                    b.queue.len(),
                    b.patience
                );
            }
            std::thread::sleep(Duration::from_millis(1));
        }
        if b.peak.get() > 0 || b.dropped.get() > 0 {
            tracing::info!(
                peak_batches = b.peak.get(),
                dropped_batches = b.dropped.get(),
                "telemetry backlog delivered (the launcher fell behind)"
            );
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use std::cell::{Cell, RefCell};

    use cpsloop_common::frames::{ControllerTelemetry, ControllerTelemetryBatch};

    use super::*;

    /// Records the batches sent.
    struct Sent(RefCell<Vec<Vec<u64>>>);

    impl FrameTx<ControllerTelemetryBatch> for &Sent {
        fn send(&self, b: &ControllerTelemetryBatch) -> Result<()> {
            let steps = b.items().iter().map(|t| t.record.step).collect();
            self.0.borrow_mut().push(steps);
            Ok(())
        }
    }

    fn frame(step: u64) -> ControllerTelemetry {
        let mut t = ControllerTelemetry::default();
        t.record.step = step;
        t
    }

    /// A receiver that takes `room` batches, then is full until given more room.
    struct Starved {
        got: RefCell<Vec<Vec<u64>>>,
        room: Cell<usize>,
    }

    impl FrameTx<ControllerTelemetryBatch> for &Starved {
        fn send(&self, _b: &ControllerTelemetryBatch) -> Result<()> {
            unreachable!("a backlog offers, never sends");
        }
        fn offer(&self, b: &ControllerTelemetryBatch) -> Result<Offer> {
            if self.room.get() == 0 {
                return Ok(Offer::Full);
            }
            self.room.set(self.room.get() - 1);
            let steps = b.items().iter().map(|t| t.record.step).collect();
            self.got.borrow_mut().push(steps);
            Ok(Offer::Sent)
        }
    }

    #[test]
    fn a_full_receiver_loses_nothing_and_keeps_the_order() {
        let rx = Starved {
            got: RefCell::new(Vec::new()),
            room: Cell::new(1),
        };
        let tx = BatchTx::<ControllerTelemetryBatch, _>::with_backlog(
            &rx,
            2,
            Duration::from_secs(5),
            Shutdown::never(),
        );
        for k in 0..9 {
            tx.send(&frame(k))
                .expect("a full receiver never fails a send");
        }
        // One batch went out, three are held, step 8 is being gathered.
        assert_eq!(*rx.got.borrow(), vec![vec![0, 1]]);
        assert_eq!(tx.held(), 3);
        rx.room.set(100);
        tx.flush().expect("the receiver has room again");
        let got: Vec<u64> = rx.got.borrow().iter().flatten().copied().collect();
        assert_eq!(got, (0..9).collect::<Vec<_>>());
        assert_eq!(tx.held(), 0);
    }

    #[test]
    fn the_end_of_a_run_gives_up_on_a_receiver_that_never_takes() {
        let rx = Starved {
            got: RefCell::new(Vec::new()),
            room: Cell::new(0),
        };
        let tx = BatchTx::<ControllerTelemetryBatch, _>::with_backlog(
            &rx,
            1,
            Duration::from_millis(20),
            Shutdown::never(),
        );
        tx.send(&frame(0)).expect("held");
        let e = tx.flush().expect_err("nobody takes it");
        assert!(e.to_string().contains("1 telemetry batches held"), "{e}");
    }

    #[test]
    fn frames_go_out_in_order_in_batches_and_the_rest_on_flush() {
        let sent = Sent(RefCell::new(Vec::new()));
        let tx = BatchTx::<ControllerTelemetryBatch, _>::new(&sent, 3);
        for k in 0..7 {
            tx.send(&frame(k)).expect("send");
        }
        assert_eq!(*sent.0.borrow(), vec![vec![0, 1, 2], vec![3, 4, 5]]);
        tx.flush().expect("flush");
        tx.flush().expect("an empty flush sends nothing");
        assert_eq!(sent.0.borrow().len(), 3);
        assert_eq!(sent.0.borrow()[2], vec![6]);
        let every = BatchTx::<ControllerTelemetryBatch, _>::new(&sent, 0);
        every.send(&frame(9)).expect("send");
        assert_eq!(sent.0.borrow()[3], vec![9], "a batch of 1 sends at once");
        let most = BatchTx::<ControllerTelemetryBatch, _>::new(&sent, 1000);
        for k in 0..TELEMETRY_BATCH as u64 {
            most.send(&frame(k)).expect("send");
        }
        assert_eq!(sent.0.borrow()[4].len(), TELEMETRY_BATCH);
    }
}
