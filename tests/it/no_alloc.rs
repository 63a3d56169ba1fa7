//! The loop's per-step path allocates nothing: a counting global allocator (armed only on the
//! test's own thread) around N steps of the production runner (the role runners `sim` and the
//! role processes drive, here over the in-memory transport, with the telemetry join and
//! metrics of the recorder), and around CSV row formatting into a reused String.
//! Also what iceoryx2's ports do per frame (receive: nothing; a loaned send: one allocation).

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use cpsloop_common::metrics::{beyond_bound, MetricsAccumulator};
use cpsloop_common::telemetry::{write_csv_row, TrajectoryRow};
use cpsloop_runtime::load::ScenarioOpts;
use cpsloop_runtime::recorder::Rows;
use cpsloop_runtime::runner::memory::InProcess;

struct Counting;

// Per thread, so tests running in parallel do not count each other's allocations.
thread_local! {
    static ARMED: Cell<bool> = const { Cell::new(false) };
    static ALLOCATIONS: Cell<u64> = const { Cell::new(0) };
    /// Size of the first allocation seen while armed (a hint of what allocated).
    static FIRST_SIZE: Cell<usize> = const { Cell::new(0) };
}

fn note(size: usize) {
    if ARMED.with(Cell::get) {
        let before = ALLOCATIONS.with(|a| a.replace(a.get() + 1));
        if before == 0 {
            FIRST_SIZE.with(|f| f.set(size));
        }
    }
}

// SAFETY: forwards every call to the system allocator unchanged; only counts.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        note(layout.size());
        // SAFETY: the caller's contract is passed on unchanged.
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        note(layout.size());
        // SAFETY: as above.
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        note(new_size);
        // SAFETY: as above.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: as above.
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Allocations made by `f` on this thread (and the size of the first one).
fn allocations_in(f: impl FnOnce()) -> (u64, usize) {
    ALLOCATIONS.with(|a| a.set(0));
    FIRST_SIZE.with(|f| f.set(0));
    ARMED.with(|a| a.set(true));
    f();
    ARMED.with(|a| a.set(false));
    (ALLOCATIONS.with(Cell::get), FIRST_SIZE.with(Cell::get))
}

/// Keeps the last row the loop produced (storing it in a cell does not allocate).
#[derive(Clone, Default)]
struct LastRow(std::rc::Rc<Cell<TrajectoryRow>>);

impl Rows for LastRow {
    fn push(&mut self, row: &TrajectoryRow) -> anyhow::Result<()> {
        self.0.set(*row);
        Ok(())
    }
}

/// The in-process loop of the default scenario, one row per round.
struct Loop {
    lp: InProcess<LastRow>,
    last: LastRow,
    n: usize,
}

impl Loop {
    fn new() -> Self {
        let loaded = ScenarioOpts::default().load().expect("default scenario");
        let last = LastRow::default();
        Self {
            lp: InProcess::new(&loaded, last.clone()).expect("loop"),
            last,
            n: loaded.scenario.plant.order,
        }
    }

    /// One round of the runner: one step of each role, and the row it completed.
    fn step(&mut self) -> TrajectoryRow {
        assert!(self.lp.round().expect("round"), "the loop ended early");
        self.last.0.get()
    }
}

#[test]
fn role_steps_allocate_nothing_after_warm_up() {
    let mut lp = Loop::new();
    for _ in 0..200 {
        lp.step();
    }
    let mut last = TrajectoryRow::default();
    let (count, first) = allocations_in(|| {
        for _ in 0..5000 {
            last = lp.step();
        }
    });
    assert_eq!(
        count, 0,
        "5000 runner steps allocated {count} times (first allocation: {first} bytes)"
    );
    // Telemetry is sent one step late, so rows trail the plant by one step.
    assert_eq!(last.plant.step, 5198);
    assert_eq!(lp.lp.recorder.counters().rejected_frames, 0);
}

#[test]
fn metrics_per_step_allocate_nothing_after_warm_up() {
    let mut lp = Loop::new();
    let loaded = ScenarioOpts::default().load().expect("default scenario");
    let s = &loaded.scenario;
    let mut metrics = MetricsAccumulator::new(lp.n, s.dt, s.steps, s.divergence_bound);
    let rows: Vec<TrajectoryRow> = (0..5200).map(|_| lp.step()).collect();
    for r in &rows[..200] {
        metrics.record(r);
    }
    let n = lp.n;
    let (count, first) = allocations_in(|| {
        for r in &rows[200..] {
            let _ = beyond_bound(&r.plant.x[..n], s.divergence_bound);
            metrics.record(r);
        }
    });
    assert_eq!(
        count, 0,
        "5000 metric updates allocated {count} times (first allocation: {first} bytes)"
    );
}

