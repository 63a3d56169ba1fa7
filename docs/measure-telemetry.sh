#!/usr/bin/env bash
# Telemetry off the critical path, each change measured on its own: alternated rounds of
# `cpsloop run` with telemetry batches of 16 or 1 frames, and the launcher's writer thread at
# nice 10 or 0. Prints one line per run and the median of each configuration.
#
#   docs/measure-telemetry.sh [ROUNDS] [LOCKSTEP_STEPS] [REALTIME_STEPS]
#
# Needs a release build (`cargo build --release`) and python3. Numbers are the loop's
# round-trip latency in µs (summary.json latency_ns) and, in realtime, the deadline misses.
set -euo pipefail
rounds=${1:-5}
lock_steps=${2:-40000}
rt_steps=${3:-3000}
bin=${CPSLOOP:-target/release/cpsloop}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT

configs=("batch16-nice10:--telemetry-batch 16 --recorder-nice 10"
         "batch1-nice10:--telemetry-batch 1 --recorder-nice 10"
         "batch16-nice0:--telemetry-batch 16 --recorder-nice 0")
rt_configs=("batch1-nice10:--telemetry-batch 1 --recorder-nice 10"
            "batch16-nice10:--telemetry-batch 16 --recorder-nice 10"
            "batch1-nice0:--telemetry-batch 1 --recorder-nice 0")

run() { # mode steps name options...
  local mode=$1 steps=$2 name=$3; shift 3
  local dir="$out/$mode-$name-$RANDOM"
  "$bin" run --mode "$mode" --steps "$steps" --out "$dir" "$@" >/dev/null 2>&1 || true
  python3 - "$dir/summary.json" "$mode" "$name" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
l = s.get("latency_ns") or {}
us = lambda k: l.get(k, float("nan")) / 1000
print(f"{sys.argv[2]:9} {sys.argv[3]:15} p50 {us('p50'):7.1f} p99 {us('p99'):8.1f} "
      f"p99.9 {us('p999'):9.1f} wall {s['wall_s']:6.3f} s "
      f"misses {s.get('deadline_misses')}")
PY
}

echo "# $(nproc) CPUs, load $(cut -d' ' -f1-3 /proc/loadavg), $(date -u +%FT%TZ)"
for r in $(seq "$rounds"); do
  for c in "${configs[@]}"; do
    # shellcheck disable=SC2086
    run lockstep "$lock_steps" "${c%%:*}" ${c#*:}
  done
  for c in "${rt_configs[@]}"; do
    # shellcheck disable=SC2086
    run realtime "$rt_steps" "${c%%:*}" ${c#*:}
  done
done | tee "$out/all.txt"
echo "# medians over $rounds rounds"
python3 - "$out/all.txt" <<'PY'
import re, statistics, sys
rows = {}
for line in open(sys.argv[1]):
    f = line.split()
    key = (f[0], f[1])
    vals = dict(p50=float(f[3]), p99=float(f[5]), p999=float(f[7]), wall=float(f[9]))
    m = f[-1]
    vals["misses"] = float(m) if m != "None" else float("nan")
    rows.setdefault(key, []).append(vals)
for (mode, name), vs in rows.items():
    med = {k: statistics.median(v[k] for v in vs) for k in vs[0]}
    print(f"{mode:9} {name:15} p50 {med['p50']:7.1f} p99 {med['p99']:8.1f} "
          f"p99.9 {med['p999']:9.1f} wall {med['wall']:6.3f} misses {med['misses']}")
PY
