//! The realtime attacker's held command and its lost-command count, driven in-process over
//! in-memory queues: a single non-finite command is forwarded once as it came (the plant
//! refuses that one frame) and never held, so every sample after it carries the last finite
//! command; forged, wrapped, reordered and duplicated command numbers never inflate
//! `lost_commands` past the samples sent.

use cpsloop_attacker::profile::CompileContext;
use cpsloop_attacker::{builtin_profile, CompiledProfile};
use cpsloop_common::frames::{ActuatorFrame, AttackerTelemetry, CommandFrame, SensorFrame};
use cpsloop_common::scenario::Scenario;
use cpsloop_runtime::role::{AttackerRole, PlantRole};
use cpsloop_runtime::runner::{AttackerPorts, AttackerRunner, NoSwaps, Poll, Step};
use cpsloop_runtime::transport::memory::Queue;
use cpsloop_runtime::Mode;

type Runner = AttackerRunner<
    Queue<SensorFrame>,
    Queue<SensorFrame>,
    Queue<CommandFrame>,
    Queue<ActuatorFrame>,
    Queue<AttackerTelemetry>,
    NoSwaps,
>;

const DT: f64 = 0.001;

fn no_clock() -> u64 {
    0
}

/// A realtime attacker without an attack, and the test's ends of its channels: (true state
/// in, commands in, actuator frames out, telemetry out).
#[allow(clippy::type_complexity)]
fn attacker() -> (
    Runner,
    Queue<SensorFrame>,
    Queue<CommandFrame>,
    Queue<ActuatorFrame>,
    Queue<AttackerTelemetry>,
) {
    let ctx = CompileContext {
        n: 2,
        dt: DT,
        horizon: 10.0,
        seed: 1,
    };
    let profile = CompiledProfile::compile(&builtin_profile("none").unwrap(), &ctx).unwrap();
    let (sensor_true, command, actuator, telemetry) = Default::default();
    let ports = AttackerPorts {
        sensor_true: Queue::clone(&sensor_true),
        sensor_attacked: Queue::default(),
        command: Queue::clone(&command),
        actuator: Queue::clone(&actuator),
        telemetry: Queue::clone(&telemetry),
    };
    let role = AttackerRole::new(profile, 2);
    let runner = AttackerRunner::new(role, DT, Mode::Realtime, ports, NoSwaps, no_clock);
    (runner, sensor_true, command, actuator, telemetry)
}

fn sample(k: u64) -> SensorFrame {
    SensorFrame {
        seq: k,
        step: k,
        t: k as f64 * DT,
        n: 2,
        ..Default::default()
    }
}

fn command(sample: u64, number: u32, v: f64) -> CommandFrame {
    CommandFrame {
        seq: sample,
        step: sample,
        v,
        event: 1,
        number,
        ..Default::default()
    }
}

/// Polls until the runner waits (the event window of a sample) or nothing is left.
fn run(r: &mut Runner) {
    for _ in 0..1000 {
        match r.poll().unwrap() {
            Poll::Progress => {}
            Poll::Pending(_) | Poll::Done => return,
        }
    }
    panic!("the attacker never waited");
}

/// Drains a queue.
fn drain<T: Copy>(q: &Queue<T>) -> Vec<T> {
    use cpsloop_runtime::transport::FrameRx;
    std::iter::from_fn(|| q.try_recv().unwrap()).collect()
}

fn send<T: Copy>(q: &Queue<T>, f: T) {
    use cpsloop_runtime::transport::FrameTx;
    q.send(&f).unwrap();
}

#[test]
fn a_single_non_finite_command_is_forwarded_once_and_never_held() {
    let (mut r, sensor, commands, actuator, _tel) = attacker();
    send(&sensor, sample(0));
    send(&commands, command(0, 0, 1.5));
    run(&mut r);
    // The NaN event answering sample 0, then 20 samples with no command.
    send(&commands, command(0, 1, f64::NAN));
    run(&mut r);
    for k in 1..=20 {
        send(&sensor, sample(k));
        run(&mut r);
    }
    let frames = drain(&actuator);
    let nan = frames.iter().filter(|a| !a.v.is_finite()).count();
    assert_eq!(
        nan, 1,
        "the NaN went to the plant once, as it came: {frames:?}"
    );
    let after = &frames[frames.len() - 20..];
    assert!(
        after.iter().all(|a| a.v == 1.5),
        "every later sample carries the last finite command: {after:?}"
    );
    assert_eq!(r.non_finite_commands(), 1);

    // The plant refuses the one non-finite frame, not every sample after it.
    let mut plant = PlantRole::new(&Scenario::default_scenario()).unwrap();
    for a in &frames {
        plant.on_actuator(Some(a)).unwrap();
    }
    assert_eq!(plant.rejected_frames, 1);
}

#[test]
fn forged_command_numbers_count_no_more_lost_commands_than_samples() {
    let (mut r, sensor, commands, _actuator, tel) = attacker();
    let samples = 50u64;
    for k in 0..samples {
        send(&sensor, sample(k));
        // The honest command, a forged one far ahead answering a sample never sent, a
        // duplicate, and a stale one far behind.
        send(&commands, command(k, k as u32, 0.5));
        send(
            &commands,
            command(u64::MAX, 1_617_096_984u32.wrapping_add(k as u32), 0.5),
        );
        send(&commands, command(k, k as u32, 0.5));
        send(&commands, command(k, (k as u32).wrapping_sub(1000), 0.5));
        run(&mut r);
    }
    send(&sensor, sample(samples));
    run(&mut r);
    let lost = drain(&tel)
        .iter()
        .map(|t| t.lost_commands)
        .max()
        .unwrap_or(0);
    assert!(
        lost <= samples,
        "lost_commands {lost} after {samples} samples"
    );
}
