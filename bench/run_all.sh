#!/usr/bin/env bash
# The figures of docs/performance.md: whole-run benchmarks at 1 and 2 threads, from the
# initial state and from a steady state. Needs a Release build (scripts/build.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
b=build/bench/granseg_bench_run
steps=${STEPS:-50000}
for threads in 1 2; do
  for case in floor2000 single1000 single2000 double2400; do
    "$b" "$case" "$steps" 0 "$threads"
  done
done
# Steady state: 10 s of driving first (the cluster at the cool end has formed).
for threads in 1 2; do
  "$b" single2000 "$steps" 10 "$threads"
done
# The contact-heavy state of the gravity studies: a bed on the piston at Gamma = 1 (0.4 s of
# warm-up lets it form).
"$b" gravity2400 20000 0.4 1
