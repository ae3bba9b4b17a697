#!/usr/bin/env bash
# The full reproduction's tables from the committed archive, for docs/reproduction/full/tables/.
#
#   bash scripts/full_tables.sh [ARCHIVE [DEST]]
#     ARCHIVE default archive/repro_full/out, DEST default docs/reproduction/full/tables
#
# Restores ARCHIVE's finished runs into a temporary directory (python/granseg_archive.py
# restore), writes the interim report there with the work tree's build (`build/granseg
# reproduce --full --interim`: it runs nothing, it reads the finished runs), and copies the
# tables of every study that has all its runs (results.csv, points.csv; fig6's flux.csv and
# model/ too) into DEST/<study>/. Studies still missing runs are listed and left alone, so a
# table in DEST is always a whole study's. The interim report stays in the temporary directory
# (printed at the end) for the rows to quote; nothing is committed. ARCHIVE and DEST are taken
# relative to the repository root. For the calibrated reproduction (archive/repro_calibrated/out)
# the interim report needs its --set overrides, so this script is for repro_full only.
set -euo pipefail
cd "$(dirname "$0")/.."
archive=${1:-archive/repro_full/out}
dest=${2:-docs/reproduction/full/tables}
[ -x build/granseg ] || { echo "full_tables: build/granseg missing (bash scripts/build.sh)" >&2; exit 2; }
[ -d "$archive" ] || { echo "full_tables: no archive at $archive" >&2; exit 2; }
out=$(mktemp -d /tmp/granseg-full-tables.XXXXXX)
/usr/bin/python3 python/granseg_archive.py restore "$archive" "$out"
build/granseg reproduce --full --interim --out "$out" > "$out/interim.log" 2>&1 ||
  { cat "$out/interim.log" >&2; exit 1; }
# The studies with every run finished, by the report's own count (python/granseg_report.py).
complete=$(/usr/bin/python3 - "$out" <<'EOF'
import json, os, sys
sys.path.insert(0, "python")
from granseg_report import study_completeness
root = sys.argv[1]
with open(os.path.join(root, "reproduce.json")) as f:
    done = study_completeness(root, json.load(f))
for name, (have, need) in sorted(done.items()):
    print(("complete " if need and have == need else "partial ") + name + f" {have} {need}")
EOF
)
while read -r state name have need; do
  [ -n "$state" ] || continue
  if [ "$state" = complete ]; then
    mkdir -p "$dest/$name"
    for f in results.csv points.csv flux.csv; do
      [ -f "$out/$name/$f" ] && cp "$out/$name/$f" "$dest/$name/$f"
    done
    if [ -d "$out/$name/model" ]; then
      rm -rf "$dest/$name/model" && cp -r "$out/$name/model" "$dest/$name/model"
    fi
    echo "full_tables: $name: all $need runs, tables copied to $dest/$name"
  else
    echo "full_tables: $name: $have of $need runs, left alone"
  fi
done <<< "$complete"
echo "full_tables: the interim report is $out/report.md"
