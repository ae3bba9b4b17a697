#!/usr/bin/env bash
# The test suite: a Release build with warnings as errors, then the same tests under
# AddressSanitizer + UndefinedBehaviorSanitizer. Exit status non-zero on any failure.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs="$(nproc)"
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DGRANSEG_WERROR=ON > /dev/null
cmake --build build -j"$jobs"
ctest --test-dir build -j"$jobs" --output-on-failure
if [ "${GRANSEG_SKIP_SANITIZERS:-0}" != "1" ]; then
  cmake -S . -B build-sanitize -DCMAKE_BUILD_TYPE=RelWithDebInfo -DGRANSEG_WERROR=ON -DGRANSEG_SANITIZE=ON \
        -DGRANSEG_BUILD_BENCH=OFF > /dev/null
  cmake --build build-sanitize -j"$jobs"
  ctest --test-dir build-sanitize -j"$jobs" --output-on-failure
fi
