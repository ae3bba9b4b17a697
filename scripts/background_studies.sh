#!/usr/bin/env bash
# The long studies (calibration sweeps, the full reproduction) in the background, at nice 19,
# resumable across sessions and across machines. Not part of the test suite.
#
#   setsid nohup bash scripts/background_studies.sh > ~/granseg-bg.log 2>&1 &   # start or go on
#   kill -TERM -- -"$(cat ~/granseg-bg.pid)"                                     # stop (checkpoints)
# (TERM, not INT: a shell started in the background ignores SIGINT and cannot trap it; granseg
# takes either, writes its checkpoints and exits, and the script saves the archive and stops.)
#   python3 python/granseg_archive.py save ~/calibration/wall archive/calibration/wall  # by hand
#
# GRANSEG_BG_QUICK=1 runs every study with --quick and GRANSEG_ARCHIVE=DIR archives into DIR
# instead of archive/ (both for trying the script out).
#
# Layout: runs in $GRANSEG_BG_ROOT (default $HOME): calibration/<study>/ (one sweep each),
# repro_full/out/ (`granseg reproduce --full`) and repro_calibrated/out/ (fig8 and fig10 again
# with the calibrated preset's wall, `--set contact.wall.restitution=0.95`, and no VTK snapshots,
# `--set run.snapshot_interval=0`: the report's calibrated rows); logs in bg-logs/. Their
# finished runs are mirrored in the work tree's archive/ (archive/calibration/<study>,
# archive/repro_full/out, archive/repro_calibrated/out): at the start the archive is restored
# into the run directories (a new machine goes on from the runs committed last time), after each
# study and every 10 minutes the finished runs are saved into it; committing archive/ is left
# to the engineer (git add archive && git commit).
# At the stop (TERM) the runs in progress are saved too, checkpoint and all (`save
# --unfinished`, into each run's resume/), so that a new machine goes on with them from their
# checkpoints instead of from t = 0.
#
# The binary: an interrupted run's checkpoint resumes only with the build that wrote it (its
# git describe), so the chain keeps one. It is built once into $GRANSEG_BG_ROOT/granseg-bin/
# from the commit named in $ARCHIVE/background_build.txt (the build the archived checkpoints
# came from; a clean checkout of it, in a temporary git worktree, tests and benchmarks off),
# or from HEAD when that file is absent, and the commit is written there. Finished runs are
# reused whatever build made them. To run a newer build (an engine change): delete the binary
# and archive/background_build.txt; the runs in progress then start again from t = 0, unless
# they are finished first by the binary that wrote their checkpoints: stop the chain (TERM),
# run `$GRANSEG_BG_ROOT/granseg-bin/granseg run --resume DIR` for each run directory holding a
# checkpoint.bin and no summary.json, then delete the binary and the file and start the chain,
# which reuses them (done so on 2026-12-22 for the due pair filter's build). (The
# script says when the binary is older than the work tree; a study it cannot read, say with a
# key added since, fails and is logged, and the chain goes on with the next one.)
set -uo pipefail
cd "$(dirname "$0")/.."
root=${GRANSEG_BG_ROOT:-$HOME}
store=${GRANSEG_ARCHIVE:-archive}
quick=()
mode=--full
[ "${GRANSEG_BG_QUICK:-0}" = 1 ] && quick=(--quick) && mode=--quick
bin=$root/granseg-bin/granseg
logs=$root/bg-logs
mkdir -p "$logs" "$root/calibration" "$root/repro_full/out" "$root/repro_calibrated/out"
# One chain at a time: a second one would run the same studies into the same directories.
running=$(cat "$root/granseg-bg.pid" 2> /dev/null || true)
if [ -n "$running" ] && kill -0 "$running" 2> /dev/null &&
   grep -q background_studies "/proc/$running/cmdline" 2> /dev/null; then
  echo "background_studies: already running (pid $running); stop it first: kill -TERM -- -$running"
  exit 1
fi
echo $$ > "$root/granseg-bg.pid"
build_file=$store/background_build.txt
if [ ! -x "$bin" ]; then
  commit=$(git rev-parse HEAD)
  if [ -f "$build_file" ]; then
    if git cat-file -e "$(cat "$build_file")^{commit}" 2> /dev/null; then
      commit=$(cat "$build_file")
    else
      echo "background_studies: $build_file names no commit of this repository; building HEAD"
    fi
  fi
  src=$root/granseg-bin/src
  mkdir -p "$(dirname "$bin")"
  rm -rf "$src" && git worktree prune
  # The build names itself by git describe, whose hash git lengthens as the repository grows:
  # pinned to 7 digits (this commit's length when the chain began) so that a later rebuild of
  # the same commit names itself as its checkpoints do.
  { git worktree add --detach "$src" "$commit" &&
    (cd "$src" && GIT_CONFIG_COUNT=1 GIT_CONFIG_KEY_0=core.abbrev GIT_CONFIG_VALUE_0=7 \
      bash scripts/build.sh -DGRANSEG_BUILD_TESTS=OFF -DGRANSEG_BUILD_BENCH=OFF -DGRANSEG_PYTHON=OFF) &&
    cp "$src/build/granseg" "$bin.tmp" && mv "$bin.tmp" "$bin"; } > "$logs/build.txt" 2>&1 ||
    { echo "background_studies: build of $commit failed ($logs/build.txt)"; rm -f "$root/granseg-bg.pid"; exit 1; }
  git worktree remove --force "$src"
  mkdir -p "$store" && echo "$commit" > "$build_file"
