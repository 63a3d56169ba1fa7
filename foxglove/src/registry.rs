//! What the server's threads share: the connected clients' queues, the profile in force
//! (latched for clients that subscribe later), and the counters of the run.

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::mpsc::{SyncSender, TrySendError};
use std::sync::{Arc, Mutex, MutexGuard};

/// One message for the clients, serialised once.
#[derive(Debug)]
pub struct Outgoing {
    pub(crate) channel: u32,
    /// The message's timestamp (loop time in ns, as a recording's log time).
    pub(crate) log_ns: u64,
    pub(crate) payload: Vec<u8>,
}

type Queue = SyncSender<Arc<Outgoing>>;

/// Shared state of one server.
#[derive(Default)]
pub struct Registry {
    clients: Mutex<Vec<(u64, Queue)>>,
    latched: Mutex<Option<Arc<Outgoing>>>,
    closing: AtomicBool,
    next_id: AtomicU64,
    subscriptions: AtomicU64,
    /// Messages a client's queue had no room for.
    pub(crate) dropped_messages: AtomicU64,
    pub(crate) clients_served: AtomicU64,
}

fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    // A client thread that panicked leaves plain data behind: keep serving.
    m.lock().unwrap_or_else(|e| e.into_inner())
}

impl Registry {
    /// Adds a client's queue; returns its id (None once the run ended).
    pub fn join(&self, queue: Queue) -> Option<u64> {
        let mut clients = lock(&self.clients);
        if self.closing() {
            return None;
        }
        let id = self.next_id.fetch_add(1, Ordering::Relaxed);
        self.clients_served.fetch_add(1, Ordering::Relaxed);
        clients.push((id, queue));
        Some(id)
    }

    pub(crate) fn leave(&self, id: u64) {
        lock(&self.clients).retain(|(i, _)| *i != id);
    }

    pub(crate) fn has_clients(&self) -> bool {
        !lock(&self.clients).is_empty()
    }

    /// Queues `m` for every client; a full queue drops it for that client.
    pub fn broadcast(&self, m: Arc<Outgoing>) {
        lock(&self.clients).retain(|(_, q)| match q.try_send(Arc::clone(&m)) {
            Ok(()) => true,
            Err(TrySendError::Full(_)) => {
                self.dropped_messages.fetch_add(1, Ordering::Relaxed);
                true
            }
            Err(TrySendError::Disconnected(_)) => false,
        });
    }

    /// Keeps `m` as the last message of its channel, for clients that subscribe later.
    pub fn latch(&self, m: Outgoing) -> Arc<Outgoing> {
        let m = Arc::new(m);
        *lock(&self.latched) = Some(Arc::clone(&m));
        m
    }

    /// The latched message of `channel`.
    pub fn latched(&self, channel: u32) -> Option<Arc<Outgoing>> {
        lock(&self.latched)
            .as_ref()
            .filter(|m| m.channel == channel)
            .cloned()
    }

    /// Counts a new subscription (for waiting on a first client).
    pub fn subscribed(&self) {
        self.subscriptions.fetch_add(1, Ordering::Relaxed);
    }

    pub(crate) fn subscriptions(&self) -> u64 {
        self.subscriptions.load(Ordering::Relaxed)
    }

    /// The run ended: clients finish their queues and close; no new client is accepted.
    pub fn close(&self) {
        self.closing.store(true, Ordering::Release);
        lock(&self.clients).clear();
    }

    pub(crate) fn closing(&self) -> bool {
        self.closing.load(Ordering::Acquire)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::mpsc::sync_channel;

    fn msg(channel: u32) -> Outgoing {
        Outgoing {
            channel,
            log_ns: 0,
            payload: Vec::new(),
        }
    }

    #[test]
    fn a_full_queue_drops_and_counts_and_a_gone_client_is_removed() {
        let r = Registry::default();
        let (tx, rx) = sync_channel(1);
        r.join(tx);
        let (gone, gone_rx) = sync_channel(1);
        r.join(gone);
        drop(gone_rx);
        r.broadcast(Arc::new(msg(1)));
        r.broadcast(Arc::new(msg(2)));
        assert_eq!(r.dropped_messages.load(Ordering::Relaxed), 1);
        assert_eq!(rx.try_recv().map(|m| m.channel), Ok(1));
        assert_eq!(lock(&r.clients).len(), 1);
        r.close();
        assert!(r.closing() && !r.has_clients());
        let (late, _late_rx) = sync_channel(1);
        assert_eq!(r.join(late), None);
    }

    #[test]
    fn the_latched_message_is_kept_per_channel() {
        let r = Registry::default();
        assert!(r.latched(8).is_none());
        r.latch(msg(8));
        assert!(r.latched(8).is_some() && r.latched(7).is_none());
    }
}
