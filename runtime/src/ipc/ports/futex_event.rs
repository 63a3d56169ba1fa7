//! A futex-based event back-end for iceoryx2, and the service type that uses it.
//!
//! iceoryx2's default inter-process event (`UnixDatagramShmCountingBitSet`) keeps the event
//! ids in shared memory and wakes the listener with a Unix datagram: every notification is a
//! `sendto` and every wake-up a `recvfrom`, on top of the bookkeeping. Its semaphore back-end
//! blocks for real only in `blocking_wait`; its `timed_wait` (the one a role needs, to check
//! its timeout and shutdown) is a loop of `yield_now` and sleeps. This back-end keeps one
//! `u32` futex word per listener in the event's shared-memory state:
//!
//! - notify: swap the word to [`NOTIFIED`]; only when it was [`SLEEPING`] call `futex_wake`
//!   (a notification to a listener that is not asleep costs one atomic swap, no system call);
//! - wait: swap the word to [`IDLE`]; if it was notified, return; else mark it [`SLEEPING`]
//!   and `futex_wait` with the timeout (a real sleep in the kernel on a monotonic timeout).
//!
//! No notification is lost: a notifier that finds the word not sleeping leaves it notified,
//! and the next wait sees that before it sleeps.

use core::fmt::Debug;
use core::marker::PhantomData;
use core::mem::MaybeUninit;
use core::ptr::NonNull;
use core::sync::atomic::{AtomicU32, Ordering};
use core::time::Duration;

use iceoryx2::service::internal::ServiceInternal;
use iceoryx2_bb_elementary_traits::testing::abandonable::Abandonable;
use iceoryx2_bb_elementary_traits::zero_copy_send::ZeroCopySend;
use iceoryx2_bb_lock_free::mpmc::counting_bit_set::RelocatableCountingBitSet;
use iceoryx2_bb_system_types::file_name::FileName;
use iceoryx2_bb_system_types::path::Path;
use iceoryx2_cal::dynamic_storage::{self, DynamicStorage};
use iceoryx2_cal::event::common::EventImpl;
use iceoryx2_cal::event::trigger::{Configuration, HandlerInterface, State, WaiterInterface};
use iceoryx2_cal::event::{
    ListenerCreateError, ListenerWaitError, NotifierNotifyError, NotifierOpenError,
};
use iceoryx2_cal::named_concept::{NamedConceptPathHintRemoveError, NamedConceptRemoveError};
use rustix::io::Errno;
use rustix::thread::futex;

/// No notification since the listener last looked, and it is not asleep.
const IDLE: u32 = 0;
/// A notification is waiting for the listener.
const NOTIFIED: u32 = 1;
/// The listener sleeps in `futex_wait` (or is about to).
const SLEEPING: u32 = 2;

/// The futex word of one listener, in the event's shared memory.
#[derive(Debug)]
#[repr(C)]
pub struct FutexMgmt {
    word: AtomicU32,
}

// SAFETY: one `AtomicU32` (the layout of a `u32` in every process), `#[repr(C)]`, no
// pointers: position independent.
unsafe impl ZeroCopySend for FutexMgmt {}

type Storage<E> = dynamic_storage::posix_shared_memory::Storage<State<E, FutexMgmt>>;

/// Notifier side: wakes the listener whose futex word it was opened on.
#[derive(Debug)]
pub struct FutexNotify<E, S> {
    /// Points into the event's shared-memory state, which the iceoryx2 notifier handle keeps
    /// mapped for as long as this handle lives.
    word: NonNull<AtomicU32>,
    _p: PhantomData<(E, S)>,
}

// SAFETY: the pointee is an atomic in shared memory, made for access from any thread.
unsafe impl<E, S> Send for FutexNotify<E, S> {}
// SAFETY: as above.
unsafe impl<E, S> Sync for FutexNotify<E, S> {}

impl<E, S> Abandonable for FutexNotify<E, S> {
    unsafe fn abandon_in_place(_this: NonNull<Self>) {}
}

impl<E, S> FutexNotify<E, S> {
    fn word(&self) -> &AtomicU32 {
        // SAFETY: see `word`: the mapping outlives this handle.
        unsafe { self.word.as_ref() }
    }
}

impl<E, S> HandlerInterface<E, FutexMgmt, S> for FutexNotify<E, S>
where
    E: iceoryx2_cal::event::event_state::EventState,
    S: DynamicStorage<State<E, FutexMgmt>>,
{
    fn open(
        _name: &FileName,
        _config: &Configuration,
        mgmt: &FutexMgmt,
    ) -> Result<Self, NotifierOpenError> {
        Ok(Self {
            word: NonNull::from(&mgmt.word),
            _p: PhantomData,
        })
    }

    fn notify(&self) -> Result<(), NotifierNotifyError> {
        if self.word().swap(NOTIFIED, Ordering::AcqRel) == SLEEPING {
            futex::wake(self.word(), futex::Flags::empty(), 1)
                .map_err(|_| NotifierNotifyError::InternalFailure)?;
        }
        Ok(())
    }
}

