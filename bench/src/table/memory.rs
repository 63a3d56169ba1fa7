//! The memory table: peak RSS of the real roles and of the floors' processes, and the loop's
//! shared memory.

use std::collections::BTreeMap;
use std::fmt::Write;

use super::cells::kib;
use crate::report::BenchReport;

/// Peak RSS of each floor role, the largest over the strategies, per transport.
fn floor_peaks(r: &BenchReport) -> [(&'static str, BTreeMap<String, u64>); 2] {
    let mut iox = BTreeMap::new();
    let mut uds = BTreeMap::new();
    for row in &r.lockstep {
        for (map, res) in [(&mut iox, &row.floor_iceoryx2), (&mut uds, &row.floor_uds)] {
            for (role, k) in &res.vm_hwm_kib {
                let e: &mut u64 = map.entry(role.clone()).or_default();
                *e = (*e).max(*k);
            }
        }
    }
    [("iceoryx2", iox), ("UDS", uds)]
}

/// The memory of one loop (none when not measured).
pub(super) fn memory_table(s: &mut String, r: &BenchReport) {
    let Some(mem) = &r.memory else {
        return;
    };
    let _ = writeln!(s, "\n## Memory\n");
    let _ = writeln!(s, "| process | peak RSS (VmHWM) |\n|---|---|");
    for (role, k) in &mem.roles_vm_hwm_kib {
        let _ = writeln!(s, "| {role} (real role, {}) | {} |", mem.strategy, kib(*k));
    }
    for (what, peaks) in floor_peaks(r) {
        for (role, k) in peaks {
            let _ = writeln!(
                s,
                "| floor {what} {role} (max over strategies) | {} |",
                kib(k)
            );
        }
    }
    let _ = writeln!(
        s,
        "| bench process (runs the launcher in-process) | {} |",
        kib(mem.bench_process_vm_hwm_kib)
    );
    let _ = writeln!(
        s,
        "\nShared memory of one loop: {} files in /dev/shm, {:.1} MiB apparent, {:.1} MiB \
         allocated.\nMethod: {}.",
        mem.shm.files,
        mem.shm.apparent_bytes as f64 / (1024.0 * 1024.0),
        mem.shm.allocated_bytes as f64 / (1024.0 * 1024.0),
        mem.method
    );
}
