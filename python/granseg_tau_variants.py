#!/usr/bin/env python3
"""The waiting time tau of double-cell runs under several readings of its definition.

    PYTHONPATH=build/python /usr/bin/python3 python/granseg_tau_variants.py SWEEP_DIR [--csv OUT]

For every finished run of a sweep directory (runs/<point>/s<seed>/ with summary.json),
granseg's own segregation analysis (granseg.segregation, the code that writes summary.json) is
repeated with tau's level and averaging window changed:
  brief        90 % of eps, centred 5 s mean of |eps_1| (granseg's default, physics brief)
  level 63 %   the same at 1 - 1/e of eps (an e-folding time of the rise)
  level 50 %   the same at half of eps
  instant 90 % 90 % of eps reached by |eps_1| itself (window 0)
  instant 50 % half of eps reached by |eps_1| itself
A censored tau (the level not reached within the run) prints as '>T'; a run that is not
segregated or not resolved has no tau. Prints a Markdown table per point (drive frequency and
Gamma, each variant's mean and standard error over the segregated seeds) and, with --csv, every
run's values.
"""
import csv
import glob
import math
import os
import sys

import numpy as np

# This file's directory holds the granseg package's sources (python/granseg) without the
# compiled core; the built package is the one on PYTHONPATH (build/python).
sys.path = [p for p in sys.path if os.path.abspath(p or ".") != os.path.dirname(os.path.abspath(__file__))]
import granseg  # noqa: E402

VARIANTS = [("brief", 0.9, 5.0), ("level 63 %", 1.0 - math.exp(-1.0), 5.0), ("level 50 %", 0.5, 5.0),
            ("instant 90 %", 0.9, 0.0), ("instant 50 %", 0.5, 0.0)]


def read_toml(path):
    import tomllib
    with open(path, "rb") as f:
        return tomllib.load(f)


def tau_text(seg):
    if seg.get("verdict") != "segregated":
        return None, seg.get("verdict")
    if seg.get("tau_censored"):
        return None, f">{seg.get('tau_lower_bound'):.0f}"
    return seg.get("tau"), None


def main(argv):
    if len(argv) < 2:
        print(__doc__, file=sys.stderr)
        return 2
    sweep = argv[1]
    out_csv = argv[argv.index("--csv") + 1] if "--csv" in argv else None
    rows = []
    for ts_path in sorted(glob.glob(os.path.join(sweep, "runs", "*", "s*", "timeseries.csv"))):
        run_dir = os.path.dirname(ts_path)
        if not os.path.exists(os.path.join(run_dir, "summary.json")):
            continue  # running or interrupted: its series is not the run's
        cfg = read_toml(os.path.join(run_dir, "config.toml"))
        d = np.genfromtxt(ts_path, delimiter=",", names=True)
        total = cfg["particles"]["count"]
        crossings = float(d["crossings_12"][-1] + d["crossings_21"][-1])
        f, a = cfg["drive"]["frequency"], cfg["drive"]["amplitude"]
        row = {"point": run_dir.split(os.sep)[-2], "seed": cfg["run"]["seed"], "frequency": f,
               "Gamma": a * (2 * math.pi * f) ** 2 / 9.80665, "duration": float(d["t"][-1])}
        for name, level, window in VARIANTS:
            seg = granseg.segregation(d["t"], d["eps_1"], total, crossings, tau_level=level, tau_window=window)
            value, note = tau_text(seg)
            row[name] = value
            row[name + " note"] = note
            if name == "brief":
                row["eps"] = seg.get("eps")
                row["verdict"] = seg.get("verdict")
        rows.append(row)
    if not rows:
        print(f"no runs with timeseries.csv under {sweep}/runs", file=sys.stderr)
        return 1
    if out_csv:
        with open(out_csv, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
            w.writeheader()
            w.writerows(rows)
    names = [v[0] for v in VARIANTS]
    print("| f [Hz] | Gamma | seeds (segregated) | eps | " + " | ".join(f"tau, {n} [s]" for n in names) + " |")
    print("|---" * (4 + len(names)) + "|")

    def mean_se(values, digits=1):
        values = [v for v in values if v is not None]
        if not values:
            return "-"
        m = sum(values) / len(values)
        if len(values) < 2:
            return f"{m:.{digits}f}"
        se = math.sqrt(sum((v - m) ** 2 for v in values) / (len(values) - 1) / len(values))
        return f"{m:.{digits}f} +- {se:.{digits}f}"

    for point in sorted({r["point"] for r in rows}):
        rs = [r for r in rows if r["point"] == point]
        seg = [r for r in rs if r["verdict"] == "segregated"]
        cells = []
        for n in names:
            text = mean_se([r[n] for r in seg])
            censored = [r[n + " note"] for r in seg if r[n] is None and r[n + " note"]]
            cells.append(text + (f" ({len(censored)} censored: {', '.join(censored)})" if censored else ""))
        print(f"| {rs[0]['frequency']:g} | {rs[0]['Gamma']:.2f} | {len(rs)} ({len(seg)}) | "
              f"{mean_se([r['eps'] for r in seg], 3)} | " + " | ".join(cells) + " |")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
