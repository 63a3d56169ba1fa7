//! Labels of a summary for figures ([`Summary::describe`], [`Summary::latency_groups`]).

use super::{LatencyStats as Percentiles, Summary};

impl Summary {
    /// One line naming the run, for figure subtitles.
    pub fn describe(&self) -> String {
        let ms = self.dt * 1e3;
        format!(
            "{} run · preset {} · attack {} · etm {} · controller {} · {} steps of {ms} ms · seed {}",
            self.mode, self.preset, self.attack, self.etm, self.controller, self.steps, self.seed
        )
    }

    /// The loop histogram and the hops, labelled, when the run recorded them.
    pub fn latency_groups(&self) -> Option<Vec<(&'static str, Percentiles)>> {
        let l = self.latency_ns?;
        let mut groups = vec![("loop round trip", l)];
        if let Some(h) = &self.hops_ns {
            groups.extend([
                ("plant → attacker", h.plant_to_attacker),
                ("attacker → controller", h.attacker_to_controller),
                ("controller → attacker", h.controller_to_attacker),
                ("attacker → plant", h.attacker_to_plant),
            ]);
        }
        Some(groups)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SIM: &str = r#"{"mode":"sim","scenario":"paper-example","preset":"paper",
        "controller":"paper","etm":"switching","attack":"paper","n":2,"steps":40000,
        "steps_run":40000,"dt":0.001,"seed":1,"transmissions":264,"diverged":false,
        "diverged_step":null,"diverged_t":null,"iae":1.0}"#;

    #[test]
    fn reads_a_sim_summary_without_latency() {
        let r: Summary = serde_json::from_str(SIM).unwrap();
        assert_eq!(r.metrics.transmissions, 264);
        assert!(r.latency_groups().is_none());
        assert!(r
            .describe()
            .contains("preset paper · attack paper · etm switching"));
        assert!(r.describe().contains("40000 steps of 1 ms"));
    }

    #[test]
    fn the_reader_reads_what_the_writer_wrote() {
        let mut s: Summary = serde_json::from_str(SIM).unwrap();
        s.metrics.max_abs_x_last_half = None;
        s.latency_covers = Some("every step".into());
        let json = serde_json::to_string(&s).unwrap();
        let back: Summary = serde_json::from_str(&json).unwrap();
        assert_eq!(back, s);
        let v: serde_json::Value = serde_json::from_str(&json).unwrap();
        // Flattened: the metrics stay top-level keys, as summary.json always had them.
        assert_eq!(v["transmissions"], 264);
        assert!(v["max_abs_x_last_half"].is_null());
        assert!(v.get("metrics").is_none());
    }

    #[test]
    fn latency_groups_list_the_loop_then_the_hops() {
        let p = r#"{"count":9,"p50":1,"p90":2,"p99":3,"p999":4,"max":5}"#;
        let text = SIM.replace(
            r#""iae":1.0"#,
            &format!(
                r#""latency_ns":{p},"hops_ns":{{"plant_to_attacker":{p},
                "attacker_to_controller":{p},"controller_to_attacker":{p},"attacker_to_plant":{p}}}"#
            ),
        );
        let r: Summary = serde_json::from_str(&text).unwrap();
        let g = r.latency_groups().unwrap();
        assert_eq!(g.len(), 5);
        assert_eq!(g[0].0, "loop round trip");
        assert_eq!(g[4].1.labelled()[3], ("p99.9", 4));
    }
}