#[test]
fn csv_rows_into_a_reused_string_allocate_nothing_after_warm_up() {
    let mut lp = Loop::new();
    let rows: Vec<TrajectoryRow> = (0..2000).map(|_| lp.step()).collect();
    let mut line = String::new();
    // Warm-up: the same rows once, so the String has grown to the longest of them.
    for r in &rows {
        line.clear();
        write_csv_row(&mut line, lp.n, r);
    }
    let mut bytes = 0usize;
    let (count, first) = allocations_in(|| {
        for r in &rows {
            line.clear();
            write_csv_row(&mut line, lp.n, r);
            bytes += line.len();
        }
    });
    assert_eq!(
        count, 0,
        "formatting 2000 CSV rows allocated {count} times (first allocation: {first} bytes)"
    );
    assert!(bytes > 2000 * 20);
}

#[test]
fn the_counter_sees_allocations() {
    let (count, first) = allocations_in(|| {
        let v: Vec<u64> = std::hint::black_box(vec![7; 16]);
        std::hint::black_box(&v);
    });
    assert_eq!((count, first), (1, 128));
}

/// Allocations on this thread summed over `n` calls of `f`, each counted on its own (so work
/// between the calls is not counted).
fn allocations_each(n: usize, mut f: impl FnMut(&mut dyn FnMut(&mut dyn FnMut()))) -> u64 {
    let mut total = 0;
    for _ in 0..n {
        f(&mut |g| total += allocations_in(g).0);
    }
    total
}

#[test]
fn iceoryx2_ports_per_step() {
    use cpsloop_common::frames::SensorFrame;
    use cpsloop_common::naming::Channel;
    use cpsloop_runtime::ipc::{create_node, Rx, Tx};

    let id = format!("noalloc-{}", std::process::id());
    let node = create_node(&id, "test", None).expect("node");
    let rx = Rx::<SensorFrame>::new(&node, &id, Channel::SensorTrue, false).expect("rx");
    let tx = Tx::<SensorFrame>::new(&node, &id, Channel::SensorAttacked, false).expect("tx");
    let rx2 = Rx::<SensorFrame>::new(&node, &id, Channel::SensorAttacked, false).expect("rx2");
    // A raw publisher on the first channel, to compare iceoryx2's own send paths.
    let service =
        cpsloop_runtime::ipc::ports::open_pubsub::<SensorFrame>(&node, &id, Channel::SensorTrue)
            .expect("service");
    let publisher = service.publisher_builder().create().expect("publisher");
    let frame = SensorFrame::default();
    for _ in 0..100 {
        tx.send(frame).expect("send");
        rx2.try_recv().expect("recv").expect("a frame");
        publisher.send_copy(frame).expect("send_copy");
        rx.try_recv().expect("recv").expect("a frame");
    }
    let n = 1000;
    // The project's Tx::send: loan_uninit + write_payload + send.
    let loan_send = allocations_each(n, |count| {
        count(&mut || tx.send(frame).expect("send"));
        rx2.try_recv().expect("recv").expect("a frame");
    });
    // A received sample (taken and dropped).
    let receive = allocations_each(n, |count| {
        tx.send(frame).expect("send");
        count(&mut || {
            rx2.try_recv().expect("recv").expect("a frame");
        });
    });
    // iceoryx2's send_copy.
    let send_copy = allocations_each(n, |count| {
        count(&mut || {
            publisher.send_copy(frame).expect("send_copy");
        });
        rx.try_recv().expect("recv").expect("a frame");
    });
    // Receiving is allocation-free.
    assert_eq!(receive, 0, "{n} receives allocated {receive} times");
    // iceoryx2 0.10 allocates once per loaned sample, whichever send path is used:
    // `ChunkMutSharedState::new` puts the chunk's shared state in a fresh `Rc` (measured: exactly
    // one per send). More than that would be ours (the `Tx` wrapper).
    assert!(
        loan_send <= n as u64 && send_copy <= n as u64,
        "allocations of {n} sends: loan_uninit+send {loan_send}, send_copy {send_copy}"
    );
}
