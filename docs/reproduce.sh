#!/usr/bin/env bash
# Regenerates everything docs/REPRODUCTION.md shows: the runs, the sweep table and the figures.
#
#   docs/reproduce.sh                # from anywhere inside the repository
#   OUT=/tmp/repro docs/reproduce.sh # put the run folders elsewhere (default out/reproduce)
#
# Writes the run folders (summary.json, trajectory.csv) under $OUT, the measured summaries to
# $OUT/measured.txt, and the committed images and tables to docs/figures/.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
out="${OUT:-out/reproduce}"
figs="docs/figures"
mkdir -p "$out" "$figs/paper" "$figs/tuned"

cargo build --release --quiet
# A private copy of the binary: other builds may replace target/release/cpsloop meanwhile.
bin="$out/cpsloop"
cp target/release/cpsloop "$bin"
size=(--width 1000 --height 650)
log="$out/measured.txt"
: >"$log"

for preset in paper tuned; do
  # The paper's example: section-IV plant, paper attack, switching ETM, 40000 steps of 1 ms.
  "$bin" sim --preset "$preset" --out "$out/$preset" | tee -a "$log"
  # The time-triggered reference (a transmission every step).
  "$bin" sim --preset "$preset" --etm time --out "$out/$preset-time" | tee -a "$log"
  # The non-resilient baseline under the same attack (Fig. 7).
  "$bin" sim --preset "$preset" --controller baseline --out "$out/$preset-baseline" | tee -a "$log"
  "$bin" report "$out/$preset" --baseline "$out/$preset-baseline" \
    --out "$out/figures-$preset" "${size[@]}"
  cp "$out/figures-$preset"/*.png "$figs/$preset/"
done

# The same tuned run as three processes (lockstep): its trajectory must equal the sim's, and
# its summary holds the latency percentiles drawn in the latency chart.
"$bin" run --preset tuned --out "$out/run-tuned" | tee -a "$log"
if cmp -s "$out/run-tuned/trajectory.csv" "$out/tuned/trajectory.csv"; then
  echo "lockstep trajectory == sim trajectory (byte for byte)" | tee -a "$log"
else
  echo "WARNING: lockstep trajectory differs from the sim's" | tee -a "$log"
fi
"$bin" report "$out/run-tuned" --no-baseline --out "$out/figures-run" "${size[@]}"
cp "$out/figures-run/latency.png" "$figs/latency.png"

# The grid: both presets, with and without attack, every ETM strategy. The example's switching
# is periodic and its attacks deterministic, so the seed changes nothing here (try --seeds 1,2:
# the rows repeat exactly); it matters for random switching or random attack profiles.
"$bin" sweep --preset paper,tuned --attack none,paper --etm switching,relative,fixed,time \
  --seeds 1 --out "$out/sweep" | tee -a "$log"
cp "$out/sweep/sweep.md" "$out/sweep/sweep.csv" "$figs/"

echo
echo "machine: $(nproc) CPUs, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)" | tee -a "$log"
echo "wrote $out/ and $figs/; measured summaries in $log"
