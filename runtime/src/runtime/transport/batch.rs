//! A telemetry channel that sends its frames in batches ([`TelemetryBatch`]): one send of
//! the underlying transport per `len` frames, and the rest on [`FrameTx::flush`].

use std::cell::RefCell;

use anyhow::Result;
use cpsloop_common::frames::{TelemetryBatch, TELEMETRY_BATCH};

use super::FrameTx;

/// Frames of `B::Item` gathered into batches `B` sent on `tx`.
pub struct BatchTx<B, X> {
    tx: X,
    len: usize,
    batch: RefCell<B>,
}

impl<B: TelemetryBatch, X: FrameTx<B>> BatchTx<B, X> {
    /// Batches of `len` frames (clamped to 1..=[`TELEMETRY_BATCH`]; 1 sends every frame).
    pub fn new(tx: X, len: usize) -> Self {
        Self {
            tx,
            len: len.clamp(1, TELEMETRY_BATCH),
            batch: RefCell::new(B::default()),
        }
    }

    /// The underlying channel (for its connection counts).
    pub fn inner(&self) -> &X {
        &self.tx
    }
}

impl<B: TelemetryBatch, X: FrameTx<B>> FrameTx<B::Item> for BatchTx<B, X> {
    fn send(&self, frame: &B::Item) -> Result<()> {
        let full = {
            let mut b = self.batch.borrow_mut();
            b.push(*frame) || b.items().len() >= self.len
        };
        if full {
            self.flush()?;
        }
        Ok(())
    }

    fn flush(&self) -> Result<()> {
        let mut batch = self.batch.borrow_mut();
        if batch.is_empty() {
            return Ok(());
        }
        let sent = self.tx.send(&batch);
        batch.clear();
        sent
    }
}

#[cfg(test)]
mod tests {
    use std::cell::RefCell;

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
