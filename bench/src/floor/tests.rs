//! The floor roles stepped in one thread over in-memory queues, and the floor processes' code
//! over iceoryx2 and Unix sockets with the three roles in threads of one process.

use std::time::Duration;

use cpsloop_common::frames::{ActuatorFrame, CommandFrame, SensorFrame};
use cpsloop_runtime::ipc::shutdown::Shutdown;
use cpsloop_runtime::ipc::WaitStrategy;
use cpsloop_runtime::runner::{Poll, Step};
use cpsloop_runtime::transport::memory::Queue;

use super::{run_role, timing, FloorAttacker, FloorController, FloorPlant, PlantOutcome};
use crate::child::{Role, Transport};

/// Runs the three roles of a floor in threads (controller, attacker, then plant), checks that
/// only the plant reports, and returns what it measured.
pub(crate) fn roles_in_threads<F>(run: F) -> PlantOutcome
where
    F: Fn(Role) -> anyhow::Result<Option<PlantOutcome>> + Clone + Send + 'static,
{
    let order = [Role::Controller, Role::Attacker, Role::Plant];
    let threads = order.map(|role| {
        let run = run.clone();
        std::thread::spawn(move || run(role))
    });
    let mut plant = None;
    for (role, t) in order.into_iter().zip(threads) {
        let out = t
            .join()
            .expect("role thread")
            .unwrap_or_else(|e| panic!("{}: {e:#}", role.name()));
        assert_eq!(out.is_some(), role == Role::Plant, "{}", role.name());
        plant = plant.or(out);
    }
    plant.expect("the plant's outcome")
}

fn timeout() -> Duration {
    Duration::from_secs_f64(cpsloop_runtime::DEFAULT_TIMEOUT_S)
}

#[test]
fn the_floor_roles_step_the_lockstep_protocol_over_queues() {
    let (st, sa) = (Queue::<SensorFrame>::default(), Queue::default());
    let (c, a) = (
        Queue::<CommandFrame>::default(),
        Queue::<ActuatorFrame>::default(),
    );
    let steps = 5;
    let mut plant = FloorPlant::new(st.clone(), a.clone(), steps);
    let mut attacker = FloorAttacker::new(st, sa.clone(), c.clone(), a);
    let mut controller = FloorController::new(sa, c);
    let mut done = [false; 3];
    for _ in 0..1000 {
        let polls = [plant.poll(), attacker.poll(), controller.poll()];
        for (d, p) in done.iter_mut().zip(polls) {
            *d |= matches!(p.expect("a poll"), Poll::Done);
        }
        if done == [true; 3] {
            break;
        }
    }
    assert_eq!(done, [true; 3], "every role ends after the stop frame");
    let o = plant.outcome();
    assert_eq!(o.latency.count, steps);
    assert_eq!(o.hops.controller_to_attacker.count, steps);
}

#[test]
fn the_floor_runs_over_iceoryx2_in_threads() {
    let steps = 200;
    for wait in [WaitStrategy::Event, WaitStrategy::Hybrid] {
        let id = format!("floortest-{}-{}", std::process::id(), wait.name());
        let out = roles_in_threads(move |role| {
            let t = timing(wait, timeout());
            run_role(
                Transport::Iceoryx2,
                role,
                &id,
                None,
                &t,
                steps,
                &Shutdown::never(),
            )
        });
        assert_eq!(out.latency.count, steps);
        assert_eq!(out.hops.plant_to_attacker.count, steps);
    }
}

#[test]
fn the_floor_runs_over_sockets_in_threads() {
    let dir = tempfile::tempdir().expect("temp dir");
    let steps = 200;
    for wait in [WaitStrategy::Event, WaitStrategy::Hybrid] {
        let d = dir.path().join(wait.name());
        std::fs::create_dir_all(&d).expect("socket dir");
        let out = roles_in_threads(move |role| {
            let t = timing(wait, timeout());
            run_role(
                Transport::Uds,
                role,
                "",
                Some(&d),
                &t,
                steps,
                &Shutdown::never(),
            )
        });
        assert_eq!(out.latency.count, steps);
        assert_eq!(out.hops.attacker_to_plant.count, steps);
    }
}
