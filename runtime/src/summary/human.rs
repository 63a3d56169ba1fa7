//! The console summary of a run: what summary.json says, for reading. Undefined values
//! (the band of a diverged run) show as `–`, never as a number that looks measured.

use cpsloop_common::error::Sig;

use super::{HopsNs, LatencyStats, Summary};
use crate::text::{count, fixed};

/// `part` as a percentage of `whole`.
fn percent(part: u64, whole: u64) -> String {
    format!("{:.2} %", 100.0 * part as f64 / whole.max(1) as f64)
}

/// Most profile segments the console lists (summary.json has all of them).
const MAX_SEGMENTS_SHOWN: usize = 6;

impl Summary {
    /// A short human summary.
    pub fn human(&self) -> String {
        let m = &self.metrics;
        let opt = |v: Option<f64>| v.map_or("–".to_string(), |x| format!("{} s", fixed(x, 4)));
        let mut s = format!(
            "{} | {} preset={} controller={} etm={} attack={} | n={} steps={}/{} dt={} s\n",
            self.mode,
            self.scenario,
            self.preset,
            self.controller,
            self.etm,
            self.attack,
            self.n,
            m.steps_run,
            self.steps,
            Sig(self.dt)
        );
        s += &format!(
            "  diverged={}{}  max|x| (t ≥ T/2) = {}  IAE={}  ISE={}  effort={}\n",
            m.diverged,
            m.diverged_t
                .map_or(String::new(), |t| format!(" at t={} s", fixed(t, 3))),
            m.max_abs_x_last_half
                .map_or("–".to_string(), |v| fixed(v, 5)),
            fixed(m.iae, 4),
            fixed(m.ise, 5),
            fixed(m.control_effort, 2)
        );
        s += &format!(
            "  transmissions={} of {} ({})  inter-event min={} mean={}  rejected={} lost={}\n",
            m.transmissions,
            m.steps_run,
            percent(m.transmissions, m.steps_run),
            opt(m.min_inter_event_s),
            opt(m.mean_inter_event_s),
            self.rejected_frames,
            self.lost_frames
        );
        if let Some(g) = &self.gain_match {
            let list = |v: &[f64]| v.iter().map(|x| Sig(*x).to_string()).collect::<Vec<_>>();
            s += &format!(
                "  baseline gains c^b = [{}] ({}",
                list(&g.c).join(", "),
                g.rule
            );
            if let (Some(x0), Some(r)) = (&g.x0, &g.reference) {
                s += &format!(" rule, reference x(0) = [{}], {r}", list(x0).join(", "));
            }
            if let Some(phi) = &g.phi_star {
                s += &format!(", Φ* = [{}]", list(phi).join(", "));
            }
            s += ")\n";
        }
        s += &self.impact_line();
        s += &self.realtime_line();
        s += &self.missing_line();
        s += &self.forged_line();
        if let Some(l) = &self.latency_ns {
            s += &latency_table(l, self.hops_ns.as_ref());
            if let Some(c) = &self.latency_covers {
                s += &format!("  latency counts {c}\n");
            }
        }
        if self.decimate > 1 {
            s += &format!(
                "  trajectory.csv holds every {}th step (--decimate)\n",
                self.decimate
            );
        }
        s += &format!("  wall {} s", fixed(self.wall_s, 3));
        if let Some(f) = &self.failure {
            s += &format!("\n  INCOMPLETE: {f}");
        }
        s
    }

    /// "wrote DIR/summary.json, …": the files of the run in `dir`.
    pub fn written(&self, dir: &std::path::Path) -> String {
        let traj = if self.trajectory_sha256.is_some() {
            ", trajectory.csv"
        } else {
            ""
        };
        format!(
            "wrote {}/summary.json{traj} and scenario.toml",
            dir.display()
        )
    }

    /// The residual |x − x̌| and, when the profile changed, IAE and max|x| per segment.
    fn impact_line(&self) -> String {
        let a = &self.metrics.attack_impact;
        let Some(r) = a.residual_max_abs else {
            return String::new();
        };
        let mut s = format!("  attack: residual max|x − x̌| = {}", fixed(r, 5));
        if a.segments.len() > 1 {
            let mut segs: Vec<String> = a
                .segments
                .iter()
                .take(MAX_SEGMENTS_SHOWN)
                .map(|g| {
                    format!(
                        "[{} from t={} s: IAE={} max|x|={}]",
                        g.profile,
                        Sig(g.from_t),
                        fixed(g.iae, 4),
                        fixed(g.max_abs_x, 5)
                    )
                })
                .collect();
            let more = a.segments.len().saturating_sub(MAX_SEGMENTS_SHOWN);
            if more > 0 {
                segs.push(format!("(+{more} more in summary.json)"));
            }
            s += &format!("  per profile {}", segs.join(" "));
        }
        s + "\n"
    }

    /// Realtime: how many samples missed their deadline (absent in lockstep, where there is
    /// no deadline).
    fn realtime_line(&self) -> String {
        let Some(misses) = self.deadline_misses else {
            return String::new();
        };
        let missing = self.missing_steps.unwrap_or(0);
        let steps = self.metrics.steps_run + missing;
        let mut s = format!(
            "  deadline misses={} of {} steps ({}), late frames={}, late commands={}, missing \
             rows={}: a miss is a sample period that ended before any actuator frame (not even \
             the held command) arrived; a late frame (at the plant) or command (at the \
             attacker) arrived after its sample's period\n",
            misses,
            steps,
            percent(misses, steps),
            self.late_frames.unwrap_or(0),
            self.late_commands.unwrap_or(0),
            missing
        );
        if let Some(l) = &self.lost_by_channel {
            s += &format!(
                "  lost frames (never arrived) by link: sensor/true={} sensor/attacked={} \
                 actuator={} (samples never answered) command={}\n",
                l.sensor_true, l.sensor_attacked, l.actuator, l.command
            );
        }
        if let Some(d) = &self.fault_dropped {
            s += &format!(
                "  dropped on purpose by --link-fault: sensor/true={} sensor/attacked={} \
                 actuator={} command={}\n",
                d.sensor_true, d.sensor_attacked, d.actuator, d.command
            );
        }
        s
    }

