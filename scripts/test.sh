#!/usr/bin/env bash
# The test suite: a Release build with warnings as errors, the Python module and the report's
# verdict rules under pytest, then the same tests under
# AddressSanitizer + UndefinedBehaviorSanitizer and a check that both builds compute the same
# trajectory, then the input readers' fuzz targets for a
# bounded time (clang's libFuzzer; skipped with a message where clang is missing).
# Exit status non-zero on any failure.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs="$(nproc)"
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DGRANSEG_WERROR=ON > /dev/null
cmake --build build -j"$jobs"
ctest --test-dir build -j"$jobs" --output-on-failure
# The Python module (build/python/granseg) and the report's verdict rules (python/granseg_report.py)
# on synthetic tables, under Debian's python3-pytest.
PYTHONPATH="$PWD/build/python" /usr/bin/python3 -m pytest -q tests/python
if [ "${GRANSEG_SKIP_SANITIZERS:-0}" != "1" ]; then
  cmake -S . -B build-sanitize -DCMAKE_BUILD_TYPE=RelWithDebInfo -DGRANSEG_WERROR=ON -DGRANSEG_SANITIZE=ON \
        -DGRANSEG_BUILD_BENCH=OFF > /dev/null
  cmake --build build-sanitize -j"$jobs"
  ctest --test-dir build-sanitize -j"$jobs" --output-on-failure
  tests/cross_build_identity.sh build/granseg build-sanitize/granseg
fi
if [ "${GRANSEG_SKIP_FUZZ:-0}" != "1" ]; then
  if command -v clang++ > /dev/null && CC=clang CXX=clang++ cmake -S fuzz -B build-fuzz > /dev/null 2>&1; then
    cmake --build build-fuzz -j"$jobs"
    seconds="${GRANSEG_FUZZ_SECONDS:-20}"
    for target in config particle_csv flux_table; do
      scratch="$(mktemp -d)"  # new inputs go here; the committed seed corpus stays as it is
      mkdir "$scratch/corpus"
      if ! build-fuzz/"fuzz_${target}" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
           "$scratch/corpus" "fuzz/corpus/${target}" > "$scratch/log" 2>&1 < /dev/null; then
        tail -n 60 "$scratch/log"
        echo "test.sh: fuzz_${target} FAILED (crash input saved in the working directory)"
        exit 1
      fi
      echo "fuzz_${target}: $(grep -E '^Done' "$scratch/log")"
      rm -rf "$scratch"
    done
  else
    echo "test.sh: fuzz targets SKIPPED: clang++ with libFuzzer not available (install clang libclang-rt-14-dev)"
  fi
fi
