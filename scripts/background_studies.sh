#!/usr/bin/env bash
# The long studies (calibration sweeps, the full reproduction) in the background, at nice 19,
# resumable across sessions and across machines. Not part of the test suite.
#
#   setsid nohup bash scripts/background_studies.sh > ~/granseg-bg.log 2>&1 &   # start or go on
#   kill -INT -- -"$(cat ~/granseg-bg.pid)"                                      # stop (checkpoints)
#   python3 python/granseg_archive.py save ~/calibration/wall archive/calibration/wall  # by hand
#
# Layout: runs in $GRANSEG_BG_ROOT (default $HOME): calibration/<study>/ (one sweep each) and
# repro_full/out/ (`granseg reproduce --full`); logs in bg-logs/. Their finished runs are
# mirrored in the work tree's archive/ (archive/calibration/<study>, archive/repro_full/out):
# at the start the archive is restored into the run directories (a new machine goes on from
# the runs committed last time), after each study and every 10 minutes the finished runs are
# saved into it; committing archive/ is left to the engineer (git add archive && git commit).
#
# The binary is copied once to $GRANSEG_BG_ROOT/granseg-bin/granseg and kept: an interrupted
# run's checkpoint refuses a different build, so replacing the binary restarts those runs from
# t = 0 (finished runs are reused whatever build made them). Delete it to run a newer build.
set -uo pipefail
cd "$(dirname "$0")/.."
root=${GRANSEG_BG_ROOT:-$HOME}
bin=$root/granseg-bin/granseg
logs=$root/bg-logs
mkdir -p "$logs" "$root/calibration" "$root/repro_full/out"
echo $$ > "$root/granseg-bg.pid"
if [ ! -x "$bin" ]; then
  [ -x build/granseg ] || bash scripts/build.sh
  mkdir -p "$(dirname "$bin")" && cp build/granseg "$bin"
  echo "background_studies: binary of $(git rev-parse --short HEAD) copied to $bin"
fi

calibration=(sj10_development wall tangential_damping sj10_wall cell_length drive_amplitude tau_definition window_20hz divider_thickness)
# the zero-g studies first (the gravity ones need the bed regime's cost)
zero_g=(fig9 fig10_ fig11 fig8 sensitivity)
gravity=(fig10b fig12)

archive() { /usr/bin/python3 python/granseg_archive.py "$@"; }
save_all() {
  for s in "${calibration[@]}"; do
    [ -d "$root/calibration/$s" ] && archive save "$root/calibration/$s" "archive/calibration/$s"
  done
  archive save "$root/repro_full/out" archive/repro_full/out
}
for d in archive/calibration/*/; do
  [ -d "$d" ] && archive restore "$d" "$root/calibration/$(basename "$d")"
done
[ -d archive/repro_full/out ] && archive restore archive/repro_full/out "$root/repro_full/out"

(while sleep 600; do save_all > /dev/null; done) &
saver=$!
stopped=0
trap 'stopped=1' INT TERM
trap 'kill $saver 2>/dev/null; save_all' EXIT

for s in "${calibration[@]}"; do
  [ $stopped = 1 ] && exit 130
  nice -n 19 "$bin" sweep "studies/calibration/$s.toml" --out "$root/calibration/$s" --jobs 2 > "$logs/$s.txt" 2>&1
  archive save "$root/calibration/$s" "archive/calibration/$s"
done
for only in "${zero_g[*]}" "${gravity[*]}"; do
  [ $stopped = 1 ] && exit 130
  # shellcheck disable=SC2086  # the study prefixes are separate arguments of --only
  nice -n 19 "$bin" reproduce --full --only $only --no-report --jobs 2 --out "$root/repro_full/out" \
    >> "$logs/reproduce.txt" 2>&1
  archive save "$root/repro_full/out" archive/repro_full/out
done
echo "background_studies: all studies finished"
