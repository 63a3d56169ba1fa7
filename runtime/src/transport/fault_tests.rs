use std::sync::Mutex;
use std::time::Duration;

use super::*;
use crate::transport::link_fault::parse_link_fault;
use cpsloop_common::frames::{CommandFrame, SensorFrame, FLAG_STOP};

/// A sender that records each frame's sequence number and when it was handed over.
#[derive(Default)]
struct Recorder(Mutex<Vec<(u64, Instant)>>);

impl FrameTx<CommandFrame> for Arc<Recorder> {
    fn send(&self, frame: &CommandFrame) -> Result<()> {
        self.0
            .lock()
            .map_err(|_| anyhow!("poisoned"))?
            .push((frame.seq, Instant::now()));
        Ok(())
    }
}

fn fault(loss: f64, delay: Duration) -> LinkFault {
    LinkFault {
        loss,
        delay,
        seed: 7,
    }
}

fn command(seq: u64) -> CommandFrame {
    CommandFrame {
        seq,
        ..Default::default()
    }
}

#[test]
fn the_options_are_checked_by_name() {
    let f = parse_link_fault("command:loss=0.01,delay=5ms,seed=3").unwrap();
    assert_eq!(
        f,
        [(Channel::Command, fault(0.01, Duration::from_millis(5)))].map(|(c, mut f)| {
            f.seed = 3;
            (c, f)
        })
    );
    assert_eq!(parse_link_fault("all:loss=0.5").unwrap().len(), 4);
    assert_eq!(
        parse_link_fault("actuator:delay=250us").unwrap()[0].1.delay,
        Duration::from_micros(250)
    );
    for (bad, names) in [
        ("command:loss=1", "loss=1"),
        ("command:loss=-0.1", "loss=-0.1"),
        ("command:loss=nan", "loss=nan"),
        ("command:delay=5", "delay=5"),
        ("command:delay=11s", "delay=11s"),
        ("telemetry/plant:loss=0.1", "sensor/attacked"),
        ("command:jitter=1ms", "jitter"),
        ("command", "CHANNEL:loss"),
    ] {
        let e = parse_link_fault(bad).unwrap_err().to_string();
        assert!(
            e.contains("--link-fault") && e.contains(bad) && e.contains(names),
            "{bad}: {e}"
        );
    }
}

#[test]
fn the_seeded_loss_rate_is_near_p_and_the_same_every_time() {
    let f = fault(0.01, Duration::ZERO);
    let drops = |f: &LinkFault| {
        let mut d = Dropper::new(f, Channel::Actuator);
        (0..100_000).filter(|_| d.drop_next()).count()
    };
    let n = drops(&f);
    // 1000 expected, σ ≈ 31.5: a 5σ band.
    assert!((840..=1160).contains(&n), "{n} of 100000 dropped");
    assert_eq!(drops(&f), n, "the same seed drops the same frames");
    let mut other = f;
    other.seed = 8;
    assert_ne!(drops(&other), n, "another seed, another stream");
    assert_eq!(drops(&fault(0.0, Duration::ZERO)), 0);
}

#[test]
fn frames_that_end_the_run_are_never_dropped() {
    let stop = SensorFrame {
        flags: FLAG_STOP,
        ..Default::default()
    };
    assert!(stop.must_arrive() && !SensorFrame::default().must_arrive());
    assert!(!command(1).must_arrive());
}

#[test]
fn a_lossy_link_without_delay_delivers_the_rest_in_order_and_counts_the_drops() {
    let rec = Arc::new(Recorder::default());
    let tx = FaultyTx::new(rec.clone(), Channel::Command, fault(0.2, Duration::ZERO)).unwrap();
    for seq in 0..5000 {
        tx.send(&command(seq)).unwrap();
    }
    let (sent, dropped) = tx.counts();
    drop(tx);
    let got: Vec<u64> = rec.0.lock().unwrap().iter().map(|(s, _)| *s).collect();
    assert_eq!(sent, 5000);
    assert_eq!(got.len() as u64, sent - dropped);
    assert!((800..=1200).contains(&dropped), "{dropped}");
    assert!(got.windows(2).all(|w| w[0] < w[1]), "order kept");
}

#[test]
fn a_delayed_link_delivers_no_frame_before_its_delay_and_keeps_the_order() {
    let delay = Duration::from_millis(5);
    let rec = Arc::new(Recorder::default());
    let tx = FaultyTx::new(rec.clone(), Channel::Command, fault(0.0, delay)).unwrap();
    let mut sent_at = Vec::new();
    for seq in 0..200 {
        sent_at.push(Instant::now());
        tx.send(&command(seq)).unwrap();
        if seq % 20 == 0 {
            std::thread::sleep(Duration::from_micros(300));
        }
    }
    // Dropping the link waits for the queued frames.
    drop(tx);
    let got = rec.0.lock().unwrap().clone();
    assert_eq!(got.len(), 200, "every frame is delivered");
    for (i, (seq, at)) in got.iter().enumerate() {
        assert_eq!(*seq, i as u64, "in order");
        assert!(
            *at >= sent_at[i] + delay,
            "frame {i} delivered {:?} after its send",
            *at - sent_at[i]
        );
    }
}

/// A sender that fails every send.
struct Broken;

impl FrameTx<CommandFrame> for Broken {
    fn send(&self, _frame: &CommandFrame) -> Result<()> {
        Err(anyhow!("peer gone"))
    }
}

#[test]
fn a_failure_of_the_delayed_sender_reaches_the_next_send() {
    let tx = FaultyTx::new(
        Broken,
        Channel::Command,
        fault(0.0, Duration::from_micros(100)),
    )
    .unwrap();
    tx.send(&command(0)).unwrap();
    let mut failed = None;
    for seq in 1..10_000 {
        std::thread::sleep(Duration::from_millis(1));
        if let Err(e) = tx.send(&command(seq)) {
            failed = Some(e.to_string());
            break;
        }
    }
    let e = failed.expect("the failure comes back");
    assert!(e.contains("command") && e.contains("peer gone"), "{e}");
}
