#!/usr/bin/env python3
"""Combine bench/profile_vs_lammps summaries over seeds (same duration).

Usage: combine_seeds.py OUT.md SUMMARY.csv [SUMMARY.csv ...]

Per code and quantity (cool-end slab fraction, first/last ratio): the mean over seeds, with two
errors: from the block standard errors (sqrt(sum se_i^2) / n) and from the spread between
seeds (sd over seeds / sqrt(n); with 2 seeds, |difference| / 2). Then each granseg variant
against LAMMPS by the rule |difference| <= 2 combined errors, with either error.
"""
import csv
import math
import sys


def main():
    if len(sys.argv) < 3:
        print(__doc__, file=sys.stderr)
        return 2
    out, paths = sys.argv[1], sys.argv[2:]
    rows = [r for p in paths for r in csv.DictReader(open(p))]
    durations = {r["duration_s"] for r in rows}
    if len(durations) != 1:
        sys.exit(f"combine_seeds: different durations {durations}")
    seeds = sorted({r["seed"] for r in rows})
    codes = list(dict.fromkeys(r["code"] for r in rows))
    res = {}
    for c in codes:
        for q in ("first", "ratio"):
            key = ("first_fraction", "first_stderr") if q == "first" else ("ratio_first_last", "ratio_stderr")
            v = [(float(r[key[0]]), float(r[key[1]])) for r in rows if r["code"] == c]
            n = len(v)
            m = sum(x for x, _ in v) / n
            se_block = math.sqrt(sum(s * s for _, s in v)) / n
            se_seed = math.sqrt(sum((x - m) ** 2 for x, _ in v) / (n - 1) / n) if n > 1 else float("nan")
            res[(c, q)] = (m, se_block, se_seed, [x for x, _ in v])
    md = [f"# Seeds {', '.join(seeds)} combined, {durations.pop()} s each", "",
          "| code | quantity | per seed | mean | se (block errors) | se (seed spread) |", "|---|---|---|---|---|---|"]
    for c in codes:
        for q, label in (("first", "cool-end fraction"), ("ratio", "first/last ratio")):
            m, sb, ss, per = res[(c, q)]
            f = ".4f" if q == "first" else ".1f"
            md.append(f"| {c} | {label} | {', '.join(format(x, f) for x in per)} | {m:{f}} | {sb:{f}} | {ss:{f}} |")
    md += ["", "Rule: agree when |difference| <= 2 sqrt(se_1^2 + se_2^2).", "",
           "| comparison | quantity | difference | agrees (block se) | agrees (seed-spread se) |",
           "|---|---|---|---|---|"]
    for c in codes:
        if c == "lammps" or "lammps" not in codes:
            continue
        for q, label in (("first", "cool-end fraction"), ("ratio", "first/last ratio")):
            a, b = res[(c, q)], res[("lammps", q)]
            d = a[0] - b[0]
            cb, cs = math.hypot(a[1], b[1]), math.hypot(a[2], b[2])
            md.append(f"| {c} - lammps | {label} | {d:+.4g} | {'yes' if abs(d) <= 2 * cb else 'no'} "
                      f"(2 se = {2 * cb:.4g}) | {'yes' if abs(d) <= 2 * cs else 'no'} (2 se = {2 * cs:.4g}) |")
    open(out, "w").write("\n".join(md) + "\n")
    print("\n".join(md))
    return 0


if __name__ == "__main__":
    sys.exit(main())
