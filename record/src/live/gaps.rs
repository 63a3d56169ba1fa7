//! What a recorder attached to a running loop saw of each telemetry channel, and which steps
//! of the loop its recording lacks (pure: fed step numbers, no I/O). Nothing missing is
//! silently absent: every step before the recorder joined, between two steps it saw, and
//! after it stopped is counted (docs/recording.md, "Recording a running loop").

use serde::Serialize;

/// Most gaps listed one by one (the count covers them all).
const MAX_LISTED_GAPS: usize = 8;

/// The steps of one channel (or of the joined recording) that a recorder saw.
#[derive(Debug, Default, Clone, PartialEq, Eq, Serialize)]
pub struct ChannelSeen {
    /// Frames seen (one per step).
    pub(crate) seen: u64,
    pub(crate) first: Option<u64>,
    pub(crate) last: Option<u64>,
    /// Steps missing between the first and the last seen.
    pub(crate) gap_steps: u64,
    /// The first gaps, as inclusive [first, last] step ranges.
    pub(crate) gaps: Vec<[u64; 2]>,
    /// Frames whose step was not after the last one seen (a restarted role), not counted.
    pub(crate) out_of_order: u64,
}

impl ChannelSeen {
    /// Counts a frame of `step`.
    pub fn observe(&mut self, step: u64) {
        match self.last {
            None => self.first = Some(step),
            Some(last) if step <= last => {
                self.out_of_order += 1;
                return;
            }
            Some(last) if step > last + 1 => {
                self.gap_steps += step - last - 1;
                if self.gaps.len() < MAX_LISTED_GAPS {
                    self.gaps.push([last + 1, step - 1]);
                }
            }
            Some(_) => {}
        }
        self.seen += 1;
        self.last = Some(step);
    }
}

/// Why a recording of a running loop stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Stop {
    /// The plant's final frame arrived (and the other roles' last steps).
    LoopEnded,
    /// SIGINT or SIGTERM.
    Signal,
    /// `--duration` passed.
    Duration,
    /// The role process that ran the recorder ended.
    RoleEnded,
    /// Every telemetry publisher left without a final frame (the loop was stopped or died).
    LoopGone,
}

/// The steps of the loop a recording lacks.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct Missed {
    /// Steps 0 .. the first recorded one (the recorder joined late).
    pub(crate) before_join: u64,
    /// Steps between the first and the last recorded one.
    pub(crate) in_gaps: u64,
    /// Steps after the last recorded one up to the loop's last step (known when the loop
    /// ended while recording; otherwise up to the scenario's last step).
    pub(crate) after_last: u64,
    pub(crate) total: u64,
}

/// Which steps of a loop of `steps` steps the joined recording `joined` lacks; `ran` is how
/// many steps the loop ran, when its final frame was seen.
pub fn missed(joined: &ChannelSeen, steps: u64, ran: Option<u64>) -> Missed {
    let end = ran.unwrap_or(steps);
    let (before_join, after_last) = match (joined.first, joined.last) {
        (Some(first), Some(last)) => (first, end.saturating_sub(last + 1)),
        _ => (end, 0),
    };
    Missed {
        before_join,
        in_gaps: joined.gap_steps,
        after_last,
        total: before_join + joined.gap_steps + after_last,
    }
}

/// What a recorder saw of a loop: each telemetry channel, the joined steps (the recording),
/// and the missed steps.
#[derive(Debug, Clone, Serialize)]
pub struct LoopSeen {
    pub(crate) loop_id: String,
    pub(crate) stop: Stop,
    pub(crate) recorded: ChannelSeen,
    pub(crate) missed: Missed,
    pub(crate) plant: ChannelSeen,
    pub(crate) attacker: ChannelSeen,
    pub(crate) controller: ChannelSeen,
}

fn range(c: &ChannelSeen) -> String {
    match (c.first, c.last) {
        (Some(f), Some(l)) => format!("steps {f}..={l}"),
        _ => "no steps".into(),
    }
}

impl LoopSeen {
    /// The console report: the recorded steps, every missed step, each channel.
    pub fn human(&self) -> String {
        let m = &self.missed;
        let mut out = format!(
            "recorded {} steps of loop {} ({}), stopped: {:?}\n  missed {} steps: {} before \
             the recorder joined, {} in gaps, {} after the last recorded step\n",
            self.recorded.seen,
            self.loop_id,
            range(&self.recorded),
            self.stop,
            m.total,
            m.before_join,
            m.in_gaps,
            m.after_last
        );
        for (name, c) in [
            ("telemetry/plant", &self.plant),
            ("telemetry/attacker", &self.attacker),
            ("telemetry/controller", &self.controller),
        ] {
            out.push_str(&format!(
                "  {name}: {} frames, {}, {} steps in gaps {:?}\n",
                c.seen,
                range(c),
                c.gap_steps,
                c.gaps
            ));
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn seen(steps: impl IntoIterator<Item = u64>) -> ChannelSeen {
        let mut c = ChannelSeen::default();
        steps.into_iter().for_each(|s| c.observe(s));
        c
    }

    #[test]
    fn gaps_are_counted_in_steps_and_listed() {
        let c = seen([3, 4, 7, 8, 20]);
        assert_eq!((c.seen, c.first, c.last), (5, Some(3), Some(20)));
        assert_eq!(c.gap_steps, 2 + 11);
        assert_eq!(c.gaps, vec![[5, 6], [9, 19]]);
        let c = seen([0, 1, 1, 0, 2]);
        assert_eq!((c.seen, c.gap_steps, c.out_of_order), (3, 0, 2));
        let many = seen((0..100).map(|k| 2 * k));
        assert_eq!(many.gap_steps, 99);
        assert_eq!(many.gaps.len(), MAX_LISTED_GAPS);
    }

    #[test]
    fn a_late_recorder_misses_the_steps_before_it_joined() {
        let joined = seen(250..1000);
        let m = missed(&joined, 1000, Some(1000));
        assert_eq!(m.before_join, 250);
        assert_eq!((m.in_gaps, m.after_last, m.total), (0, 0, 250));
        assert_eq!(m.total + joined.seen, 1000);
    }

    #[test]
    fn a_stopped_recorder_misses_the_rest_and_an_empty_one_everything() {
        let joined = seen((0..10).chain(12..40));
        let m = missed(&joined, 100, None);
        assert_eq!((m.before_join, m.in_gaps, m.after_last), (0, 2, 60));
        assert_eq!(m.total + joined.seen, 100);
        // The loop ended early (divergence after 50 steps): the rest was never run.
        assert_eq!(missed(&joined, 100, Some(50)).after_last, 10);
        let none = missed(&ChannelSeen::default(), 100, None);
        assert_eq!((none.before_join, none.total), (100, 100));
    }
}
