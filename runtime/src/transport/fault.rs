//! Network faults at the frame level (`--link-fault CHANNEL:loss=P,delay=D[,seed=N]`): a
//! sender wrapper that drops each frame with probability P (a seeded PRNG, so a run drops the
//! same frames of the same stream) and delivers the others D after they were sent, in order.
//!
//! It stands in for `tc netem loss P delay D` where the kernel has no netem. It is not the same
//! fault: netem drops IP packets, and over Zenoh's TCP a dropped packet is retransmitted, so it
//! arrives late; here the frame itself is gone, as over a datagram link. Frames that end the run
//! ([`MustArrive`]) are delayed but never dropped.

use std::collections::VecDeque;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Condvar, Mutex, MutexGuard};
use std::thread::JoinHandle;
use std::time::Instant;

use anyhow::{anyhow, Result};
use cpsloop_common::naming::Channel;

use super::link_fault::{LinkFault, MustArrive};
use super::opts::DATA_CHANNELS;
use super::FrameTx;

/// The drop decisions of one stream: splitmix64 seeded with the fault's seed and the channel,
/// so the four channels of a run drop independent frames.
#[derive(Debug, Clone)]
pub struct Dropper {
    state: u64,
    loss: f64,
}

impl Dropper {
    /// The drop decisions of `fault` on `channel`.
    pub fn new(fault: &LinkFault, channel: Channel) -> Self {
        let lane = DATA_CHANNELS
            .iter()
            .position(|&c| c == channel)
            .unwrap_or(DATA_CHANNELS.len()) as u64;
        Self {
            state: fault.seed ^ lane.wrapping_mul(0xA076_1D64_78BD_642F),
            loss: fault.loss,
        }
    }

    fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// True when the next frame is dropped.
    pub fn drop_next(&mut self) -> bool {
        if self.loss <= 0.0 {
            return false;
        }
        let u = (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        u < self.loss
    }
}

/// Frames sent and dropped on one faulty link.
#[derive(Debug, Default)]
pub struct FaultCounts {
    /// Frames sent.
    pub sent: AtomicU64,
    /// Frames dropped on purpose.
    pub dropped: AtomicU64,
}

/// The frames waiting for their delivery time, and how the sender thread ended.
struct Queue<T> {
    frames: VecDeque<(Instant, T)>,
    closed: bool,
    error: Option<String>,
}

struct Shared<T> {
    queue: Mutex<Queue<T>>,
    wake: Condvar,
}

impl<T> Shared<T> {
    fn lock(&self) -> MutexGuard<'_, Queue<T>> {
        // A panic in the sender thread leaves the queue as it was: keep using it.
        self.queue.lock().unwrap_or_else(|p| p.into_inner())
    }
}

/// The timed queue of a delayed link and its sender thread (taken when joined).
type Delayed<T> = (Arc<Shared<T>>, Option<JoinHandle<()>>);

/// A sender `X` behind a faulty link.
pub struct FaultyTx<T, X> {
    inner: Arc<X>,
    channel: Channel,
    fault: LinkFault,
    dropper: Mutex<Dropper>,
    counts: Arc<FaultCounts>,
    /// With a delay: the timed queue and its sender thread.
    delayed: Option<Delayed<T>>,
}

impl<T, X> FaultyTx<T, X>
where
    T: MustArrive + Send + 'static,
    X: FrameTx<T> + Send + Sync + 'static,
{
    /// Wraps `inner`, the sender of `channel`; with a delay, starts the sender thread.
    pub fn new(inner: X, channel: Channel, fault: LinkFault) -> Result<Self> {
        let inner = Arc::new(inner);
        let delayed = if fault.delay.is_zero() {
            None
        } else {
            let shared = Arc::new(Shared {
                queue: Mutex::new(Queue {
                    frames: VecDeque::new(),
                    closed: false,
                    error: None,
                }),
                wake: Condvar::new(),
            });
            let (s, tx) = (shared.clone(), inner.clone());
            let thread = std::thread::Builder::new()
                .name(format!("fault-{}", channel.suffix().replace('/', "-")))
                .spawn(move || deliver(&s, tx.as_ref()))
                .map_err(|e| anyhow!("starting the sender thread of {}: {e}", channel.suffix()))?;
            Some((shared, Some(thread)))
        };
        Ok(Self {
            inner,
            channel,
            fault,
            dropper: Mutex::new(Dropper::new(&fault, channel)),
            counts: Arc::new(FaultCounts::default()),
            delayed,
        })
    }
}