/// Listener side: sleeps on its futex word.
#[derive(Debug)]
pub struct FutexWait<E, S> {
    word: NonNull<AtomicU32>,
    _p: PhantomData<(E, S)>,
}

// SAFETY: as for `FutexNotify`.
unsafe impl<E, S> Send for FutexWait<E, S> {}
// SAFETY: as above.
unsafe impl<E, S> Sync for FutexWait<E, S> {}

impl<E, S> Abandonable for FutexWait<E, S> {
    unsafe fn abandon_in_place(_this: NonNull<Self>) {}
}

impl<E, S> FutexWait<E, S> {
    fn word(&self) -> &AtomicU32 {
        // SAFETY: the iceoryx2 listener keeps the event's state mapped while this lives.
        unsafe { self.word.as_ref() }
    }

    /// Sleeps until notified or `timeout` passed (`None`: no timeout).
    fn sleep(&self, timeout: Option<Duration>) -> Result<(), ListenerWaitError> {
        let w = self.word();
        if w.swap(IDLE, Ordering::AcqRel) == NOTIFIED {
            return Ok(());
        }
        if w.compare_exchange(IDLE, SLEEPING, Ordering::AcqRel, Ordering::Acquire)
            .is_err()
        {
            // Notified between the swap and here.
            w.swap(IDLE, Ordering::AcqRel);
            return Ok(());
        }
        let ts = timeout
            .map(rustix::time::Timespec::try_from)
            .transpose()
            .map_err(|_| ListenerWaitError::InternalFailure)?;
        let slept = futex::wait(w, futex::Flags::empty(), SLEEPING, ts.as_ref());
        // Whatever woke us (a notification, the timeout, EAGAIN because the word changed
        // before we slept), the listener drains its event ids next; a notification that came
        // in the meantime is consumed with them. A swap, not a store: it acquires what the
        // notifier published before it set the word.
        w.swap(IDLE, Ordering::AcqRel);
        // A signal (EINTR) is a spurious wake-up: the caller checks its shutdown flag after
        // every wait.
        match slept {
            Ok(()) | Err(Errno::AGAIN | Errno::TIMEDOUT | Errno::INTR) => Ok(()),
            Err(_) => Err(ListenerWaitError::InternalFailure),
        }
    }
}

impl<E, S> WaiterInterface<E, FutexMgmt, S> for FutexWait<E, S>
where
    E: iceoryx2_cal::event::event_state::EventState,
    S: DynamicStorage<State<E, FutexMgmt>>,
{
    const IS_FILE_DESCRIPTOR_BASED: bool = false;

    unsafe fn remove(
        _name: &FileName,
        _config: &Configuration,
    ) -> Result<bool, NamedConceptRemoveError> {
        // Nothing outside the event's shared-memory state, which iceoryx2 removes.
        Ok(true)
    }

    fn remove_path_hint(_value: &Path) -> Result<(), NamedConceptPathHintRemoveError> {
        Ok(())
    }

    fn create(
        _name: &FileName,
        _config: &Configuration,
        mgmt: &mut MaybeUninit<FutexMgmt>,
    ) -> Result<Self, ListenerCreateError> {
        let mgmt = mgmt.write(FutexMgmt {
            word: AtomicU32::new(IDLE),
        });
        Ok(Self {
            word: NonNull::from(&mgmt.word),
            _p: PhantomData,
        })
    }

    fn try_wait(&self) -> Result<(), ListenerWaitError> {
        self.empty_buffer()
    }

    fn timed_wait(&self, timeout: Duration) -> Result<(), ListenerWaitError> {
        self.sleep(Some(timeout))
    }

    fn blocking_wait(&self) -> Result<(), ListenerWaitError> {
        self.sleep(None)
    }

    fn empty_buffer(&self) -> Result<(), ListenerWaitError> {
        self.word().swap(IDLE, Ordering::AcqRel);
        Ok(())
    }
}

type Bits = RelocatableCountingBitSet;

/// The event concept: iceoryx2's counting bit set of event ids in shared memory, woken through
/// the futex word.
pub type FutexEvent = EventImpl<
    Bits,
    FutexMgmt,
    Storage<Bits>,
    FutexNotify<Bits, Storage<Bits>>,
    FutexWait<Bits, Storage<Bits>>,
