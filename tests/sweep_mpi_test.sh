#!/usr/bin/env bash
# A tiny sweep (2 points x 2 seeds) gives the same results.csv run serially, with 2 local
# workers, and over 2 MPI ranks (mpirun). Wall times (the last column) are left out.
# Usage: sweep_mpi_test.sh GRANSEG MPIEXEC SOURCE_DIR WORK_DIR
set -euo pipefail
granseg="$1" mpiexec="$2" src="$3" work="$4"
rm -rf "$work"
mkdir -p "$work"
cat > "$work/tiny.toml" <<TOML
base = "$src/scenarios/sj10.toml"
seeds = 2
[set]
"run.duration" = 0.15
"run.output_interval" = 0.01
"run.snapshot_interval" = 0.0
[grid]
"particles.count" = [60, 90]
TOML
"$granseg" sweep "$work/tiny.toml" --out "$work/serial" --jobs 1
"$granseg" sweep "$work/tiny.toml" --out "$work/workers" --jobs 2
"$mpiexec" --allow-run-as-root --oversubscribe -n 2 "$granseg" sweep "$work/tiny.toml" --out "$work/mpi"
strip() { sed 's/,[^,]*$//' "$1"; }
for d in workers mpi; do
  if ! diff <(strip "$work/serial/results.csv") <(strip "$work/$d/results.csv"); then
    echo "results.csv differs between serial and $d"
    exit 1
  fi
done
test "$(wc -l < "$work/mpi/results.csv")" -eq 5
test "$(ls "$work"/mpi/runs/*/*/summary.json | wc -l)" -eq 4
echo "sweep: serial, 2 workers and 2 MPI ranks agree"
