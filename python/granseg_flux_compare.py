#!/usr/bin/env python3
"""Whether two flux tables F(N) differ, count by count, with a stated rule.

    /usr/bin/python3 python/granseg_flux_compare.py BASE.csv OTHER.csv [OTHER2.csv ...] [--window x20mm]
        [--scale S1 S2 ...]

Each table is a flux.csv of `granseg flux` or of a calibration sweep (flux/gNNN/flux.csv:
N, window, rate, rate_stderr). For every OTHER table against BASE, on the counts both have
for the window:
  - z = (F_other - F_base) / sqrt(se_other^2 + se_base^2) per count;
  - chi^2 = sum z^2 over the k common counts and its p-value under "the same F" (chi^2 with
    k degrees of freedom); the rule: the tables **differ** when p < 0.01, else they are
    **not distinguishable** at these errors (the errors come from 2-3 seeds each and are
    themselves uncertain by 30-50 %, so p is a rough guide, not an exact level);
  - the mean ratio F_other / F_base over the common counts, with its standard error from the
    per-count errors (propagated, the counts independent), to say how large a difference is;
  - the count with the largest |z|.
With --scale, each OTHER table's rates and errors are multiplied by its factor first: e.g. the
zero-g scaling test compares F(N) at f with the base's at f0 scaled by f0 / f.
Prints one Markdown row per OTHER table.
"""
import argparse
import csv
import math
import sys

from scipy.stats import chi2


def read_table(path, window, scale=1.0):
    rows = {}
    with open(path) as f:
        for r in csv.DictReader(f):
            if r["window"] == window and r["rate"] != "":
                rows[int(float(r["N"]))] = (scale * float(r["rate"]), scale * float(r["rate_stderr"] or 0.0))
    return rows


def compare(base, other):
    common = sorted(set(base) & set(other))
    if not common:
        return None
    zs, ratios, ratio_vars = [], [], []
    for n in common:
        (fb, sb), (fo, so) = base[n], other[n]
        se = math.hypot(sb, so)
        zs.append((n, (fo - fb) / se if se > 0 else 0.0))
        if fb > 0:
            r = fo / fb
            ratios.append(r)
            ratio_vars.append(r * r * ((so / fo) ** 2 if fo > 0 else 0.0) + r * r * (sb / fb) ** 2)
    x2 = sum(z * z for _, z in zs)
    k = len(zs)
    p = float(chi2.sf(x2, k))
    mean_ratio = sum(ratios) / len(ratios) if ratios else float("nan")
    mean_ratio_se = math.sqrt(sum(ratio_vars)) / len(ratios) if ratios else float("nan")
    worst = max(zs, key=lambda nz: abs(nz[1]))
    return {"counts": k, "chi2": x2, "p": p, "ratio": mean_ratio, "ratio_se": mean_ratio_se, "worst_N": worst[0],
            "worst_z": worst[1], "beyond_2sigma": sum(1 for _, z in zs if abs(z) > 2.0),
            "verdict": "differ" if p < 0.01 else "not distinguishable"}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("base")
    ap.add_argument("others", nargs="+")
    ap.add_argument("--window", default="x20mm")
    ap.add_argument("--scale", type=float, nargs="+", help="a factor on each OTHER table's rates, in order")
    a = ap.parse_args(argv)
    scales = a.scale or [1.0] * len(a.others)
    if len(scales) != len(a.others):
        print(f"granseg_flux_compare: {len(scales)} --scale factors for {len(a.others)} tables", file=sys.stderr)
        return 2
    try:
        base = read_table(a.base, a.window)
    except (OSError, KeyError, ValueError) as e:
        print(f"granseg_flux_compare: {a.base}: {e}", file=sys.stderr)
        return 2
    print(f"base {a.base}, window {a.window}\n")
    print("| table | counts | mean F / F_base | chi^2 / dof | p | counts beyond 2 sigma | largest z (N) | verdict |")
    print("|---|---|---|---|---|---|---|---|")
    for path, scale in zip(a.others, scales):
        c = compare(base, read_table(path, a.window, scale))
        if scale != 1.0:
            path = f"{path} x {scale:g}"
        if c is None:
            print(f"| {path} | 0 | - | - | - | - | - | no common counts |")
            continue
        print(f"| {path} | {c['counts']} | {c['ratio']:.3f} ± {c['ratio_se']:.3f} | {c['chi2']:.1f} / {c['counts']} | "
              f"{c['p']:.2g} | {c['beyond_2sigma']} | {c['worst_z']:+.1f} ({c['worst_N']}) | {c['verdict']} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
