//! Telemetry sent one step late: a runner holds step k's frame and sends it right after its
//! data frame of step k + 1, off the loop's critical path; the stop sends what is held.

use anyhow::Result;

use crate::transport::FrameTx;

/// The telemetry frame of the step before, held until the next data frame is out.
pub(super) struct LateTelemetry<F> {
    held: Option<F>,
}

impl<F> LateTelemetry<F> {
    pub(super) fn new() -> Self {
        Self { held: None }
    }

    /// Holds `frame` (the step just done) until [`LateTelemetry::send`].
    pub(super) fn hold(&mut self, frame: F) {
        self.held = Some(frame);
    }

    /// The frame held, to complete before it goes (counts known only at the stop).
    pub(super) fn held_mut(&mut self) -> Option<&mut F> {
        self.held.as_mut()
    }

    /// Sends the frame held, if any, after `complete` has filled in what is known only now.
    pub(super) fn send(
        &mut self,
        tx: &impl FrameTx<F>,
        complete: impl FnOnce(&mut F),
    ) -> Result<()> {
        match self.held.take() {
            Some(mut frame) => {
                complete(&mut frame);
                tx.send(&frame)
            }
            None => Ok(()),
        }
    }
}