>;

/// iceoryx2's `ipc::Service` with the futex event back-end; every other concept is the same.
/// The loop's event services (one per data channel, `--wait event`) are opened with it.
#[derive(Debug, Clone)]
pub struct FutexIpc {}

type Base = iceoryx2::service::ipc::Service;
type BaseOf<S> = <Base as iceoryx2::service::Service>::DynamicStorage<S>;

impl iceoryx2::service::Service for FutexIpc {
    type StaticStorage = <Base as iceoryx2::service::Service>::StaticStorage;
    type ConfigSerializer = <Base as iceoryx2::service::Service>::ConfigSerializer;
    type PersistentDynamicStorage<T: Debug + Send + Sync + ZeroCopySend + 'static> =
        <Base as iceoryx2::service::Service>::PersistentDynamicStorage<T>;
    type Bag = <Base as iceoryx2::service::Service>::Bag;
    type DynamicStorage<T: Debug + Send + Sync + ZeroCopySend + 'static> = BaseOf<T>;
    type ServiceNameHasher = <Base as iceoryx2::service::Service>::ServiceNameHasher;
    type SharedMemory = <Base as iceoryx2::service::Service>::SharedMemory;
    type ResizableSharedMemory = <Base as iceoryx2::service::Service>::ResizableSharedMemory;
    type Connection = <Base as iceoryx2::service::Service>::Connection;
    type Event = FutexEvent;
    type Monitoring = <Base as iceoryx2::service::Service>::Monitoring;
    type Reactor = <Base as iceoryx2::service::Service>::Reactor;
    type ArcThreadSafetyPolicy<T: Send + Debug + Abandonable> =
        <Base as iceoryx2::service::Service>::ArcThreadSafetyPolicy<T>;
    type BlackboardMgmt<KeyType: Send + Sync + Debug + ZeroCopySend + 'static> =
        <Base as iceoryx2::service::Service>::BlackboardMgmt<KeyType>;
    type BlackboardPayload = <Base as iceoryx2::service::Service>::BlackboardPayload;
    type UniqueId = <Base as iceoryx2::service::Service>::UniqueId;
}

impl ServiceInternal<FutexIpc> for FutexIpc {}

#[cfg(test)]
mod tests {
    use super::*;
    use iceoryx2::prelude::*;

    #[test]
    fn a_notification_before_the_wait_is_seen_and_none_is_made_up() {
        let node = NodeBuilder::new()
            .signal_handling_mode(SignalHandlingMode::Disabled)
            .create::<FutexIpc>()
            .unwrap();
        let name = format!("futextest-{}", std::process::id());
        let ev = node
            .service_builder(&ServiceName::new(&name).unwrap())
            .event()
            .open_or_create()
            .unwrap();
        let notifier = ev.notifier_builder().create().unwrap();
        let listener = ev.listener_builder().create().unwrap();
        let mut seen = 0;
        listener
            .timed_wait(|_| seen += 1, Duration::from_millis(1))
            .unwrap();
        assert_eq!(seen, 0, "no notification was sent");
        notifier.notify().unwrap();
        listener
            .timed_wait(|_| seen += 1, Duration::from_secs(5))
            .unwrap();
        assert_eq!(seen, 1);
        listener.try_wait(|_| seen += 1).unwrap();
        assert_eq!(seen, 1, "the notification was consumed");
    }

    #[test]
    fn a_sleeping_listener_is_woken_from_another_thread() {
        let name = format!("futextest-wake-{}", std::process::id());
        let node = NodeBuilder::new()
            .signal_handling_mode(SignalHandlingMode::Disabled)
            .create::<FutexIpc>()
            .unwrap();
        let sname = ServiceName::new(&name).unwrap();
        let ev = node
            .service_builder(&sname)
            .event()
            .open_or_create()
            .unwrap();
        let listener = ev.listener_builder().create().unwrap();
        let notifying = std::thread::spawn(move || {
            let node = NodeBuilder::new()
                .signal_handling_mode(SignalHandlingMode::Disabled)
                .create::<FutexIpc>()
                .unwrap();
            let ev = node
                .service_builder(&sname)
                .event()
                .open_or_create()
                .unwrap();
            let notifier = ev.notifier_builder().create().unwrap();
            std::thread::sleep(Duration::from_millis(20));
            notifier.notify().unwrap();
        });
        // Waits (up to a minute) until the other thread's notification arrives.
        let mut seen = 0;
        while seen == 0 {
            listener
                .timed_wait(|_| seen += 1, Duration::from_secs(60))
                .unwrap();
        }
        notifying.join().unwrap();
        assert_eq!(seen, 1);
    }
}
