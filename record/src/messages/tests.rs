use super::*;

#[test]
fn wall_stamps_map_the_monotonic_clock_and_zero_is_unknown() {
    let clock = WallOffset {
        wall_minus_mono_ns: 1_700_000_000_000_000_000,
    };
    assert_eq!(clock.stamp(0), None);
    let s = clock.stamp(1_500_000_123).unwrap();
    assert_eq!(s.mono_ns, 1_500_000_123);
    assert_eq!(
        s.wall,
        WallTime {
            sec: 1_700_000_001,
            nsec: 500_000_123
        }
    );
}

#[test]
fn a_step_without_stamps_has_no_latency_and_a_stamped_one_has_each_hop() {
    let mut p = PlantTelemetry::default();
    assert_eq!(latency_msg(&p).values(), [None; 6]);
    p.stamps.plant_send = 100;
    p.stamps.attacker_sensor = 110;
    p.stamps.controller_recv = 130;
    p.stamps.controller_send = 160;
    p.stamps.attacker_actuator = 200;
    p.plant_recv = 250;
    assert_eq!(
        latency_msg(&p).values(),
        [Some(150), Some(10), Some(20), Some(30), Some(40), Some(50)]
    );
}

#[test]
fn realtime_steps_without_an_event_have_no_command() {
    let (p, a) = (PlantTelemetry::default(), AttackerTelemetry::default());
    let mut c = ControllerTelemetry::default();
    let clock = WallOffset {
        wall_minus_mono_ns: 0,
    };
    assert!(step_messages(&p, &a, &c, &clock, false).command.is_none());
    assert!(step_messages(&p, &a, &c, &clock, true).command.is_some());
    c.record.event = 1;
    assert!(
        step_messages(&p, &a, &c, &clock, false)
            .command
            .unwrap()
            .event
    );
}
