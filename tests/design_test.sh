#!/usr/bin/env bash
# granseg design end to end on tests/data/tiny_design/tiny.toml: the flux scan, the model stage,
# the ranking, one confirmed candidate, the tables, the answer and the figures; a second
# invocation reuses every run; bad input exits 2 naming the key and writes nothing; a limit that
# excludes every candidate is an answer ("no feasible design", exit 0), not an error.
#   tests/design_test.sh GRANSEG_BINARY SOURCE_DIR WORK_DIR
set -euo pipefail
granseg="$1"; src="$2"; work="$3"
rm -rf "$work"; mkdir -p "$work"
fail() { echo "design_test: $*"; exit 1; }
design="$src/tests/data/tiny_design/tiny.toml"
out="$work/out"
"$granseg" design "$design" --out "$out" --jobs 2 > "$work/log" 2>&1 || { cat "$work/log"; fail "design failed"; }
for f in design.csv confirm.csv summary.json report.md design.toml base_config.toml \
         flux/f7Hz_A2mm_g0/flux.csv flux/f7Hz_A2mm_g0/base_config.toml figures/design_f7Hz_A2mm_g0.png \
         figures/confirm.png; do
  [ -s "$out/$f" ] || fail "$f missing or empty"
done
# 2 drives x 2 N x 2 windows; the 12 Hz drive (Gamma 1.16) is beyond the limit and not scanned.
[ "$(($(wc -l < "$out/design.csv") - 1))" = 8 ] || fail "design.csv should have 8 candidates"
[ "$(grep -c 'Gamma = 1.16 > max_gamma = 1' "$out/design.csv")" = 4 ] || fail "the 12 Hz candidates must be infeasible by Gamma"
[ ! -e "$out/flux/f12Hz_A2mm_g0" ] || fail "a drive beyond the limit was scanned"
[ "$(($(wc -l < "$out/confirm.csv") - 1))" = 1 ] || fail "confirm.csv should have the one confirmed candidate"
[ -d "$out/confirm" ] && [ "$(ls "$out"/confirm/*/ | grep -c '^s[12]$')" = 2 ] || fail "two confirmation seeds expected"
grep -q '"answer": "best feasible design"' "$out/summary.json" || fail "summary.json has no answer"
grep -q '^\*\*Best feasible design\*\*' "$out/report.md" || fail "report.md does not name the best design"
# Every row has the header's fields (csv rules: the reason may be quoted).
/usr/bin/python3 - "$out/design.csv" "$out/confirm.csv" <<'PY' || fail "a table's rows do not match its header"
import csv, sys
for path in sys.argv[1:]:
    rows = list(csv.reader(open(path)))
    assert all(len(r) == len(rows[0]) for r in rows), path
    head = rows[0]
    if "feasible" in head:
        for r in rows[1:]:
            d = dict(zip(head, r))
            assert d["feasible"] in ("0", "1") and (d["rank"] == "") == (d["feasible"] == "0"), r
PY
# The same command again reuses the scans and the confirmations.
stamp="$(stat -c %Y "$out/flux/f7Hz_A2mm_g0/runs/N00040/s1/summary.json")"
sleep 1
"$granseg" design "$design" --out "$out" --jobs 2 > "$work/log2" 2>&1 || { cat "$work/log2"; fail "second design failed"; }
[ "$(stat -c %Y "$out/flux/f7Hz_A2mm_g0/runs/N00040/s1/summary.json")" = "$stamp" ] || fail "a finished scan run was rerun"
# The table of the first call, passed with --flux, replaces the scan: nothing new is run.
"$granseg" design "$design" --out "$work/given" --flux "$out/flux/f7Hz_A2mm_g0/flux.csv" --confirm 0 \
  > "$work/log3" 2>&1 || { cat "$work/log3"; fail "design with --flux failed"; }
[ ! -e "$work/given/flux" ] || fail "--flux should replace the scan"
cmp -s <(cut -d, -f1-18 "$out/design.csv") <(cut -d, -f1-18 "$work/given/design.csv") ||
  fail "the same table must give the same model columns"