impl<T, X> FaultyTx<T, X> {
    /// The wrapped sender (for its connection state).
    pub fn inner(&self) -> &X {
        &self.inner
    }

    /// Frames given to this link and frames it dropped.
    pub fn counts(&self) -> (u64, u64) {
        (
            self.counts.sent.load(Ordering::Relaxed),
            self.counts.dropped.load(Ordering::Relaxed),
        )
    }
}

/// The sender thread: delivers each frame once its time has come, in order, until the link
/// is closed and empty or the inner sender fails.
fn deliver<T, X: FrameTx<T>>(shared: &Shared<T>, tx: &X) {
    let mut q = shared.lock();
    loop {
        let Some(&(due, _)) = q.frames.front() else {
            if q.closed {
                break;
            }
            q = shared.wake.wait(q).unwrap_or_else(|p| p.into_inner());
            continue;
        };
        let now = Instant::now();
        if now < due {
            q = shared
                .wake
                .wait_timeout(q, due - now)
                .map(|(g, _)| g)
                .unwrap_or_else(|p| p.into_inner().0);
            continue;
        }
        let Some((_, frame)) = q.frames.pop_front() else {
            continue;
        };
        drop(q);
        let sent = tx.send(&frame);
        q = shared.lock();
        if let Err(e) = sent {
            q.error = Some(format!("{e:#}"));
            q.frames.clear();
            break;
        }
    }
    drop(q);
    if let Err(e) = tx.flush() {
        shared.lock().error = Some(format!("{e:#}"));
    }
}

impl<T, X> FrameTx<T> for FaultyTx<T, X>
where
    T: MustArrive + Copy,
    X: FrameTx<T>,
{
    fn dropped_on_purpose(&self) -> u64 {
        self.counts().1
    }

    fn send(&self, frame: &T) -> Result<()> {
        self.counts.sent.fetch_add(1, Ordering::Relaxed);
        let dropped = self
            .dropper
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .drop_next();
        if dropped && !frame.must_arrive() {
            self.counts.dropped.fetch_add(1, Ordering::Relaxed);
            return Ok(());
        }
        let Some((shared, _)) = &self.delayed else {
            return self.inner.send(frame);
        };
        let mut q = shared.lock();
        if let Some(e) = &q.error {
            return Err(anyhow!(
                "sending on {} (delayed by --link-fault): {e}",
                self.channel.suffix()
            ));
        }
        q.frames
            .push_back((Instant::now() + self.fault.delay, *frame));
        drop(q);
        shared.wake.notify_one();
        Ok(())
    }
}

impl<T, X> Drop for FaultyTx<T, X> {
    /// Delivers the frames still queued (each at its time), then reports what was dropped.
    fn drop(&mut self) {
        if let Some((shared, thread)) = &mut self.delayed {
            shared.lock().closed = true;
            shared.wake.notify_one();
            if let Some(t) = thread.take() {
                let _ = t.join();
            }
            if let Some(e) = &shared.lock().error {
                tracing::error!(channel = self.channel.suffix(), "delayed frames lost: {e}");
            }
        }
        let (sent, dropped) = self.counts();
        tracing::warn!(
            channel = self.channel.suffix(),
            fault_dropped = dropped,
            frames = sent,
            loss = self.fault.loss,
            delay_us = self.fault.delay.as_micros() as u64,
            "--link-fault: frames dropped on purpose on this link"
        );
    }
}

#[cfg(test)]
#[path = "fault_tests.rs"]
mod tests;
