//! The options of one bench run: what to measure, how long, and where its processes run.

use std::path::PathBuf;

use cpsloop_runtime::ipc::WaitStrategy;
use cpsloop_runtime::placement::PinSpec;

/// Options of `cpsloop bench`.
#[derive(Debug, Clone)]
pub struct BenchArgs {
    /// Output folder for bench.json, bench.md and the runs' own outputs.
    pub out: PathBuf,
    /// Lockstep steps per measurement (the default scenario's 40000; 0: skip the lockstep
    /// rows, the loop over Zenoh, the throughput and the recording's cost).
    pub steps: u64,
    /// Wait strategies to measure in lockstep.
    pub strategies: Vec<WaitStrategy>,
    /// Step cap for pure spin (three spinning processes on two cores cost ~4 ms per hop).
    pub spin_steps: u64,
    /// Wait strategies of the realtime loop.
    pub realtime_strategies: Vec<WaitStrategy>,
    /// Steps of each realtime row (0: skip them).
    pub realtime_steps: u64,
    /// Step rates of the realtime rows, Hz.
    pub realtime_rates: Vec<f64>,
    /// Hog threads beside the realtime loop, one row per count (0: none).
    pub realtime_loads: Vec<usize>,
    /// The realtime roles' and the floor's SCHED_FIFO priority (None: FIFO at 49 where
    /// allowed, else SCHED_OTHER; 0: SCHED_OTHER), as `run --rt-priority`.
    pub rt_priority: Option<u8>,
    /// Repetitions of the timed in-process sim.
    pub sim_repeats: u32,
    /// Steps of the lockstep run watched for memory (0: skip).
    pub memory_steps: u64,
    /// Frame sizes of the payload sweep, bytes (empty: skip it).
    pub payload: Vec<usize>,
    /// Round trips per size and transport of the payload sweep.
    pub payload_steps: u64,
    /// Wait strategy of the payload sweep.
    pub payload_wait: WaitStrategy,
    /// Where the loops' processes run (the real loops and the floors alike).
    pub pin: PinSpec,
}

impl BenchArgs {
    /// How many measurements [`run`] starts (each announced once through its `progress`):
    /// four per lockstep strategy (with the loop over Zenoh, [`zenoh`]) and the sim's
    /// throughput (unless `steps` is 0), one per realtime row (rate × load × strategy),
    /// memory, two per payload size.
    pub fn measurements(&self) -> u64 {
        let lockstep = if self.steps > 0 {
            4 * self.strategies.len() + 1
        } else {
            0
        };
        let realtime = if self.realtime_steps > 0 {
            self.realtime_grid().len()
        } else {
            0
        };
        let sweep = if self.payload_steps > 0 {
            2 * self.payload.len()
        } else {
            0
        };
        (lockstep + realtime + usize::from(self.memory_steps > 0) + sweep) as u64
    }

    /// The realtime rows in the order they run: (rate, load, strategy), strategies innermost.
    pub(crate) fn realtime_grid(&self) -> Vec<(f64, usize, WaitStrategy)> {
        let mut grid = Vec::new();
        for &rate in &self.realtime_rates {
            for &load in &self.realtime_loads {
                for &w in &self.realtime_strategies {
                    grid.push((rate, load, w));
                }
            }
        }
        grid
    }
}

impl Default for BenchArgs {
    fn default() -> Self {
        Self {
            out: PathBuf::from("out/bench"),
            steps: 40_000,
            strategies: vec![
                WaitStrategy::Event,
                WaitStrategy::Spin,
                WaitStrategy::Hybrid,
            ],
            spin_steps: 2000,
            realtime_strategies: vec![cpsloop_runtime::proc::DEFAULT_REALTIME_WAIT],
            realtime_steps: 3000,
            realtime_rates: vec![1000.0, 2000.0, 5000.0],
            realtime_loads: vec![0, 2],
            rt_priority: None,
            sim_repeats: 3,
            memory_steps: 5000,
            payload: vec![64, 1 << 10, 16 << 10, 256 << 10, 1 << 20],
            payload_steps: 2000,
            payload_wait: cpsloop_runtime::proc::DEFAULT_WAIT,
            pin: PinSpec::Auto,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::BenchArgs;
    use cpsloop_runtime::ipc::WaitStrategy;

    #[test]
    fn the_default_bench_announces_every_measurement_it_counts() {
        // 3 lockstep strategies × 4, 3 rates × 2 loads × 1 realtime strategy, throughput,
        // memory, 5 payload sizes × 2.
        let default = BenchArgs::default();
        assert_eq!(default.realtime_grid().len(), 6);
        assert_eq!(default.measurements(), 30);
        let quick = BenchArgs {
            realtime_steps: 0,
            memory_steps: 0,
            payload_steps: 0,
            ..BenchArgs::default()
        };
        assert_eq!(quick.measurements(), 13);
        // Only the realtime grid: 2 rates × 3 loads × 2 strategies.
        let realtime_only = BenchArgs {
            steps: 0,
            memory_steps: 0,
            payload_steps: 0,
            realtime_rates: vec![1000.0, 4000.0],
            realtime_loads: vec![0, 1, 2],
            realtime_strategies: vec![WaitStrategy::Event, WaitStrategy::Hybrid],
            ..BenchArgs::default()
        };
        assert_eq!(realtime_only.measurements(), 12);
        let first = realtime_only.realtime_grid()[0];
        assert_eq!(first, (1000.0, 0, WaitStrategy::Event));
    }
}
