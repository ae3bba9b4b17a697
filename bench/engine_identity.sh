#!/bin/bash
# Two granseg binaries on the engine's regimes: are the trajectories bitwise the same, and what
# does each cost? For an engine change meant to leave the results alone (a faster kernel): run
# it with the binary before the change and the one after. Each case runs once per binary (the
# old, then the new: run the script twice for a second round), into WORKDIR/<case>_<a|b>; timeseries.csv and final_state.csv are compared
# byte for byte, and the cost is printed as nanoseconds per particle-step of user CPU time
# (less disturbed by other jobs on the machine than the wall time summary.json reports).
#
#   bench/engine_identity.sh OLD_BINARY NEW_BINARY [WORKDIR]
#
# STATE=final_state.csv CONFIG=config.toml adds a case started from a run's final state (e.g.
# a long zero-g run's segregated cluster, the state most of a double-cell run is spent in).
# Last, the new binary's first case stopped part way and resumed, against the old one's. Exit
# status 1 if any case differs or fails.
set -u
set -f  # the --set values below hold brackets: no globbing of the unquoted argument lists
if [ $# -lt 2 ]; then
  echo "usage: $0 OLD_BINARY NEW_BINARY [WORKDIR]" >&2
  exit 2
fi
old=$(realpath "$1"); new=$(realpath "$2")
work=${3:-$(mktemp -d /tmp/granseg-identity.XXXXXX)}
mkdir -p "$work"
here=$(cd "$(dirname "$0")/.." && pwd)
sj10="$here/scenarios/sj10.toml"
single="$here/scenarios/single_cell.toml"
g="--set gravity.vector=[9.81,0.0,0.0]"

cases=(
  "zero_g_20hz|$sj10 --set drive.amplitude=3e-3 --set drive.frequency=20.0 --set run.duration=2"
  "gravity_bed|$sj10 --set drive.amplitude=3e-3 --set drive.frequency=9.12 $g --set run.duration=0.6"
  "gravity_20hz|$sj10 --set drive.amplitude=3e-3 --set drive.frequency=20.3 $g --set run.duration=2"
  "two_threads|$sj10 --set drive.amplitude=3e-3 --set drive.frequency=28.8 --set run.threads=2 --set run.duration=1"
  "single_cell|$single --set run.duration=1"
)
if [ -n "${STATE:-}" ]; then
  # A resolved config of an adaptive run cannot be rerun at a fixed length as it stands.
  grep -v -E '^(min_duration|max_duration|until_steady) ' "${CONFIG:?set CONFIG to the config.toml of the run that wrote STATE}" > "$work/state_config.toml"
  cases+=("from_state|$work/state_config.toml --set particles.initial_state=$(realpath "$STATE") --set run.duration=3")
fi

# User CPU seconds (from time's output) over the run's particle-steps (from its summary).
ns_per_particle_step() {
  /usr/bin/python3 - "$1" <<'PY'
import json, sys
out = sys.argv[1]
s = json.load(open(out + "/summary.json"))
user = float(open(out + ".time").read().split()[-1])
print(f"{user / (s['steps'] * s['N']) * 1e9:.3f}")
PY
}

status=0
printf '%-14s %-10s %12s %12s\n' case identical "a ns/p-step" "b ns/p-step"
for c in "${cases[@]}"; do
  name=${c%%|*}
  args=${c#*|}
  cost=()
  for side in a b; do
    bin=$([ $side = a ] && echo "$old" || echo "$new")
    out="$work/${name}_$side"
    rm -rf "$out"
    # shellcheck disable=SC2086
    if ! /usr/bin/time -f "%U" -o "$out.time" "$bin" run $args --out "$out" --set run.checkpoint_interval=0 \
        --set run.snapshot_interval=0 --set run.progress_interval=0 > "$out.log" 2>&1; then
      echo "$name: $bin failed (log: $out.log)" >&2
      status=1
      continue 2
    fi
    cost+=("$(ns_per_particle_step "$out")")
  done
  same=yes
  for f in timeseries.csv final_state.csv; do
    cmp -s "$work/${name}_a/$f" "$work/${name}_b/$f" || same=NO
  done
  [ $same = yes ] || status=1
  printf '%-14s %-10s %12s %12s\n' "$name" "$same" "${cost[0]}" "${cost[1]}"
done
# A run stopped part way (TERM, as a session's end stops the chain) and resumed from its last
# checkpoint ends bitwise as the uninterrupted one: the new binary's first case, checkpoints
# every 0.1 s of simulated time, stopped after 1 s of wall time and resumed, against the old
# binary's uninterrupted run of that case.
name=${cases[0]%%|*}
args=${cases[0]#*|}
out="$work/resumed_b"
rm -rf "$out"
# shellcheck disable=SC2086
timeout -s TERM 1 "$new" run $args --out "$out" --set run.checkpoint_interval=0.1 --set run.snapshot_interval=0 \
  --set run.progress_interval=0 > "$out.log" 2>&1
if [ -f "$out/summary.json" ]; then
  how="(finished within 1 s: not stopped)"
else
  "$new" run --resume "$out" >> "$out.log" 2>&1 || { echo "resumed: $new run --resume failed (log: $out.log)" >&2; status=1; }
  how="($(grep -o 'at t = [0-9.e+-]* s' "$out.log" | head -1 | sed 's/^at/resumed at/'))"
fi
same=yes
for f in timeseries.csv final_state.csv; do
  cmp -s "$work/${name}_a/$f" "$out/$f" || same=NO
done
[ $same = yes ] || status=1
printf '%-14s %-10s %s\n' "resumed" "$same" "$name of b stopped and resumed, against a $how"
echo "outputs in $work"
exit $status
