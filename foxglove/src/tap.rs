//! The live view's [`Tap`]: runs on the launcher's telemetry thread, so it only reads the
//! clock, decimates and tries to queue a copy of the admitted frames; a full queue drops the
//! frame (counted), it never waits.

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::mpsc::{SyncSender, TrySendError};
use std::sync::Arc;

use cpsloop_common::frames::{AttackerTelemetry, ControllerTelemetry, PlantTelemetry};
use cpsloop_runtime::tap::Tap;

use super::decimate::Decimator;
use super::hub::Feed;

/// What the tap admits of each step, given its clock reading.
#[derive(Debug, Clone)]
pub struct Admission {
    steps: Decimator,
    events: Decimator,
    /// The profile index last handed on (a swap is always shown, at its step).
    profile: Option<u32>,
}

impl Admission {
    pub(crate) fn new(rate_hz: u32) -> Self {
        Self {
            steps: Decimator::per_second(rate_hz),
            events: Decimator::per_second(rate_hz),
            profile: None,
        }
    }

    /// None: not shown; Some(true): every topic of the step; Some(false): only its command
    /// (an ETM event). Call [`Admission::handed_on`] once the frame was queued.
    pub fn admit(&mut self, now_ns: u64, profile: u32, event: bool) -> Option<bool> {
        let step = self.steps.admit(now_ns);
        if step || self.profile != Some(profile) {
            return Some(true);
        }
        (event && self.events.admit(now_ns)).then_some(false)
    }

    pub(crate) fn handed_on(&mut self, profile: u32) {
        self.profile = Some(profile);
    }
}

/// The tap `Server::tap` returns.
pub struct LiveTap {
    pub(super) tx: SyncSender<Feed>,
    pub(super) admission: Admission,
    pub(super) dropped: Arc<AtomicU64>,
    pub(super) now: fn() -> u64,
}

impl LiveTap {
    fn send(&self, feed: Feed) -> bool {
        match self.tx.try_send(feed) {
            Ok(()) => true,
            Err(TrySendError::Full(_)) => {
                self.dropped.fetch_add(1, Ordering::Relaxed);
                false
            }
            Err(TrySendError::Disconnected(_)) => false,
        }
    }
}

impl Tap for LiveTap {
    fn step(&mut self, p: &PlantTelemetry, a: &AttackerTelemetry, c: &ControllerTelemetry) {
        let profile = a.record.profile;
        let now = (self.now)();
        let Some(all) = self.admission.admit(now, profile, c.record.event != 0) else {
            return;
        };
        let parts = Box::new((*p, *a, *c));
        if self.send(Feed::Step { parts, all }) {
            self.admission.handed_on(profile);
        }
    }

    fn last(&mut self, p: &PlantTelemetry) {
        self.send(Feed::Last(Box::new(*p)));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steps_are_decimated_events_come_between_and_a_swap_always_shows() {
        let mut a = Admission::new(100);
        assert_eq!(a.admit(0, 0, false), Some(true));
        a.handed_on(0);
        assert_eq!(a.admit(1_000, 0, false), None);
        assert_eq!(a.admit(2_000, 0, true), Some(false));
        // The event rate is limited too.
        assert_eq!(a.admit(3_000, 0, true), None);
        // A swap shows at once, and again until it was handed on.
        assert_eq!(a.admit(4_000, 1, false), Some(true));
        assert_eq!(a.admit(5_000, 1, false), Some(true));
        a.handed_on(1);
        assert_eq!(a.admit(6_000, 1, false), None);
        assert_eq!(a.admit(10_000_000, 1, false), Some(true));
    }
}