# A table that matches no candidate (here: the amplitude given in mm) is refused before anything is written.
cp "$out/flux/f7Hz_A2mm_g0/flux.csv" "$work/bare.csv"
set +e
"$granseg" design "$design" --out "$work/unmatched" --flux "$work/bare.csv,frequency=7,amplitude=2" > "$work/log6" 2>&1
rc=$?
set -e
[ "$rc" = 2 ] || { cat "$work/log6"; fail "an unmatched --flux table should exit 2, got $rc"; }
grep -q "matches no candidate" "$work/log6" || fail "the message should say the table matches no candidate"
[ ! -e "$work/unmatched" ] || fail "a refused design must not write its directory"
# A window whose F(N) rises over the whole table (the smoothed F has no maximum, as in the
# cool-end cluster) is named, with what it may mean, in the log, report.md and summary.json; a
# window whose F peaks is not.
cat > "$work/shaped.csv" <<'CSV'
N,window,rate,rate_stderr
20,x15mm,10,0.2
40,x15mm,16,0.2
60,x15mm,12,0.2
80,x15mm,8,0.2
20,x30mm,5,0.2
40,x30mm,10,0.2
60,x30mm,15,0.2
80,x30mm,20,0.2
CSV
"$granseg" design "$design" --out "$work/shaped" --flux "$work/shaped.csv,frequency=7,amplitude=0.002" --confirm 0 \
  > "$work/log8" 2>&1 || { cat "$work/log8"; fail "design with a shaped table failed"; }
grep -q "window x30mm: F(N) has no maximum up to N = 80" "$work/log8" || { cat "$work/log8"; fail "no warning for the rising F"; }
! grep -q "window x15mm: F(N) has no maximum" "$work/log8" || fail "a warning for the peaked F"
grep -q '^\*\*Windows where F(N) has no maximum\*\*.* at x30mm (table up to N = 80)\. Either the critical N' "$work/shaped/report.md" ||
  fail "report.md should name the window without a maximum"
/usr/bin/python3 - "$work/shaped/summary.json" <<'PY' || fail "summary.json's flux_without_maximum"
import json, sys
w = json.load(open(sys.argv[1]))["flux_without_maximum"]
assert [(e["window"], e["flux_table_N_max"]) for e in w] == [("x30mm", 80)], w
PY
# Without a confirmation, no confirm.csv of an earlier call stays.
"$granseg" design "$design" --out "$out" --confirm 0 > "$work/log7" 2>&1 || { cat "$work/log7"; fail "--confirm 0 failed"; }
[ ! -e "$out/confirm.csv" ] || fail "a stale confirm.csv stayed"
# A design refused before anything is written: exit 2, the message names KEY, no DIR.
expect_refused() {  # FILE NAME KEY WHAT
  local rc
  set +e
  "$granseg" design "$1" --out "$work/$2" > "$work/log_$2" 2>&1
  rc=$?
  set -e
  [ "$rc" = 2 ] || { cat "$work/log_$2"; fail "$4 should exit 2, got $rc"; }
  grep -q "$3" "$work/log_$2" || fail "the message should name $3"
  [ ! -e "$work/$2" ] || fail "a refused design must not write its directory"
}
# Bad input: a window outside the wall exits 2, names the key, and writes no directory.
sed 's/"window.center" = \[0.015, 0.030\]/"window.center" = [0.015, 0.078]/' "$design" > "$work/bad.toml"
sed -i "s|^base = .*|base = \"$src/scenarios/sj10.toml\"|" "$work/bad.toml"
expect_refused "$work/bad.toml" bad window.center "a window outside the wall"
# Confirming the base's own choice when it is not a candidate (the base here is the SJ-10
# scenario, N = 2400): exit 2 naming confirm.base, no directory.
sed "s|^base = .*|base = \"$src/scenarios/sj10.toml\"|" "$design" > "$work/base.toml"
sed -i 's/^seeds = 2$/seeds = 2\nbase = true/' "$work/base.toml"
grep -q '^base = true' "$work/base.toml" || fail "the test's design should ask for the base's confirmation"
expect_refused "$work/base.toml" base confirm.base "confirm.base without the base among the candidates"
# A limit that excludes everything: the answer is "no feasible design", with the nearest candidate.
sed 's/max_gamma = 1.0/max_gamma = 0.1/' "$design" > "$work/none.toml"
sed -i "s|^base = .*|base = \"$src/scenarios/sj10.toml\"|" "$work/none.toml"
"$granseg" design "$work/none.toml" --out "$work/none" > "$work/log5" 2>&1 || { cat "$work/log5"; fail "no feasible design must exit 0"; }
grep -q '"answer": "no feasible design"' "$work/none/summary.json" || fail "summary.json should say no feasible design"
grep -q '"nearest_breaks": "Gamma = 0.394 > max_gamma = 0.1"' "$work/none/summary.json" || fail "the nearest candidate and its limit"
echo "design_test: passed"
