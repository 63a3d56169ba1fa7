#!/usr/bin/env bash
# Regenerates everything docs/REPRODUCTION.md shows: point runs, distributions over x(0),
# basin maps, the attack-family study, the ablation, the figures and the three-process run.
#
#   docs/reproduce.sh                # from anywhere inside the repository
#   OUT=/tmp/repro docs/reproduce.sh # put the run folders elsewhere (default out/reproduce)
#   SAMPLES=200 docs/reproduce.sh    # starts per distribution cell (default 100)
#
# Writes run folders under $OUT, the console output to $OUT/measured.txt, and the committed
# images and tables to docs/figures/, then reruns every claim of docs/claims.toml (a drift
# fails the script). About 75 minutes on 2 CPUs (about 40 for the runs, 35 for the claims).
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
out="${OUT:-out/reproduce}"
samples="${SAMPLES:-100}"
figs="docs/figures"
mkdir -p "$out" "$figs"

cargo build --release --quiet
# A private copy of the binary: other builds may replace target/release/cpsloop meanwhile.
bin="$out/cpsloop"
cp target/release/cpsloop "$bin"
export RUST_LOG="${RUST_LOG:-error}"
size=(--width 1000 --height 650)
log="$out/measured.txt"
: >"$log"
presets=paper,paper-free,tuned
controllers=paper,baseline,baseline-tuned

# 1. Point runs from the paper's x(0) = [0.5, -0.5]: every preset, the resilient scheme, both
#    fair baselines, the time-triggered reference (δ = μ = 0) and the (74)-regime variant.
for preset in paper paper-free tuned; do
  for controller in paper baseline; do
    "$bin" sim --preset "$preset" --controller "$controller" --out "$out/$preset-$controller" | tee -a "$log"
  done
  for etm in time time-regime; do
    "$bin" sim --preset "$preset" --etm "$etm" --out "$out/$preset-$etm" | tee -a "$log"
  done
done
"$bin" sim --controller baseline-tuned --out "$out/baseline-tuned" | tee -a "$log"

