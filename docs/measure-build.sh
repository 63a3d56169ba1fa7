#!/usr/bin/env bash
# The size of the `cpsloop` command and of a role binary, stripped and not: the release
# profile with and without the `zenoh` feature, and the `dist` profile (release + fat LTO,
# one codegen unit) without it (docs/PERFORMANCE.md "Build"). Builds into the workspace's
# target/ (the dist build takes several times the release build's time).
# Usage: docs/measure-build.sh
set -euo pipefail
cd "$(dirname "$0")/.."
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
for build in release/no-zenoh release/zenoh dist/no-zenoh; do
  profile="${build%/*}"
  features="${build#*/}"
  if [ "$features" = no-zenoh ]; then flag=--no-default-features; else flag=; fi
  cargo build --profile "$profile" --quiet -p cpsloop $flag --bins
  for bin in cpsloop cpsloop-plant; do
    cp "target/$profile/$bin" "$out/$bin"
    strip -o "$out/$bin.stripped" "$out/$bin"
    printf '%-17s %-14s %6.1f MB unstripped %5.1f MB stripped\n' "$build" "$bin" \
      "$(echo "$(stat -c %s "$out/$bin") / 1000000" | bc -l)" \
      "$(echo "$(stat -c %s "$out/$bin.stripped") / 1000000" | bc -l)"
  done
done
