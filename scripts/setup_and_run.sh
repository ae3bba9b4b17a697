#!/usr/bin/env bash
# From a fresh clone: install dependencies, build, run the default scenario (single cell,
# N = 2000, f = 10 Hz, A = 3 mm, 60 s of simulated time) into out/single_cell, and plot it.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install_deps.sh
bash scripts/build.sh
./build/granseg run scenarios/single_cell.toml --out out/single_cell "$@"
./build/granseg plot out/single_cell
echo "setup_and_run: results in out/single_cell (summary.json, profile.csv, timeseries.csv, *.png)"
