#!/usr/bin/env bash
# How long the roles outlive a launcher killed with SIGKILL, with two CPU hogs beside them:
# TRIES realtime runs, each killed once it steps; prints, per try, the time until the last
# role process is gone, then the worst.
#   bash docs/measure-launcher-death.sh [TRIES]
set -euo pipefail
cd "$(dirname "$0")/.."
TRIES=${1:-10}
[ -n "${NO_BUILD:-}" ] || cargo build --release --quiet --bin cpsloop --bin cpsloop-plant --bin cpsloop-attacker \
  --bin cpsloop-controller
BIN=$PWD/target/release/cpsloop
OUT=$(mktemp -d)
roles() { pgrep -f -- "--loop $1 " || true; }
worst=0
for i in $(seq 1 "$TRIES"); do
  id="death-$$-$i"
  "$BIN" run --loop "$id" --mode realtime --steps 100000000 --out "$OUT/$i" >/dev/null 2>&1 &
  launcher=$!
  for _ in $(seq 1 300); do
    [ "$(roles "$id" | wc -l)" -ge 3 ] && [ -s "$OUT/$i/trajectory.csv" -o -e /tmp/iceoryx2/cpsloop-$id.token ] && break
    sleep 0.05
  done
  sleep 1
  sh -c 'while :; do :; done' & hog1=$!
  sh -c 'while :; do :; done' & hog2=$!
  start=$(date +%s%N)
  kill -9 "$launcher"
  wait "$launcher" 2>/dev/null || true
  while [ -n "$(roles "$id")" ]; do
    sleep 0.005
    [ $(( $(date +%s%N) - start )) -gt 10000000000 ] && break
  done
  ms=$(( ($(date +%s%N) - start) / 1000000 ))
  kill "$hog1" "$hog2"; wait "$hog1" "$hog2" 2>/dev/null || true
  left=$(roles "$id" | wc -l)
  echo "try $i: roles gone after ${ms} ms (left: $left)"
  [ "$ms" -gt "$worst" ] && worst=$ms
  "$BIN" clean --loop "$id" >/dev/null
done
echo "worst: ${worst} ms over $TRIES tries"
rm -rf "$OUT"