elif [ -f "$build_file" ] && ! "$bin" --version | grep -q "git $(cut -c1-7 "$build_file")"; then
  echo "background_studies: $bin is not the build $build_file names: the archived checkpoints will not resume with it"
fi
echo "background_studies: $("$bin" --version | head -1) (work tree: git $(git rev-parse --short HEAD))"

calibration=(sj10_development wall tangential_damping sj10_wall cell_length drive_amplitude tau_definition window_flux window_20hz divider_thickness wall_damping)
# The reproductions, in this order: output directory, the studies (--only), overrides (--set).
# The results of the paper (brief section 6) first, the extras after them (2026-12-22: at about
# 5 core-hours a session the chain takes many sessions). First the single-cell fig4 and fig6
# (0.6 core-hours with 3 seeds; docs/reproduction/full/tables holds them from an earlier run, not
# their run directories, and the report needs them in the same --out: with them done, a report
# of every finished study can be written at any stop; since 2026-12-22 fig4 has 60 seeds, 2.9
# core-hours more, as its near-exponential row at N = 2000 sits on the rule's bound with 3);
# then the zero-g double-cell studies fig11, fig8
# and fig10 (the calibration compares with them: the window and divider studies with fig11's
# x_l = 10 and 35 mm rows); then fig8 again with the calibrated preset's wall
# (scenarios/sj10_calibrated.toml's one change; the Fig. 7-8 row the brief's wall leaves not
# resolved may be decided there); then fig9; then gravity (the brief's geometry,
# fig10b and fig12, and granseg's variant with the window near the driven piston,
# gravity_window_near_piston); last the extras: fig10 with the initial speed scaled with the
# drive (fig10v: why fig10's rate differs from the paper's), fig10 with the calibrated wall, and
# the sensitivity to k and dt.
# The calibrated reproduction also writes no VTK snapshots (sj10.toml's every 5 s; no table reads
# them): a run that writes them cannot be saved unfinished at a stop (its snapshots would have
# to travel). fig10 has none already, so its config is the same either way.
calibrated_wall="contact.wall.restitution=0.95 run.snapshot_interval=0"
reproductions=("repro_full/out|fig4 fig6|"
               "repro_full/out|fig11 fig8 fig10_|"
               "repro_calibrated/out|fig8|$calibrated_wall"
               "repro_full/out|fig9|"
               "repro_full/out|fig10b fig12 gravity_window|"
               "repro_full/out|fig10v|"
               "repro_calibrated/out|fig10_|$calibrated_wall"
               "repro_full/out|sensitivity|")

archive() { /usr/bin/python3 python/granseg_archive.py "$@"; }
lock=$root/granseg-bg.lock
# One saver at a time (the periodic one, the one after a study, the one at exit).
save() { flock "$lock" /usr/bin/python3 python/granseg_archive.py save "$@"; }
save_all() {  # [--unfinished]: the runs in progress too (at the stop)
  for s in "${calibration[@]}"; do
    [ -d "$root/calibration/$s" ] && save "$@" "$root/calibration/$s" "$store/calibration/$s"
  done
  for d in repro_full/out repro_calibrated/out; do save "$@" "$root/$d" "$store/$d"; done
}
for d in "$store"/calibration/*/; do
  [ -d "$d" ] && archive restore "$d" "$root/calibration/$(basename "$d")"
done
for d in repro_full/out repro_calibrated/out; do
  [ -d "$store/$d" ] && archive restore "$store/$d" "$root/$d"
done

(while sleep 600; do save_all > /dev/null 2>&1; done) &
saver=$!
stopped=0
failed=0
trap 'stopped=1' INT TERM
trap 'kill $saver 2>/dev/null; wait $saver 2>/dev/null; save_all --unfinished; rm -f "$root/granseg-bg.pid"' EXIT

# A study's exit status: 0 finished, 130 or 143 stopped by the signal, anything else failed.
check() {
  local rc=$1 what=$2
  [ "$rc" = 0 ] && return
  if [ $stopped = 1 ]; then exit 130; fi
  failed=$((failed + 1))
  echo "background_studies: $what failed (exit $rc; see its log); going on"
}
for s in "${calibration[@]}"; do
  [ $stopped = 1 ] && exit 130
  nice -n 19 "$bin" sweep "studies/calibration/$s.toml" --out "$root/calibration/$s" --jobs 2 "${quick[@]}" > "$logs/$s.txt" 2>&1
  check $? "calibration $s"
  save "$root/calibration/$s" "$store/calibration/$s"
done
for step in "${reproductions[@]}"; do
  [ $stopped = 1 ] && exit 130
  IFS='|' read -r out only set <<< "$step"
  sets=()
  for kv in $set; do sets+=(--set "$kv"); done
  # --studies: the work tree's, not those of the source the binary was built from (a build of
  # an older commit, in a worktree since removed, would look there).
  # shellcheck disable=SC2086  # the study prefixes are separate arguments of --only
  nice -n 19 "$bin" reproduce "$mode" --only $only "${sets[@]}" --no-report --jobs 2 --studies "$PWD/studies" \
    --out "$root/$out" >> "$logs/reproduce.txt" 2>&1
  check $? "reproduce --only $only ${sets[*]} --out $out"
  save "$root/$out" "$store/$out"
done
if [ $failed = 0 ]; then echo "background_studies: all studies finished"; else echo "background_studies: done, $failed failed"; fi