# 2. Figures of the paper's Figs. 1-7 (resilient vs the gain-matched baseline).
for preset in paper paper-free tuned; do
  mkdir -p "$figs/$preset"
  "$bin" report "$out/$preset-paper" --baseline "$out/$preset-baseline" \
    --out "$out/figures-$preset" "${size[@]}"
  cp "$out/figures-$preset"/*.png "$figs/$preset/"
done

# 3. Distributions: every preset x controller, with and without the paper attack, over
#    $samples uniform starts in [-2, 2]^2; and the chaos test: $samples starts within 1e-9 of
#    the paper's x(0).
"$bin" sweep --preset $presets --controller $controllers --attack paper,none \
  --x0-box=-2:2 --samples "$samples" --out "$out/dist-box" | tee -a "$log"
"$bin" sweep --preset $presets --controller $controllers --attack paper \
  --perturb 1e-9 --samples "$samples" --out "$out/dist-perturb" | tee -a "$log"
"$bin" sweep --preset $presets --controller paper --attack paper,none \
  --etm switching,time,time-regime --x0-box=-2:2 --samples "$samples" \
  --out "$out/dist-etm" | tee -a "$log"
for d in dist-box dist-perturb dist-etm; do
  cp "$out/$d/sweep.md" "$figs/$d.md"
  cp "$out/$d/sweep.csv" "$figs/$d.csv"
done

# 4. Basin maps on the 9x9 grid of x(0) in [-2, 2]^2.
"$bin" basin --preset $presets --controller $controllers --out "$out/basin" | tee -a "$log"
mkdir -p "$figs/basin"
cp "$out/basin"/*.png "$out/basin/basin.md" "$out/basin/basin.csv" "$figs/basin/"

# 5. Where resilience matters: attack families swept in magnitude.
"$bin" resilience --samples "$samples" --out "$out/resilience" | tee -a "$log"
mkdir -p "$figs/resilience"
cp "$out/resilience"/*.png "$out/resilience/resilience.md" "$out/resilience/resilience.csv" \
  "$figs/resilience/"

# 6. Ablations: each departure from a printed value restored one at a time.
for of in tuned paper-free; do
  "$bin" ablate --of "$of" --against paper --out "$out/ablate-$of" | tee -a "$log"
  cp "$out/ablate-$of/ablation.md" "$figs/ablation-$of.md"
done

# 6b. Which mechanism does the work: each named part of the scheme switched off alone, under
#     no attack, the paper attack and every attack family, on the same starts (about 8 minutes).
"$bin" ablate --mechanisms --samples "$samples" --radius 1 --out "$out/mechanisms" | tee -a "$log"
cp "$out/mechanisms/mechanisms.md" "$out/mechanisms/mechanisms.csv" "$figs/"

# 6c. Robustness: the paper attack x1, x2, x3 at four timings (1 ms x 40000, the 20 s reading
#     0.5 ms x 40000, 0.5 ms x 80000, 2 ms x 20000) for every controller, signed included; the
#     same run sweeps actuator reversal (actuator-gain, m = 1.1 ... 3) for the sign-keeping law
#     (about 6 minutes). Then the grid over [-2, 2]^2 with band threshold 0.02 (about 4 minutes).
"$bin" resilience --family actuator-gain --magnitudes 0,1.1,1.5,2,2.5,3 \
  --controller paper,baseline,baseline-tuned,signed --paper-scales 1,2,3 \
  --samples "$samples" --out "$out/robustness" | tee -a "$log"
"$bin" resilience --family actuator-gain --magnitudes 0 --paper-scales 1,2,3 \
  --samples "$samples" --box 2 --band-threshold 0.02 --out "$out/robustness-box2" | tee -a "$log"
mkdir -p "$figs/robustness"
cp "$out/robustness/resilience.md" "$figs/robustness/robustness.md"
cp "$out/robustness/robustness.csv" "$out/robustness/resilience.csv" "$figs/robustness/"
cp "$out/robustness/resilience_actuator-gain.png" "$figs/robustness/"
cp "$out/robustness-box2/resilience.md" "$figs/robustness/robustness-box2.md"
cp "$out/robustness-box2/robustness.csv" "$figs/robustness/robustness-box2.csv"

# 6d. Beyond the paper: the sign-keeping law's gain c_n scanned under actuator reversal
#     (about a minute each).
mkdir -p "$figs/signed"
for cn in 1.311 5 20 35 70; do
  "$bin" resilience --family actuator-gain --magnitudes 1.1,1.5,2,2.5,3 --controller signed \
    --samples "$samples" --set "controller.params.c=[0.5737,$cn]" --out "$out/signed-cn-$cn" \
    | tee -a "$log"
  cp "$out/signed-cn-$cn/resilience.md" "$figs/signed/cn-$cn.md"
done

# 7. The tuned run as three processes (lockstep): its trajectory must equal the sim's.
"$bin" run --preset tuned --out "$out/run-tuned" | tee -a "$log"
if cmp -s "$out/run-tuned/trajectory.csv" "$out/tuned-paper/trajectory.csv"; then
  echo "lockstep trajectory == sim trajectory (byte for byte)" | tee -a "$log"
else
  echo "WARNING: lockstep trajectory differs from the sim's" | tee -a "$log"
fi
"$bin" report "$out/run-tuned" --no-baseline --out "$out/figures-run" "${size[@]}"
cp "$out/figures-run/latency.png" "$figs/latency.png"

# 8. Every documented number (docs/claims.toml), rerun and compared with the pages.
"$bin" claims check --root "$root" 2>&1 | tee -a "$log"

# The docs' long examples (sh,runnable-slow blocks), run as written.
cargo test --release --test it -- --ignored doc_commands::slow_runnable_blocks_run 2>&1 | tee -a "$log"

echo
echo "machine: $(nproc) CPUs, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)" | tee -a "$log"
echo "wrote $out/ and $figs/; console output in $log"
