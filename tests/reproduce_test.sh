#!/usr/bin/env bash
# granseg reproduce on two tiny studies (tests/data/tiny_studies, named like the Fig. 6 and Fig. 9 studies so the report treats them as those): quick mode runs each study's
# [quick] variant, writes the study tables, flux.csv and the flux model from the flux study, and
# report.md with a row per result of the paper (studies not run say so); a second invocation
# reuses every run. Needs python3-matplotlib for the report.
#   tests/reproduce_test.sh GRANSEG_BINARY SOURCE_DIR WORK_DIR
set -euo pipefail
granseg="$1"; src="$2"; work="$3"
rm -rf "$work"
fail() { echo "reproduce_test: $*"; exit 1; }
"$granseg" reproduce --quick --studies "$src/tests/data/tiny_studies" --out "$work" --jobs 2 > "$work.log" 2>&1 ||
  { cat "$work.log"; fail "reproduce failed"; }
for f in reproduce.json report.md fig6_tiny_flux/results.csv fig6_tiny_flux/flux.csv fig6_tiny_flux/model/bifurcation.csv \
         fig9_tiny_double/results.csv fig9_tiny_double/points.csv figures/fig6a_flux.png; do
  [ -s "$work/$f" ] || fail "$f missing or empty"
done
# Quick mode: 5 counts x 1 seed and 2 points x 1 seed.
[ "$(($(wc -l < "$work/fig6_tiny_flux/results.csv") - 1))" = 5 ] || fail "fig6_tiny_flux should have 5 quick runs"
[ "$(($(wc -l < "$work/fig9_tiny_double/results.csv") - 1))" = 2 ] || fail "fig9_tiny_double should have 2 quick runs"
grep -q '"mode": "quick"' "$work/reproduce.json" || fail "reproduce.json does not record the mode"
grep -q "0.6" "$work/fig6_tiny_flux/runs/p000/s1/config.toml" || fail "the quick duration did not reach the runs"
grep -q "| Fig. 6a | F(N) is non-monotonic |" "$work/report.md" || fail "report.md lacks the Fig. 6a row"
grep -q "| Fig. 4 | N = 500: near-uniform profile | – |  | \*\*not run\*\*" "$work/report.md" || fail "a study not run must say so"
# Every row states its rule: the rule column of the Fig. 9 row is not empty.
grep -q "| Fig. 9 | .* | onset bracket inside" "$work/report.md" || fail "the Fig. 9 row does not state its rule"
# A second invocation reuses every run.
stamp="$(stat -c %Y "$work/fig6_tiny_flux/runs/p000/s1/summary.json")"
sleep 1
"$granseg" reproduce --quick --studies "$src/tests/data/tiny_studies" --out "$work" --jobs 2 > "$work.log" 2>&1 ||
  { cat "$work.log"; fail "second reproduce failed"; }
[ "$(stat -c %Y "$work/fig6_tiny_flux/runs/p000/s1/summary.json")" = "$stamp" ] || fail "a finished run was rerun"
# An invocation with --only keeps the other studies of the directory in its manifest (the
# report covers them all); one with other overrides (--set) is refused there.
"$granseg" reproduce --quick --studies "$src/tests/data/tiny_studies" --only fig6 --out "$work" --no-report > "$work.log" 2>&1 ||
  { cat "$work.log"; fail "reproduce --only fig6 failed"; }
grep -q '"fig9_tiny_double"' "$work/reproduce.json" || fail "--only dropped the other study from reproduce.json"
if "$granseg" reproduce --quick --studies "$src/tests/data/tiny_studies" --only fig9 --set contact.wall.restitution=0.95 \
     --out "$work" > "$work.log" 2>&1; then fail "--set into a reproduction made without it was accepted"; fi
grep -q "give another --out" "$work.log" || { cat "$work.log"; fail "the refusal does not say what to do"; }
# --set: every run of the chosen studies gets the override, after (over) its study's own [set]; a
# key a study sweeps is refused, naming it; the report puts the second directory's rows beside the first's.
cal="$work.calibrated"
rm -rf "$cal"
if "$granseg" reproduce --quick --studies "$src/tests/data/tiny_studies" --only fig9 --set particles.count=150 \
     --out "$cal" > "$work.log" 2>&1; then fail "--set of a swept key was accepted"; fi
grep -q "particles.count is swept by study fig9_tiny_double" "$work.log" || { cat "$work.log"; fail "the refusal does not name the key and study"; }
"$granseg" reproduce --quick --studies "$src/tests/data/tiny_studies" --only fig9 --set contact.wall.restitution=0.95 \
  --set run.duration=0.2 --out "$cal" --jobs 2 > "$work.log" 2>&1 || { cat "$work.log"; fail "reproduce --set failed"; }
