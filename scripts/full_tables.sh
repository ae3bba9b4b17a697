#!/usr/bin/env bash
# The full reproduction's tables from the committed archive, for docs/reproduction/full/tables/.
#
#   bash scripts/full_tables.sh [ARCHIVE [DEST [CAL_ARCHIVE]]]
#     ARCHIVE default archive/repro_full/out, DEST default docs/reproduction/full/tables,
#     CAL_ARCHIVE default archive/repro_calibrated/out
#
# Restores ARCHIVE's finished runs into a temporary directory (python/granseg_archive.py
# restore), writes the interim report there with the work tree's build (`build/granseg
# reproduce --full --interim`: it runs nothing, it reads the finished runs), and copies the
# tables of every study that has all its runs (results.csv, points.csv; fig6's flux.csv and
# model/ too) into DEST/<study>/. Studies still missing runs are listed and left alone, so a
# table in DEST is always a whole study's. The calibrated reproduction (the background chain's
# repro_calibrated: fig8 and fig10 with the calibrated preset's wall) the same way, from
# CAL_ARCHIVE with the mode and --set overrides its reproduction.json names (python/granseg_archive.py
# keeps them), into DEST/calibrated/<study>/, and its rows go into the interim report beside the
# default's (python/granseg_report.py --calibrated); skipped, with a line that says so, where
# CAL_ARCHIVE holds no reproduction.json. A study's model/ (fig6's flux model) is copied with its
# tables only: after a change of the flux model's code alone, remove DEST/<study>/model first. The interim report stays in the temporary directory (printed at the
# end) for the rows to quote; nothing is committed. Paths are taken relative to the repository
# root.
set -euo pipefail
cd "$(dirname "$0")/.."
archive=${1:-archive/repro_full/out}
dest=${2:-docs/reproduction/full/tables}
cal_archive=${3:-archive/repro_calibrated/out}
[ -x build/granseg ] || { echo "full_tables: build/granseg missing (bash scripts/build.sh)" >&2; exit 2; }
[ -d "$archive" ] || { echo "full_tables: no archive at $archive" >&2; exit 2; }

# Prints "complete|partial NAME HAVE NEED" per study of the reproduction in $1, by the report's
# own count (python/granseg_report.py).
completeness() {
  /usr/bin/python3 - "$1" <<'PY'
import json, os, sys
sys.path.insert(0, "python")
from granseg_report import study_completeness
root = sys.argv[1]
with open(os.path.join(root, "reproduce.json")) as f:
    done = study_completeness(root, json.load(f))
for name, (have, need) in sorted(done.items()):
    print(("complete " if need and have == need else "partial ") + name + f" {have} {need}")
PY
}

# Copies the tables of the complete studies of the reproduction in $1 into $2/<study>/.
copy_tables() {
  local out=$1 to=$2 state name have need states
  states=$(completeness "$out")  # its own line: set -e stops the script where it fails
  while read -r state name have need; do
    [ -n "$state" ] || continue
    if [ "$state" = complete ]; then
      mkdir -p "$to/$name"
      local changed=0
      for f in results.csv points.csv flux.csv; do
        if [ -f "$out/$name/$f" ] && ! cmp -s "$out/$name/$f" "$to/$name/$f"; then
          cp "$out/$name/$f" "$to/$name/$f"
          changed=1
        fi
      done
      # The flux model's files name the temporary flux.csv and the build: rewritten only with
      # the tables they come from, not at every call.
      if [ -d "$out/$name/model" ] && { [ $changed = 1 ] || [ ! -d "$to/$name/model" ]; }; then
        rm -rf "$to/$name/model" && cp -r "$out/$name/model" "$to/$name/model"
      fi
      if [ $changed = 1 ]; then
        echo "full_tables: $name: all $need runs, tables copied to $to/$name"
      else
        echo "full_tables: $name: all $need runs, tables in $to/$name unchanged"
      fi
    else
      echo "full_tables: $name: $have of $need runs, left alone"
    fi
  done <<< "$states"
}

out=$(mktemp -d /tmp/granseg-full-tables.XXXXXX)
/usr/bin/python3 python/granseg_archive.py restore "$archive" "$out"
build/granseg reproduce --full --interim --out "$out" > "$out/interim.log" 2>&1 ||
  { cat "$out/interim.log" >&2; exit 1; }
copy_tables "$out" "$dest"

if [ -f "$cal_archive/reproduction.json" ]; then
  cal=$(mktemp -d /tmp/granseg-full-tables-calibrated.XXXXXX)
  /usr/bin/python3 python/granseg_archive.py restore "$cal_archive" "$cal"
  # The mode, the studies it holds and the overrides it was run with, as reproduce's arguments
  # (an assignment, so that set -e sees the script fail).
  args=$(/usr/bin/python3 - "$cal_archive" <<'PY'
import json, os, sys
root = sys.argv[1]
with open(os.path.join(root, "reproduction.json")) as f:
    record = json.load(f)
studies = sorted(d for d in os.listdir(root) if os.path.isdir(os.path.join(root, d, "runs")))
if not studies or record.get("mode") not in ("full", "quick"):
    sys.exit(f"full_tables: {root}: no study with runs, or no mode in reproduction.json")
print("--" + record["mode"])
print("--only")
print(*studies, sep="\n")
for kv in record.get("set", []):
    print("--set")
    print(kv)
PY
  )
  mapfile -t cal_args <<< "$args"
  build/granseg reproduce --interim --no-report "${cal_args[@]}" --out "$cal" > "$cal/interim.log" 2>&1 ||
    { cat "$cal/interim.log" >&2; exit 1; }
  copy_tables "$cal" "$dest/calibrated" | sed 's/^full_tables: /full_tables: calibrated /'
  /usr/bin/python3 python/granseg_report.py "$out" --calibrated "$cal" >> "$out/interim.log" 2>&1 ||
    { cat "$out/interim.log" >&2; exit 1; }
  echo "full_tables: the calibrated reproduction ($cal, ${cal_args[*]}) has its rows in the report"
else
  echo "full_tables: no calibrated reproduction ($cal_archive/reproduction.json missing): its rows left out"
fi
echo "full_tables: the interim report is $out/report.md"
