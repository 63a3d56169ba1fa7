#!/usr/bin/env bash
# The realtime loop against this machine's wake-up floor, measured the same way at the same
# time: each run of `cpsloop run --mode realtime` has `cpsloop rtcheck` (one probe thread per
# CPU at the loop's policy, sleeping to absolute deadlines) running beside it for the run's
# length, under the same load (plain `sh` busy loops at normal priority, so that a build
# without `--load` is measured under exactly the same load). With OLD=path/to/old/cpsloop the
# old build runs too, alternated round by round with the new one.
#
#   docs/measure-realtime.sh [ROUNDS] [STEPS]            # default 2 rounds of 40000 steps
#   OLD=/tmp/old-target/release/cpsloop docs/measure-realtime.sh 2 40000
#
# Prints one line per run: build, rate, load, deadline misses, rows written of the steps,
# lost frames, the CPU of launcher + roles per second of wall (from /usr/bin/time: the hogs
# are other processes, the probe's CPU is not in it), the scheduling the roles got, and the
# floor's over-budget wake-ups, p99 and max, and the CPU time the host took from this VM
# meanwhile (steal, /proc/stat): a stall no guest priority can prevent. Then the placement comparison under 2 busy loops:
# `--pin auto` (realtime: FIFO roles together on the least busy CPU) against `--pin none` and
# the lockstep placement, and two loops at once with `auto` and with `none`.
set -euo pipefail
rounds=${1:-2}
steps=${2:-40000}
new=${CPSLOOP:-target/release/cpsloop}
old=${OLD:-}
out=$(mktemp -d)
hogs=()
cleanup() { for h in "${hogs[@]}"; do kill "$h" 2>/dev/null || true; done; rm -rf "$out"; }
trap cleanup EXIT

load() { # N: start N busy loops
  for _ in $(seq 1 "$1"); do sh -c 'while :; do :; done' & hogs+=($!); done
}
unload() { for h in "${hogs[@]}"; do kill "$h" 2>/dev/null || true; done; hogs=(); }

steal() { awk '/^cpu /{print $9}' /proc/stat; }   # jiffies the host took from this VM

row() { # build rate load dir timefile floorjson [steal_before steal_after]
  python3 - "$@" <<'PY'
import json, os, sys
build, rate, load, d, timef, floor = sys.argv[1:7]
stolen = ""
if len(sys.argv) > 8:
    hz = os.sysconf("SC_CLK_TCK")
    stolen = f" steal {(int(sys.argv[8]) - int(sys.argv[7])) / hz:.1f} cpu-s"
s = json.load(open(f"{d}/summary.json"))
rows = sum(1 for _ in open(f"{d}/trajectory.csv")) - 1
t = dict(l.strip().split(": ", 1) for l in open(timef) if ": " in l)
cpu = float(t["User time (seconds)"]) + float(t["System time (seconds)"])
wall = s["wall_s"]
lost = sum((s.get("lost_by_channel") or {}).values())
try:
    f = json.load(open(floor))
    fl = f"floor over {f['over_budget']}/{f['periods']} p99 {f['p99_ns']/1e3:.0f} max {f['max_ns']/1e3:.0f} us"
except Exception as e:
    fl = f"floor -"
print(f"{build:4} {rate:>5} Hz load {load}  misses {s.get('deadline_misses')!s:>6} "
      f"rows {rows}/{s['steps']} lost {lost:>5} cpu {100*cpu/wall:6.1f} % "
      f"sched {s.get('scheduling') or 'n/a'} | {fl}{stolen}")
PY
}

one() { # build bin rate load [extra run options...]
  local build=$1 bin=$2 rate=$3 n=$4; shift 4
  local dir="$out/$build-$rate-$n-$RANDOM" dt secs
  dt=$(python3 -c "print(1/$rate)")
  secs=$(python3 -c "print(max(1, $steps/$rate))")
  local s0; s0=$(steal)
  load "$n"
  "$new" rtcheck --rate "$rate" --seconds "$secs" --json "$dir.floor.json" >/dev/null 2>&1 &
  local probe=$!
  /usr/bin/time -v -o "$dir.time" "$bin" run --mode realtime --steps "$steps" --dt "$dt" \
    --out "$dir" "$@" >/dev/null 2>&1 || true
  wait "$probe" || true
  unload
  row "$build" "$rate" "$n" "$dir" "$dir.time" "$dir.floor.json" "$s0" "$(steal)"
}

echo "# $(nproc) CPUs, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)," \
     "load $(cut -d' ' -f1-3 /proc/loadavg), $(date -u +%FT%TZ), $steps steps per run"
for r in $(seq 1 "$rounds"); do
  for n in 0 2; do
    [ -n "$old" ] && one old "$old" 1000 "$n"
    one new "$new" 1000 "$n"
  done
done
for rate in 2000 5000; do
  for n in 0 2; do one new "$new" "$rate" "$n"; done
done

echo "# placement under 2 busy loops, 1 kHz, $steps steps"
for r in $(seq 1 "$rounds"); do
  for pin in auto none plant=0,attacker=1,controller=0,launcher=0; do
    echo "--pin $pin:"
    one new "$new" 1000 2 --pin "$pin"
  done
done
echo "# two loops at once, 1 kHz, $steps steps each, no other load"
for pin in auto none; do
  a="$out/two-a-$RANDOM"; b="$out/two-b-$RANDOM"
  /usr/bin/time -v -o "$a.time" "$new" run --mode realtime --steps "$steps" --pin "$pin" \
    --out "$a" >/dev/null 2>&1 &
  pa=$!
  sleep 1
  /usr/bin/time -v -o "$b.time" "$new" run --mode realtime --steps "$steps" --pin "$pin" \
    --out "$b" >/dev/null 2>&1 || true
  wait "$pa" || true
  echo "--pin $pin (placements: $(python3 -c "import json,sys; print(*[json.load(open(f+'/summary.json'))['placement'] for f in sys.argv[1:]], sep=' / ')" "$a" "$b")):"
  row new 1000 0 "$a" "$a.time" none
  row new 1000 0 "$b" "$b.time" none
done