    /// The messages dropped as forged, replayed or malformed by channel (a network
    /// transport's), or nothing when no channel travels over one.
    fn forged_line(&self) -> String {
        match &self.forged_frames {
            Some(f) => format!(
                "  dropped as forged, replayed or malformed (never applied): sensor/true={} \
                 sensor/attacked={} actuator={} command={}\n",
                f.sensor_true, f.sensor_attacked, f.actuator, f.command
            ),
            None => String::new(),
        }
    }

    /// "missing N rows …" with the first gaps, or nothing when no step lacks its row.
    fn missing_line(&self) -> String {
        let Some(n) = self.missing_steps.filter(|&n| n > 0) else {
            return String::new();
        };
        let ranges: Vec<String> = self
            .missing_ranges
            .iter()
            .map(|[a, b]| {
                if a == b {
                    format!("{a}")
                } else {
                    format!("{a}-{b}")
                }
            })
            .collect();
        let listed: u64 = self.missing_ranges.iter().map(|[a, b]| b - a + 1).sum();
        let more = if listed < n { ", ..." } else { "" };
        format!(
            "  MISSING {}: steps {}{more} have no row in trajectory.csv (telemetry lost)\n",
            count(n, "row"),
            ranges.join(", ")
        )
    }
}

/// The latency table of the human summary (µs).
pub fn latency_table(loop_ns: &LatencyStats, hops: Option<&HopsNs>) -> String {
    let row = |name: &str, l: &LatencyStats| {
        // No sample, no number: a 0.0 would read as a measured zero latency.
        let us = |v: u64| match l.count {
            0 => "–".to_string(),
            _ => format!("{:.1}", v as f64 / 1000.0),
        };
        format!(
            "  {name:<24} {:>8} {:>9} {:>9} {:>9} {:>9} {:>9}\n",
            l.count,
            us(l.p50),
            us(l.p90),
            us(l.p99),
            us(l.p999),
            us(l.max)
        )
    };
    let mut s = format!(
        "  {:<24} {:>8} {:>9} {:>9} {:>9} {:>9} {:>9}\n",
        "latency (µs)", "count", "p50", "p90", "p99", "p99.9", "max"
    );
    s += &row("loop round trip", loop_ns);
    if let Some(h) = hops {
        s += &row("plant → attacker", &h.plant_to_attacker);
        s += &row("attacker → controller", &h.attacker_to_controller);
        s += &row("controller → attacker", &h.controller_to_attacker);
        s += &row("attacker → plant", &h.attacker_to_plant);
    }
    s
}

#[cfg(test)]
mod tests {
    use cpsloop_common::impact::Segment;

    use super::super::ByChannel;

    use super::*;

    #[test]
    fn a_latency_row_without_samples_shows_no_numbers() {
        let none = LatencyStats::default();
        let one = LatencyStats {
            count: 1,
            p50: 1500,
            ..LatencyStats::default()
        };
        let t = latency_table(&none, None);
        let row = t.lines().nth(1).unwrap_or_default();
        assert!(!row.contains("0.0") && row.matches('–').count() == 5, "{t}");
        let t = latency_table(&one, None);
        assert!(t.lines().nth(1).unwrap_or_default().contains("1.5"), "{t}");
    }

    #[test]
    fn the_console_says_what_was_dropped_as_forged_only_over_a_network() {
        let mut s = Summary::default();
        assert!(!s.human().contains("forged"));
        s.forged_frames = Some(ByChannel {
            actuator: 7,
            command: 2,
            ..ByChannel::default()
        });
        let line = s.forged_line();
        assert!(
            line.contains("forged, replayed or malformed")
                && line.contains("actuator=7 command=2")
                && line.contains("sensor/true=0"),
            "{line}"
        );
        assert!(s.human().contains(line.trim()));
    }

    #[test]
    fn the_console_lists_the_first_segments_and_says_how_many_more() {
        let mut s = Summary::default();
        s.metrics.attack_impact.residual_max_abs = Some(0.5);
        s.metrics.attack_impact.segments = (0..10)
            .map(|i| Segment {
                profile: i,
                from_t: f64::from(i) * 0.1,
                ..Segment::default()
            })
            .collect();
        let line = s.impact_line();
        assert!(
            line.starts_with("  attack: residual max|x − x̌| = 0.50000  per profile [0 from t=0 s")
        );
        assert!(line.contains("[5 from t=0.5 s"), "{line}");
        assert!(!line.contains("[6 from"), "{line}");
        assert!(
            line.trim_end().ends_with("(+4 more in summary.json)"),
            "{line}"
        );
        // A diverged run's band and a huge effort read as such.
        s.metrics.diverged = true;
        s.metrics.control_effort = 6.6e104;
        let h = s.human();
        assert!(h.contains("max|x| (t ≥ T/2) = –"), "{h}");
        assert!(h.contains("effort=6.6e104"), "{h}");
    }
}
