#!/usr/bin/env bash
# The size of the `cpsloop` command and of a role binary, stripped and not, with and without
# the `zenoh` feature (docs/PERFORMANCE.md "Build"). Builds into the workspace's target/.
# Usage: docs/measure-build.sh
set -euo pipefail
cd "$(dirname "$0")/.."
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
for features in no-zenoh zenoh; do
  if [ "$features" = no-zenoh ]; then flag=--no-default-features; else flag=; fi
  cargo build --release --quiet -p cpsloop $flag --bins
  for bin in cpsloop cpsloop-plant; do
    cp "target/release/$bin" "$out/$bin"
    strip -o "$out/$bin.stripped" "$out/$bin"
    printf '%-9s %-14s %6.1f MB unstripped %5.1f MB stripped\n' "$features" "$bin" \
      "$(echo "$(stat -c %s "$out/$bin") / 1000000" | bc -l)" \
      "$(echo "$(stat -c %s "$out/$bin.stripped") / 1000000" | bc -l)"
  done
done
