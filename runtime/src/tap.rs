//! A second consumer of the joined telemetry beside the trajectory rows: the recording of
//! `--record FILE.mcap` (implemented above the runtime, which links no recording format).
//! The recorder hands it every joined step and the plant's final frame, on the thread that
//! drains the telemetry; an implementation keeps that cheap (copy, batch, write elsewhere).
//! [`Fanout`] feeds several (`run --record FILE.mcap --foxglove`: the recording and the live
//! view).

use cpsloop_common::frames::{AttackerTelemetry, ControllerTelemetry, PlantTelemetry};

/// Receives the telemetry the recorder joined (in step order).
pub trait Tap {
    /// The three roles' telemetry of one step, as joined into a trajectory row.
    fn step(&mut self, p: &PlantTelemetry, a: &AttackerTelemetry, c: &ControllerTelemetry);
    /// The plant's final frame (counters, the last step; not a row).
    fn last(&mut self, p: &PlantTelemetry);
}

/// Hands every step and the final frame to each of its taps, in order.
#[derive(Default)]
pub struct Fanout(pub Vec<Box<dyn Tap>>);

impl Fanout {
    /// One tap as itself, several as a fan-out.
    pub fn of(mut taps: Vec<Box<dyn Tap>>) -> Box<dyn Tap> {
        if taps.len() == 1 {
            if let Some(t) = taps.pop() {
                return t;
            }
        }
        Box::new(Self(taps))
    }
}

impl Tap for Fanout {
    fn step(&mut self, p: &PlantTelemetry, a: &AttackerTelemetry, c: &ControllerTelemetry) {
        for t in &mut self.0 {
            t.step(p, a, c);
        }
    }

    fn last(&mut self, p: &PlantTelemetry) {
        for t in &mut self.0 {
            t.last(p);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::{Arc, Mutex};

    struct Count(Arc<Mutex<(u32, u32)>>);

    impl Tap for Count {
        fn step(&mut self, _: &PlantTelemetry, _: &AttackerTelemetry, _: &ControllerTelemetry) {
            self.0.lock().unwrap().0 += 1;
        }
        fn last(&mut self, _: &PlantTelemetry) {
            self.0.lock().unwrap().1 += 1;
        }
    }

    #[test]
    fn every_tap_sees_every_step_and_the_last_frame() {
        let (a, b) = (Arc::default(), Arc::default());
        let mut f = Fanout::of(vec![
            Box::new(Count(Arc::clone(&a))),
            Box::new(Count(Arc::clone(&b))),
        ]);
        let (p, at, c) = Default::default();
        f.step(&p, &at, &c);
        f.step(&p, &at, &c);
        f.last(&p);
        assert_eq!(*a.lock().unwrap(), (2, 1));
        assert_eq!(*b.lock().unwrap(), (2, 1));
    }
}