grep -q "^duration = 0.2" "$cal/fig9_tiny_double/runs/p000/s1/config.toml" || fail "--set did not win over the study's [set]"
grep -q '"contact.wall.restitution=0.95"' "$cal/reproduce.json" || fail "reproduce.json does not record --set"
grep -A3 '^ *\[contact.wall\]' "$cal/fig9_tiny_double/runs/p000/s1/config.toml" | grep -q "restitution = 0.9499" ||
  fail "the override did not reach the runs"
grep -A3 '^ *\[contact.wall\]' "$work/fig9_tiny_double/runs/p000/s1/config.toml" | grep -q "restitution = 0.8000" ||
  fail "the default runs should keep the brief's wall restitution"
/usr/bin/python3 "$src/python/granseg_report.py" "$work" --calibrated "$cal" > "$work.log" 2>&1 ||
  { cat "$work.log"; fail "report --calibrated failed"; }
grep -q "| Fig. 9 \*calibrated\* | (\`contact.wall.restitution=0.95\`, \`run.duration=0.2\`) |" "$work/report.md" || fail "no calibrated Fig. 9 row"
if grep -q "Fig. 6a \*calibrated\*" "$work/report.md"; then fail "a calibrated row for a study the calibration did not run"; fi
# --interim runs nothing: with one fig9 run's summary.json gone (so not finished), its table
# leaves that run out, the report says "interim" beside the verdicts of the rows that read the
# study (Fig. 9 and 6b) and of no other, and the run stays unfinished; a plain invocation then
# runs it and the report is whole again.
rm "$work/fig9_tiny_double/runs/p001/s1/summary.json"
"$granseg" reproduce --quick --studies "$src/tests/data/tiny_studies" --interim --out "$work" > "$work.log" 2>&1 ||
  { cat "$work.log"; fail "reproduce --interim failed"; }
grep -q "reproduce --interim: 6 of 7 runs finished" "$work.log" || { cat "$work.log"; fail "--interim does not count the runs"; }
[ ! -e "$work/fig9_tiny_double/runs/p001/s1/summary.json" ] || fail "--interim ran a run"
[ "$(($(wc -l < "$work/fig9_tiny_double/results.csv") - 1))" = 1 ] || fail "--interim's table should hold the 1 finished run"
grep -q "^\*\*Interim report\*\* (.reproduce --interim.: nothing was run for it): 6 of 7 runs finished" "$work/report.md" ||
  fail "the report does not say it is interim"
grep -q "| Fig. 9 | .*(interim: fig9_tiny_double 1 of 2 runs)" "$work/report.md" || fail "the Fig. 9 row is not marked interim"
grep -q "| Fig. 6b | .*(interim: fig9_tiny_double 1 of 2 runs)" "$work/report.md" || fail "the Fig. 6b row is not marked interim"
grep -q "| Fig. 6a | F(N) is non-monotonic | x" "$work/report.md" || fail "the interim report lost the Fig. 6a row"
if grep -q "| Fig. 6a | .*interim" "$work/report.md"; then fail "a row of a complete study is marked interim"; fi
# A study none of whose runs is finished keeps no table of earlier runs: its row says not run.
mv "$work/fig9_tiny_double/runs/p000/s1/summary.json" "$work.p000.json"
"$granseg" reproduce --quick --studies "$src/tests/data/tiny_studies" --interim --out "$work" > "$work.log" 2>&1 ||
  { cat "$work.log"; fail "reproduce --interim with a study of no finished run failed"; }
[ "$(wc -l < "$work/fig9_tiny_double/results.csv")" = 1 ] || fail "--interim kept the table of runs no longer finished"
grep -q "| Fig. 9 | .* | – |  | \*\*not run\*\*" "$work/report.md" || fail "a study with no finished run must say not run"
mv "$work.p000.json" "$work/fig9_tiny_double/runs/p000/s1/summary.json"
"$granseg" reproduce --quick --studies "$src/tests/data/tiny_studies" --out "$work" --jobs 2 > "$work.log" 2>&1 ||
  { cat "$work.log"; fail "reproduce after --interim failed"; }
[ -s "$work/fig9_tiny_double/runs/p001/s1/summary.json" ] || fail "the unfinished run was not run after --interim"
if grep -qi "interim" "$work/report.md"; then fail "a whole reproduction's report still says interim"; fi
echo "reproduce_test: passed"
