#!/usr/bin/env bash
# What a flood of hot-swap requests costs the loop: the lockstep loop's round-trip p50 with
# no flood, with 4 client threads that only wake up as often as a flood's (the machine load
# alone), and with 4 clients sending valid requests back to back; alternated PAIRS times.
#   bash docs/measure-swap-flood.sh [PAIRS] [STEPS]
set -euo pipefail
cd "$(dirname "$0")/.."
PAIRS=${1:-3}
STEPS=${2:-300000}
cargo build --release --quiet --bin cpsloop --example swap_flood
BIN=target/release/cpsloop
FLOOD=target/release/examples/swap_flood
OUT=$(mktemp -d)
p50() { python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['latency_ns']['p50'])" "$1"; }
for i in $(seq 1 "$PAIRS"); do
  $BIN run --loop "quiet-$$-$i" --steps "$STEPS" --attack none --out "$OUT/quiet$i" >/dev/null
  $FLOOD "idle-$$-$i" 4 600 idle &
  pid=$!
  $BIN run --loop "idle-$$-$i" --steps "$STEPS" --attack none --out "$OUT/idle$i" >/dev/null
  kill "$pid" 2>/dev/null || true
  wait "$pid" 2>/dev/null || true
  $FLOOD "flood-$$-$i" 4 600 > "$OUT/flood$i.txt" &
  pid=$!
  $BIN run --loop "flood-$$-$i" --steps "$STEPS" --attack none --out "$OUT/flood$i" >/dev/null
  kill "$pid" 2>/dev/null || true
  wait "$pid" 2>/dev/null || true
  echo "round $i: p50 quiet $(p50 "$OUT/quiet$i/summary.json") ns, load only $(p50 "$OUT/idle$i/summary.json") ns, flooded $(p50 "$OUT/flood$i/summary.json") ns"
done
