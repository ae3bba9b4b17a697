#!/usr/bin/env python3
"""PNG figures of a granseg run directory.

    granseg plot DIR          (or: /usr/bin/python3 python/granseg_plot.py DIR)

Writes into DIR:
  profile.png   density profile along the vibration axis (paper Fig. 4), with block errors
  energy.png    energy series: kinetic, rotational, elastic; work by walls, dissipation, balance
"""
import csv
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    cols = {name: [] for name in header}
    for r in body:
        for name, v in zip(header, r):
            cols[name].append(float(v))
    return cols


def plot_profile(run_dir, summary):
    prof = read_csv(os.path.join(run_dir, "profile.csv"))
    x_mm = [1e3 * x for x in prof["x_center"]]
    width_mm = 1e3 * (prof["x_hi"][0] - prof["x_lo"][0])
    n = summary.get("N", "?")
    steady = summary.get("steady_interval", {})
    fig, (ax, axl) = plt.subplots(1, 2, figsize=(10, 4))
    for a, log in ((ax, False), (axl, True)):
        a.bar(x_mm, prof["fraction"], width=0.9 * width_mm, yerr=prof["fraction_stderr"],
              color="#4477aa", ecolor="k", capsize=2)
        a.axhline(1.0 / len(x_mm), color="gray", ls="--", lw=1, label="uniform")
        a.set_xlabel("x from the cool end [mm]  (piston at x = L)")
        a.set_ylabel("fraction of particles per slab")
        if log:
            a.set_yscale("log")
            a.set_title("log scale: a straight line is exponential")
        else:
            a.set_title(f"N = {n}, steady state {steady.get('start', 0):g}-{steady.get('end', 0):g} s")
        a.legend()
    fig.tight_layout()
    out = os.path.join(run_dir, "profile.png")
    fig.savefig(out, dpi=120)
    plt.close(fig)
    return out


def plot_energy(run_dir):
    ts = read_csv(os.path.join(run_dir, "timeseries.csv"))
    t = ts["t"]
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(8, 7), sharex=True)
    a1.plot(t, ts["kinetic_translational"], label="kinetic (translation)")
    a1.plot(t, ts["kinetic_rotational"], label="kinetic (rotation)")
    a1.plot(t, ts["elastic"], label="elastic (contacts)")
    a1.set_ylabel("energy [J]")
    a1.set_yscale("log")
    a1.legend()
    a2.plot(t, ts["work_by_walls"], label="work done by the walls")
    a2.plot(t, ts["dissipated"], label="dissipated in contacts")
    a2.plot(t, ts["energy_balance_drift"], label="balance drift (integration error)")
    a2.set_xlabel("t [s]")
    a2.set_ylabel("cumulative energy [J]")
    a2.legend()
    fig.tight_layout()
    out = os.path.join(run_dir, "energy.png")
    fig.savefig(out, dpi=120)
    plt.close(fig)
    return out


def main(argv):
    if len(argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    run_dir = argv[1]
    summary_path = os.path.join(run_dir, "summary.json")
    if not os.path.exists(summary_path):
        print(f"granseg plot: {run_dir} has no summary.json (not a finished run directory)", file=sys.stderr)
        return 1
    with open(summary_path) as f:
        summary = json.load(f)
    written = []
    if os.path.exists(os.path.join(run_dir, "profile.csv")):
        written.append(plot_profile(run_dir, summary))
    written.append(plot_energy(run_dir))
    for w in written:
        print(f"granseg plot: wrote {w}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
