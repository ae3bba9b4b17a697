#!/usr/bin/env bash
# Same config, two builds, same trajectory: the Release build (drift kernel cloned for
# AVX-512/AVX2, picked at load time, -O3, 2 threads) against the sanitizer build (baseline
# kernel only, -O2, 1 thread). Both compile without FMA contraction, so every operation must
# round the same way; any difference in final_state.csv or timeseries.csv fails.
#   tests/cross_build_identity.sh RELEASE_BINARY OTHER_BINARY
set -euo pipefail
a="$1"; b="$2"
dir="$(mktemp -d)"
trap 'rm -rf "$dir"' EXIT
cd "$(dirname "$0")/.."
"$a" run scenarios/sj10.toml --set run.duration=0.2 --set run.threads=2 --out "$dir/a" > "$dir/log" 2>&1 ||
  { cat "$dir/log"; exit 1; }
ASAN_OPTIONS=detect_leaks=0 "$b" run scenarios/sj10.toml --set run.duration=0.2 --out "$dir/b" > "$dir/log" 2>&1 ||
  { cat "$dir/log"; exit 1; }
for f in final_state.csv timeseries.csv; do
  if ! cmp -s "$dir/a/$f" "$dir/b/$f"; then
    echo "cross_build_identity: $f differs between $a and $b"
    exit 1
  fi
done
echo "cross_build_identity: $a (2 threads) and $b (1 thread) give bitwise the same timeseries and final state"
