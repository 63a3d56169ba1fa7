#!/usr/bin/env bash
# The Zenoh session's settings, each measured on its own: alternated rounds of
# `cpsloop run --transport zenoh` (lockstep, hybrid wait) with Zenoh's own defaults (the
# default transport, its runtime of five thread pools), its low-latency transport, all pools
# handed over to one runtime thread (ZENOH_RUNTIME), both, and this build's default (the
# low-latency transport, Zenoh's pools). Prints one line per run and the median of each
# configuration, beside the same loop over iceoryx2.
#
#   docs/measure-zenoh.sh [ROUNDS] [STEPS]
#
# Needs a release build (`cargo build --release`) and python3. Numbers are the loop's
# round-trip latency in µs (summary.json latency_ns).
set -euo pipefail
rounds=${1:-3}
steps=${2:-5000}
bin=${CPSLOOP:-target/release/cpsloop}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT

# Zenoh's defaults: what this build used before it set its own.
cat >"$out/plain.json5" <<'EOF'
{ scouting: { multicast: { enabled: false } }, listen: { endpoints: [] } }
EOF
cat >"$out/lowlatency.json5" <<'EOF'
{ scouting: { multicast: { enabled: false } }, listen: { endpoints: [] },
  transport: { unicast: { lowlatency: true, qos: { enabled: false } } } }
EOF
zenoh_rt='()'
one_rt='(rx: (handover: app), tx: (handover: app), acc: (handover: app), net: (handover: app))'

z="--transport zenoh"
configs=("zenoh-defaults|$zenoh_rt|$z --zenoh-config $out/plain.json5"
         "lowlatency|$zenoh_rt|$z --zenoh-config $out/lowlatency.json5"
         "one-thread|$one_rt|$z --zenoh-config $out/plain.json5"
         "ll+one-thread|$one_rt|$z --zenoh-config $out/lowlatency.json5"
         "this-build|unset|$z"
         "iceoryx2|unset|--transport iceoryx2")

run() { # name runtime options...
  local name=$1 rt=$2; shift 2
  local dir="$out/$name-$RANDOM"
  if [ "$rt" = unset ]; then
    env -u ZENOH_RUNTIME "$bin" run --steps "$steps" --wait hybrid --no-trajectory \
      --out "$dir" "$@" >/dev/null 2>&1 || true
  else
    ZENOH_RUNTIME="$rt" "$bin" run --steps "$steps" --wait hybrid --no-trajectory \
      --out "$dir" "$@" >/dev/null 2>&1 || true
  fi
  python3 - "$dir/summary.json" "$name" <<'PY'
import json, sys
try:
    s = json.load(open(sys.argv[1]))
except OSError:
    print(f"{sys.argv[2]:15} failed"); sys.exit()
l = s.get("latency_ns") or {}
us = lambda k: l.get(k, float("nan")) / 1000
print(f"{sys.argv[2]:15} p50 {us('p50'):7.1f} p99 {us('p99'):8.1f} "
      f"wall {s['wall_s']:6.3f} s complete {s['complete']}")
PY
}

echo "# $(nproc) CPUs, load $(cut -d' ' -f1-3 /proc/loadavg), $(date -u +%FT%TZ)"
for r in $(seq "$rounds"); do
  for c in "${configs[@]}"; do
    IFS='|' read -r name rt opts <<<"$c"
    # shellcheck disable=SC2086
    run "$name" "$rt" $opts
  done
done | tee "$out/all.txt"
echo "# medians (µs)"
python3 - "$out/all.txt" <<'PY'
import re, statistics, sys
rows = {}
for line in open(sys.argv[1]):
    m = re.match(r"(\S+)\s+p50\s+(\S+)\s+p99\s+(\S+)", line)
    if m:
        rows.setdefault(m[1], []).append((float(m[2]), float(m[3])))
for name, v in rows.items():
    print(f"{name:15} p50 {statistics.median(a for a, _ in v):7.1f} "
          f"p99 {statistics.median(b for _, b in v):8.1f}  ({len(v)} runs)")
PY
echo "# load after: $(cut -d' ' -f1-3 /proc/loadavg)"
